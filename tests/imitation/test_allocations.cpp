// ImitationPipeline::process() allocates nothing (the header's promise, for the real-time loop):
// the C allocator (malloc and its family: operator new and Eigen's heap matrices both end there)
// is interposed in this test executable by counting versions, and the
// shared recordings (all frames in memory first) run through the pipeline with the counter armed,
// in the default, frame-by-frame and seed variants and with the arm options.
#include <mobimo/imitation/imitation_pipeline.hpp>

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "../support/counting_allocator.hpp"
#include "nao_test_robot.hpp"
#include "one_leg_balance.hpp"

namespace im = mobimo::imitation;

namespace {

long allocationsWhileProcessing(const im::MocapRecording& recording,
                                const im::ImitationParams& params) {
  const im::test::NaoTestRobot& robot = im::test::naoTestRobot();
  im::ImitationPipeline pipeline(robot.model, robot.semantic, robot.config, params);
  pipeline.start(recording.metadata, recording.frames.empty() ? nullptr : &recording.frames[0]);
  pipeline.process(recording.frames.front());  // the first frame may size scratch buffers
  mobimo::test_support::AllocationCounter counter;
  for (std::size_t k = 1; k < recording.frames.size(); ++k) pipeline.process(recording.frames[k]);
  return counter.count();
}

}  // namespace

TEST(ImitationAllocations, ProcessAllocatesNothing) {
  if (!mobimo::test_support::kCountsAllocations) GTEST_SKIP() << "AddressSanitizer owns malloc";
  {  // the counter sees allocations in this executable: operator new and Eigen's malloc
    mobimo::test_support::AllocationCounter counter;
    const std::vector<double> probe(16, 1.0);
    EXPECT_EQ(counter.count(), 1);
    Eigen::VectorXd heap(64);
    heap.setConstant(probe[3]);
    volatile double sum = heap.sum();
    EXPECT_EQ(counter.count(), 2) << sum;
  }
  std::vector<std::pair<std::string, im::MocapRecording>> recordings;
  recordings.emplace_back("one-leg balance", im::test::oneLegBalance());
  for (const char* name : {"test_mocap.mvnx", "test_mocap.bvh", "cmu_131_01_walk.bvh"})
    if (auto recording = im::test::sharedRecording(name))
      recordings.emplace_back(name, std::move(*recording));
  im::ImitationParams options;
  options.arm_branch_seeds = true;
  options.limit_arm_joint_speed = true;
  for (const auto& [name, recording] : recordings)
    for (const auto& [variant, params] :
         {std::pair{"default", im::ImitationParams{}},
          std::pair{"frame by frame", im::ImitationParams::frameByFrame()},
          std::pair{"seed", im::ImitationParams::faithful()}, std::pair{"arm options", options}})
      EXPECT_EQ(allocationsWhileProcessing(recording, params), 0) << name << ", " << variant;
}
