// The arm options of the imitation pipeline on the real CMU walk (skipped when absent):
// limit_arm_joint_speed against the URDF velocity limits of the emitted trajectory, and
// arm_branch_seeds against the hands' error without them. Every frame must stay stable.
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

struct ArmRun {
  im::ImitationSummary summary;
  double max_arm_speed_ratio = 0.0;  ///< max over frames >= 2 and arm joints of |dq/dt| / limit
  double max_speed_ratio = 0.0;      ///< the same over every joint
  std::size_t speed_violation_frames = 0;
  int unstable = 0;
};

ArmRun run(const Robot& robot, const im::MocapRecording& recording,
           const im::ImitationParams& params) {
  im::ImitationPipeline pipeline(robot.model, robot.semantic, robot.config, params);
  pipeline.start(recording.metadata, recording.frames.empty() ? nullptr : &recording.frames[0]);
  std::vector<int> arm_variables;
  for (const im::Limb limb : {im::Limb::LeftArm, im::Limb::RightArm}) {
    const im::LimbConfig& c = robot.config.limbs[static_cast<std::size_t>(limb)];
    const core::Chain chain(robot.model, c.root, c.tip, c.locked);
    arm_variables.insert(arm_variables.end(), chain.variables().begin(), chain.variables().end());
  }
  ArmRun out;
  std::vector<im::FrameResult> frames;
  Eigen::VectorXd previous;
  double previous_time = 0.0;
  for (const im::MocapFrame& frame : recording.frames) {
    frames.push_back(pipeline.process(frame));
    if (!frames.back().stability.stable) ++out.unstable;
    const Eigen::VectorXd& q = pipeline.configuration();
    if (frames.size() >= 2) {
      const auto ratio = [&](Eigen::Index v) {
        return std::abs(q[v] - previous[v]) / (frame.time - previous_time) /
               robot.model.velocity_limits[v];
      };
      for (const int v : arm_variables)
        out.max_arm_speed_ratio = std::max(out.max_arm_speed_ratio, ratio(v));
      double frame_ratio = 0.0;
      for (Eigen::Index v = 0; v < q.size(); ++v)
        if (robot.model.velocity_limits[v] > 0.0) frame_ratio = std::max(frame_ratio, ratio(v));
      out.max_speed_ratio = std::max(out.max_speed_ratio, frame_ratio);
      out.speed_violation_frames += frame_ratio > 1.0 + 1e-6 ? 1 : 0;
    }
    previous = q;
    previous_time = frame.time;
  }
  out.summary = im::summarize(frames, recording.metadata.frame_rate);
  return out;
}

std::optional<im::MocapRecording> shared(const std::string& name) {
  return im::test::sharedRecording(name);
}

void print(const std::string& name, const ArmRun& r) {
  std::cout << name << ": hands " << r.summary.hand_err_cm << " cm, max arm joint speed "
            << r.max_arm_speed_ratio << " x its limit, unstable " << r.unstable << "\n";
}

}  // namespace

// Without the joint speed limit (`--no-joint-speed-limit`, the default before issue 18) the
// right arm's joints step up to several times their URDF limits per frame near the workspace
// boundary; with the arms' limit alone every arm step is within it (1e-9: rounding).
TEST(ArmOptions, JointSpeedLimitHoldsOnTheCmuWalk) {
  const std::optional<im::MocapRecording> walk = shared("cmu_131_01_walk.bvh");
  if (!walk) GTEST_SKIP() << "shared recording not available";
  const Robot& robot = im::test::naoTestRobot();
  im::ImitationParams limited = im::ImitationParams::withoutJointSpeedLimit();
  limited.limit_arm_joint_speed = true;
  const ArmRun free_run = run(robot, *walk, im::ImitationParams::withoutJointSpeedLimit());
  const ArmRun limited_run = run(robot, *walk, limited);
  print("default", free_run);
  print("limit_arm_joint_speed", limited_run);
  EXPECT_GT(free_run.max_arm_speed_ratio, 2.0);
  // the summary's joint speeds (FrameResult::joint_speed_ratio) agree with the emitted frames
  for (const ArmRun* r : {&free_run, &limited_run}) {
    EXPECT_NEAR(r->summary.max_joint_speed_ratio, r->max_speed_ratio, 1e-6);
    EXPECT_EQ(r->summary.joint_speed_violation_frames, r->speed_violation_frames);
  }
  EXPECT_LE(limited_run.max_arm_speed_ratio, 1.0 + 1e-9);
  EXPECT_EQ(limited_run.unstable, 0);
  EXPECT_EQ(free_run.unstable, 0);
}

// The seeds find the better branch: the hands' mean error falls by more than 0.02 cm (the
// certified floor is 1.44 cm, tests/imitation/test_hand_floor.cpp), still 0 unstable frames.
// Without the joint speed limit: with it a branch switch takes many frames and the hands lag.
TEST(ArmOptions, BranchSeedsBringTheHandsCloserOnTheCmuWalk) {
  const std::optional<im::MocapRecording> walk = shared("cmu_131_01_walk.bvh");
  if (!walk) GTEST_SKIP() << "shared recording not available";
  const Robot& robot = im::test::naoTestRobot();
  im::ImitationParams seeded = im::ImitationParams::withoutJointSpeedLimit();
  seeded.arm_branch_seeds = true;
  const ArmRun local = run(robot, *walk, im::ImitationParams::withoutJointSpeedLimit());
  const ArmRun seeded_run = run(robot, *walk, seeded);
  print("default", local);
  print("arm_branch_seeds", seeded_run);
  EXPECT_LT(seeded_run.summary.hand_err_cm, local.summary.hand_err_cm - 0.02);
  EXPECT_EQ(seeded_run.unstable, 0);
}

TEST(ArmOptions, BadSeedCountIsAClearError) {
  const Robot& robot = im::test::naoTestRobot();
  im::ImitationParams bad;
  bad.arm_branch_seeds = true;
  bad.branch_seed_count = 0;
  EXPECT_THROW(im::ImitationPipeline(robot.model, robot.semantic, robot.config, bad),
               im::ImitationError);
}
