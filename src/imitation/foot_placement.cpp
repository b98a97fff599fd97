#include <mobimo/imitation/foot_placement.hpp>

#include <mobimo/imitation/target_postprocessing.hpp>

#include <algorithm>
#include <cmath>

namespace mobimo::imitation {

FootPlacement::FootPlacement(const StabilizationParams& params, const StabilizerCoupling& coupling)
    : params_(params), coupling_(coupling) {}

int FootPlacement::solveFoot(RobotLimbs& limbs, int side, const Eigen::Vector3d& centre,
                             const Eigen::Vector3d& normal) const {
  const size_t limb =
      side == 0 ? static_cast<size_t>(Limb::LeftLeg) : static_cast<size_t>(Limb::RightLeg);
  const core::Transform pose = limbs.tipPose(limb);
  const Eigen::Matrix3d rotation =
      Eigen::Quaterniond::FromTwoVectors(pose.rotation.col(2), normal).toRotationMatrix() *
      pose.rotation;
  const Eigen::Vector3d origin = centre - rotation * limbs.soleCentreLocal(side);
  auto qc = limbs.gatherLimb(limb);
  const core::IkTask task = core::IkTask::positionAxis(origin, normal);
  const core::IkResult r =
      params_.exact_foot_ik ? core::solveExact(limbs.chain(limb), limbs.chainData(limb),
                                               limbs.workspace(limb), task, qc, params_.exact_foot)
                            : core::solveDls(limbs.chain(limb), limbs.chainData(limb),
                                             limbs.workspace(limb), task, qc, params_.foot_ik);
  limbs.scatterLimb(limb, qc);
  limbs.forward();
  return r.iterations;
}

int FootPlacement::place(RobotLimbs& limbs, StabilizationState& state, const StabilizerInput& input,
                         double target, bool planted, FrameResult& result) const {
  const double dt = input.dt;
  const std::array<Eigen::Vector3d, kLimbCount>& targets = *input.targets;
  const std::array<Eigen::Vector3d, kLimbCount>& previous_tips = *input.previous_tips;
  int iterations = 0;
  const int passes = std::max(1, params_.stabilization_passes);
  // planted feet: the ground normal turns from the last frame's towards `wanted` at most at
  // trunk_tilt_speed (0: the trunk's vertical throughout)
  const Eigen::Vector3d last_normal = state.ground_normal;
  const auto turned = [&](const Eigen::Vector3d& wanted) -> Eigen::Vector3d {
    if (params_.trunk_tilt_speed <= 0.0) return Eigen::Vector3d::UnitZ();
    const double angle = std::acos(std::clamp(last_normal.dot(wanted), -1.0, 1.0));
    const double step = params_.trunk_tilt_speed * dt;
    if (angle <= step) return wanted;
    const Eigen::Vector3d axis = last_normal.cross(wanted).normalized();
    return (Eigen::AngleAxisd(step, axis) * last_normal).normalized();
  };
  Eigen::Vector3d free_swing_target = Eigen::Vector3d::Zero();  // swing_foot_in_trunk_frame
  for (int pass = 0; pass < passes; ++pass) {
    limbs.forward();
    const Eigen::Vector3d com = limbs.centerOfMass();
    const Eigen::Vector3d left = limbs.soleCentre(0), right = limbs.soleCentre(1);
    if (state.robot_support == SupportMode::Double) {
      Eigen::Vector3d planted_left = left, planted_right = right;
      if (planted) {
        // planted feet: their relative position in the ground plane stays that of the last frame
        // (soles on a floor cannot slide against each other); the CoM shift below translates both
        const Eigen::Vector3d mid = 0.5 * (left + right);
        planted_left = mid - 0.5 * state.sole_difference;
        planted_right = mid + 0.5 * state.sole_difference;
      }
      FootRetarget retarget = planted
                                  ? translateDoubleSupport(com, planted_left, planted_right, target,
                                                           turned(Eigen::Vector3d::UnitZ()))
                                  : retargetDoubleSupport(com, left, right, target);
      state.ground_normal = retarget.normal;
      if (params_.keep_leg_height) {
        // common shift along the normal (keeps the offset and the normal): the feet's mean
        // height moves from the last frame's towards the post-processed targets' (the human's
        // support foot) at most at leg_height_speed, so the retargeting's lifts do not add up
        // to a crouch and a support change does not jerk the trunk
        const Eigen::Vector3d& n = retarget.normal;
        constexpr size_t kLL = static_cast<size_t>(Limb::LeftLeg);
        constexpr size_t kRL = static_cast<size_t>(Limb::RightLeg);
        const double before = 0.5 * (previous_tips[kLL] + previous_tips[kRL]).dot(n);
        // right after a touch-down the height is held: the foot that just landed may still
        // rebound, and shortening the legs then lifts it out of reach (the replay falls)
        const double wanted = state.double_support_time < params_.leg_height_settle_time
                                  ? before
                                  : 0.5 * (targets[kLL] + targets[kRL]).dot(n);
        const double step = params_.leg_height_speed * dt;
        double shift = before + std::clamp(wanted - before, -step, step) -
                       0.5 * (retarget.left + retarget.right).dot(n);
        // no foot beyond its leg's reach (the tilted 5-D foot task needs some slack)
        for (const size_t l : {kLL, kRL}) {
          const Eigen::Vector3d d =
              (l == kLL ? retarget.left : retarget.right) - limbs.basePoint(l);
          const double reach = coupling_.maximum_reach[l] - coupling_.leg_reach_margin - 0.01;
          // |d + s n|^2 <= reach^2  <=>  s^2 + 2 (d.n) s + |d|^2 - reach^2 <= 0
          const double b = d.dot(n), c = d.squaredNorm() - reach * reach;
          const double disc = b * b - c;
          if (disc < 0.0 || c > 0.0) {
            shift = std::max(shift, 0.0);  // already at the limit: only shorten
            continue;
          }
          shift = std::clamp(shift, -b - std::sqrt(disc), -b + std::sqrt(disc));
        }
        retarget.left += shift * n;
        retarget.right += shift * n;
      }
      iterations += solveFoot(limbs, 0, retarget.left, retarget.normal);
      iterations += solveFoot(limbs, 1, retarget.right, retarget.normal);
      // a foot that cannot reach its target along the normal (leg stretched): the other foot
      // follows along the normal, which keeps the soles coplanar and the CoM projection
      const double miss_left = (limbs.soleCentre(0) - retarget.left).dot(retarget.normal);
      const double miss_right = (limbs.soleCentre(1) - retarget.right).dot(retarget.normal);
      const double miss = miss_right - miss_left;
      if (params_.follow_missing_foot) {
        // the foot that missed by more (up at a stretched leg, down at a knee or ankle limit of
        // a crouch) sets the height, the other follows it along the normal
        if (std::abs(miss) > 0.5 * params_.touchdown_height) {
          if (std::abs(miss_right) > std::abs(miss_left))
            iterations +=
                solveFoot(limbs, 0, retarget.left + miss_right * retarget.normal, retarget.normal);
          else
            iterations +=
                solveFoot(limbs, 1, retarget.right + miss_left * retarget.normal, retarget.normal);
        }
      } else if (miss > 0.5 * params_.touchdown_height)
        iterations +=
            solveFoot(limbs, 0, limbs.soleCentre(0) + miss * retarget.normal, retarget.normal);
      else if (miss < -0.5 * params_.touchdown_height)
        iterations +=
            solveFoot(limbs, 1, limbs.soleCentre(1) - miss * retarget.normal, retarget.normal);
    } else {
      const int s = state.robot_support == SupportMode::Left ? 0 : 1;
      const int w = 1 - s;
      Eigen::Vector3d support = s == 0 ? left : right;
      Eigen::Vector3d swing = s == 0 ? right : left;
      Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
      bool shift_swing = false;
      // the capture-point stepping only: the experimental upright_trunk of the frame-by-frame
      // controller keeps its placement (with a free swing its one-leg replay falls at frame 181)
      const bool free_swing =
          planted && params_.swing_foot_in_trunk_frame && params_.dynamic_stepping;
      if (free_swing) {
        if (pass == 0) {
          // the swing foot towards its post-processed target in the trunk frame (the sole
          // centre of the limb IK's result plus what its few DLS iterations left), from the last
          // output at the foot speed limit; the stance foot stays where it stood
          const size_t swing_limb = static_cast<size_t>(w == 0 ? Limb::LeftLeg : Limb::RightLeg);
          const Eigen::Vector3d wanted =
              swing + (targets[swing_limb] - limbs.tipPose(swing_limb).translation);
          swing = limitStep(state.last_sole_centre[static_cast<size_t>(w)], wanted,
                            params_.swing_foot_speed * dt);
          support = state.last_sole_centre[static_cast<size_t>(s)];
          free_swing_target = swing;
        }
        swing = free_swing_target;
        const Eigen::Vector3d l = s == 0 ? support : swing, r = s == 0 ? swing : support;
        normal = turned(supportNormal(com, l, r, target));
        // the CoM over the target point by moving the stance foot alone: the trunk (and the
        // swing leg with it) shifts over the stance sole
        support += shiftUnder(com, l + target * (r - l), normal);
        shift_swing = pass == 0;
      } else if (planted) {
        if (pass == 0) {
          // the support foot stays where it stood (the mapping moved it); the swing foot moves
          // relative to it, at most at the foot speed limit towards the mapped relative position
          const Eigen::Vector3d wanted = swing - support;
          const Eigen::Vector3d before = state.last_sole_centre[static_cast<size_t>(w)] -
                                         state.last_sole_centre[static_cast<size_t>(s)];
          support = state.last_sole_centre[static_cast<size_t>(s)];
          swing = support + limitStep(before, wanted, coupling_.foot_speed_limit * dt);
        }
        // the trunk stays upright: both feet move in the ground plane until the CoM is above the
        // target point (the pelvis shifts over the support foot instead of the robot leaning)
        const Eigen::Vector3d l = s == 0 ? support : swing, r = s == 0 ? swing : support;
        normal = turned(supportNormal(com, l, r, target));
        const Eigen::Vector3d shift = shiftUnder(com, l + target * (r - l), normal);
        support += shift;
        swing += shift;
        shift_swing = pass == 0 || shift.norm() > 1e-5;
      } else {
        normal = supportNormal(com, left, right, target);  // Eq. 2.12
      }
      state.ground_normal = normal;
      if (coupling_.postprocess) {
        // swing foot: above the ground; lowered flat onto it when the human has touched down
        const double height = (swing - support).dot(normal);
        const bool touchdown = input.human_support != state.robot_support;
        // lowest height this frame: the foot descends from where it was in the previous frame at
        // the foot speed limit, near the ground (gentle touch-down) at the touch-down speed
        const double descent =
            params_.gentle_touchdown && state.swing_height <= params_.touchdown_slow_height
                ? params_.touchdown_speed * dt
                : coupling_.foot_speed_limit * dt;
        const double lowest = std::max(0.0, state.swing_height - descent);
        if (touchdown) {
          // lower the swing foot flat onto the ground, from where it was in the previous frame
          // (the mapping keeps pulling it towards the human's foot)
          if (pass == 0) state.touchdown_height = lowest;
          const double lowered = std::min(height, state.touchdown_height);
          iterations += solveFoot(limbs, w, swing - (height - lowered) * normal, normal);
          // where the swing leg cannot reach the ground, the support leg bends by the rest
          // (moving the support sole along the normal keeps the CoM over its centre)
          const Eigen::Vector3d reached = limbs.soleCentre(w);
          const double rest = (reached - support).dot(normal) - lowered;
          if (rest > 0.5 * params_.touchdown_height) {
            iterations += solveFoot(limbs, s, support + rest * normal, normal);
            continue;
          }
        } else {
          const double floor =
              std::max(params_.swing_clearance, params_.gentle_touchdown ? lowest : 0.0);
          if (height < floor)
            iterations += solveFoot(limbs, w, swing + (floor - height) * normal, normal);
          else if (shift_swing)
            iterations += solveFoot(limbs, w, swing, normal);
        }
      }
      iterations += solveFoot(limbs, s, support, normal);
    }
  }
  limbs.forward();
  const Eigen::Vector3d com = limbs.centerOfMass();
  const Eigen::Vector3d left = limbs.soleCentre(0), right = limbs.soleCentre(1);
  result.achieved_offset = comOffset(com, left, right);
  if (state.robot_support == SupportMode::Double) {
    state.swing_down = true;
    state.swing_height = 0.0;  // a new single support lifts the foot from the ground
    state.double_support_time += dt;
  } else {
    state.double_support_time = 0.0;
    const int s = state.robot_support == SupportMode::Left ? 0 : 1;
    const size_t swing_limb =
        s == 0 ? static_cast<size_t>(Limb::RightLeg) : static_cast<size_t>(Limb::LeftLeg);
    const Eigen::Vector3d& support = s == 0 ? left : right;
    const Eigen::Vector3d& swing = s == 0 ? right : left;
    const double height = (swing - support).dot(state.ground_normal);
    state.swing_height = height;
    const double tilt = std::acos(
        std::clamp(limbs.tipPose(swing_limb).rotation.col(2).dot(state.ground_normal), -1.0, 1.0));
    state.swing_down = std::abs(height) <= params_.touchdown_height &&
                       tilt <= 0.5 * coupling_.contact_tilt_tolerance;
  }
  state.robot_offset = target;
  result.robot_offset = target;
  result.robot_support = state.robot_support;
  return iterations;
}

}  // namespace mobimo::imitation
