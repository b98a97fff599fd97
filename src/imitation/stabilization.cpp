#include <mobimo/imitation/stabilization.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mobimo::imitation {

double comOffset(const Eigen::Vector3d& com, const Eigen::Vector3d& left,
                 const Eigen::Vector3d& right) {
  const Eigen::Vector3d line = right - left;
  const double length2 = line.squaredNorm();
  if (length2 < 1e-12) return 0.5;
  return (com - left).dot(line) / length2;  // Eq. 2.11
}

double offsetVelocityLimit(double offset, const OffsetControlParams& params) {
  const double o = std::clamp(offset, 0.0, 1.0);
  const double shape = 1.0 - (2.0 * o - 1.0) * (2.0 * o - 1.0);
  return params.min_velocity + (params.max_velocity - params.min_velocity) * shape;
}

double stepOffset(double current, double target, double dt, const OffsetControlParams& params) {
  const double goal = std::clamp(target, 0.0, 1.0);
  const double step = offsetVelocityLimit(current, params) * dt;
  if (std::abs(goal - current) <= step) return goal;
  return std::clamp(current + (goal > current ? step : -step), 0.0, 1.0);
}

SupportMode nextRobotSupport(SupportMode robot, SupportMode human, double robot_offset,
                             bool swing_foot_down, double entry_offset) {
  switch (robot) {
    case SupportMode::Double:
      if (human == SupportMode::Left && robot_offset <= entry_offset) return SupportMode::Left;
      if (human == SupportMode::Right && robot_offset >= 1.0 - entry_offset)
        return SupportMode::Right;
      return SupportMode::Double;
    case SupportMode::Left:
      return human != SupportMode::Left && swing_foot_down ? SupportMode::Double
                                                           : SupportMode::Left;
    case SupportMode::Right:
      return human != SupportMode::Right && swing_foot_down ? SupportMode::Double
                                                            : SupportMode::Right;
  }
  return robot;
}

double targetOffset(SupportMode human, double human_offset) {
  switch (human) {
    case SupportMode::Left:
      return 0.0;
    case SupportMode::Right:
      return 1.0;
    case SupportMode::Double:
      break;
  }
  return std::clamp(human_offset, 0.0, 1.0);
}

Eigen::Vector3d supportNormal(const Eigen::Vector3d& com, const Eigen::Vector3d& left,
                              const Eigen::Vector3d& right, double offset) {
  const Eigen::Vector3d n = com - (left + offset * (right - left));  // Eq. 2.12
  const double norm = n.norm();
  return norm > 1e-12 ? Eigen::Vector3d(n / norm) : Eigen::Vector3d::UnitZ();
}

FootRetarget retargetDoubleSupport(const Eigen::Vector3d& com, const Eigen::Vector3d& left,
                                   const Eigen::Vector3d& right, double target) {
  FootRetarget out;
  out.left = left;
  out.right = right;
  const double current = comOffset(com, left, right);
  const double goal = std::clamp(target, 0.0, 1.0);
  if (std::abs(goal - current) > 1e-9) {
    // Move the foot on the side the CoM goes to along the line towards the CoM. The offset is
    // monotone from `current` at t = 0 to 0 (left foot) or 1 (right foot) at t_end, where the CoM
    // projects onto the moved foot; bisect on [0, t_end].
    const bool move_left = goal < current;
    const Eigen::Vector3d& moving = move_left ? left : right;
    const Eigen::Vector3d direction = com - moving;
    const Eigen::Vector3d line = right - left;
    const double d2 = direction.squaredNorm();
    const double t_end =
        d2 > 1e-12
            ? std::clamp((move_left ? direction.dot(line) : -direction.dot(line)) / d2, 0.0, 1.0)
            : 0.0;
    const auto offset_at = [&](double t) {
      const Eigen::Vector3d p = moving + t * direction;
      return move_left ? comOffset(com, p, right) : comOffset(com, left, p);
    };
    double lo = 0.0, hi = t_end;
    for (int i = 0; i < 40; ++i) {
      const double mid = 0.5 * (lo + hi);
      const double o = offset_at(mid);
      if (move_left ? o > goal : o < goal)
        lo = mid;
      else
        hi = mid;
    }
    (move_left ? out.left : out.right) = moving + hi * direction;
  }
  out.offset = comOffset(com, out.left, out.right);
  out.normal = supportNormal(com, out.left, out.right, out.offset);
  return out;
}

}  // namespace mobimo::imitation

namespace mobimo::imitation {

Eigen::Vector3d shiftUnder(const Eigen::Vector3d& com, const Eigen::Vector3d& point,
                           const Eigen::Vector3d& normal) {
  const Eigen::Vector3d d = com - point;
  return d - d.dot(normal) * normal;
}

FootRetarget translateDoubleSupport(const Eigen::Vector3d& com, const Eigen::Vector3d& left,
                                    const Eigen::Vector3d& right, const double target,
                                    const Eigen::Vector3d& normal) {
  FootRetarget out;
  const double n2 = normal.squaredNorm();
  if (!(n2 > 1e-24)) throw std::invalid_argument("translateDoubleSupport: zero normal");
  const Eigen::Vector3d n = normal / std::sqrt(n2);
  const double mean = 0.5 * (left + right).dot(n);
  out.left = left + (mean - left.dot(n)) * n;
  out.right = right + (mean - right.dot(n)) * n;
  const double goal = std::clamp(target, 0.0, 1.0);
  const Eigen::Vector3d point = out.left + goal * (out.right - out.left);
  const Eigen::Vector3d shift = shiftUnder(com, point, n);
  out.left += shift;
  out.right += shift;
  out.normal = n;
  out.offset = comOffset(com, out.left, out.right);
  return out;
}

double capturePoint(const PendulumState& state, const double omega) {
  return state.position + state.velocity / omega;
}

double cartTableZmp(const double position, const double acceleration, const double omega) {
  return position - acceleration / (omega * omega);
}

PendulumState stepPendulum(const PendulumState& state, const double goal, const double zmp_min,
                           const double zmp_max, const double omega, const double dt,
                           const double rate) {
  if (!(omega > 0.0) || !(zmp_min <= zmp_max) || !(rate > 0.0))
    throw std::invalid_argument("stepPendulum: omega and rate must be > 0 and zmp_min <= zmp_max");
  const double xi = capturePoint(state, omega);
  const double zmp =
      std::clamp(xi + rate * (xi - std::clamp(goal, zmp_min, zmp_max)), zmp_min, zmp_max);
  const double ch = std::cosh(omega * dt), sh = std::sinh(omega * dt);
  const double e = state.position - zmp;
  return {zmp + e * ch + state.velocity / omega * sh, e * omega * sh + state.velocity * ch};
}

double shrunkRectangleReach(const double half_x, const double half_y, const double margin,
                            const Eigen::Vector2d& direction) {
  const double ax = half_x - margin, ay = half_y - margin;
  if (ax <= 0.0 || ay <= 0.0) return 0.0;
  double reach = std::numeric_limits<double>::infinity();
  if (std::abs(direction.x()) > 1e-12) reach = std::min(reach, ax / std::abs(direction.x()));
  if (std::abs(direction.y()) > 1e-12) reach = std::min(reach, ay / std::abs(direction.y()));
  return std::isfinite(reach) ? reach : 0.0;
}

}  // namespace mobimo::imitation
