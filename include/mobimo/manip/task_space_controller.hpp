#pragma once
// The task-space velocity controller that executes a PTRM path (seed Section 6.4.2: "a
// task-space motion controller, which maps the desired task-space velocity commands to
// velocities in joint space"). The tip follows the waypoint polyline (position linear,
// orientation by slerp) under a trapezoidal speed profile; at every control step
//   qdot = J+ (xdot_d + K e) + (I - J+ J) k_n (q_plan(s) - q),   J+ = J^T (J J^T + lambda^2 I)^-1
// with e the 6-D tip error and q_plan the planner's configuration at the same path parameter
// (the null-space term keeps the redundant arm on the configurations the planner checked),
// scaled into the joint velocity limits. Every step is checked (ArmChecker::segmentValid): a
// collision stops the arm at the last valid configuration.
#include <mobimo/manip/arm_checker.hpp>
#include <mobimo/world/skill_result.hpp>

#include <vector>

namespace mobimo::manip {

struct ControllerParams {
  double rate_hz = 100.0;
  double max_speed = 0.2;          ///< [m/s] tip
  double max_acceleration = 0.5;   ///< [m/s^2] tip
  double max_angular_speed = 0.8;  ///< [rad/s] tip
  double position_gain = 5.0;      ///< K, linear rows [1/s]
  double orientation_gain = 5.0;   ///< K, angular rows [1/s]
  double damping = 0.01;           ///< lambda
  double nullspace_gain = 2.0;     ///< k_n [1/s]
  double joint_resolution = 0.02;  ///< [rad] collision checks between control steps
  double settle_tolerance_m = 5e-4, settle_tolerance_rad = 5e-3;  ///< at the end
  double settle_time_s = 1.0;  ///< at most this long after the profile ends
};

enum class ExecutionStatus { Completed, Collision, Interrupted, NotSettled };
const char* toString(ExecutionStatus status);

struct ExecutionResult {
  ExecutionStatus status = ExecutionStatus::Completed;
  double duration_s = 0.0;            ///< simulated
  double max_tracking_error_m = 0.0;  ///< largest tip position error during the motion
  double final_error_m = 0.0, final_error_rad = 0.0;
  int steps = 0;
};

/// Execute the tip path `waypoints` (chain root frame; waypoints[0] should be the tip at q)
/// from q (dim dof, updated to the configuration reached). `plan` (dim dof states, may be
/// empty) are the planner's configurations along the path, start to goal. Calls hooks.progress,
/// hooks.stop_requested and hooks.pose (with `base_pose` and time since `time_offset_s`).
ExecutionResult executePath(ArmChecker& checker, const std::vector<core::Transform>& waypoints,
                            const std::vector<Eigen::VectorXd>& plan, Eigen::VectorXd& q,
                            const ControllerParams& params = {},
                            const world::SkillHooks* hooks = nullptr,
                            const Eigen::Vector3d& base_pose = Eigen::Vector3d::Zero(),
                            double time_offset_s = 0.0);

}  // namespace mobimo::manip
