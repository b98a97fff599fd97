#include <mobimo/imitation/target_postprocessing.hpp>

#include <algorithm>
#include <cmath>

namespace mobimo::imitation {
namespace {

// Pushes two targets apart symmetrically until they are `distance` apart.
void separate(Eigen::Vector3d& a, Eigen::Vector3d& b, double distance,
              const Eigen::Vector3d& fallback_axis) {
  Eigen::Vector3d d = a - b;
  const double length = d.norm();
  if (length >= distance) return;
  const Eigen::Vector3d axis = length > 1e-9 ? Eigen::Vector3d(d / length) : fallback_axis;
  const double push = 0.5 * (distance - length);
  a += push * axis;
  b -= push * axis;
}

}  // namespace

Eigen::Vector3d limitStep(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double max_step) {
  const Eigen::Vector3d step = to - from;
  const double length = step.norm();
  return length > max_step && length > 0.0 ? Eigen::Vector3d(from + step * (max_step / length))
                                           : to;
}

bool limitCatchUpSteps(LimbPoints& targets, const LimbPoints& previous_tips, double dt,
                       const TargetParams& params, bool feet_decide) {
  bool caught_up = true;
  for (size_t l = 0; l < kLimbCount; ++l) {
    const double limit =
        (isLeg(static_cast<Limb>(l)) ? params.foot_speed_limit : params.hand_speed_limit) * dt;
    const bool decides = feet_decide || !isLeg(static_cast<Limb>(l));
    caught_up = caught_up && (!decides || (targets[l] - previous_tips[l]).norm() <=
                                              limit + params.catch_up_tolerance);
    targets[l] = limitStep(previous_tips[l], targets[l], limit);
  }
  return caught_up;
}

void postprocessTargets(LimbPoints& targets, const LimbPoints& previous_tips,
                        const TargetContext& context, double dt, const TargetParams& params) {
  constexpr size_t kL = static_cast<size_t>(Limb::LeftArm),
                   kR = static_cast<size_t>(Limb::RightArm);
  constexpr size_t kLL = static_cast<size_t>(Limb::LeftLeg);
  constexpr size_t kRL = static_cast<size_t>(Limb::RightLeg);
  // end-effector separation (hands, feet)
  separate(targets[kL], targets[kR], params.hand_separation, Eigen::Vector3d::UnitY());
  if (params.separate_feet_laterally) {
    // the left sole stays at least foot_separation to the left of the right one (trunk y):
    // pushing apart along their difference would push crossed feet further across
    const double gap = targets[kLL].y() - targets[kRL].y();
    if (gap < params.foot_separation) {
      const double push = 0.5 * (params.foot_separation - gap);
      targets[kLL].y() += push;
      targets[kRL].y() -= push;
    }
  } else {
    separate(targets[kLL], targets[kRL], params.foot_separation, Eigen::Vector3d::UnitY());
  }
  // speed of non-support end-effectors while the CoM follows a controlled path: in single
  // support, while the CoM is being moved over a foot for one (human in single support), or
  // while the offset control is velocity-limited (the CoM lags its target); hands, and the
  // swing foot. Following the human's double-support offset within the limit is no shift.
  const double goal = targetOffset(context.human_support, context.human_offset);
  const bool shifting = context.robot_support != SupportMode::Double ||
                        (!params.hand_limit_in_single_support_only &&
                         (context.human_support != SupportMode::Double ||
                          std::abs(goal - context.robot_offset) >
                              offsetVelocityLimit(context.robot_offset, context.offset) * dt));
  if (shifting) {
    targets[kL] = limitStep(previous_tips[kL], targets[kL], params.hand_speed_limit * dt);
    targets[kR] = limitStep(previous_tips[kR], targets[kR], params.hand_speed_limit * dt);
  }
  if (context.robot_support == SupportMode::Left)
    targets[kRL] = limitStep(previous_tips[kRL], targets[kRL], params.foot_speed_limit * dt);
  if (context.robot_support == SupportMode::Right)
    targets[kLL] = limitStep(previous_tips[kLL], targets[kLL], params.foot_speed_limit * dt);
  if (context.robot_support == SupportMode::Double) {
    // both feet stay on the ground: their height difference along the ground normal changes at
    // most at the foot speed limit (no sudden tilt of the whole robot)
    const Eigen::Vector3d& n = context.ground_normal;
    const double before = (previous_tips[kRL] - previous_tips[kLL]).dot(n);
    const double wanted = (targets[kRL] - targets[kLL]).dot(n);
    // while the robot waits in double support for a human single support, the lifted human foot
    // stays on the ground
    const double max_change =
        context.human_support == SupportMode::Double ? params.foot_speed_limit * dt : 0.0;
    const double allowed = before + std::clamp(wanted - before, -max_change, max_change);
    const double correction = wanted - allowed;
    if (context.lower_lifted_foot && context.human_support == SupportMode::Left) {
      targets[kRL] -= correction * n;  // the human's swing foot comes down to the ground
    } else if (context.lower_lifted_foot && context.human_support == SupportMode::Right) {
      targets[kLL] += correction * n;
    } else {
      // split between both feet: their mean height then includes half the lifted foot's
      targets[kRL] -= 0.5 * correction * n;
      targets[kLL] += 0.5 * correction * n;
    }
  }
}

}  // namespace mobimo::imitation
