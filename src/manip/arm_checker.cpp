#include <mobimo/core/kinematics.hpp>
#include <mobimo/manip/arm_checker.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace mobimo::manip {
namespace {

// Pops the restriction it was given when the scope ends (early returns included).
struct RestrictionScope {
  collision::CollisionWorld& world;
  ~RestrictionScope() { world.popMotionRestriction(); }
};

}  // namespace

ArmChecker::ArmChecker(const core::Model& model, const core::Chain& chain,
                       collision::CollisionWorld world)
    : model_(&model), chain_(&chain), world_(std::move(world)), data_(model) {
  q_full_ = Eigen::VectorXd::Zero(model.nq);
  q_full_ = model.clampToLimits(q_full_);
  root_frame_ = model.frameIndex(chain.rootName());
  setBaseConfiguration(q_full_);
  const int n = chain.dof();
  seg_a_.resize(n);
  seg_diff_.resize(n);
  seg_state_.resize(n);
  seg_motion_full_ = Eigen::VectorXd::Zero(model.nq);
}

void ArmChecker::setBaseConfiguration(const Eigen::VectorXd& q_full) {
  if (q_full.size() != model_->nq)
    throw std::invalid_argument("ArmChecker: configuration has " + std::to_string(q_full.size()) +
                                " values, the model " + std::to_string(model_->nq));
  q_full_ = q_full;
  core::forwardKinematics(*model_, data_, q_full_);
  root_in_world_ = core::framePose(*model_, data_, root_frame_);
}

Eigen::VectorXd ArmChecker::fullConfiguration(
    const Eigen::Ref<const Eigen::VectorXd>& q_arm) const {
  Eigen::VectorXd q = q_full_;
  chain_->scatter(q_arm, q);
  return q;
}

bool ArmChecker::withinLimits(const Eigen::Ref<const Eigen::VectorXd>& q_arm) const {
  for (int i = 0; i < q_arm.size(); ++i)
    if (!(q_arm[i] >= chain_->lowerLimits()[i] && q_arm[i] <= chain_->upperLimits()[i]))
      return false;
  return true;
}

bool ArmChecker::collisionFreeAt(const Eigen::Ref<const Eigen::VectorXd>& q_arm) {
  chain_->scatter(q_arm, q_full_);
  core::forwardKinematics(*model_, data_, q_full_);
  world_.update(data_);
  ++collision_checks_;
  return !world_.inCollision();
}

bool ArmChecker::isValid(const Eigen::Ref<const Eigen::VectorXd>& q_arm) {
  return withinLimits(q_arm) && collisionFreeAt(q_arm);
}

void ArmChecker::stateAt(int s) {
  seg_state_ = seg_a_ + (static_cast<double>(s) / seg_steps_) * seg_diff_;
}

bool ArmChecker::segmentValid(const Eigen::Ref<const Eigen::VectorXd>& q_a,
                              const Eigen::Ref<const Eigen::VectorXd>& q_b, double resolution) {
  if (!(resolution > 0)) throw std::invalid_argument("ArmChecker: resolution must be > 0");
  if (!isValid(q_b)) return false;
  seg_a_ = q_a;
  seg_diff_ = q_b - q_a;
  seg_steps_ =
      std::max(1, static_cast<int>(std::ceil(seg_diff_.cwiseAbs().maxCoeff() / resolution)));
  // the joint box between two states inside the limits is inside the limits: only collisions
  return intervalValid(0, seg_steps_);
}

bool ArmChecker::intervalValid(int lo, int hi) {
  // states lo and hi are known valid; check the interior lo+1 .. hi-1
  if (hi - lo < 2) return true;
  const int mid = lo + (hi - lo) / 2;
  stateAt(mid);
  if (hi - lo == 2) return collisionFreeAt(seg_state_);
  chain_->scatter(seg_state_, q_full_);
  core::forwardKinematics(*model_, data_, q_full_);
  world_.update(data_);
  // every interior state lies within `reach` steps of mid, per joint
  const int reach = std::max(mid - lo - 1, hi - 1 - mid);
  seg_motion_full_.setZero();
  const auto& vars = chain_->variables();
  for (std::size_t i = 0; i < vars.size(); ++i)
    seg_motion_full_[vars[i]] =
        std::abs(seg_diff_[static_cast<Eigen::Index>(i)]) * static_cast<double>(reach) / seg_steps_;
  const std::size_t pairs_left = world_.pushMotionRestriction(seg_motion_full_);
  const RestrictionScope scope{world_};
  ++collision_checks_;
  if (world_.inCollision()) return false;
  if (pairs_left == 0) return true;  // no pair can touch anywhere in (lo, hi)
  return intervalValid(lo, mid) && intervalValid(mid, hi);
}

}  // namespace mobimo::manip
