#pragma once
// Stage 3 of the imitation pipeline: post-processing of the mapped targets (seed section 2.5):
// end-effector separation (hands, feet), the speed limit of end-effectors that do not support
// the robot while its CoM follows a controlled path, and in double support the feet's height
// difference along the ground normal rate-limited. Also the blend back after a stall
// (ImitationPipeline::resumeFrom): every target approaches from the previous tip at its limit.
// Plain functions on the targets (chain root frame [m], by Limb); no robot kinematics.
#include <mobimo/imitation/posture.hpp>
#include <mobimo/imitation/stabilization.hpp>

#include <array>

namespace mobimo::imitation {

using LimbPoints = std::array<Eigen::Vector3d, kLimbCount>;  ///< by Limb, chain root frame [m]

/// Speeds and distances at robot scale.
struct TargetParams {
  bool postprocess = true;        ///< false: the targets go to IK as mapped (for comparison)
  double hand_speed_limit = 1.0;  ///< [m/s] non-support hands while the CoM is shifting
  /// Improvement (false = faithful): the hand speed limit applies in robot single support only.
  /// In double support the retargeting re-centres the CoM on every frame for the arms' actual
  /// pose, so a fast hand cannot push it off its path there (the check verifies each frame);
  /// false: also while the robot shifts its CoM for a human single support or lags the human's
  /// offset (most frames of a walk).
  bool hand_limit_in_single_support_only = true;
  double foot_speed_limit = 0.5;  ///< [m/s] swing foot
  double hand_separation = 0.05;  ///< [m] hand targets pushed apart below this distance
  double foot_separation = 0.08;  ///< [m] sole centres pushed apart below this distance
  /// Improvement (false = faithful): the foot separation is lateral (trunk y, the left sole at
  /// least foot_separation to the left of the right one) instead of along the feet's difference.
  /// Mapped feet can cross (the CMU rest pose splays the legs by 20 deg, so standing feet map
  /// 5.6 cm inwards): pushing along the difference keeps them crossed (410 of the CMU walk's 994
  /// frames had the left sole right of the right one, 632 overlapping soles), a pose the
  /// robot's feet cannot take.
  bool separate_feet_laterally = true;
  double catch_up_tolerance = 0.002;  ///< [m] resumeFrom() ends when every target is this close
};

/// The robot's and the human's state the post-processing depends on.
struct TargetContext {
  SupportMode human_support = SupportMode::Double;
  double human_offset = 0.5;
  SupportMode robot_support = SupportMode::Double;           ///< of the last frame
  double robot_offset = 0.5;                                 ///< of the last frame
  Eigen::Vector3d ground_normal = Eigen::Vector3d::UnitZ();  ///< of the last frame
  OffsetControlParams offset;  ///< the stabilization's velocity limit (is the CoM lagging?)
  /// StabilizationParams::keep_leg_height: while the robot waits in double support for a human
  /// single support, the human's lifted foot is lowered onto the ground (else both feet share
  /// the correction)
  bool lower_lifted_foot = true;
};

/// Section 2.5 on `targets`; `previous_tips` are the tips of the last emitted frame, dt [s] > 0.
void postprocessTargets(LimbPoints& targets, const LimbPoints& previous_tips,
                        const TargetContext& context, double dt, const TargetParams& params);

/// After a stall: every target moves from its previous tip at most at its speed limit. Returns
/// true when every deciding end-effector was within the step (+ catch_up_tolerance); with
/// `feet_decide` false (planted feet, offset by the pelvis shift) only the hands decide.
bool limitCatchUpSteps(LimbPoints& targets, const LimbPoints& previous_tips, double dt,
                       const TargetParams& params, bool feet_decide);

/// `to`, but at most `max_step` [m] from `from`.
Eigen::Vector3d limitStep(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double max_step);

}  // namespace mobimo::imitation
