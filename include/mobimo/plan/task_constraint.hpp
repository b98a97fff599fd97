#pragma once
// Task constraints of the seed (Eqs. 5.5-5.12): a task frame, the constrained coordinates t_cc and
// the bounds B of the admissible displacement of the end effector from the task frame.
#include <mobimo/core/se3.hpp>

#include <array>

namespace mobimo::plan {

/// Task constraint. Coordinates are x, y, z [m] of the end effector in the task frame and the
/// fixed-axis roll, pitch, yaw [rad] of its rotation relative to the task frame (Eq. 5.8).
struct TaskConstraint {
  core::Transform frame;                          ///< task frame F^t in the world
  std::array<bool, 6> t_cc{};                     ///< Eq. 5.5: constrained coordinates
  core::Vector6d lower = core::Vector6d::Zero();  ///< B(:,1) [m, rad], <= upper
  core::Vector6d upper = core::Vector6d::Zero();  ///< B(:,2) [m, rad]

  bool any() const;  ///< some coordinate constrained
};

/// Eqs. 5.7-5.8: displacement dx (dim 6: x y z [m], roll pitch yaw [rad]) of the end-effector
/// world pose `ee` from the task frame.
core::Vector6d taskDisplacement(const core::Transform& frame, const core::Transform& ee);

/// Eqs. 5.9-5.12: bounded task error e^b (dim 6) of displacement dx: 0 for unconstrained
/// coordinates and inside the bounds, dx_i outside (faithful: pulls to the task frame).
core::Vector6d boundedError(const TaskConstraint& c, const core::Vector6d& dx);

/// Improved error (dim 6): dx_i minus its nearest point of [lower_i + m_i, upper_i - m_i] outside
/// the bounds, 0 inside, with m_i = min(margin, (upper_i - lower_i) / 2): pulls to the nearest
/// bound, slightly inside it.
core::Vector6d nearestBoundError(const TaskConstraint& c, const core::Vector6d& dx, double margin);

/// Largest amount by which a constrained coordinate of dx leaves its bounds (0 inside) [m or rad].
double constraintViolation(const TaskConstraint& c, const core::Vector6d& dx);

}  // namespace mobimo::plan
