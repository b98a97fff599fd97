#include <mobimo/imitation/limb_ik.hpp>

#include <mobimo/core/chain.hpp>

#include <algorithm>
#include <span>
#include <string>

namespace mobimo::imitation {

LimbIk::LimbIk(const RobotLimbs& limbs, const LimbIkParams& params) : params_(params) {
  if (!params_.arm_branch_seeds) return;
  const RobotImitationConfig& config = limbs.config();
  const std::string where = config.source.empty() ? std::string("robot config") : config.source;
  if (params_.branch_seed_count < 1 || params_.branch_seed_count > 64)
    throw ImitationError(where + ": branch_seed_count must be in [1, 64]");
  for (const Limb arm : {Limb::LeftArm, Limb::RightArm})
    seed_tables_.emplace_back(limbs.chain(static_cast<size_t>(arm)), params_.branch_seed_samples);
}

int LimbIk::solve(RobotLimbs& limbs, const std::array<Eigen::Vector3d, kLimbCount>& targets,
                  const Eigen::VectorXd& q_previous, double dt, bool first_frame) {
  int iterations = 0;
  for (size_t l = 0; l < kLimbCount; ++l) {
    const bool arm = !isLeg(static_cast<Limb>(l));
    iterations += solveLimb(limbs, l, targets[l], arm ? params_.arm_ik : params_.leg_ik);
    if (arm && params_.arm_branch_seeds) iterations += trySeededBranches(limbs, l, targets[l]);
    if (arm && params_.limit_arm_joint_speed && !first_frame)
      limitArmJointSpeed(limbs, l, q_previous, dt);
    else if (arm && params_.limit_joint_speed && !first_frame)
      scaleArmStep(limbs, l, q_previous, dt);
  }
  return iterations;
}

int LimbIk::solveLimb(RobotLimbs& limbs, std::size_t limb, const Eigen::Vector3d& target,
                      const core::DlsParams& dls) const {
  auto qc = limbs.gatherLimb(limb);
  const core::IkTask task = core::IkTask::position(target);
  const core::IkResult r = core::solveDls(limbs.chain(limb), limbs.chainData(limb),
                                          limbs.workspace(limb), task, qc, dls);
  int iterations = r.iterations;
  if (!isLeg(static_cast<Limb>(limb)) && params_.exact_arm_ik &&
      r.position_error_m > params_.exact_arm_threshold)
    iterations += core::solveExact(limbs.chain(limb), limbs.chainData(limb), limbs.workspace(limb),
                                   task, qc, params_.exact_arm)
                      .iterations;
  limbs.scatterLimb(limb, qc);
  return iterations;
}

int LimbIk::trySeededBranches(RobotLimbs& limbs, std::size_t limb, const Eigen::Vector3d& target) {
  const core::Chain& chain = limbs.chain(limb);
  core::ChainData& data = limbs.chainData(limb);
  auto qc = limbs.gatherLimb(limb);
  const double local = (core::chainForwardKinematics(chain, data, qc).translation - target).norm();
  if (local <= params_.branch_threshold) return 0;
  const core::TipSeedTable& table =
      seed_tables_[limb == static_cast<size_t>(Limb::LeftArm) ? 0 : 1];
  std::array<std::size_t, 64> nearest{};
  const std::span<std::size_t> seeds(nearest.data(),
                                     static_cast<size_t>(params_.branch_seed_count));
  table.nearest(target, seeds);
  const core::IkTask task = core::IkTask::position(target);
  int iterations = 0;
  double best = local - params_.branch_gain;
  bool found = false;
  for (const std::size_t seed : seeds) {
    seed_q_ = table.configuration(seed);
    iterations +=
        core::solveExact(chain, data, limbs.workspace(limb), task, seed_q_, params_.exact_arm)
            .iterations;
    const double error =
        (core::chainForwardKinematics(chain, data, seed_q_).translation - target).norm();
    if (error < best) {
      best = error;
      best_seed_q_ = seed_q_;
      found = true;
    }
  }
  if (found) limbs.scatterLimb(limb, best_seed_q_);
  return iterations;
}

double jointSpeedScale(const Eigen::VectorXd& q_previous, const Eigen::VectorXd& q,
                       const Eigen::VectorXd& velocity_limits, std::span<const int> variables,
                       double dt, double scale) {
  double s = 1.0;
  for (const int v : variables) {
    const double limit = velocity_limits[v] * scale * dt;
    const double step = std::abs(q[v] - q_previous[v]);
    if (limit > 0.0 && step > limit) s = std::min(s, limit / step);
  }
  return s;
}

// One factor for the arm's whole step: clamping joint by joint would change the step's direction,
// and a step whose joints partly cancel at the hand (a branch change, a null-space motion) would
// then move the hand further than the unclamped step.
void LimbIk::scaleArmStep(RobotLimbs& limbs, std::size_t limb, const Eigen::VectorXd& q_previous,
                          double dt) const {
  Eigen::VectorXd& q = limbs.q();
  const std::span<const int> variables = limbs.chain(limb).variables();
  const double s = jointSpeedScale(q_previous, q, limbs.model().velocity_limits, variables, dt,
                                   params_.arm_joint_speed_scale);
  if (s >= 1.0) return;
  for (const int v : variables) q[v] = q_previous[v] + s * (q[v] - q_previous[v]);
}

void LimbIk::limitArmJointSpeed(RobotLimbs& limbs, std::size_t limb,
                                const Eigen::VectorXd& q_previous, double dt) const {
  const core::Model& model = limbs.model();
  Eigen::VectorXd& q = limbs.q();
  for (const int v : limbs.chain(limb).variables()) {
    const double limit = model.velocity_limits[v];
    if (!(limit > 0.0)) continue;
    const double step = params_.arm_joint_speed_scale * limit * dt;
    q[v] = std::clamp(q[v], q_previous[v] - step, q_previous[v] + step);
  }
}

}  // namespace mobimo::imitation
