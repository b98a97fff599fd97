#pragma once
// What the imitation pipeline reports for one frame (FrameResult).
#include <mobimo/imitation/posture.hpp>
#include <mobimo/imitation/verification.hpp>

#include <array>
#include <cstdint>

namespace mobimo::imitation {

/// What happened in one frame.
struct FrameResult {
  double time = 0.0;  ///< [s]
  int64_t index = 0;  ///< source sample index
  SupportMode human_support = SupportMode::Double;
  SupportMode robot_support = SupportMode::Double;
  double human_offset = 0.5;     ///< o_CoM of the human (Eq. 2.11)
  double robot_offset = 0.5;     ///< o^_R, the robot target offset after the velocity limit
  double achieved_offset = 0.5;  ///< offset of the generated configuration
  /// |generated - mapped| end-effector position [m] by Limb (the seed's similarity measure).
  std::array<double, kLimbCount> error{};
  /// |generated - mapped target clamped into the reachable shell| [m] by Limb (the part of the
  /// error the robot's kinematics do not force).
  std::array<double, kLimbCount> reachable_error{};
  /// Distance of the mapped target outside the reachable shell [m] by Limb (without the leg
  /// margin): no pose of the limb is closer, so error >= unreachable.
  std::array<double, kLimbCount> unreachable{};
  /// Half the amount [m] by which the mapped left sole is less than a sole width (mean width of
  /// the SRDF sole rectangles) left of the right one (trunk y): soles side by side that do not
  /// overlap are at least that far from the mapped feet on the mean of both feet (a floor of the
  /// foot error for such poses).
  double foot_crossing = 0.0;
  int ik_iterations = 0;
  double mapping_ms = 0.0;        ///< posture extraction, mapping, post-processing and IK
  double stabilization_ms = 0.0;  ///< stabilization and verification
  double total_ms = 0.0;
  double cpu_ms = 0.0;         ///< thread CPU time of the frame (total_ms minus preemption)
  SupportStability stability;  ///< of the emitted configuration
  bool held = false;           ///< the frame failed the check; the last stable pose was emitted
  int retries = 0;             ///< stabilizations repeated from the last stable legs
  bool legs_held = false;      ///< passed only with the last stable feet (arms of this frame)
  bool speed_limited = false;  ///< limit_joint_speed slowed the legs' step of this frame
  /// max over joints of |q - previous output| / (URDF velocity limit * dt): above 1 a servo
  /// cannot follow the step within the frame; 0 on the first frame after start()
  double joint_speed_ratio = 0.0;
  /// follow_head_gaze: the angle [rad] between the human's gaze relative to the torso and the
  /// emitted head's (joint limits, velocity limits and held frames make it > 0)
  bool head_followed = false;
  double head_error = 0.0;
};

}  // namespace mobimo::imitation
