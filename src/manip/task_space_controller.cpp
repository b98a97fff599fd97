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
  Eigen::VectorXd vlim(n);
  for (int i = 0; i < n; ++i) {
    const double v =
        checker.model().velocity_limits[chain.variables()[static_cast<std::size_t>(i)]];
    vlim[i] = v > 0 ? v : 1.0;
  }
  // samples of the path: the planner's configurations with their tip poses when given (so that
  // the task-space target and the null-space reference move together), else the waypoints
  std::vector<core::Transform> poses;
  if (!plan.empty()) {
    for (const auto& qp : plan) poses.push_back(core::chainForwardKinematics(chain, data, qp));
  } else {
    poses = waypoints;
  }
  if (poses.empty()) return result;
  // path parameter [m]: the tip distance, rotations at the angular speed limit, joint motion at
  // the joint speed limits (all scaled to max_speed)
  const double ratio = params.max_speed / params.max_angular_speed;
  std::vector<double> s_at(poses.size(), 0.0);
  for (std::size_t i = 1; i < poses.size(); ++i) {
    double length = segmentLength(poses[i - 1], poses[i], ratio);
    if (!plan.empty())
      length =
          std::max(length, ((plan[i] - plan[i - 1]).cwiseAbs().array() / vlim.array()).maxCoeff() *
                               params.max_speed);
    s_at[i] = s_at[i - 1] + length;
  }
  const double total = s_at.back();
  Eigen::VectorXd q_ref(n), q_rate = Eigen::VectorXd::Zero(n), qdot(n), q_next(n), z(n), ff(n);
  Eigen::VectorXi held(n);
  core::Matrix6Xd J(6, n), Jh(6, n);
  // pose, reference configuration and feed-forward direction at path parameter s
  const auto sample = [&](double s, core::Transform& pose, core::Vector6d& direction) {
    std::size_t i = 0;
    while (i + 2 < poses.size() && s > s_at[i + 1]) ++i;
    direction.setZero();
    if (poses.size() == 1) {
      pose = poses[0];
      if (!plan.empty()) q_ref = plan[0];
      return;
    }
    const double len = s_at[i + 1] - s_at[i];
    const double f = len > 0 ? std::clamp((s - s_at[i]) / len, 0.0, 1.0) : 1.0;
    const core::Transform& a = poses[i];
    const core::Transform& b = poses[i + 1];
    pose.translation = a.translation + f * (b.translation - a.translation);
    pose.rotation =
        Eigen::Quaterniond(a.rotation).slerp(f, Eigen::Quaterniond(b.rotation)).toRotationMatrix();
    if (!plan.empty()) {
      q_ref = plan[i] + f * (plan[i + 1] - plan[i]);
      q_rate = len > 0 ? Eigen::VectorXd((plan[i + 1] - plan[i]) / len) : Eigen::VectorXd::Zero(n);
    }
    if (len > 0) {
      direction.head<3>() = (b.translation - a.translation) / len;
      const Eigen::AngleAxisd turn(a.rotation.transpose() * b.rotation);
      direction.tail<3>() = a.rotation * turn.axis() * (turn.angle() / len);
    }
  };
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
    core::Vector6d direction;
    sample(s, target, direction);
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
    J = core::chainJacobian(chain, data);
    // joint feed-forward along the planned configurations (zero without a plan); the task-space
    // command corrects what it leaves: xdot_d + K e - J qdot_ff
    ff = plan.empty() ? Eigen::VectorXd::Zero(n) : Eigen::VectorXd(q_rate * speed);
    const core::Vector6d command = direction * speed + gain.cwiseProduct(error) - J * ff;
    // active set (as the planner's IK): a joint at a limit that would move outwards is held and
    // the others take over its share; two passes settle it in practice
    held.setZero();
    for (int pass = 0; pass < 3; ++pass) {
      Jh = J;
      for (int i = 0; i < n; ++i)
        if (held[i]) Jh.col(i).setZero();
      core::Matrix6d system = Jh * Jh.transpose();
      system.diagonal().array() += params.damping * params.damping;
      const Eigen::LDLT<core::Matrix6d> ldlt(system);
      qdot = ff + Jh.transpose() * ldlt.solve(command);
      if (!plan.empty()) {
        // null-space motion towards the planned configuration: z - J+ (J z)
        z = params.nullspace_gain * (q_ref - q);
        for (int i = 0; i < n; ++i)
          if (held[i]) z[i] = 0;
        qdot += z - Jh.transpose() * ldlt.solve(Jh * z);
      }
      bool changed = false;
      for (int i = 0; i < n; ++i)
        if (!held[i] && ((q[i] <= chain.lowerLimits()[i] + 1e-9 && qdot[i] < 0) ||
                         (q[i] >= chain.upperLimits()[i] - 1e-9 && qdot[i] > 0)))
          held[i] = 1, changed = true;
      if (!changed) break;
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
