// Physics replay (issue 3, verification): a MuJoCo model of the NAO built from our URDF data
// (core::Model bodies: joint frames, masses, CoM, inertias; sole boxes from the SRDF rectangles,
// slightly larger; a floor plane; a free joint on the torso; position servos on every joint) is
// driven along the trajectory ImitationPipeline produces, and must not fall: the torso height
// stays within 3 cm of its initial value and the torso tilt under 15 degrees. Recordings: the
// shared test_mocap.mvnx (skipped when absent) and the synthetic one-leg balance. Servos: plain
// stiff position servos clamped to the URDF effort limits (the NAO's), and as a second case soft
// servos with a static-torque feed-forward.
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/model.hpp>
#include <mobimo/imitation/imitation_pipeline.hpp>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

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

/// Ground frame of the support soles in the root frame (origin at the left/support sole, z the
/// mean sole normal, x the first sole's forward axis projected on the ground).
core::Transform groundFrame(const core::Model& model, const core::Data& data,
                            const std::array<core::Sole, 2>& soles, SupportMode support) {
  const core::Transform left = core::framePose(model, data, soles[0].frame);
  const core::Transform right = core::framePose(model, data, soles[1].frame);
  const core::Transform& first = support == SupportMode::Right ? right : left;
  Eigen::Vector3d n = support == SupportMode::Double
                          ? (left.rotation.col(2) + right.rotation.col(2)).normalized()
                          : first.rotation.col(2);
  Eigen::Vector3d x = first.rotation.col(0);
  x = (x - x.dot(n) * n).normalized();
  core::Transform g;
  g.rotation.col(0) = x;
  g.rotation.col(1) = n.cross(x);
  g.rotation.col(2) = n;
  g.translation = support == SupportMode::Double ? 0.5 * (left.translation + right.translation)
                                                 : first.translation;
  // the origin in the ground plane: sole origins may differ in height by the contact tolerance
  return g;
}

std::string vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(12);
  s << v.x() << ' ' << v.y() << ' ' << v.z();
  return s.str();
}
std::string quat(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  std::ostringstream s;
  s.precision(12);
  s << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z();
  return s.str();
}

/// Plain position servos as on the NAO: no feed-forward, the torque clamped to each joint's URDF
/// effort limit (3.0-3.3 N m legs). Stiffness: the single-support hip needs ~2.4 N m (measured:
/// kp 20 sags 0.12 rad), ~80% of its effort limit; kp 200 reaches the full effort limit at
/// 0.015 rad (0.9 deg) of error, a stiff geared servo, and still cannot exceed the motor's torque.
/// docs/imitation.md lists the sweep (kp 20-1000, damping 0.1-2).
struct ServoParams {
  double kp_leg = 200.0, kp_other = 100.0;  ///< [N m/rad]
  double damping = 0.3;                     ///< [N m s/rad]
  double armature = 0.01;                   ///< [kg m^2] reflected rotor inertia (geared servos)
  double sole_margin = 0.01;                ///< [m] sole boxes larger than the FSR rectangles
  double timestep = 0.001;                  ///< [s]
  bool effort_limited = true;               ///< servo torque within the URDF effort limit
  /// feed-forward of the static joint torques (gravity minus what contacts carry, from the last
  /// step); not what the NAO does, kept as a second case with soft servos (softServos())
  bool gravity_compensation = false;
};
/// Soft servos (kp 20 / 10, unlimited torque) with the static-torque feed-forward.
ServoParams softServosWithFeedForward() {
  ServoParams p;
  p.kp_leg = 20.0;
  p.kp_other = 10.0;
  p.effort_limited = false;
  p.gravity_compensation = true;
  return p;
}

/// MJCF of `model` with the root body placed at `world_root` (free joint).
std::string buildMjcf(const core::Model& model, const std::array<core::Sole, 2>& soles,
                      const core::Transform& world_root, const ServoParams& p) {
  std::vector<std::vector<int>> children(model.bodies.size());
  for (size_t b = 1; b < model.bodies.size(); ++b)
    children[static_cast<size_t>(model.bodies[b].parent)].push_back(static_cast<int>(b));
  std::ostringstream xml;
  xml.precision(12);
  xml << "<mujoco model=\"" << model.name << "\">\n"
      << "  <compiler angle=\"radian\" inertiafromgeom=\"false\" balanceinertia=\"true\"/>\n"
      << "  <option timestep=\"" << p.timestep << "\" gravity=\"0 0 -9.81\"/>\n"
      << "  <worldbody>\n"
      << "    <geom name=\"floor\" type=\"plane\" size=\"5 5 0.1\" contype=\"0\" conaffinity=\"1\""
         " friction=\"1 0.005 0.0001\"/>\n";
  const auto soleGeoms = [&](int body) {
    for (const core::Sole& sole : soles) {
      const core::Frame& frame = model.frames[static_cast<size_t>(sole.frame)];
      if (frame.body != body) continue;
      const double h = 0.005;  // half thickness; the box's bottom face is the sole plane
      const Eigen::Vector3d centre(0.5 * (sole.min_x + sole.max_x), 0.5 * (sole.min_y + sole.max_y),
                                   h);
      const Eigen::Vector3d half(0.5 * (sole.max_x - sole.min_x) + p.sole_margin,
                                 0.5 * (sole.max_y - sole.min_y) + p.sole_margin, h);
      xml << "<geom name=\"" << frame.name << "\" type=\"box\" size=\"" << vec(half) << "\" pos=\""
          << vec(frame.placement * centre) << "\" quat=\"" << quat(frame.placement.rotation)
          << "\" contype=\"1\" conaffinity=\"0\" friction=\"1 0.005 0.0001\"/>\n";
    }
  };
  const auto inertial = [&](const core::Body& b) {
    const double mass = std::max(b.mass, 1e-3);
    Eigen::Matrix3d i = b.inertia;
    if (b.mass < 1e-3 || i.diagonal().minCoeff() < 1e-7) i = Eigen::Matrix3d::Identity() * 1e-6;
    xml << "<inertial pos=\"" << vec(b.com) << "\" mass=\"" << mass << "\" fullinertia=\""
        << i(0, 0) << ' ' << i(1, 1) << ' ' << i(2, 2) << ' ' << i(0, 1) << ' ' << i(0, 2) << ' '
        << i(1, 2) << "\"/>\n";
  };
  const std::function<void(int)> body = [&](int index) {
    const core::Body& b = model.bodies[static_cast<size_t>(index)];
    const int var = b.variable;
    xml << "<body name=\"" << b.joint_name << "\" pos=\"" << vec(b.placement.translation)
        << "\" quat=\"" << quat(b.placement.rotation) << "\">\n";
    const double lo = model.lower_limits[var], hi = model.upper_limits[var];
    xml << "<joint name=\"" << b.joint_name << "\" type=\""
        << (b.type == core::JointType::Revolute ? "hinge" : "slide") << "\" axis=\"0 0 1\"";
    if (std::isfinite(lo) && std::isfinite(hi)) {
      // joint value = multiplier * q + offset
      const double a = b.multiplier * lo + b.offset, c = b.multiplier * hi + b.offset;
      xml << " limited=\"true\" range=\"" << std::min(a, c) << ' ' << std::max(a, c) << "\"";
    }
    xml << " damping=\"" << p.damping << "\" armature=\"" << p.armature << "\"/>\n";
    inertial(b);
    soleGeoms(index);
    for (int c : children[static_cast<size_t>(index)]) body(c);
    xml << "</body>\n";
  };
  xml << "    <body name=\"root\" pos=\"" << vec(world_root.translation) << "\" quat=\""
      << quat(world_root.rotation) << "\">\n<freejoint name=\"root\"/>\n";
  inertial(model.bodies[0]);
  soleGeoms(0);
  for (int c : children[0]) body(c);
  xml << "    </body>\n  </worldbody>\n  <actuator>\n";
  for (size_t b = 1; b < model.bodies.size(); ++b) {
    const std::string& name = model.bodies[b].joint_name;
    const bool leg = name.find("Hip") != std::string::npos ||
                     name.find("Knee") != std::string::npos ||
                     name.find("Ankle") != std::string::npos;
    xml << "    <position name=\"" << name << "\" joint=\"" << name << "\" kp=\""
        << (leg ? p.kp_leg : p.kp_other) << "\"";
    const double effort = model.effort_limits[model.bodies[b].variable];
    if (p.effort_limited && effort > 0.0)
      xml << " forcelimited=\"true\" forcerange=\"" << -effort << ' ' << effort << "\"";
    xml << "/>\n";
  }
  xml << "  </actuator>\n</mujoco>\n";
  return xml.str();
}

struct ReplayResult {
  double initial_height = 0.0;
  double min_height = 1e9, max_height = -1e9, max_tilt_deg = 0.0;
  double kin_min_height = 1e9, kin_max_height = -1e9, kin_max_tilt_deg = 0.0;
  /// [m] largest |simulated - planned torso height| at the end of a frame: the planned height is
  /// the frame's kinematic torso height above its support ground (a crouch in the trajectory
  /// is not a fall)
  double max_height_deviation = 0.0;
  double max_track_err = 0.0;  ///< [rad] worst |joint - target| after settling
  std::string worst_joint;
  double sim_seconds = 0.0;
  int first_fall_frame = -1;  ///< first frame after which the tilt had passed 15 deg (-1: none)
};

using ModelPtr = std::unique_ptr<mjModel, decltype(&mj_deleteModel)>;
using DataPtr = std::unique_ptr<mjData, decltype(&mj_deleteData)>;

ReplayResult replay(const Trajectory& t, const std::string& name, const ServoParams& p = {}) {
  const core::Model& model = robot().model;
  core::Data data(model);
  const int torso = model.frameIndex("torso");
  const core::Frame& torso_frame = model.frames[static_cast<size_t>(torso)];
  ReplayResult r;
  // the kinematic torso height/tilt above the support ground of each frame
  std::vector<double> planned_height(t.q.size());
  for (size_t k = 0; k < t.q.size(); ++k) {
    core::forwardKinematics(model, data, t.q[k]);
    const core::Transform g = groundFrame(model, data, t.soles, t.support[k]);
    const core::Transform torso_in_ground = g.inverse() * core::framePose(model, data, torso);
    planned_height[k] = torso_in_ground.translation.z();
    r.kin_min_height = std::min(r.kin_min_height, torso_in_ground.translation.z());
    r.kin_max_height = std::max(r.kin_max_height, torso_in_ground.translation.z());
    r.kin_max_tilt_deg =
        std::max(r.kin_max_tilt_deg,
                 std::acos(std::clamp(torso_in_ground.rotation(2, 2), -1.0, 1.0)) * 180.0 / M_PI);
  }
  core::forwardKinematics(model, data, t.q.front());
  core::Transform world_root = groundFrame(model, data, t.soles, t.support.front()).inverse();
  world_root.translation.z() += 0.0005;  // soles 0.5 mm above the floor
  const std::string xml = buildMjcf(model, t.soles, world_root, p);
  const test::TempFile file(name + ".xml", xml);
  char error[1000] = "";
  ModelPtr m(mj_loadXML(file.path().c_str(), nullptr, error, sizeof(error)), &mj_deleteModel);
  if (!m) {
    ADD_FAILURE() << "MuJoCo rejected the model: " << error << "\n" << xml;
    return r;
  }
  DataPtr d(mj_makeData(m.get()), &mj_deleteData);
  // actuator i drives body i + 1 (same order); joint value = multiplier * q + offset
  std::vector<int> qadr(model.bodies.size(), -1), dofadr(model.bodies.size(), -1);
  for (size_t b = 1; b < model.bodies.size(); ++b) {
    const int j = mj_name2id(m.get(), mjOBJ_JOINT, model.bodies[b].joint_name.c_str());
    EXPECT_GE(j, 0);
    qadr[b] = m->jnt_qposadr[j];
    dofadr[b] = m->jnt_dofadr[j];
  }
  const auto targets = [&](const Eigen::VectorXd& q, double* ctrl) {
    for (size_t b = 1; b < model.bodies.size(); ++b) {
      const core::Body& body = model.bodies[b];
      ctrl[b - 1] = body.multiplier * q[body.variable] + body.offset;
    }
  };
  targets(t.q.front(), d->ctrl);
  for (size_t b = 1; b < model.bodies.size(); ++b) d->qpos[qadr[b]] = d->ctrl[b - 1];
  mj_forward(m.get(), d.get());
  const auto torsoPose = [&] {
    core::Transform root;
    root.translation = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3);  // body 1 = root
    root.rotation = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9);
    return root * torso_frame.placement;
  };
  r.initial_height = torsoPose().translation.z();
  const auto sample = [&] {
    const core::Transform pose = torsoPose();
    r.min_height = std::min(r.min_height, pose.translation.z());
    r.max_height = std::max(r.max_height, pose.translation.z());
    r.max_tilt_deg = std::max(r.max_tilt_deg,
                              std::acos(std::clamp(pose.rotation(2, 2), -1.0, 1.0)) * 180.0 / M_PI);
  };
  std::vector<double> from(static_cast<size_t>(m->nu)), to(static_cast<size_t>(m->nu));
  const auto run = [&](double seconds, bool track) {
    const int steps = static_cast<int>(std::lround(seconds / m->opt.timestep));
    for (int s = 0; s < steps; ++s) {
      const double a = (s + 1.0) / steps;
      for (int i = 0; i < m->nu; ++i) d->ctrl[i] = (1.0 - a) * from[i] + a * to[i];
      if (p.gravity_compensation)
        // feed-forward: the static torque of the last step (gravity and Coriolis minus what
        // contacts and limits carried), so the servos only correct the tracking error
        for (size_t b = 1; b < model.bodies.size(); ++b) {
          const int dof = dofadr[b];
          d->qfrc_applied[dof] = d->qfrc_bias[dof] - d->qfrc_constraint[dof];
        }
      mj_step(m.get(), d.get());
      sample();
      if (track)
        for (int i = 0; i < m->nu; ++i) {
          const double err = std::abs(d->qpos[qadr[i + 1]] - d->ctrl[i]);
          if (err > r.max_track_err) {
            r.max_track_err = err;
            r.worst_joint = model.bodies[static_cast<size_t>(i) + 1].joint_name;
          }
        }
      r.sim_seconds += m->opt.timestep;
    }
  };
  targets(t.q.front(), from.data());
  to = from;
  run(0.5, false);  // settle on the first frame
  for (size_t k = 1; k < t.q.size(); ++k) {
    from = to;
    targets(t.q[k], to.data());
    run(1.0 / t.rate, true);
    if (r.first_fall_frame < 0 && r.max_tilt_deg >= 15.0) r.first_fall_frame = static_cast<int>(k);
    r.max_height_deviation =
        std::max(r.max_height_deviation, std::abs(torsoPose().translation.z() - planned_height[k]));
  }
  from = to;
  run(1.0, true);  // hold the last frame
  std::cout << name << ": torso height initial " << r.initial_height << " m, range ["
            << r.min_height << ", " << r.max_height << "], max tilt " << r.max_tilt_deg
            << " deg; kinematic height range [" << r.kin_min_height << ", " << r.kin_max_height
            << "], max tilt " << r.kin_max_tilt_deg << " deg; height off the plan by up to "
            << r.max_height_deviation << " m; max servo error " << r.max_track_err << " rad ("
            << r.worst_joint << "); first frame above 15 deg " << r.first_fall_frame << "; "
            << r.sim_seconds << " s simulated, " << t.q.size() << " frames\n";
  return r;
}

// Up: the torso tilts less than 15 deg and its height stays within 3 cm of the planned one at
// every frame (the CMU walk's trajectory crouches 6.9 cm with the human; measured against the
// initial height that would count as a fall).
void expectUpright(const ReplayResult& r, const std::string& name) {
  EXPECT_LT(r.max_height_deviation, 0.03) << name;
  EXPECT_LT(r.max_tilt_deg, 15.0) << name;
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
  ImitationParams params = ImitationParams::frameByFrame();  // dynamic_stepping overrides it
  params.upright_trunk = true;
  const Trajectory t = imitate(test::oneLegBalance(), params);
  expectUpright(replay(t, "one-leg-balance-upright"), "one-leg-balance (upright trunk)");
  params.trunk_tilt_speed = 0.0;
  const ReplayResult vertical = replay(imitate(test::oneLegBalance(), params), "one-leg-vertical");
  EXPECT_GT(vertical.max_tilt_deg, 15.0);  // the hip roll cannot hold a vertical trunk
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
  EXPECT_GT(frame_by_frame.max_tilt_deg, 15.0);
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
  const ImitationParams params = ImitationParams::frameByFrame();  // gentle_touchdown: on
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
  ImitationParams fast_params = ImitationParams::frameByFrame();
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

}  // namespace
}  // namespace mobimo::imitation
