#pragma once
// Stage 4 of the imitation pipeline: inverse kinematics of the four limbs towards their
// post-processed targets (seed Eqs. 2.7-2.10: DLS with joint-limit weighting, 30 iterations per
// arm, 5 per leg), from the previous frame's configuration. Improvements: a Levenberg-Marquardt
// finish for arms that DLS leaves short; options: seeds of other IK branches for an arm stuck in
// its branch, and arm joints limited to their URDF velocity.
#include <mobimo/core/ik.hpp>
#include <mobimo/core/tip_seed_table.hpp>
#include <mobimo/imitation/robot_limbs.hpp>

#include <array>
#include <span>
#include <vector>

namespace mobimo::imitation {

struct LimbIkParams {
  core::DlsParams arm_ik = core::DlsParams::arm();  ///< 30 fixed iterations
  core::DlsParams leg_ik = core::DlsParams::leg();  ///< 5 fixed iterations (mapping)
  /// Improvement (false = faithful): when the 30 DLS iterations of an arm leave more than
  /// `exact_arm_threshold` to its target (slow convergence near joint limits, unreachable
  /// targets), finish with Levenberg-Marquardt from the DLS result; it ends at the nearest
  /// reachable point where DLS with lambda = 0.3 stops short.
  bool exact_arm_ik = true;
  double exact_arm_threshold = 1e-3;  ///< [m]
  core::ExactIkParams exact_arm = [] {
    core::ExactIkParams p;
    p.position_tolerance = 1e-4;
    p.max_iterations = 30;
    p.max_restarts = 0;
    return p;
  }();
  /// Option (default off): when an arm's local IK (DLS, then LM, both from the previous
  /// frame's configuration) leaves more than `branch_threshold` to its target, LM also starts
  /// from the `branch_seed_count` grid seeds whose tips lie nearest to the target
  /// (core::TipSeedTable, `branch_seed_samples` values per joint), and the arm takes that answer
  /// when it is at least `branch_gain` closer. A local solve stays in its branch: on the CMU walk
  /// the right arm hangs at its shoulder-pitch limit while the hand target rises beside the
  /// shoulder (hands 1.51 cm against a certified joint-limit floor of 1.44; with the seeds 1.48).
  /// Off by default because the switch to the other branch is a jump in joint space (up to 60
  /// times a joint's URDF velocity limit in one frame); with `limit_arm_joint_speed` the switch
  /// takes several frames instead (docs/imitation.md has the numbers).
  bool arm_branch_seeds = false;
  int branch_seed_samples = 6;      ///< grid values per arm joint (6^5 seeds for the NAO arm)
  int branch_seed_count = 3;        ///< seeds tried per arm and frame, 1..64
  double branch_threshold = 0.005;  ///< [m] local error above which the seeds are tried
  double branch_gain = 0.002;       ///< [m] the seeded answer must be this much closer
  /// Option (default off): every arm joint moves per frame at most by its URDF velocity limit
  /// times dt (times `arm_joint_speed_scale`), from the second frame after start() on. The IK
  /// answers of two frames can lie far apart in joint space (a new branch, the nearest reachable
  /// point of a target outside the workspace jumping along its boundary), and a servo cannot
  /// follow such a step; the hands then lag the mapped targets. Applied before the
  /// stabilization, which balances the arms as they are.
  bool limit_arm_joint_speed = false;
  double arm_joint_speed_scale = 1.0;
  /// Improvement (default on since issue 18; `--no-joint-speed-limit` and faithful() turn it
  /// off): an output a NAO can execute. Each arm's step from the last output scaled by one
  /// factor to the limits before the stabilization (`limit_arm_joint_speed` clamps joint by
  /// joint instead, which can turn the step and move the hand further); the legs after
  /// the verification: when a leg joint would move faster than its URDF velocity limit, both
  /// legs' step from the last output is scaled by one factor (so the feet keep their relation)
  /// to the limit, re-checked, halved until the check passes, else the legs keep the last
  /// output (ImitationPipeline::limitLegJointSpeed). No joint of an emitted frame then exceeds
  /// its limit.
  bool limit_joint_speed = true;
};

/// The largest s in [0, 1] such that q_previous + s (q - q_previous) moves none of `variables`
/// faster than its velocity limit (times `scale`) over dt; joints without a limit are ignored.
double jointSpeedScale(const Eigen::VectorXd& q_previous, const Eigen::VectorXd& q,
                       const Eigen::VectorXd& velocity_limits, std::span<const int> variables,
                       double dt, double scale = 1.0);

class LimbIk {
 public:
  /// Builds the arms' seed tables when arm_branch_seeds is on; throws ImitationError naming the
  /// robot config when branch_seed_count is outside [1, 64].
  LimbIk(const RobotLimbs& limbs, const LimbIkParams& params = {});

  /// Every limb towards targets[limb] from limbs.q(): DLS (arm_ik / leg_ik), the LM finish and
  /// the branch seeds of arms, then the arms' joint speed limit against `q_previous` (the last
  /// output; skipped with `first_frame`). Returns the IK iterations. No forward().
  int solve(RobotLimbs& limbs, const std::array<Eigen::Vector3d, kLimbCount>& targets,
            const Eigen::VectorXd& q_previous, double dt, bool first_frame);
  /// One limb: DLS with `dls` (and for arms the LM finish). Returns the iterations.
  int solveLimb(RobotLimbs& limbs, std::size_t limb, const Eigen::Vector3d& target,
                const core::DlsParams& dls) const;
  const LimbIkParams& params() const { return params_; }

 private:
  /// arm_branch_seeds: LM from the seeds nearest to the arm's target; returns iterations.
  int trySeededBranches(RobotLimbs& limbs, std::size_t limb, const Eigen::Vector3d& target);
  /// limit_joint_speed: the arm's step from q_previous scaled by one factor to the limits.
  void scaleArmStep(RobotLimbs& limbs, std::size_t limb, const Eigen::VectorXd& q_previous,
                    double dt) const;
  /// limit_arm_joint_speed: the arm's joints step from q_previous at most at their limits.
  void limitArmJointSpeed(RobotLimbs& limbs, std::size_t limb, const Eigen::VectorXd& q_previous,
                          double dt) const;

  LimbIkParams params_;
  std::vector<core::TipSeedTable> seed_tables_;  ///< by arm (Limb::LeftArm, Limb::RightArm)
  core::IkJointVector seed_q_, best_seed_q_;     ///< trySeededBranches scratch
};

}  // namespace mobimo::imitation
