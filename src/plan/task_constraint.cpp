// Task constraint error (seed Eqs. 5.7-5.12).
#include <mobimo/plan/task_constraint.hpp>

#include <algorithm>

namespace mobimo::plan {

bool TaskConstraint::any() const {
  return std::any_of(t_cc.begin(), t_cc.end(), [](bool b) { return b; });
}

core::Vector6d taskDisplacement(const core::Transform& frame, const core::Transform& ee) {
  // Eq. 5.7: T^t_e = (T^0_t)^-1 T^0_e; Eq. 5.8: as x y z roll pitch yaw
  const core::Transform rel = frame.inverse() * ee;
  core::Vector6d dx;
  dx.head<3>() = rel.translation;
  dx.tail<3>() = core::rpyFromRotation(rel.rotation);
  return dx;
}

core::Vector6d boundedError(const TaskConstraint& c, const core::Vector6d& dx) {
  core::Vector6d e = core::Vector6d::Zero();
  for (int i = 0; i < 6; ++i) {
    if (!c.t_cc[static_cast<std::size_t>(i)]) continue;          // Eq. 5.10
    if (dx[i] < c.lower[i] || dx[i] > c.upper[i]) e[i] = dx[i];  // Eq. 5.12
  }
  return e;
}

core::Vector6d nearestBoundError(const TaskConstraint& c, const core::Vector6d& dx, double margin) {
  core::Vector6d e = core::Vector6d::Zero();
  for (int i = 0; i < 6; ++i) {
    if (!c.t_cc[static_cast<std::size_t>(i)]) continue;
    if (dx[i] >= c.lower[i] && dx[i] <= c.upper[i]) continue;
    const double m = std::min(margin, 0.5 * (c.upper[i] - c.lower[i]));
    e[i] = dx[i] - std::clamp(dx[i], c.lower[i] + m, c.upper[i] - m);
  }
  return e;
}

double constraintViolation(const TaskConstraint& c, const core::Vector6d& dx) {
  double v = 0.0;
  for (int i = 0; i < 6; ++i) {
    if (!c.t_cc[static_cast<std::size_t>(i)]) continue;
    v = std::max({v, c.lower[i] - dx[i], dx[i] - c.upper[i]});
  }
  return v;
}

}  // namespace mobimo::plan
