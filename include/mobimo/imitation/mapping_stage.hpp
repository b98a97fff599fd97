#pragma once
// Stage 2 of the imitation pipeline: posture mapping (seed section 2.3, Eqs. 2.3-2.6) from the
// human posture to robot end-effector targets in the trunk frame, calibrated on the reference
// posture, and the reachable shell of each limb: the mapped target clamped radially between the
// shortest and the longest reach of the limb over its joint ranges (an improvement), with the
// distance of the mapped target outside the shell (a floor of the seed's error no IK removes).
#include <mobimo/imitation/mapping.hpp>
#include <mobimo/imitation/posture.hpp>
#include <mobimo/imitation/robot_limbs.hpp>

#include <array>

namespace mobimo::imitation {

struct MappingParams {
  /// [rad] a human reference limb further than this from the configured robot T-pose limb turns
  /// the robot reference limb onto it (calibration on non-T-pose references, e.g. BVH rest
  /// poses: the seed's common reference posture).
  double reference_tolerance = 0.35;
  /// Improvement (false = faithful): clamp every mapped target radially into its limb's
  /// reachable shell (distance from the shoulder / hip between the shortest and the longest
  /// reach over the joint ranges; legs stop `leg_reach_margin` short of the longest reach, which
  /// keeps the knee off its stretched singularity) before post-processing and IK.
  /// The errors are still reported against the mapped targets (FrameResult::error) and also
  /// against the clamped ones (FrameResult::reachable_error) in both variants.
  bool clamp_to_workspace = true;
  double leg_reach_margin = 0.005;  ///< [m]
};

/// The targets of one frame, by Limb, in the chain root frame [m].
struct MappedTargets {
  std::array<Eigen::Vector3d, kLimbCount> mapped;     ///< Eq. 2.6
  std::array<Eigen::Vector3d, kLimbCount> reachable;  ///< mapped, clamped into the shell
  std::array<double, kLimbCount> unreachable{};       ///< |mapped - shell| (0 inside) [m]
  /// Half the amount [m] by which the mapped left sole is less than a sole width (mean width of
  /// the SRDF sole rectangles) left of the right one (trunk y); see FrameResult::foot_crossing.
  double foot_crossing = 0.0;
};

class MappingStage {
 public:
  /// Samples the reachable shells of the limbs (moves limbs.q()).
  MappingStage(RobotLimbs& limbs, const MappingParams& params = {});

  /// Calibration on the human reference (seed section 2.3.1): the robot reference is the config's
  /// T-pose with every limb whose human reference direction differs by more than
  /// reference_tolerance turned onto it by IK (legs kept for upper-body sources, whose legs get
  /// the ratio 0). Leaves the robot reference configuration in limbs.q() (forward() done).
  void calibrate(RobotLimbs& limbs, const PostureExtractor& human, bool upper_body);
  const MappingCalibration& calibration() const { return calibration_; }

  /// Maps `human` (after limbs.forward() of the configuration the bases are taken from).
  void map(const RobotLimbs& limbs, const HumanPosture& human, MappedTargets& out) const;
  /// The targets IK works towards: reachable with clamp_to_workspace, else mapped.
  const std::array<Eigen::Vector3d, kLimbCount>& ikTargets(const MappedTargets& t) const {
    return params_.clamp_to_workspace ? t.reachable : t.mapped;
  }

  /// Shortest and longest distance from the limb's base (shoulder / hip) to its tip over the
  /// joint ranges [m], by Limb.
  const std::array<double, kLimbCount>& minimumReach() const { return reach_min_; }
  const std::array<double, kLimbCount>& maximumReach() const { return reach_max_; }
  const MappingParams& params() const { return params_; }

 private:
  MappingParams params_;
  MappingCalibration calibration_;
  std::array<double, kLimbCount> reach_min_{}, reach_max_{};
};

}  // namespace mobimo::imitation
