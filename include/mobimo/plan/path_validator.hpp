#pragma once
// Independent path validator: re-checks joint limits, collisions and every task bound along a
// joint-space path at a fine resolution. Uses its own interpolation and a core::Chain for the
// end-effector pose (not the planner's code path).
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/plan/task_constraint.hpp>

#include <optional>
#include <string>
#include <vector>

namespace mobimo::plan {

struct PathValidationOptions {
  double resolution = 0.025;           ///< [rad or m] of joint distance between checked states
  double constraint_tolerance = 1e-3;  ///< [m or rad] allowed excess over a bound
};

struct PathValidation {
  bool valid = false;
  std::string reason;              ///< first failure ("collision", "bound roll", ...); "" if valid
  int first_invalid_segment = -1;  ///< edge index of the first failure
  long states_checked = 0;
  double max_constraint_violation = 0;  ///< [m or rad] largest excess over a bound
  core::Vector6d min_displacement = core::Vector6d::Zero();  ///< per task coordinate over the path
  core::Vector6d max_displacement = core::Vector6d::Zero();
};

/// Check `path` (waypoints dim model.nq; joints with a 2 pi range interpolate the short way).
/// `world` is copied (the caller's stays untouched).
PathValidation validatePath(const core::Model& model, const collision::CollisionWorld& world,
                            const std::string& ee_link,
                            const std::optional<TaskConstraint>& constraint,
                            const std::vector<Eigen::VectorXd>& path,
                            const PathValidationOptions& options = {});

}  // namespace mobimo::plan
