#include <mobimo/control/waypoint_tracker.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mobimo::control {

Eigen::Vector3d poseError(const Eigen::Vector3d& pose, const Eigen::Vector3d& target) {
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  const double dx = target.x() - pose.x(), dy = target.y() - pose.y();
  return {c * dx + s * dy, -s * dx + c * dy, wrapAngle(target.z() - pose.z())};
}

WaypointTracker::WaypointTracker(std::vector<Eigen::Vector3d> waypoints,
                                 const TrackerParams& params)
    : waypoints_(std::move(waypoints)), params_(params) {
  if (waypoints_.empty()) throw std::invalid_argument("WaypointTracker: no waypoints");
  if (!(params_.lin_min < params_.lin_max) || !(params_.rot_min < params_.rot_max))
    throw std::invalid_argument("WaypointTracker: lower thresholds must be below the upper ones");
  corner_.assign(waypoints_.size(), false);
  if (!params_.stop_at_corners) return;
  // direction of the last non-zero x-y move before each waypoint vs the next one after it
  Eigen::Vector2d incoming = Eigen::Vector2d::Zero();
  for (std::size_t i = 1; i + 1 < waypoints_.size(); ++i) {
    const Eigen::Vector2d in = waypoints_[i].head<2>() - waypoints_[i - 1].head<2>();
    if (in.norm() > 1e-9) incoming = in.normalized();
    Eigen::Vector2d out = Eigen::Vector2d::Zero();
    for (std::size_t j = i + 1; j < waypoints_.size() && out.norm() <= 1e-9; ++j)
      out = waypoints_[j].head<2>() - waypoints_[i].head<2>();
    if (incoming.norm() == 0.0 || out.norm() <= 1e-9) continue;
    const double cos_turn = std::clamp(incoming.dot(out.normalized()), -1.0, 1.0);
    corner_[i] = std::acos(cos_turn) > params_.corner_angle;
  }
}

bool WaypointTracker::beyondUpper(const Eigen::Vector3d& e) const {
  return std::abs(e.x()) > params_.lin_max || std::abs(e.y()) > params_.lin_max ||
         std::abs(e.z()) > params_.rot_max;
}

std::size_t WaypointTracker::selectTarget(std::size_t from, const Eigen::Vector3d& est) const {
  for (std::size_t i = from; i + 1 < waypoints_.size(); ++i)
    if (corner_[i] || beyondUpper(poseError(est, waypoints_[i]))) return i;
  return waypoints_.size() - 1;
}

Eigen::Vector3d WaypointTracker::update(const Eigen::Vector3d& estimate) {
  if (arrived_) return Eigen::Vector3d::Zero();
  if (!started_) {
    target_ = selectTarget(0, estimate);
    started_ = true;
  }
  Eigen::Vector3d e = poseError(estimate, waypoints_[target_]);
  const bool final = target_ + 1 == waypoints_.size();
  const bool corner = corner_[target_];
  const double lin_min = final    ? params_.goal_lin
                         : corner ? std::min(params_.lin_min, params_.corner_lin)
                                  : params_.lin_min;
  const double rot_min = final ? params_.goal_rot : params_.rot_min;
  const bool reached =
      std::abs(e.x()) < lin_min && std::abs(e.y()) < lin_min && std::abs(e.z()) < rot_min;
  if (reached && final) {
    arrived_ = true;
    return Eigen::Vector3d::Zero();
  }
  if (!final && (reached || (params_.carrot && !corner && !beyondUpper(e)))) {
    target_ = selectTarget(target_ + 1, estimate);
    e = poseError(estimate, waypoints_[target_]);
  }
  Eigen::Vector3d twist(params_.gain_lin * e.x(), params_.gain_lin * e.y(),
                        params_.gain_rot * e.z());
  const double speed = twist.head<2>().norm();
  if (speed > params_.max_speed) twist.head<2>() *= params_.max_speed / speed;
  twist.z() = std::clamp(twist.z(), -params_.max_turn_rate, params_.max_turn_rate);
  return twist;
}

std::vector<Eigen::Vector3d> densifyPath(const std::vector<Eigen::Vector3d>& path,
                                         double max_step_m, double max_step_rad) {
  if (!(max_step_m > 0) || !(max_step_rad > 0))
    throw std::invalid_argument("densifyPath: steps must be positive");
  std::vector<Eigen::Vector3d> out;
  if (path.empty()) return out;
  out.push_back(path.front());
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector3d& a = path[i - 1];
    const Eigen::Vector3d& b = path[i];
    const double dth = wrapAngle(b.z() - a.z());
    const int n =
        std::max(1, static_cast<int>(std::ceil(std::max((b - a).head<2>().norm() / max_step_m,
                                                        std::abs(dth) / max_step_rad))));
    for (int k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      out.emplace_back(a.x() + t * (b.x() - a.x()), a.y() + t * (b.y() - a.y()),
                       wrapAngle(a.z() + t * dth));
    }
  }
  return out;
}

double distanceToPath(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector2d& p) {
  if (path.empty()) return 0.0;
  double best = (path.front().head<2>() - p).norm();
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector2d a = path[i - 1].head<2>(), b = path[i].head<2>();
    const Eigen::Vector2d d = b - a;
    const double len2 = d.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * d - p).norm());
  }
  return best;
}

TrackResult trackPath(const std::vector<Eigen::Vector3d>& path, SimulatedBase& base,
                      const TrackerParams& params, const world::SkillHooks& hooks,
                      double time_limit_s) {
  WaypointTracker tracker(path, params);
  TrackResult r;
  r.trajectory.push_back(base.pose());
  double t = 0.0;
  const double n = static_cast<double>(path.size());
  while (!tracker.arrived() && t < time_limit_s) {
    if (hooks.stop_requested && hooks.stop_requested()) {
      base.brake();
      r.interrupted = true;
      break;
    }
    const Eigen::Vector3d command = tracker.update(base.estimate());
    if (tracker.arrived()) break;
    base.step(command, params.dt);
    t += params.dt;
    r.trajectory.push_back(base.pose());
    r.max_wheel_rim_speed =
        std::max(r.max_wheel_rim_speed,
                 base.wheelSpeeds().cwiseAbs().maxCoeff() * base.wheelParams().wheel_radius);
    r.max_tracking_error_m =
        std::max(r.max_tracking_error_m, distanceToPath(path, base.pose().head<2>()));
    if (hooks.pose) hooks.pose(base.pose(), t);
    if (hooks.progress)
      hooks.progress(static_cast<double>(tracker.target()) / std::max(1.0, n - 1));
  }
  base.brake();
  r.arrived = tracker.arrived();
  r.duration_s = t;
  r.final_pose = base.pose();
  r.final_estimate = base.estimate();
  r.final_error_m = (r.final_pose.head<2>() - path.back().head<2>()).norm();
  r.final_error_rad = std::abs(wrapAngle(r.final_pose.z() - path.back().z()));
  if (r.arrived && hooks.progress) hooks.progress(1.0);
  return r;
}

}  // namespace mobimo::control
