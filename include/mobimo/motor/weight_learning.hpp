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
//  - weights stay in [min_weight, max_weight] (a weight's sign has no effect on Eq. 3.16) and a
//    joint takes at most max_updates_per_joint steps per sweep (a guard, rarely reached);
//  - the controller is only re-run when a weight changed (it is deterministic), and the sweeps
//    stop early when a whole sweep changed nothing (every later sweep would be identical).
#include <mobimo/motor/tracking_controller.hpp>

namespace mobimo::motor {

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
  double min_weight = 1e-3;
  double max_weight = 100.0;
};

struct WeightLearningResult {
  Eigen::VectorXd weights;        ///< learned w, dim 19
  int iterations = 0;             ///< sweeps run (<= max_iterations)
  int controller_runs = 0;        ///< controller runs used
  int updates = 0;                ///< weight changes made
  double tracking_error_m = 0.0;  ///< mean hand position error with the final weights [m]
  double joint_rmse_rad = 0.0;    ///< RMS joint residual, all joints and frames [rad]
  Eigen::VectorXd joint_rmse;     ///< per-joint RMSE with the final weights [rad], dim 19
};

/// Learns the joint weights for the controller's reference motion. On return the controller
/// holds the run with the learned weights.
WeightLearningResult learnJointWeights(TrackingController& controller,
                                       const WeightLearningParams& params = {});

}  // namespace mobimo::motor
