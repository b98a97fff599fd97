#pragma once
// End-effector trajectory tracking with the weighted damped least-squares controller
// (seed Eqs. 3.4-3.16): q(t_{k+1}) = q(t_k) + qdot(t_k) dt with
//   qdot = W_q [ Jw+ (xdot_d(t_{k+1}) + K e(t_k)) - (I - Jw+ Jw) z ],
// where xdot_d(t_{k+1}) = (x_d(t_{k+1}) - x_d(t_k)) / dt is the backward difference that moves the
// hand from x_d(t_k) to x_d(t_{k+1}), e the 6-D pose error at t_k, K = I, q(0) = q^h(0), variable
// damping (lambda_max 0.04, eps 0.0008) and the null-space joint-limit gradient (gamma 0.2):
// core::weightedDlsVelocity. A run allocates nothing: all buffers are sized at construction.
#include <mobimo/core/ik.hpp>
#include <mobimo/motor/motion_mapping.hpp>

namespace mobimo::motor {

class TrackingController {
 public:
  /// Controller for `model` tracking `reference` (both must outlive the controller).
  /// `params` sets K, damping and the null-space task; its joint_weights are ignored (see run).
  TrackingController(const UpperBodyModel& model, const MappedMotion& reference,
                     core::WeightedDlsParams params = {});

  /// Runs the controller over the whole reference with joint weights W_q = diag(weights)
  /// (dim 19, finite, >= 0, not all 0) from q(0) = q^h(0); returns q^c (19 x frames) [rad].
  /// With weight normalization on (see setNormalizeWeights) the weights are first rescaled to a
  /// product of 1 over their six largest, so the result depends on their ratios only.
  const Eigen::MatrixXd& run(const Eigen::Ref<const Eigen::VectorXd>& weights);

  const Eigen::MatrixXd& jointTrajectory() const { return q_c_; }  ///< last run, 19 x frames
  /// Hand positions of the last run in the hip frame [m], 3 x frames.
  const Eigen::Matrix3Xd& handPositions() const { return hand_c_; }
  /// Mean distance between recorded and controlled hand positions of the last run [m].
  double meanTrackingError() const;
  /// RMS over frames of q^c_j - q^h_j for joint j of the last run [rad] (the seed's
  /// computeJointTrajectoryError of Alg. 2).
  double jointRmse(int joint) const;
  /// Per-joint RMSE (dim 19) of the last run [rad].
  Eigen::VectorXd jointRmse() const;
  /// The seed's "mean residual error" (Section 3.5.2): mean over the 19 joints of the per-joint
  /// RMSE of the last run [rad].
  double meanJointRmse() const;
  /// RMS of q^c - q^h over all joints and frames of the last run [rad] (weighs the worst joints
  /// more than meanJointRmse).
  double totalJointRmse() const;
  /// Mean of |q^c - q^h| over all joints and frames of the last run [rad].
  double meanAbsoluteJointError() const;

  const UpperBodyModel& model() const { return *model_; }
  const MappedMotion& reference() const { return *reference_; }
  int runs() const { return runs_; }  ///< number of runs so far

 private:
  const UpperBodyModel* model_;
  const MappedMotion* reference_;
  core::WeightedDlsParams params_;
  core::ChainData data_;
  core::IkWorkspace ws_;
  Eigen::MatrixXd q_c_;
  Eigen::Matrix3Xd hand_c_;
  Eigen::VectorXd q_, qdot_;
  int runs_ = 0;
  bool normalize_ = false;

 public:
  /// Weight normalization before each run, off by default (the seed: W_q = diag(weights) as
  /// given). On: the weights are rescaled to a product of 1 over their six largest, so the
  /// damping of Eq. 3.9 (which sees sqrt(det(Jw Jw^T)) ~ c^6 under W -> cW) and the null-space
  /// motion (~ c) no longer follow the weights' common scale.
  void setNormalizeWeights(bool on) { normalize_ = on; }
  bool normalizesWeights() const { return normalize_; }
};

}  // namespace mobimo::motor
