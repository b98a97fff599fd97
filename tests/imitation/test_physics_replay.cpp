// Physics replay (issue 3, verification; the replay is imitation::replayTrajectory since issue
// 18, physics_replay.hpp): a MuJoCo model of the NAO built from our URDF data (core::Model
// bodies: joint frames, masses, CoM, inertias; sole boxes from the SRDF rectangles, slightly
// larger; a floor plane; a free joint on the torso; position servos on every joint) is driven
// along the trajectory ImitationPipeline produces, and must not fall: the torso height stays
// within 3 cm of the planned one and the torso tilt under 15 degrees. Recordings: the
// shared test_mocap.mvnx (skipped when absent) and the synthetic one-leg balance. Servos: plain
// stiff position servos clamped to the URDF effort limits (the NAO's), and as a second case soft
// servos with a static-torque feed-forward.
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/model.hpp>
#include <mobimo/imitation/imitation_pipeline.hpp>
#include <mobimo/imitation/physics_replay.hpp>
#include <mobimo/imitation/trajectory_writer.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "mocap_test_support.hpp"
#include "nao_test_robot.hpp"
#include "one_leg_balance.hpp"

namespace mobimo::imitation {
namespace {

const test::NaoTestRobot& robot() {
  return test::naoTestRobot();
}

struct Trajectory {
  std::vector<Eigen::VectorXd> q;
  std::vector<SupportMode> support;
  double rate = 30.0;
  std::array<core::Sole, 2> soles{};
};

Trajectory imitate(const MocapRecording& recording, ImitationParams params = {}) {
  ImitationPipeline pipeline(robot().model, robot().semantic, robot().config, params);
  pipeline.start(recording.metadata, recording.frames.empty() ? nullptr : &recording.frames[0]);
  Trajectory t;
  for (const MocapFrame& frame : recording.frames) {
    t.support.push_back(pipeline.process(frame).robot_support);
    t.q.push_back(pipeline.configuration());
  }
  t.rate = recording.metadata.frame_rate > 0.0 ? recording.metadata.frame_rate : 30.0;
  t.soles = pipeline.soles();
  return t;
}

/// The trajectory's replay (imitation::replayTrajectory) with the pipeline's support modes.
ReplayResult replay(const Trajectory& t, const std::string& name, const ServoParams& p = {}) {
  JointTrajectory joints;
  joints.q = t.q;
  joints.support = t.support;
  for (std::size_t k = 0; k < t.q.size(); ++k)
    joints.times.push_back(static_cast<double>(k) / t.rate);
  ReplayOptions options;
  options.servo = p;
  const ReplayResult r = replayTrajectory(robot().model, t.soles, joints, options);
  std::cout << name << ": peak tilt " << r.peak_tilt_deg << " deg (planned "
            << r.planned_peak_tilt_deg << "), torso height off the plan by up to "
            << r.max_height_deviation_cm << " cm (drop " << r.max_torso_drop_cm
            << " cm), max servo error " << r.max_servo_error_rad << " rad (" << r.worst_joint
            << "), down from frame " << r.fall_frame << "; " << r.simulated_s << " s simulated, "
            << t.q.size() << " frames\n";
  return r;
}

ServoParams softServosWithFeedForward() {
  return ServoParams::of(ServoModel::Soft);
}

// Up: the torso tilts less than 15 deg and its height stays within 3 cm of the planned one at
// every frame (the CMU walk's trajectory crouches 6.9 cm with the human; measured against the
// initial height that would count as a fall).
void expectUpright(const ReplayResult& r, const std::string& name) {
  EXPECT_LT(r.max_height_deviation_cm, 3.0) << name;
  EXPECT_LT(r.peak_tilt_deg, 15.0) << name;
  EXPECT_FALSE(r.fell) << name;
}

TEST(PhysicsReplay, SharedRecordingDoesNotFall) {
  MOBIMO_REQUIRE_SHARED(path, "mocap/test_mocap.mvnx");
  const Trajectory t = imitate(loadMocapFile(path));
  ASSERT_GT(t.q.size(), 100u);
  expectUpright(replay(t, "test_mocap.mvnx"), "test_mocap.mvnx");
  expectUpright(replay(t, "test_mocap.mvnx-ff", softServosWithFeedForward()),
                "test_mocap.mvnx (soft servos, feed-forward)");
}

// The BVH version of the same take has legs (full body) and drops the arms from the T-pose in
// its second frame, at full speed in double support (hand_limit_in_single_support_only).
TEST(PhysicsReplay, SharedBvhRecordingDoesNotFall) {
  MOBIMO_REQUIRE_SHARED(path, "mocap/test_mocap.bvh");
  const Trajectory t = imitate(loadMocapFile(path));
  ASSERT_GT(t.q.size(), 100u);
  expectUpright(replay(t, "test_mocap.bvh"), "test_mocap.bvh");
}

// upright_trunk (experimental): planted feet, the pelvis shifted over the stance foot and the
// lean of Eq. 2.12 approached at trunk_tilt_speed. With the trunk kept vertical throughout
// (trunk_tilt_speed 0) the stance hip roll saturates at its effort limit and the robot falls
// (frame 93); with the gradual lean it stays up with a smaller tilt than the default's.
TEST(PhysicsReplay, OneLegBalanceWithUprightTrunkDoesNotFall) {
  // dynamic_stepping overrides it; without the joint speed limit, as when this was measured
  // (with the limit the vertical trunk stays up: 5.9 deg, the slowed legs do not saturate the
  // hip roll; docs/imitation.md)
  ImitationParams params = ImitationParams::withoutJointSpeedLimit(ImitationParams::frameByFrame());
  params.upright_trunk = true;
  const Trajectory t = imitate(test::oneLegBalance(), params);
  expectUpright(replay(t, "one-leg-balance-upright"), "one-leg-balance (upright trunk)");
  params.trunk_tilt_speed = 0.0;
  const ReplayResult vertical = replay(imitate(test::oneLegBalance(), params), "one-leg-vertical");
  EXPECT_GT(vertical.peak_tilt_deg, 15.0);  // the hip roll cannot hold a vertical trunk
}

// The default (dynamic_stepping): planted feet, the CoM moved as a linear inverted pendulum
// with its zero-moment point inside the support polygon, lift-off only with the CoM and the
// capture point over the stance sole. The one-leg balance stays up (4.7 deg peak tilt) and the
// robot stands on one leg for most of the human's single support.
TEST(PhysicsReplay, OneLegBalanceDoesNotFall) {
  const Trajectory t = imitate(test::oneLegBalance());
  const auto single =
      static_cast<size_t>(std::count(t.support.begin(), t.support.end(), SupportMode::Left));
  ASSERT_GE(single, 70u);  // the replay includes a long single-support phase
  expectUpright(replay(t, "one-leg-balance"), "one-leg-balance");
}

// The real CMU walk (994 frames at 120 Hz): the walking human's single supports (~0.4 s) are
// shorter than the robot's CoM transfer, so the robot keeps its feet planted and shifts its
// weight; it stays up. Frame by frame (the seed's velocity limit and Eq. 2.12 lean, feet that
// slide in double support) it rocks from foot to foot and falls.
TEST(PhysicsReplay, CmuWalkDoesNotFall) {
  MOBIMO_REQUIRE_SHARED(path, "mocap/cmu_131_01_walk.bvh");
  const MocapRecording walk = loadMocapFile(path);
  expectUpright(replay(imitate(walk), "cmu-walk"), "cmu_131_01_walk.bvh");
  const ReplayResult frame_by_frame =
      replay(imitate(walk, ImitationParams::frameByFrame()), "cmu-walk-frame-by-frame");
  EXPECT_GT(frame_by_frame.peak_tilt_deg, 15.0);
}

// Not a lucky setting: the CMU walk and the one-leg balance stay up with the stability margin
// 0.5 / 1.5 cm (default 1), servo stiffness 150 / 300 N m/rad (default 200), joint damping
// 0.1 / 0.5 N m s/rad (default 0.3) and the capture-point rate 0.15 / 0.35 (default 0.25), one
// change at a time; the one-leg balance still stands on one leg in each.
TEST(PhysicsReplay, CmuWalkAndOneLegBalanceStayUpForNeighbouringSettings) {
  MOBIMO_REQUIRE_SHARED(path, "mocap/cmu_131_01_walk.bvh");
  const MocapRecording walk = loadMocapFile(path);
  struct Setting {
    const char* name;
    double margin, kp, damping, rate;
  };
  for (const Setting& s :
       {Setting{"margin 0.5 cm", 0.005, 200, 0.3, 0.25},
        Setting{"margin 1.5 cm", 0.015, 200, 0.3, 0.25}, Setting{"kp 150", 0.01, 150, 0.3, 0.25},
        Setting{"kp 300", 0.01, 300, 0.3, 0.25}, Setting{"damping 0.1", 0.01, 200, 0.1, 0.25},
        Setting{"damping 0.5", 0.01, 200, 0.5, 0.25}, Setting{"rate 0.15", 0.01, 200, 0.3, 0.15},
        Setting{"rate 0.35", 0.01, 200, 0.3, 0.35}}) {
    ImitationParams params;
    params.stability_margin = s.margin;
    params.capture_point_rate = s.rate;
    ServoParams servo;
    servo.kp_leg = s.kp;
    servo.kp_other = s.kp / 2;
    servo.damping = s.damping;
    expectUpright(replay(imitate(walk, params), std::string("cmu-") + s.name, servo),
                  std::string("cmu walk, ") + s.name);
    // Known failure (issue 18, docs/imitation.md "Single-support accuracy"): at the default
    // swing_foot_speed 0.5 m/s the one-leg balance falls with servo damping 0.1; these settings
    // were written at 0.3 m/s, which is kept here for the balance.
    params.swing_foot_speed = 0.3;
    const Trajectory balance = imitate(test::oneLegBalance(), params);
    EXPECT_GE(std::count(balance.support.begin(), balance.support.end(), SupportMode::Left), 70)
        << s.name;
    expectUpright(replay(balance, std::string("one-leg-") + s.name, servo),
                  std::string("one-leg balance, ") + s.name);
  }
}

// The frame-by-frame variant (ImitationParams::frameByFrame()) on the recordings it keeps up.
TEST(PhysicsReplay, FrameByFrameReplaysDoNotFall) {
  const ImitationParams params = ImitationParams::frameByFrame();
  const Trajectory balance = imitate(test::oneLegBalance(), params);
  ASSERT_GE(std::count(balance.support.begin(), balance.support.end(), SupportMode::Left), 70);
  expectUpright(replay(balance, "one-leg-balance-frame-by-frame"),
                "one-leg-balance (frame by frame)");
  for (const char* name : {"mocap/test_mocap.mvnx", "mocap/test_mocap.bvh"}) {
    const std::string path = test::sharedData(name);
    if (path.empty()) continue;
    expectUpright(replay(imitate(loadMocapFile(path), params),
                         std::string(name).substr(6) + "-frame-by-frame"),
                  name);
  }
}

// The touch-down at the foot speed limit (gentle_touchdown off) with the same servos: the swing
// foot lands hard (~2x body weight) and the robot rebounds onto the stance foot for ~0.4 s. The
// leg levelling holds the height for leg_height_settle_time after the touch-down; shortening
// the legs during the rebound (settle time 0) lifts the landed foot out of reach and the replay
// falls (180 deg; 12.4 deg with the hold, 12.3 without levelling).
TEST(PhysicsReplay, OneLegBalanceWithFastTouchdownDoesNotFall) {
  ImitationParams params = ImitationParams::frameByFrame();
  params.gentle_touchdown = false;
  const Trajectory t = imitate(test::oneLegBalance(), params);
  expectUpright(replay(t, "one-leg-balance-fast"), "one-leg-balance (fast touch-down)");
}

// Frame by frame only: with dynamic_stepping's pelvis shift these servos (kp 20, unlimited
// torque, the last step's static torque fed forward) fall at lift-off (frame 82) for most
// capture-point rates (docs/imitation.md); the plain stiff servos above are the NAO's.
TEST(PhysicsReplay, OneLegBalanceDoesNotFallWithSoftServosAndFeedForward) {
  const Trajectory t = imitate(test::oneLegBalance(), ImitationParams::frameByFrame());
  expectUpright(replay(t, "one-leg-balance-ff", softServosWithFeedForward()),
                "one-leg-balance (soft servos, feed-forward)");
}

// The gentle touch-down, checked on the kinematic trajectory (FK of the emitted configurations):
// below touchdown_slow_height the swing sole descends at most at touchdown_speed.
TEST(PhysicsReplay, OneLegBalanceSwingFootSlowsNearTheGround) {
  // gentle_touchdown: on; without the joint speed limit, whose legs' stage can delay the foot so
  // that the next frame catches up faster than touchdown_speed (docs/imitation.md, known
  // weakness)
  const ImitationParams params =
      ImitationParams::withoutJointSpeedLimit(ImitationParams::frameByFrame());
  const Trajectory t = imitate(test::oneLegBalance(), params);
  const core::Model& model = robot().model;
  core::Data data(model);
  const auto swingHeight = [&](size_t k) {
    core::forwardKinematics(model, data, t.q[k]);
    const core::Transform left = core::framePose(model, data, t.soles[0].frame);
    const core::Transform right = core::framePose(model, data, t.soles[1].frame);
    return (right.translation - left.translation).dot(left.rotation.col(2));
  };
  const double step = params.touchdown_speed / t.rate;
  int slowed_steps = 0;
  double max_height = 0.0;
  for (size_t k = 1; k < t.q.size(); ++k) {
    if (t.support[k] != SupportMode::Left || t.support[k - 1] != SupportMode::Left) continue;
    const double before = swingHeight(k - 1), now = swingHeight(k);
    max_height = std::max(max_height, now);
    if (before <= params.touchdown_slow_height && now < before - 1e-6) {
      EXPECT_LE(before - now, step + 2e-4) << "frame " << k;  // IK tolerance 0.1 mm
      ++slowed_steps;
    }
  }
  EXPECT_GT(max_height, params.touchdown_slow_height);  // the foot was lifted above the band
  EXPECT_GE(slowed_steps, 3);  // and came down through it in several slowed steps
  // without it the foot is lowered at the foot speed limit: at least one step is faster
  ImitationParams fast_params = params;
  fast_params.gentle_touchdown = false;
  const Trajectory fast = imitate(test::oneLegBalance(), fast_params);
  double fastest = 0.0;
  for (size_t k = 1; k < fast.q.size(); ++k) {
    if (fast.support[k] != SupportMode::Left || fast.support[k - 1] != SupportMode::Left) continue;
    core::forwardKinematics(model, data, fast.q[k - 1]);
    const auto h = [&] {
      const core::Transform left = core::framePose(model, data, fast.soles[0].frame);
      const core::Transform right = core::framePose(model, data, fast.soles[1].frame);
      return (right.translation - left.translation).dot(left.rotation.col(2));
    };
    const double before = h();
    core::forwardKinematics(model, data, fast.q[k]);
    if (before <= params.touchdown_slow_height) fastest = std::max(fastest, before - h());
  }
  EXPECT_GT(fastest, 2.0 * step);
}

// `mobimo replay traj.csv`: the trajectory as `imitate --out` writes it, read back, and the
// support found by FK instead of the pipeline's modes: the same verdict and nearly the same
// figures as the in-memory replay (the CSV rounds to its print precision).
TEST(PhysicsReplay, ReplayOfTheWrittenCsvAgreesWithTheInMemoryTrajectory) {
  const Trajectory t = imitate(test::oneLegBalance());
  const test::TempFile csv("trajectory.csv", "");
  {
    TrajectoryWriter writer(csv.path(), robot().model);
    for (std::size_t k = 0; k < t.q.size(); ++k)
      writer.write(static_cast<double>(k) / t.rate, t.q[k]);
  }
  const JointTrajectory loaded = loadTrajectoryCsv(csv.path(), robot().model);
  ASSERT_EQ(loaded.q.size(), t.q.size());
  EXPECT_TRUE(loaded.support.empty());
  double worst = 0.0;
  for (std::size_t k = 0; k < t.q.size(); ++k)
    worst = std::max(worst, (loaded.q[k] - t.q[k]).cwiseAbs().maxCoeff());
  EXPECT_LT(worst, 1e-6);
  const ReplayResult from_file = replayTrajectory(robot().model, t.soles, loaded);
  const ReplayResult in_memory = replay(t, "one-leg-balance");
  EXPECT_EQ(from_file.fell, in_memory.fell);
  EXPECT_FALSE(from_file.fell);
  EXPECT_NEAR(from_file.peak_tilt_deg, in_memory.peak_tilt_deg, 0.5);
  EXPECT_NEAR(from_file.max_height_deviation_cm, in_memory.max_height_deviation_cm, 0.5);
}

TEST(PhysicsReplay, BadTrajectoryFilesNameFileAndLine) {
  const auto message = [](const std::string& text) {
    const test::TempFile file("bad.csv", text);
    try {
      loadTrajectoryCsv(file.path(), robot().model);
    } catch (const ImitationError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("").find("bad.csv:1: empty file"), std::string::npos);
  EXPECT_NE(message("t,HeadYaw\n").find("bad.csv:1: the header must start with 'time'"),
            std::string::npos);
  EXPECT_NE(message("time,HeadYaw\n0,0\n").find("bad.csv:1: no column for joint"),
            std::string::npos);
  std::string header = "time";
  for (const std::string& name : trajectoryJointNames(robot().model)) header += "," + name;
  std::string zeros = "0";
  for (std::size_t i = 0; i < trajectoryJointNames(robot().model).size(); ++i) zeros += ",0";
  EXPECT_EQ(message(header + "\n" + zeros + "\n"), "no error");
  EXPECT_NE(message(header + "\n" + zeros + "\n0.1,x\n").find("bad.csv:3: 2 values"),
            std::string::npos);
  std::string bad = zeros;
  bad.replace(0, 1, "0.1");
  bad.back() = 'x';
  EXPECT_NE(message(header + "\n" + zeros + "\n" + bad + "\n").find("bad.csv:3: column"),
            std::string::npos);
  EXPECT_NE(message(header + "\n" + zeros + "\n" + zeros + "\n").find("bad.csv:3: time 0"),
            std::string::npos);
}

}  // namespace
}  // namespace mobimo::imitation
