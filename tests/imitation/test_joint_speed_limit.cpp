// Executable output (issue 18): by default no joint of an emitted frame moves faster than its
// URDF velocity limit, arms and legs, on every shared recording and the synthetic one-leg
// balance, in the default and the frame-by-frame variant; every frame stays stable. The speeds
// are recomputed here from the emitted configurations and the frame times (not from
// FrameResult). Without the limit (`--no-joint-speed-limit`) the same recordings exceed it.
#include <mobimo/imitation/imitation_pipeline.hpp>

#include <gtest/gtest.h>

#include <iostream>
#include <string>
#include <vector>

#include "nao_test_robot.hpp"
#include "one_leg_balance.hpp"

namespace mobimo::imitation {
namespace {

struct SpeedRun {
  double worst_ratio = 0.0;  ///< max over frame pairs and joints of |dq| / (limit * dt)
  std::size_t frames_over = 0, unstable = 0, held = 0, speed_limited = 0;
  double hand_err_cm = 0.0, foot_err_cm = 0.0;
};

SpeedRun run(const MocapRecording& recording, const ImitationParams& params) {
  const test::NaoTestRobot& robot = test::naoTestRobot();
  ImitationPipeline pipeline(robot.model, robot.semantic, robot.config, params);
  pipeline.start(recording.metadata, recording.frames.empty() ? nullptr : &recording.frames[0]);
  SpeedRun out;
  Eigen::VectorXd previous;
  double previous_time = 0.0;
  const Eigen::VectorXd& limits = robot.model.velocity_limits;
  for (const MocapFrame& frame : recording.frames) {
    const FrameResult& r = pipeline.process(frame);
    out.unstable += r.stability.stable ? 0 : 1;
    out.held += r.held ? 1 : 0;
    out.speed_limited += r.speed_limited ? 1 : 0;
    out.hand_err_cm += 50.0 * (r.error[0] + r.error[1]);
    out.foot_err_cm += 50.0 * (r.error[2] + r.error[3]);
    const Eigen::VectorXd& q = pipeline.configuration();
    if (previous.size() > 0) {
      double frame_ratio = 0.0;
      for (Eigen::Index v = 0; v < q.size(); ++v)
        if (limits[v] > 0.0)
          frame_ratio = std::max(frame_ratio, std::abs(q[v] - previous[v]) /
                                                  (limits[v] * (frame.time - previous_time)));
      out.worst_ratio = std::max(out.worst_ratio, frame_ratio);
      out.frames_over += frame_ratio > 1.0 + 1e-6 ? 1 : 0;  // 1e-6: rounding of dt
    }
    previous = q;
    previous_time = frame.time;
  }
  out.hand_err_cm /= static_cast<double>(recording.frames.size());
  out.foot_err_cm /= static_cast<double>(recording.frames.size());
  return out;
}

std::vector<std::pair<std::string, MocapRecording>> recordings() {
  std::vector<std::pair<std::string, MocapRecording>> out;
  out.emplace_back("one-leg-balance", test::oneLegBalance());
  for (const char* name :
       {"test_mocap.mvnx", "Meri-020.mvnx", "test_mocap.bvh", "cmu_131_01_walk.bvh"})
    if (auto recording = test::sharedRecording(name)) out.emplace_back(name, std::move(*recording));
  return out;
}

TEST(JointSpeedLimit, NoJointExceedsItsLimitByDefault) {
  double worst_without = 0.0;
  for (const auto& [name, recording] : recordings()) {
    for (const auto& [variant, params] :
         {std::pair<std::string, ImitationParams>{"default", ImitationParams{}},
          {"frame-by-frame", ImitationParams::frameByFrame()}}) {
      const SpeedRun limited = run(recording, params);
      const SpeedRun free = run(recording, ImitationParams::withoutJointSpeedLimit(params));
      std::cout << name << " " << variant << ": joint speed " << free.worst_ratio << " -> "
                << limited.worst_ratio << " x limit, frames over " << free.frames_over << " -> "
                << limited.frames_over << ", legs slowed in " << limited.speed_limited
                << " frames, hands " << free.hand_err_cm << " -> " << limited.hand_err_cm
                << " cm, feet " << free.foot_err_cm << " -> " << limited.foot_err_cm << " cm\n";
      EXPECT_EQ(limited.frames_over, 0u) << name << " " << variant;
      EXPECT_LE(limited.worst_ratio, 1.0 + 1e-6) << name << " " << variant;
      EXPECT_EQ(limited.unstable, 0u) << name << " " << variant;
      EXPECT_EQ(limited.held, 0u) << name << " " << variant;
      EXPECT_EQ(free.speed_limited, 0u);
      worst_without = std::max(worst_without, free.worst_ratio);
    }
  }
  EXPECT_GT(worst_without, 1.5);  // the limit had something to do (one-leg balance: 1.9 x)
}

// The legs' stage (stage 7) is what keeps a stepping robot's legs within their limits: on the
// one-leg balance frame by frame it slows the legs' step, and the limited frames stay stable.
TEST(JointSpeedLimit, TheLegStageEngagesAndKeepsTheFramesStable) {
  const SpeedRun limited = run(test::oneLegBalance(), ImitationParams::frameByFrame());
  EXPECT_GE(limited.speed_limited, 3u);
  EXPECT_EQ(limited.frames_over, 0u);
  EXPECT_EQ(limited.unstable, 0u);
  ImitationParams arms_only =
      ImitationParams::withoutJointSpeedLimit(ImitationParams::frameByFrame());
  arms_only.limit_arm_joint_speed = true;
  const SpeedRun arms = run(test::oneLegBalance(), arms_only);
  EXPECT_GT(arms.worst_ratio, 1.2);  // the arms' limit alone leaves the knee too fast
}

}  // namespace
}  // namespace mobimo::imitation
