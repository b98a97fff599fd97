#pragma once
// The seed's closed-loop waypoint tracker (Section 6.4.1): from the current pose estimate the
// tracker steps forward through the waypoints; the first one whose error in the base frame
// (dx, dy, dtheta) exceeds an upper threshold (eps_lin,max / eps_rot,max) in some component
// becomes the target; base velocities proportional to that error are commanded; once every
// component is below a lower threshold (eps_lin,min / eps_rot,min) the waypoint counts as reached
// and the next target is selected. At the last waypoint the lower thresholds are tight.
//
//   control::WaypointTracker tracker(control::densifyPath(path, 0.1, 0.1), {});
//   while (!tracker.arrived()) base.step(tracker.update(base.estimate()), params.dt);
//
// Faithful (default): a new target only once the current one is reached (the robot slows at
// every waypoint). Improved (`carrot`): the target also advances as soon as the robot is within
// the upper thresholds of it, so the robot follows a point ahead at speed and only slows at the
// goal.
#include <mobimo/control/simulated_base.hpp>
#include <mobimo/world/skill_result.hpp>

#include <vector>

namespace mobimo::control {

struct TrackerParams {
  double lin_max = 0.3;        ///< eps_lin,max [m]: upper threshold selecting the next target
  double rot_max = 0.3;        ///< eps_rot,max [rad]
  double lin_min = 0.05;       ///< eps_lin,min [m]: intermediate waypoint reached
  double rot_min = 0.08;       ///< eps_rot,min [rad]
  double goal_lin = 0.004;     ///< tight eps_lin,min at the goal [m]
  double goal_rot = 0.004;     ///< tight eps_rot,min at the goal [rad]
  double gain_lin = 2.0;       ///< [1/s] translational velocity per metre of error
  double gain_rot = 2.0;       ///< [1/s] angular velocity per radian of error
  double max_speed = 0.8;      ///< [m/s] translational command cap (wheels limit further)
  double max_turn_rate = 1.0;  ///< [rad/s]
  bool carrot = false;         ///< improved target selection (see above)
  /// Never select a target beyond a corner of the path (a waypoint where the x-y direction of
  /// travel turns by more than corner_angle): the robot does not cut corners, so the executed
  /// path stays near the planned, collision-checked one. Ours; the seed does not say.
  bool stop_at_corners = true;
  double corner_angle = 0.1745;  ///< [rad] (10 deg)
  double corner_lin = 0.01;      ///< [m] lower threshold at a corner (it must really be reached)
  double dt = 0.05;              ///< [s] control period (localisation rate)
};

class WaypointTracker {
 public:
  /// `waypoints`: poses (x, y, theta) in the map frame, at least one. Throws on an empty list.
  WaypointTracker(std::vector<Eigen::Vector3d> waypoints, const TrackerParams& params);
  /// One control step from the pose estimate: the twist (x_dot, y_dot, theta_dot) in the base
  /// frame; zero once arrived.
  Eigen::Vector3d update(const Eigen::Vector3d& estimate);
  bool arrived() const { return arrived_; }
  std::size_t target() const { return target_; }
  const std::vector<Eigen::Vector3d>& waypoints() const { return waypoints_; }

 private:
  bool beyondUpper(const Eigen::Vector3d& e) const;
  std::size_t selectTarget(std::size_t from, const Eigen::Vector3d& estimate) const;
  std::vector<Eigen::Vector3d> waypoints_;
  std::vector<bool> corner_;  ///< dim waypoints: target selection stops here
  TrackerParams params_;
  std::size_t target_ = 0;
  bool started_ = false, arrived_ = false;
};

/// Error of `target` seen from `pose` in the base frame: (dx, dy, dtheta), dtheta wrapped.
Eigen::Vector3d poseError(const Eigen::Vector3d& pose, const Eigen::Vector3d& target);

/// Waypoints no farther apart than `max_step_m` in x-y and `max_step_rad` in theta (the planner's
/// straight edges subdivided, heading interpolated the short way round).
std::vector<Eigen::Vector3d> densifyPath(const std::vector<Eigen::Vector3d>& path,
                                         double max_step_m, double max_step_rad);

/// Distance [m] of the point (x, y) from the polyline through the path's (x, y).
double distanceToPath(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector2d& p);

struct TrackResult {
  bool arrived = false;
  bool interrupted = false;                              ///< the stop hook fired; the base braked
  double duration_s = 0.0;                               ///< simulated
  Eigen::Vector3d final_pose = Eigen::Vector3d::Zero();  ///< true pose at the end
  Eigen::Vector3d final_estimate = Eigen::Vector3d::Zero();  ///< localisation at the end
  double final_error_m = 0.0;                                ///< |true - goal| in x-y
  double final_error_rad = 0.0;                              ///< |true - goal| in theta
  double max_tracking_error_m = 0.0;        ///< max distance of the true position from the path
  double max_wheel_rim_speed = 0.0;         ///< [m/s] max over the run of r |psi_dot_i|
  std::vector<Eigen::Vector3d> trajectory;  ///< true pose after every step (first = start)
};

/// Run the tracker on the simulated base until arrival, the stop hook, or `time_limit_s` of
/// simulated time. Calls hooks.pose every step and hooks.progress with the target's index.
TrackResult trackPath(const std::vector<Eigen::Vector3d>& path, SimulatedBase& base,
                      const TrackerParams& params, const world::SkillHooks& hooks = {},
                      double time_limit_s = 300.0);

}  // namespace mobimo::control
