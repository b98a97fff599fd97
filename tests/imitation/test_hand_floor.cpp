// The hands' error floor over the joint limits: for every frame of the shared recordings, the
// certified nearest reachable point of each arm (core::nearestReachablePosition, branch and
// bound) to the mapped hand target. No pose can beat it, so the pipeline's per-frame error must
// not be below it; the gap between the two is what a better arm IK could still gain.
#include <mobimo/core/nearest_reachable.hpp>
#include <mobimo/imitation/imitation_pipeline.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <optional>

#include "nao_test_robot.hpp"

namespace im = mobimo::imitation;
namespace core = mobimo::core;

namespace {

using Robot = im::test::NaoTestRobot;

struct HandFloor {
  double error_cm = 0.0;  ///< pipeline: mean over frames and both hands of |generated - mapped|
  double floor_cm = 0.0;  ///< certified: mean of the nearest reachable distances (lower bounds)
  double gap_cm = 0.0;    ///< mean of error - upper bound of the search (what IK could gain)
  int frames = 0;
};

/// The pipeline on every frame; the search on every `stride`-th (it takes ~10 ms per hand).
HandFloor handFloor(const Robot& robot, const im::MocapRecording& recording,
                    const im::ImitationParams& params, int stride = 1) {
  im::ImitationPipeline pipeline(robot.model, robot.semantic, robot.config, params);
  pipeline.start(recording.metadata, recording.frames.empty() ? nullptr : &recording.frames[0]);
  std::array<std::optional<core::Chain>, 2> chains;
  std::array<std::optional<core::ChainData>, 2> chain_data;
  std::array<std::optional<core::NearestReachableWorkspace>, 2> workspaces;
  for (const im::Limb limb : {im::Limb::LeftArm, im::Limb::RightArm}) {
    const auto i = static_cast<std::size_t>(limb);
    const im::LimbConfig& config = robot.config.limbs[i];
    chains[i].emplace(robot.model, config.root, config.tip, config.locked);
    chain_data[i].emplace(*chains[i]);
    workspaces[i].emplace(*chains[i]);
  }
  core::NearestReachableParams search;
  search.tolerance = 2e-4;
  HandFloor floor;
  for (std::size_t f = 0; f < recording.frames.size(); ++f) {
    const im::MocapFrame& frame = recording.frames[f];
    const im::FrameResult result = pipeline.process(frame);
    if (f % static_cast<std::size_t>(stride) != 0) continue;
    for (const im::Limb limb : {im::Limb::LeftArm, im::Limb::RightArm}) {
      const auto i = static_cast<std::size_t>(limb);
      const core::NearestReachableResult nearest = core::nearestReachablePosition(
          *chains[i], *chain_data[i], *workspaces[i], pipeline.mappedTargets()[i], search);
      EXPECT_TRUE(nearest.converged) << recording.metadata.source << " frame " << frame.index;
      // the certified floor holds for the pipeline's pose too (1e-9: rounding)
      EXPECT_GE(result.error[i], nearest.lower_m - 1e-9)
          << recording.metadata.source << " frame " << frame.index << " " << im::limbName(limb);
      floor.error_cm += 100.0 * result.error[i];
      floor.floor_cm += 100.0 * nearest.lower_m;
      floor.gap_cm += 100.0 * (result.error[i] - nearest.upper_m);
    }
    ++floor.frames;
  }
  const double samples = 2.0 * std::max(floor.frames, 1);
  floor.error_cm /= samples;
  floor.floor_cm /= samples;
  floor.gap_cm /= samples;
  return floor;
}

std::optional<im::MocapRecording> shared(const std::string& name) {
  return im::test::sharedRecording(name);
}

}  // namespace

void print(const std::string& name, const HandFloor& improved, const HandFloor& seed) {
  std::cout << name << " (" << improved.frames << " frames searched): hands " << improved.error_cm
            << " cm (seed variant " << seed.error_cm << "), joint-limit floor " << improved.floor_cm
            << " cm, IK gap " << improved.gap_cm << " cm (seed variant " << seed.gap_cm << ")\n";
}

// test_mocap (arms only; the legs keep the stance): the certified floor is below every frame's
// error in both variants, and the improved variant's arm IK ends within 0.03 cm (mean) of the
// nearest reachable points (the seed variant's DLS stops 0.14-0.31 cm short). The IK's accuracy
// is measured without the joint speed limit (with it the hands lag fast targets by design:
// docs/imitation.md, "Executable output").
TEST(HandFloor, TestMocapHandsEndAtTheJointLimitFloor) {
  const Robot& robot = im::test::naoTestRobot();
  int recordings = 0;
  for (const char* name : {"test_mocap.mvnx", "test_mocap.bvh"}) {
    const std::optional<im::MocapRecording> recording = shared(name);
    if (!recording) continue;
    ++recordings;
    const HandFloor improved =
        handFloor(robot, *recording, im::ImitationParams::withoutJointSpeedLimit());
    const HandFloor seed = handFloor(robot, *recording, im::ImitationParams::faithful());
    print(name, improved, seed);
    EXPECT_LT(improved.gap_cm, 0.03) << name;
    EXPECT_GT(seed.gap_cm, 0.1) << name;
  }
  if (recordings == 0) GTEST_SKIP() << "shared recordings not available";
}

// The CMU walk, every third frame: the floor holds on every searched frame.
TEST(HandFloor, CmuWalkHandsStayAboveTheJointLimitFloor) {
  const Robot& robot = im::test::naoTestRobot();
  const std::optional<im::MocapRecording> recording = shared("cmu_131_01_walk.bvh");
  if (!recording) GTEST_SKIP() << "shared recording not available";
  const HandFloor improved =
      handFloor(robot, *recording, im::ImitationParams::withoutJointSpeedLimit(), 3);
  const HandFloor seed = handFloor(robot, *recording, im::ImitationParams::faithful(), 3);
  print("cmu_131_01_walk.bvh", improved, seed);
  EXPECT_LT(improved.gap_cm, 0.1);
  EXPECT_GT(seed.gap_cm, 1.0);
}
