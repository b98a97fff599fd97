#pragma once
// Physics check of a joint trajectory before it goes to a robot: a MuJoCo model of the robot is
// built from core::Model (joint frames, masses, CoM, inertias; a box under each sole, 1 cm larger
// than the SRDF rectangle; a floor plane; a free joint on the root), placed with its soles on the
// floor, and its position servos are driven along the trajectory (targets interpolated linearly
// within a frame, 1 ms steps). It reports whether the robot stays up.
//
// Servo models (ServoModel):
//   stiff (default, the NAO's): plain position servos, kp 200 N m/rad on the legs and 100 on the
//     other joints, joint damping 0.3 N m s/rad, armature 0.01 kg m^2 (a geared servo's rotor),
//     the torque clamped to each joint's URDF effort limit; no feed-forward.
//   soft: kp 20 / 10, unlimited torque, plus the static joint torque of the previous step fed
//     forward (gravity and bias minus what contacts and limits carry): a compliant controller,
//     not what the NAO does.
// Up means: the torso tilts less than 15 degrees and its height stays within 3 cm of the planned
// one at the end of every frame. The planned height is the frame's kinematic torso height above
// its support ground (so a crouch in the trajectory is not a fall): the support soles are
// given (imitation output) or found by FK (a sole is in support when the other lies on or
// above its plane; both when they are coplanar).
//
// Available when mobimo was built with MuJoCo (libmujoco-dev); else physicsReplayAvailable() is
// false and replayTrajectory() throws.
#include <mobimo/core/model.hpp>
#include <mobimo/core/stability.hpp>
#include <mobimo/imitation/posture.hpp>

#include <nlohmann/json.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace mobimo::imitation {

enum class ServoModel { Stiff, Soft };
/// "stiff" / "soft"; nullopt for another name.
std::optional<ServoModel> servoModelFromName(const std::string& name);

struct ServoParams {
  double kp_leg = 200.0, kp_other = 100.0;  ///< [N m/rad]
  double damping = 0.3;                     ///< [N m s/rad]
  double armature = 0.01;                   ///< [kg m^2]
  double sole_margin = 0.01;                ///< [m] sole boxes larger than the SRDF rectangles
  double timestep = 0.001;                  ///< [s]
  bool effort_limited = true;               ///< servo torque within the URDF effort limit
  bool gravity_compensation = false;        ///< feed-forward of the last step's static torque
  static ServoParams of(ServoModel model);
  /// of(servoModelFromName(name)); throws ImitationError for a name other than stiff / soft.
  static ServoParams named(const std::string& name);
};

/// A joint trajectory: configurations (dim model.nq) at times [s].
struct JointTrajectory {
  std::vector<double> times;
  std::vector<Eigen::VectorXd> q;
  /// per frame support (the imitation's robot_support); empty = found by FK
  std::vector<SupportMode> support;
};

/// Reads a trajectory CSV as `mobimo imitate --out traj.csv` writes it (header `time` then URDF
/// joint names, one row per frame, radians; mimic joints may be present and are checked against
/// their leader). Every moving joint of `model` must have a column. Throws ImitationError
/// naming file and line.
JointTrajectory loadTrajectoryCsv(const std::string& path, const core::Model& model);

struct ReplayOptions {
  ServoParams servo;
  double fall_tilt_deg = 15.0;  ///< up: torso tilt below this
  double fall_height_m = 0.03;  ///< up: torso height within this of the plan
  double settle_s = 0.5;        ///< on the first frame before the trajectory starts
  double hold_s = 1.0;          ///< on the last frame after it
};

struct ReplayResult {
  std::size_t frames = 0;
  bool fell = false;
  int fall_frame = -1;                   ///< first frame after which the robot was down (-1: none)
  double peak_tilt_deg = 0.0;            ///< largest simulated torso tilt
  double max_torso_drop_cm = 0.0;        ///< largest (planned - simulated) torso height, >= 0
  double max_height_deviation_cm = 0.0;  ///< largest |simulated - planned| torso height
  double planned_peak_tilt_deg = 0.0;    ///< largest kinematic tilt over the support ground
  double max_servo_error_rad = 0.0;      ///< worst |joint - target| while tracking
  std::string worst_joint;
  double simulated_s = 0.0;
};

bool physicsReplayAvailable();

/// {frames, fell, fall_frame (null when up), peak_tilt_deg, max_torso_drop_cm,
///  max_height_deviation_cm, planned_peak_tilt_deg, max_servo_error_rad, worst_joint,
///  simulated_s}
nlohmann::json toJson(const ReplayResult& result);

/// Replays `trajectory` (>= 1 frame; frame rate from its times) on `model` with `soles` (the
/// SRDF soles, left then right). The torso is the frame named `torso_frame`.
ReplayResult replayTrajectory(const core::Model& model, const std::array<core::Sole, 2>& soles,
                              const JointTrajectory& trajectory, const ReplayOptions& options = {},
                              const std::string& torso_frame = "torso");

}  // namespace mobimo::imitation
