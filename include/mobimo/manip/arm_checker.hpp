#pragma once
// ArmChecker: validity of arm configurations for the manipulation planners, one thread's
// workspace. A chain (e.g. omniRob lwr_link_0 -> tcp) of a whole-robot Model, the robot's
// CollisionWorld (self + environment + attached objects) and the configuration of every joint
// that is not an arm joint (the base pose of a mobile manipulator).
//
//   core::Chain chain(model, "lwr_link_0", "tcp");
//   manip::ArmChecker checker(model, chain, collision::CollisionWorld::fromUrdfFile(model, urdf));
//   checker.setBaseConfiguration(q_full);          // base x, y, theta (arm values ignored)
//   bool ok = checker.isValid(q_arm);              // limits + collision, dim chain.dof()
//   bool free = checker.segmentValid(q_a, q_b);    // straight joint-space motion, dense
//
// Both the PTRM edge check and the OMPL peer's validity checker call this class, so the two
// planners are compared on exactly the same checks.
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/core/chain.hpp>
#include <mobimo/core/data.hpp>

#include <cstdint>
#include <utility>
#include <vector>

namespace mobimo::manip {

class ArmChecker {
 public:
  /// `model` and `chain` must outlive the checker; `world` is owned (copies of a world share
  /// their geometry). The other joints start at the model's neutral configuration clamped to 0
  /// where 0 is inside the limits.
  ArmChecker(const core::Model& model, const core::Chain& chain, collision::CollisionWorld world);

  const core::Model& model() const { return *model_; }
  const core::Chain& chain() const { return *chain_; }
  collision::CollisionWorld& world() { return world_; }
  const collision::CollisionWorld& world() const { return world_; }

  /// Whole-robot configuration (dim model.nq) whose non-arm joints (the base) are kept; its arm
  /// values are overwritten by every check. Throws std::invalid_argument on a wrong dimension.
  void setBaseConfiguration(const Eigen::VectorXd& q_full);
  /// Whole-robot configuration with the arm at q_arm (dim chain.dof()).
  Eigen::VectorXd fullConfiguration(const Eigen::Ref<const Eigen::VectorXd>& q_arm) const;
  /// World pose of the chain root (depends on the base joints only).
  const core::Transform& rootInWorld() const { return root_in_world_; }

  /// Joint limits of the chain (inclusive).
  bool withinLimits(const Eigen::Ref<const Eigen::VectorXd>& q_arm) const;
  /// Limits, then collision (self, environment, attached objects) at q_arm (dim chain.dof()).
  bool isValid(const Eigen::Ref<const Eigen::VectorXd>& q_arm);
  /// Every state q_a + s/n (q_b - q_a), s = 1..n, valid, with n the smallest count that makes
  /// the joint steps <= resolution [rad] (max norm). q_a is assumed valid (not re-checked).
  /// The verdict equals checking each state; cheaper: bisection with the collision pairs
  /// restricted to those that can touch on each part (CollisionWorld::pushMotionRestriction).
  bool segmentValid(const Eigen::Ref<const Eigen::VectorXd>& q_a,
                    const Eigen::Ref<const Eigen::VectorXd>& q_b, double resolution);

  /// Number of states checked for collision so far (statistics).
  std::int64_t collisionChecks() const { return collision_checks_; }

 private:
  bool collisionFreeAt(const Eigen::Ref<const Eigen::VectorXd>& q_arm);
  bool intervalValid(int lo, int hi);
  void stateAt(int s);

  const core::Model* model_;
  const core::Chain* chain_;
  collision::CollisionWorld world_;
  core::Data data_;
  Eigen::VectorXd q_full_;  ///< dim nq: base joints kept, arm joints scratch
  core::Transform root_in_world_;
  int root_frame_ = 0;
  // segmentValid scratch
  Eigen::VectorXd seg_a_, seg_diff_, seg_state_, seg_motion_full_;
  int seg_steps_ = 0;
  std::int64_t collision_checks_ = 0;
};

}  // namespace mobimo::manip
