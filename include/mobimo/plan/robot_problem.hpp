#pragma once
// A scene as a planning problem for the tree planners: joint space with the scene's base bounds,
// validity = joint limits + collision world + task bounds, projection = first-order retraction,
// tree roots from configurations or from end-effector poses by IK (seed Section 5.2.2).
#include <mobimo/collision/sphere_checker.hpp>
#include <mobimo/core/chain.hpp>
#include <mobimo/plan/planning_problem.hpp>
#include <mobimo/plan/retraction.hpp>
#include <mobimo/scene/scene.hpp>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace mobimo::plan {

/// Which collision check the planners' state and edge checks use (the validator always uses FCL).
enum class CollisionCheckerKind {
  Fcl,     ///< FCL on the URDF shapes, edges sampled at edge_resolution (the faithful default)
  Spheres  ///< the conservative sphere model (collision::SphereChecker), edges certified
           ///< continuously; colliding states re-checked with FCL when exact_states is set
};
/// "fcl" or "spheres"; parseCollisionChecker throws std::invalid_argument on another name.
const char* collisionCheckerName(CollisionCheckerKind kind);
CollisionCheckerKind parseCollisionChecker(const std::string& name);

/// The obstacles and attached objects of a scene for the sphere checker. Throws ProblemError
/// when the scene has an OctoMap or a mesh obstacle (the sphere checker takes primitives only).
collision::SphereEnvironment sphereEnvironment(const scene::Scene& scene);

/// Joint limits intersected with the scene's world bounds for world-aligned prismatic joints
/// (a mobile base's x / y); unlimited joints get [-pi, pi]; with `improved`, 2 pi ranges wrap.
ConfigurationSpace sceneConfigurationSpace(const core::Model& model, const scene::Scene& scene,
                                           bool improved = true);

struct RobotProblemOptions {
  bool improved = true;         ///< improved or faithful retraction and angle wrap
  RetractionParams retraction;  ///< `improved` is overwritten by the field above
  /// [m or rad] allowed excess over a bound in the planner checks; 0 keeps slack for edges
  /// under the validator tolerance (1e-3).
  double constraint_tolerance = 0.0;
  double edge_resolution = 0.025;  ///< planner edge checks [rad or m of joint distance]
  int ik_attempts = 50;            ///< IK seeds tried per end-effector root
  double goal_seed_sigma = 0.3;    ///< [rad or m] Gaussian seeds around the start (goal IK)
  std::uint64_t seed = 1;          ///< IK seeds
  CollisionCheckerKind checker = CollisionCheckerKind::Fcl;
  /// Spheres only: a state the spheres call colliding is re-checked with FCL (exact verdicts,
  /// at FCL's cost for those states). Edges stay certified by the spheres alone.
  bool exact_states = false;
};

/// Bad or infeasible planning input (no IK solution, a root in collision): message names it.
class ProblemError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Owns the model, the collision world and the constraint of one scene. One per thread; the
/// PlanningProblem it makes refers to it (keep it alive while planning).
class RobotPlanningContext {
 public:
  explicit RobotPlanningContext(const scene::Scene& scene, RobotProblemOptions options = {});

  const scene::Scene& scene() const { return scene_; }
  const core::Model& model() const { return model_; }
  collision::CollisionWorld& world() { return world_; }
  const std::optional<TaskConstraint>& constraint() const { return constraint_; }
  int eeFrame() const { return ee_frame_; }
  const Eigen::VectorXd& start() const { return start_; }  ///< dim nq
  const Eigen::VectorXd& goal() const { return goal_; }    ///< dim nq
  /// Joint limits intersected with the scene's world bounds for world-aligned prismatic joints.
  const ConfigurationSpace& space() const { return space_; }

  /// World pose of the end-effector link at q (dim nq).
  core::Transform eePose(const Eigen::VectorXd& q);
  /// Limits, collision, task bounds (+ tolerance).
  bool isValid(const Eigen::VectorXd& q);
  /// The sphere checker, when options.checker is Spheres (else null).
  const collision::SphereChecker* sphereChecker() const {
    return sphere_checker_ ? &*sphere_checker_ : nullptr;
  }
  CollisionCheckerKind checker() const { return options_.checker; }
  /// Why isValid(q) is false, every cause found, "; "-separated: each joint outside its range
  /// and by how much (joint limit or scene bound), each task coordinate outside its bound and by
  /// how much, each colliding pair by name. Empty when q is valid.
  std::string invalidityReason(const Eigen::VectorXd& q);
  /// The interior points s / steps (s = 1 .. steps - 1) of the straight edge a -> b
  /// (space().interpolate): all isValid? Same verdict as isValid on each, cheaper: midpoints
  /// recursively, each with the collision pairs restricted to those that can touch anywhere on
  /// its part of the edge (CollisionWorld::pushMotionRestriction); a part whose restriction
  /// leaves no pair needs no more checks. With a task constraint every state is checked (its
  /// bounds), in the planner's bisection order, under one restriction for the edge.
  /// Adds the states evaluated to `checks`.
  bool edgeValid(const Eigen::VectorXd& a, const Eigen::VectorXd& b, int steps,
                 std::int64_t& checks);
  /// Constraint violation at q [m or rad]; 0 without a constraint.
  double violation(const Eigen::VectorXd& q);
  /// The problem for the tree planners (its functions call this context).
  PlanningProblem problem();

 private:
  Eigen::VectorXd solveRoot(const scene::Endpoint& e, const char* what, bool around_start);
  /// Limits, FK, task bounds and the world moved to q: false when q fails before the collision
  /// check.
  bool validBeforeCollision(const Eigen::VectorXd& q);
  /// Limits and task bounds only (no collision world update): the sphere path.
  bool validBeforeSpheres(const Eigen::VectorXd& q);
  /// The sphere verdict at q (FCL re-check of "colliding" under exact_states).
  bool spheresFree(const Eigen::VectorXd& q);
  /// edgeValid with the sphere checker: the task bounds at the planner's states, the collisions
  /// certified over the whole edge.
  bool sphereEdgeValid(const Eigen::VectorXd& a, const Eigen::VectorXd& b, int steps,
                       std::int64_t& checks);
  /// edgeValid's state s / steps from `a` (into edge_state_)
  const Eigen::VectorXd& stateAt(const Eigen::VectorXd& a, int steps, int s);
  /// edgeValid on the open index interval (lo, hi) of the edge from `a`, unconstrained
  bool intervalValid(const Eigen::VectorXd& a, int steps, int lo, int hi, std::int64_t& checks);

  scene::Scene scene_;
  RobotProblemOptions options_;
  core::Model model_;
  core::Data data_;
  collision::CollisionWorld world_;
  int ee_frame_ = 0;
  std::optional<TaskConstraint> constraint_;
  std::optional<FirstOrderRetraction> retraction_;
  ConfigurationSpace space_;
  Eigen::VectorXd start_, goal_;
  /// edgeValid scratch (dim nq): signed and absolute difference, box half-widths, state
  Eigen::VectorXd edge_difference_, edge_delta_, edge_motion_, edge_state_;
  std::vector<std::pair<int, int>> edge_queue_;  ///< edgeValid's work list, constrained edges
  std::optional<collision::SphereChecker> sphere_checker_;
  std::optional<collision::SphereCheckData> sphere_data_;
  /// FCL on the sphere model's exact pairs (links the spheres cannot resolve); empty if none
  std::optional<collision::CollisionWorld> exact_world_;
  /// exact_world_ free at q (forward kinematics included)
  bool exactPairsFree(const Eigen::VectorXd& q);
};

}  // namespace mobimo::plan
