// Head gaze (issue 18, `follow_head_gaze`, `imitate --head-gaze`): the NAO's HeadYaw and HeadPitch
// follow the human head relative to the torso, clamped to the joint limits and moved at most at
// the URDF velocity limits. The truth is computed here from the BVH text itself (the Neck and
// Head channels below the chest, composed as Z X Y rotations, in the performer's axes: BVH +Z
// forward, +X left, +Y up), not from the reader's segment orientations nor from HumanGaze. The
// recording (tests/imitation/data/gaze/head_turns.bvh, written by
// ../single_support/make_single_support.py) turns the head 60 degrees each way, looks 40 degrees
// down (beyond the NAO's 29.5) and 30 up, turns the chest with the head fixed on it and snaps
// the head 80 degrees in two frames (faster than HeadYaw can follow).
#include <mobimo/imitation/head_gaze.hpp>
#include <mobimo/imitation/imitation_pipeline.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "nao_test_robot.hpp"

namespace mobimo::imitation {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::string gazeFile() {
  return std::string(MOBIMO_SOURCE_DIR) + "/tests/imitation/data/gaze/head_turns.bvh";
}

/// Per frame the human gaze relative to the chest, from the file's Neck and Head channels.
std::vector<GazeAngles> gazeFromBvhText(const std::string& path) {
  std::ifstream in(path);
  std::string line, word;
  int column = 0, neck = -1, head = -1;
  std::string joint;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    words >> word;
    if (word == "ROOT" || word == "JOINT") words >> joint;
    if (word == "CHANNELS") {
      int count = 0;
      words >> count;
      if (joint == "Neck") neck = column + count - 3;  // Zrotation Xrotation Yrotation last
      if (joint == "Head") head = column + count - 3;
      column += count;
    }
    if (word == "Frame") break;  // "Frame Time:" ends the header
  }
  EXPECT_GE(neck, 0);
  EXPECT_GE(head, 0);
  std::vector<GazeAngles> out;
  while (std::getline(in, line)) {
    std::istringstream values(line);
    std::vector<double> v;
    double x = 0.0;
    while (values >> x) v.push_back(x);
    if (v.size() != static_cast<size_t>(column)) continue;
    const auto zxy = [&](int c) {
      const auto u = static_cast<size_t>(c);
      return Eigen::Matrix3d(Eigen::AngleAxisd(v[u] * kDeg, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(v[u + 1] * kDeg, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(v[u + 2] * kDeg, Eigen::Vector3d::UnitY()));
    };
    const Eigen::Vector3d g = zxy(neck) * zxy(head) * Eigen::Vector3d::UnitZ();  // BVH axes
    out.push_back({std::atan2(g.x(), g.z()), std::atan2(-g.y(), std::hypot(g.x(), g.z()))});
  }
  return out;
}

struct GazeRun {
  std::vector<Eigen::VectorXd> q;
  ImitationSummary summary;
};

GazeRun imitate(const MocapRecording& recording, const ImitationParams& params) {
  const test::NaoTestRobot& robot = test::naoTestRobot();
  ImitationPipeline pipeline(robot.model, robot.semantic, robot.config, params);
  pipeline.start(recording.metadata);
  GazeRun run;
  std::vector<FrameResult> frames;
  for (const MocapFrame& frame : recording.frames) {
    frames.push_back(pipeline.process(frame));
    run.q.push_back(pipeline.configuration());
  }
  run.summary = summarize(frames, recording.metadata.frame_rate);
  return run;
}

TEST(HeadGaze, TheHeadFollowsTheHumanHeadWithinItsLimits) {
  const test::NaoTestRobot& robot = test::naoTestRobot();
  const core::Model& model = robot.model;
  const int yaw = model.variableIndex("HeadYaw"), pitch = model.variableIndex("HeadPitch");
  const MocapRecording recording = loadMocapFile(gazeFile());
  const std::vector<GazeAngles> truth = gazeFromBvhText(gazeFile());
  ASSERT_EQ(truth.size(), recording.frames.size());
  ImitationParams params;
  params.follow_head_gaze = true;
  const GazeRun run = imitate(recording, params);
  ASSERT_EQ(run.q.size(), truth.size());

  // the expected head: the truth clamped to the limits, rate-limited from the last output
  const double dt = 1.0 / recording.metadata.frame_rate;
  double expected_yaw = 0.0, expected_pitch = 0.0, error_sum = 0.0, worst = 0.0;
  std::size_t rate_limited = 0, at_pitch_limit = 0;
  for (size_t k = 0; k < truth.size(); ++k) {
    const auto follow = [&](double wanted, double previous, int v) {
      const double clamped = std::clamp(wanted, model.lower_limits[v], model.upper_limits[v]);
      if (k == 0) return clamped;
      const double step = model.velocity_limits[v] * dt;
      return std::clamp(clamped, previous - step, previous + step);
    };
    expected_yaw = follow(truth[k].yaw, expected_yaw, yaw);
    expected_pitch = follow(truth[k].pitch, expected_pitch, pitch);
    if (std::abs(expected_yaw - truth[k].yaw) > 1e-3) ++rate_limited;
    if (std::abs(expected_pitch - model.upper_limits[pitch]) < 1e-9) ++at_pitch_limit;
    EXPECT_NEAR(run.q[k][yaw], expected_yaw, 1e-4) << "frame " << k;
    EXPECT_NEAR(run.q[k][pitch], expected_pitch, 1e-4) << "frame " << k;
    const double error = gazeAngleBetween(truth[k], {run.q[k][yaw], run.q[k][pitch]});
    error_sum += error;
    worst = std::max(worst, error);
  }
  const ImitationSummary& s = run.summary;
  std::cout << "head_err_deg " << s.head_err_deg << " (max " << s.head_err_max_deg << ") over "
            << s.head_frames << " frames; " << rate_limited << " frames speed-limited, "
            << at_pitch_limit << " at the pitch limit\n";
  // the recording does what it claims: a snap faster than HeadYaw, a look below its limit
  EXPECT_GE(rate_limited, 2u);
  EXPECT_GT(at_pitch_limit, 10u);
  // the reported error is the angle to the truth, and it comes from the limits only
  EXPECT_EQ(s.head_frames, truth.size());
  EXPECT_NEAR(s.head_err_deg, error_sum / static_cast<double>(truth.size()) / kDeg, 1e-3);
  EXPECT_NEAR(s.head_err_max_deg, worst / kDeg, 1e-3);
  EXPECT_GT(s.head_err_max_deg, 10.0);  // 40 down against 29.5, and the snap
  EXPECT_EQ(s.unstable_frames, 0u);
  EXPECT_EQ(s.held_frames, 0u);
  EXPECT_EQ(s.joint_speed_violation_frames, 0u);
  // the chest turns 25 degrees with the head fixed on it: the gaze relative to the torso is 0
  EXPECT_NEAR(run.q[245][yaw], 0.0, 0.5 * kDeg);
  EXPECT_NEAR(run.q[60][yaw], 60.0 * kDeg, 0.5 * kDeg);
  EXPECT_NEAR(run.q[100][yaw], truth[100].yaw, 1e-4);
}

TEST(HeadGaze, OffTheHeadStaysAtTheReference) {
  const test::NaoTestRobot& robot = test::naoTestRobot();
  const int yaw = robot.model.variableIndex("HeadYaw");
  const int pitch = robot.model.variableIndex("HeadPitch");
  const GazeRun run = imitate(loadMocapFile(gazeFile()), ImitationParams{});
  for (const Eigen::VectorXd& q : run.q) {
    EXPECT_EQ(q[yaw], run.q.front()[yaw]);
    EXPECT_EQ(q[pitch], run.q.front()[pitch]);
  }
  EXPECT_EQ(run.summary.head_frames, 0u);
  EXPECT_EQ(run.summary.head_err_deg, 0.0);
}

TEST(HeadGaze, AnglesAndDirectionsAgree) {
  for (const GazeAngles a : {GazeAngles{0.3, -0.2}, GazeAngles{-1.2, 0.4}, GazeAngles{2.5, 0.0}}) {
    const GazeAngles b = gazeAngles(gazeDirection(a));
    EXPECT_NEAR(b.yaw, a.yaw, 1e-12);
    EXPECT_NEAR(b.pitch, a.pitch, 1e-12);
  }
  // positive pitch looks down, positive yaw left (the NAO's HeadPitch and HeadYaw)
  EXPECT_LT(gazeDirection({0.0, 0.3}).z(), 0.0);
  EXPECT_GT(gazeDirection({0.3, 0.0}).y(), 0.0);
  EXPECT_NEAR(gazeAngleBetween({0.0, 0.0}, {0.5, 0.0}), 0.5, 1e-12);
}

TEST(HeadGaze, ABadHeadJointNameIsRefused) {
  const test::NaoTestRobot& robot = test::naoTestRobot();
  ImitationParams params;
  params.follow_head_gaze = true;
  params.head_yaw_joint = "NoSuchJoint";
  EXPECT_THROW(ImitationPipeline(robot.model, robot.semantic, robot.config, params),
               ImitationError);
}

}  // namespace
}  // namespace mobimo::imitation
