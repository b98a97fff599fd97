#pragma once
// Joint-weight learning (seed Algorithms 1 and 2, Section 3.3.3).
//
// Coordinate search over the weights along the chain: for joint i the controller is re-run after
// each weight change and the joint's trajectory RMSE against the human's decides the next step
// (Alg. 2): stop on this joint when rmse < rmse_thr or |delta rmse| < drmse_thr; otherwise, if
// the error grew, reverse the direction and scale the increment by incScaleFactor; then
// w_i += w_grad_i * w_inc_i. The whole sweep runs maxIter times (Alg. 1).
//
// Reading of the seed where it is ambiguous (documented in docs/motor.md):
//  - Alg. 2 line 3 compares the *magnitude* of the change, |delta rmse| < drmse_thr (taken
//    literally, any improvement would stop the search and only deteriorations would step);
//  - the first evaluation of a joint has rmse^{t-1} = +inf, so it steps in +w_grad;
//  - the update of line 10 is not bounded, so a weight may step through zero. Eqs. 3.13-3.16 see
//    a weight through its magnitude in the task term (Jw Jw^T = J W^2 J^T, W Jw^T = W^2 J^T); a
//    negative weight would only flip the null-space joint-limit motion towards the limit, so the
//    controller is run with |w| and |w| is the learned weight. The controller runs W_q as given
//    (no normalization, the seed's Eq. 3.15);
//  - a joint takes at most max_updates_per_joint steps per sweep (a guard, rarely reached); the
//    controller is only re-run when a weight changed (it is deterministic), and the sweeps stop
//    early when a whole sweep changed nothing (every later sweep would be identical).
//
// LearningMethod::Refined (an improvement, not in the seed) continues from the seed's result
// with a pattern search on the log weights that minimizes the seed's residual measure (mean over
// joints of the per-joint RMSE) directly, instead of each joint's own RMSE in turn; a step is
// accepted only if it lowers that residual without raising the tracking error above
// (1 + refine_tracking_slack) x the seed result's.
#include <mobimo/motor/tracking_controller.hpp>

#include <memory>
#include <optional>
#include <string_view>

namespace mobimo::motor {

enum class LearningMethod {
  Seed,     ///< Algorithms 1-2 (default)
  Refined,  ///< Algorithms 1-2, then a pattern search on the mean joint residual
};
std::string_view learningMethodName(LearningMethod method);  ///< "seed" or "refined"
std::optional<LearningMethod> learningMethodFromName(std::string_view name);

/// Parameters of Algorithms 1-2; defaults are the seed's (Section 3.4).
struct WeightLearningParams {
  double initial_weight = 1.0;     ///< w
  double initial_gradient = 1.0;   ///< w_grad (+-1)
  double initial_increment = 0.8;  ///< w_inc
  double increment_scale = 0.8;    ///< incScaleFactor
  double rmse_threshold = 0.02;    ///< rmse_thr [rad]
  double drmse_threshold = 0.001;  ///< delta rmse_thr [rad]
  int max_iterations = 10;         ///< maxIter (sweeps over all joints)
  int max_updates_per_joint = 25;  ///< guard per joint and sweep
  LearningMethod method = LearningMethod::Seed;
  // LearningMethod::Refined only: steps of the log weights halve from refine_initial_step down
  // to refine_min_step; at most refine_max_sweeps sweeps over the joints per step size.
  double refine_initial_step = 1.0;
  double refine_min_step = 0.12;
  int refine_max_sweeps = 5;
  double refine_min_weight = 1e-3;  ///< bounds of the refined weights
  double refine_max_weight = 100.0;
  double refine_tracking_slack = 0.1;  ///< allowed relative rise of the tracking error
};

struct WeightLearningResult {
  LearningMethod method = LearningMethod::Seed;
  Eigen::VectorXd weights;        ///< learned w (magnitudes), dim 19
  int iterations = 0;             ///< sweeps run (Alg. 1 sweeps, plus refinement sweeps)
  int controller_runs = 0;        ///< controller runs used
  int updates = 0;                ///< weight changes made
  double tracking_error_m = 0.0;  ///< mean hand position error with the final weights [m]
  /// The seed's "mean residual error": mean over the 19 joints of the per-joint RMSE [rad].
  double joint_rmse_rad = 0.0;
  double joint_rmse_all_rad = 0.0;  ///< RMS over all joints and frames [rad]
  double joint_mean_abs_rad = 0.0;  ///< mean |q^c - q^h| over all joints and frames [rad]
  Eigen::VectorXd joint_rmse;       ///< per-joint RMSE with the final weights [rad], dim 19
  /// Method Refined: the result of Algorithms 1-2 the refinement started from (else null).
  std::shared_ptr<const WeightLearningResult> seed;
};

/// Learns the joint weights for the controller's reference motion with params.method. On return
/// the controller holds the run with the learned weights. The controller runs as configured
/// (by default without weight normalization, the seed's W_q).
WeightLearningResult learnJointWeights(TrackingController& controller,
                                       const WeightLearningParams& params = {});

}  // namespace mobimo::motor
