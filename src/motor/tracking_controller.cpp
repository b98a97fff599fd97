// Weighted DLS end-effector tracking (seed Eqs. 3.4-3.16).
#include <mobimo/motor/tracking_controller.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <stdexcept>

namespace mobimo::motor {

TrackingController::TrackingController(const UpperBodyModel& model, const MappedMotion& reference,
                                       core::WeightedDlsParams params)
    : model_(&model),
      reference_(&reference),
      params_(std::move(params)),
      data_(model.chain),
      ws_(model.chain),
      q_c_(kUpperBodyDof, reference.frames()),
      hand_c_(3, reference.frames()),
      q_(kUpperBodyDof),
      qdot_(kUpperBodyDof) {
  if (reference.q.rows() != kUpperBodyDof || reference.frames() < 2 ||
      static_cast<int>(reference.hand.size()) != reference.frames() ||
      reference.hand_velocity.cols() != reference.frames())
    throw std::invalid_argument("TrackingController: reference is not a mapped 19-DOF motion");
  if (!(reference.dt > 0.0)) throw std::invalid_argument("TrackingController: dt must be > 0");
  params_.joint_weights = Eigen::VectorXd::Ones(kUpperBodyDof);
}

const Eigen::MatrixXd& TrackingController::run(const Eigen::Ref<const Eigen::VectorXd>& weights) {
  if (weights.size() != kUpperBodyDof)
    throw std::invalid_argument("TrackingController::run: weights must have 19 values");
  // The task term of qdot is unchanged by W -> cW except through the damping of Eq. 3.9, which
  // sees sqrt(det(Jw Jw^T)) ~ c^6, and the null-space term scales with c. With normalization
  // on, the weights are rescaled to a product of one over the six largest (the dominant terms of
  // det(Jw Jw^T)) so that only their ratios matter.
  std::array<double, kUpperBodyDof> sorted{};
  for (int j = 0; j < kUpperBodyDof; ++j) {
    if (!(weights[j] >= 0.0) || !std::isfinite(weights[j]))
      throw std::invalid_argument("TrackingController::run: weights must be finite and >= 0");
    sorted[static_cast<size_t>(j)] = weights[j];
  }
  std::partial_sort(sorted.begin(), sorted.begin() + 6, sorted.end(), std::greater<>());
  if (!(sorted[0] > 0.0))
    throw std::invalid_argument("TrackingController::run: at least one weight must be > 0");
  double scale = 1.0;
  if (normalize_) {
    if (!(sorted[5] > 0.0))
      throw std::invalid_argument(
          "TrackingController::run: weight normalization needs six weights > 0");
    double log_top = 0.0;
    for (int j = 0; j < 6; ++j) log_top += std::log(sorted[static_cast<size_t>(j)]);
    scale = std::exp(-log_top / 6.0);
  }
  params_.joint_weights = scale * weights;  // same size: no allocation
  const MappedMotion& ref = *reference_;
  const int n = ref.frames();
  const double dt = ref.dt;
  q_ = ref.q.col(0);
  core::IkTask task;
  task.type = core::TaskType::Pose;
  for (int k = 0; k + 1 < n; ++k) {
    q_c_.col(k) = q_;
    task.target = ref.hand[static_cast<size_t>(k)];
    const core::Vector6d velocity = ref.hand_velocity.col(k + 1);
    core::weightedDlsVelocity(model_->chain, data_, ws_, task, velocity, q_, params_, qdot_);
    hand_c_.col(k) = data_.tip_pose.translation;  // FK of q(t_k), computed by the step
    q_.noalias() += dt * qdot_;
  }
  q_c_.col(n - 1) = q_;
  hand_c_.col(n - 1) = core::chainForwardKinematics(model_->chain, data_, q_).translation;
  ++runs_;
  return q_c_;
}

double TrackingController::meanTrackingError() const {
  double sum = 0.0;
  const int n = reference_->frames();
  for (int t = 0; t < n; ++t)
    sum += (hand_c_.col(t) - reference_->hand[static_cast<size_t>(t)].translation).norm();
  return sum / n;
}

double TrackingController::jointRmse(int joint) const {
  return std::sqrt((q_c_.row(joint) - reference_->q.row(joint)).squaredNorm() /
                   static_cast<double>(q_c_.cols()));
}

Eigen::VectorXd TrackingController::jointRmse() const {
  Eigen::VectorXd r(kUpperBodyDof);
  for (int j = 0; j < kUpperBodyDof; ++j) r[j] = jointRmse(j);
  return r;
}

double TrackingController::meanJointRmse() const {
  double sum = 0.0;
  for (int j = 0; j < kUpperBodyDof; ++j) sum += jointRmse(j);
  return sum / kUpperBodyDof;
}

double TrackingController::meanAbsoluteJointError() const {
  return (q_c_ - reference_->q).cwiseAbs().sum() / static_cast<double>(q_c_.size());
}

double TrackingController::totalJointRmse() const {
  return std::sqrt((q_c_ - reference_->q).squaredNorm() / static_cast<double>(q_c_.size()));
}

}  // namespace mobimo::motor
