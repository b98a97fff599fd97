#pragma once
// Independent path validator: re-checks joint limits, the scene's base bounds, collisions and
// every task bound along a joint-space path at a fine resolution (default 0.005, 5x finer than the
// planners' 0.025 edge checks, so it sees a collision between two of their samples). Uses its
// own interpolation, the world poses of the base bodies and a core::Chain for the end-effector
// pose (not the planner's code path).
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/plan/task_constraint.hpp>
#include <mobimo/scene/scene.hpp>

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace mobimo::plan {

/// World box [m] the robot's base must stay in (a scene's sampling bounds, scene::Scene::bounds_*).
struct BaseBounds {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
};

struct PathValidationOptions {
  double resolution = 0.005;           ///< [rad or m] of joint distance between checked states
  double constraint_tolerance = 1e-3;  ///< [m or rad] allowed excess over a bound
  /// The world origin of every body moved by prismatic joints only (a mobile base's x / y
  /// carriage) must lie in this box, each coordinate along which one of those joints moves
  /// (within 1e-9 m). Unset: not checked.
  std::optional<BaseBounds> base_bounds;
};

/// The base bounds of a scene (its `bounds: {min, max}`).
BaseBounds sceneBaseBounds(const scene::Scene& scene);

struct PathValidation {
  bool valid = false;
  /// first failure ("collision", "bound roll", "base bounds base_x", "joint limit ..."); "" if
  /// valid
  std::string reason;
  std::string colliding_pair;      ///< reason "collision": the first pair, "a - b"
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
