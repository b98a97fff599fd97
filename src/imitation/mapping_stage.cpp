#include <mobimo/imitation/mapping_stage.hpp>

#include <mobimo/core/kinematics.hpp>

#include <algorithm>
#include <cmath>
#include <random>

namespace mobimo::imitation {

// The reachable shell of each limb: the shortest and longest distance from its base to its tip
// over the joint ranges. Seeded uniform samples, then coordinate sweeps from the best sample of
// each bound over a grid that includes both limits of every joint (extremes sit at limits).
MappingStage::MappingStage(RobotLimbs& limbs, const MappingParams& params) : params_(params) {
  const core::Model& model = limbs.model();
  std::mt19937_64 generator(0x7265616368ULL);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  constexpr int kSamples = 1024, kGrid = 33, kSweeps = 3;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nq);
  const auto reach = [&](size_t l, const Eigen::VectorXd& q) {
    limbs.q() = q;
    limbs.forward();
    return (limbs.tipPose(l).translation - limbs.basePoint(l)).norm();
  };
  for (size_t l = 0; l < kLimbCount; ++l) {
    const core::Chain& chain = limbs.chain(l);
    const auto n = chain.variables().size();
    const auto limit = [&](size_t i, double t) {
      const double lo = chain.lowerLimits()[static_cast<Eigen::Index>(i)];
      const double hi = chain.upperLimits()[static_cast<Eigen::Index>(i)];
      return std::isfinite(lo) && std::isfinite(hi) ? lo + (hi - lo) * t : 0.0;
    };
    Eigen::VectorXd best_min = model.clampToLimits(zero), best_max = best_min;
    double r_min = reach(l, best_min), r_max = r_min;
    for (int k = 0; k < kSamples; ++k) {
      Eigen::VectorXd q = zero;
      for (size_t i = 0; i < n; ++i) q[chain.variables()[i]] = limit(i, unit(generator));
      const double r = reach(l, q);
      if (r < r_min) r_min = r, best_min = q;
      if (r > r_max) r_max = r, best_max = q;
    }
    for (int sweep = 0; sweep < kSweeps; ++sweep)
      for (size_t i = 0; i < n; ++i)
        for (int g = 0; g < kGrid; ++g) {
          const double value = limit(i, g / (kGrid - 1.0));
          Eigen::VectorXd q = best_min;
          q[chain.variables()[i]] = value;
          double r = reach(l, q);
          if (r < r_min) r_min = r, best_min = q;
          q = best_max;
          q[chain.variables()[i]] = value;
          r = reach(l, q);
          if (r > r_max) r_max = r, best_max = q;
        }
    reach_min_[l] = r_min;
    reach_max_[l] = r_max;
  }
}

void MappingStage::calibrate(RobotLimbs& limbs, const PostureExtractor& human, bool upper_body) {
  const core::Model& model = limbs.model();
  const RobotImitationConfig& config = limbs.config();
  const HumanPosture& human_reference = human.reference();
  const auto frozen_reference = [&](size_t l) { return upper_body && isLeg(static_cast<Limb>(l)); };
  // robot reference tips (T-pose) and limb lengths (zero configuration: limbs stretched)
  std::array<Eigen::Vector3d, kLimbCount> robot_reference;
  std::array<double, kLimbCount> robot_lengths{};
  limbs.q() = Eigen::VectorXd::Zero(model.nq);
  limbs.forward();
  for (size_t l = 0; l < kLimbCount; ++l) {
    const LimbConfig& limb = config.limbs[l];
    const Eigen::Vector3d base =
        limbs.rootPoseInverse() *
        core::framePose(model, limbs.data(), model.frameIndex(limb.base)).translation;
    const Eigen::Vector3d end =
        limbs.rootPoseInverse() *
        core::framePose(model, limbs.data(),
                        model.frameIndex(limb.end.empty() ? limb.tip : limb.end))
            .translation;
    robot_lengths[l] = (end - base).norm();
  }
  // The robot reference must be the same posture as the human one (section 2.3.1). Where a
  // human reference limb points elsewhere than the robot's configured T-pose limb (e.g. a BVH rest
  // pose with hanging arms), the robot limb is turned onto the human limb direction about its
  // base (length kept) and solved by IK.
  limbs.q() = limbs.configReference();
  limbs.forward();
  for (size_t l = 0; l < kLimbCount; ++l) {
    if (frozen_reference(l)) continue;
    const Eigen::Vector3d base = limbs.basePoint(l);
    const Eigen::Vector3d robot_limb = limbs.tipPose(l).translation - base;
    const Eigen::Vector3d human_dir = human_reference.end_effectors[l].normalized();
    if (robot_limb.normalized().dot(human_dir) > std::cos(params_.reference_tolerance)) continue;
    const Eigen::Vector3d target =
        base + Eigen::Quaterniond::FromTwoVectors(robot_limb, human_dir) * robot_limb;
    auto qc = limbs.gatherLimb(l);
    core::solveDls(limbs.chain(l), limbs.chainData(l), limbs.workspace(l),
                   core::IkTask::position(target), qc, core::DlsParams::toTolerance(500));
    limbs.scatterLimb(l, qc);
    limbs.forward();
  }
  for (size_t l = 0; l < kLimbCount; ++l) robot_reference[l] = limbs.tipPose(l).translation;
  std::array<bool, kLimbCount> frozen{};
  frozen[2] = frozen[3] = upper_body;
  calibration_ = calibrateMapping(human_reference, human.limbLengths(), robot_reference,
                                  robot_lengths, frozen);
}

void MappingStage::map(const RobotLimbs& limbs, const HumanPosture& human,
                       MappedTargets& out) const {
  mapPosture(calibration_, human, out.mapped);
  for (size_t l = 0; l < kLimbCount; ++l) {
    // radial clamp into the reachable shell (kept for the metric in both variants)
    const Eigen::Vector3d base = limbs.basePoint(l);
    const Eigen::Vector3d ray = out.mapped[l] - base;
    const double r = ray.norm();
    const double lo = reach_min_[l];
    const double hi = std::max(
        reach_max_[l] - (isLeg(static_cast<Limb>(l)) ? params_.leg_reach_margin : 0.0), lo);
    out.reachable[l] =
        r > 1e-9 ? Eigen::Vector3d(base + ray * (std::clamp(r, lo, hi) / r)) : out.mapped[l];
    // distance to the shell itself (without the leg margin): a floor of the seed's error
    out.unreachable[l] = std::max({0.0, lo - r, r - reach_max_[l]});
  }
  // half the amount by which the mapped left sole is less than a sole width left of the right
  // one: feet whose soles do not overlap side by side are at least that far off on average
  constexpr auto kLL = static_cast<size_t>(Limb::LeftLeg);
  constexpr auto kRL = static_cast<size_t>(Limb::RightLeg);
  const std::array<core::Sole, 2>& soles = limbs.soles();
  const double width = 0.5 * (soles[0].max_y - soles[0].min_y + soles[1].max_y - soles[1].min_y);
  out.foot_crossing = 0.5 * std::max(0.0, width - (out.mapped[kLL].y() - out.mapped[kRL].y()));
}

}  // namespace mobimo::imitation
