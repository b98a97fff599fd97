#include <mobimo/manip/task_space_controller.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace mobimo::manip {

const char* toString(ExecutionStatus status) {
  switch (status) {
    case ExecutionStatus::Completed:
      return "completed";
    case ExecutionStatus::Collision:
      return "collision";
    case ExecutionStatus::Interrupted:
      return "interrupted";
    case ExecutionStatus::NotSettled:
      return "not_settled";
  }
  return "unknown";
}

namespace {

// Path parameter of a motion between two poses: metres, rotations counted at the speed ratio.
double segmentLength(const core::Transform& a, const core::Transform& b, double metres_per_rad) {
  const double angle =
      Eigen::Quaterniond(a.rotation).angularDistance(Eigen::Quaterniond(b.rotation));
  return std::max((b.translation - a.translation).norm(), angle * metres_per_rad);
}

// Trapezoidal profile over length S: position and speed at time t.
struct Profile {
  double length, v, a, t_acc, t_total;
  Profile(double s, double v_max, double a_max) : length(s), v(v_max), a(a_max) {
    if (s <= v * v / a) v = std::sqrt(s * a);  // triangle
    t_acc = v / a;
    t_total = s <= 0 ? 0 : 2 * t_acc + (s - v * t_acc) / v;
  }
  std::pair<double, double> at(double t) const {
    if (t <= 0 || length <= 0) return {0, 0};
    if (t >= t_total) return {length, 0};
    if (t < t_acc) return {0.5 * a * t * t, a * t};
    const double t_dec = t_total - t_acc;
    if (t <= t_dec) return {0.5 * a * t_acc * t_acc + v * (t - t_acc), v};
    const double r = t_total - t;
    return {length - 0.5 * a * r * r, a * r};
  }
};

}  // namespace

ExecutionResult executePath(ArmChecker& checker, const std::vector<core::Transform>& waypoints,
                            const std::vector<Eigen::VectorXd>& plan, Eigen::VectorXd& q,
                            const ControllerParams& params, const world::SkillHooks* hooks,
                            const Eigen::Vector3d& base_pose, double time_offset_s) {
  ExecutionResult result;
  const core::Chain& chain = checker.chain();
  const int n = chain.dof();
  core::ChainData data(chain);
  const double ratio = params.max_speed / params.max_angular_speed;  // m per rad
  // cumulative path parameter of the waypoints and of the planner's configurations
  std::vector<double> s_way(waypoints.size(), 0.0);
  for (std::size_t i = 1; i < waypoints.size(); ++i)
    s_way[i] = s_way[i - 1] + segmentLength(waypoints[i - 1], waypoints[i], ratio);
  const double total = waypoints.empty() ? 0.0 : s_way.back();
  std::vector<double> s_plan(plan.size(), 0.0);
  {
    core::Transform previous;
    for (std::size_t i = 0; i < plan.size(); ++i) {
      const core::Transform pose = core::chainForwardKinematics(chain, data, plan[i]);
      if (i > 0) s_plan[i] = s_plan[i - 1] + segmentLength(previous, pose, ratio);
      previous = pose;
    }
    const double plan_total = s_plan.empty() ? 0.0 : s_plan.back();
    if (plan_total > 0)
      for (double& s : s_plan) s *= total / plan_total;
  }
  const auto desired = [&](double s, core::Transform& pose, std::size_t& segment) {
    segment = 0;
    while (segment + 2 < waypoints.size() && s > s_way[segment + 1]) ++segment;
    if (waypoints.size() == 1) {
      pose = waypoints[0];
      return;
    }
    const double len = s_way[segment + 1] - s_way[segment];
    const double f = len > 0 ? std::clamp((s - s_way[segment]) / len, 0.0, 1.0) : 1.0;
    const core::Transform& a = waypoints[segment];
    const core::Transform& b = waypoints[segment + 1];
    pose.translation = a.translation + f * (b.translation - a.translation);
    pose.rotation =
        Eigen::Quaterniond(a.rotation).slerp(f, Eigen::Quaterniond(b.rotation)).toRotationMatrix();
  };
  Eigen::VectorXd q_ref(n), qdot(n), q_next(n), vlim(n);
  for (int i = 0; i < n; ++i) {
    const double v =
        checker.model().velocity_limits[chain.variables()[static_cast<std::size_t>(i)]];
    vlim[i] = v > 0 ? v : 1.0;
  }
  const auto reference = [&](double s) {
    if (plan.empty()) return false;
    const auto it = std::upper_bound(s_plan.begin(), s_plan.end(), s);
    if (it == s_plan.begin()) {
      q_ref = plan.front();
    } else if (it == s_plan.end()) {
      q_ref = plan.back();
    } else {
      const auto i = static_cast<std::size_t>(it - s_plan.begin());
      const double len = s_plan[i] - s_plan[i - 1];
      const double f = len > 0 ? (s - s_plan[i - 1]) / len : 1.0;
      q_ref = plan[i - 1] + f * (plan[i] - plan[i - 1]);
    }
    return true;
  };
  if (waypoints.empty()) return result;
  const Profile profile(total, params.max_speed, params.max_acceleration);
  const double dt = 1.0 / params.rate_hz;
  core::Vector6d gain;
  gain << Eigen::Vector3d::Constant(params.position_gain),
      Eigen::Vector3d::Constant(params.orientation_gain);
  const double end_time = profile.t_total + params.settle_time_s;
  for (double t = 0;; t += dt) {
    if (hooks && hooks->stop_requested && hooks->stop_requested()) {
      result.status = ExecutionStatus::Interrupted;
      break;
    }
    const auto [s, speed] = profile.at(t);
    core::Transform target;
    std::size_t segment = 0;
    desired(s, target, segment);
    // feed-forward twist along the current segment
    core::Vector6d twist = core::Vector6d::Zero();
    if (waypoints.size() > 1) {
      const core::Transform& a = waypoints[segment];
      const core::Transform& b = waypoints[segment + 1];
      const double len = s_way[segment + 1] - s_way[segment];
      if (len > 0) {
        twist.head<3>() = (b.translation - a.translation) / len * speed;
        const Eigen::AngleAxisd turn(a.rotation.transpose() * b.rotation);
        twist.tail<3>() = a.rotation * turn.axis() * (turn.angle() / len * speed);
      }
    }
    const core::Transform& tip = core::chainForwardKinematics(chain, data, q);
    const core::Vector6d error = core::poseError(target, tip);
    result.max_tracking_error_m = std::max(result.max_tracking_error_m, error.head<3>().norm());
    if (t >= profile.t_total) {
      const bool settled = error.head<3>().norm() < params.settle_tolerance_m &&
                           error.tail<3>().norm() < params.settle_tolerance_rad;
      if (settled || t >= end_time) {
        result.final_error_m = error.head<3>().norm();
        result.final_error_rad = error.tail<3>().norm();
        if (!settled) result.status = ExecutionStatus::NotSettled;
        break;
      }
    }
    const core::Matrix6Xd& J = core::chainJacobian(chain, data);
    const core::Vector6d command = twist + gain.cwiseProduct(error);
    core::Matrix6d system = J * J.transpose();
    system.diagonal().array() += params.damping * params.damping;
    const Eigen::LDLT<core::Matrix6d> ldlt(system);
    qdot = J.transpose() * ldlt.solve(command);
    if (reference(s)) {
      // null-space motion towards the planned configuration: z - J+ (J z)
      const Eigen::VectorXd z = params.nullspace_gain * (q_ref - q);
      qdot += z - J.transpose() * ldlt.solve(J * z);
    }
    const double over = (qdot.cwiseAbs().array() / vlim.array()).maxCoeff();
    if (over > 1) qdot /= over;
    q_next = (q + dt * qdot).cwiseMax(chain.lowerLimits()).cwiseMin(chain.upperLimits());
    if (!checker.segmentValid(q, q_next, params.joint_resolution)) {
      result.status = ExecutionStatus::Collision;
      break;
    }
    q = q_next;
    ++result.steps;
    result.duration_s = t + dt;
    if (hooks && hooks->progress && total > 0) hooks->progress(std::min(1.0, s / total));
    if (hooks && hooks->pose) hooks->pose(base_pose, time_offset_s + result.duration_s);
  }
  return result;
}

}  // namespace mobimo::manip
