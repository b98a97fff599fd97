// First-order retraction (seed Eqs. 5.13-5.17).
#include <mobimo/core/kinematics.hpp>
#include <mobimo/plan/retraction.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace mobimo::plan {

const char* toString(RetractionStatus status) {
  switch (status) {
    case RetractionStatus::Converged:
      return "converged";
    case RetractionStatus::MaxIterations:
      return "max_iterations";
    case RetractionStatus::Diverged:
      return "diverged";
  }
  return "?";
}

FirstOrderRetraction::FirstOrderRetraction(const core::Model& model, int ee_frame,
                                           TaskConstraint constraint, RetractionParams params)
    : model_(&model),
      ee_frame_(ee_frame),
      constraint_(constraint),
      params_(params),
      data_(model),
      j0_(6, model.nq),
      jtask_(6, model.nq) {
  if (ee_frame < 0 || ee_frame >= static_cast<int>(model.frames.size()))
    throw std::invalid_argument("FirstOrderRetraction: bad end-effector frame index");
}

core::Vector6d FirstOrderRetraction::displacement(const Eigen::Ref<const Eigen::VectorXd>& q) {
  core::forwardKinematics(*model_, data_, q);
  return taskDisplacement(constraint_.frame, core::framePose(*model_, data_, ee_frame_));
}

double FirstOrderRetraction::violation(const Eigen::Ref<const Eigen::VectorXd>& q) {
  return constraintViolation(constraint_, displacement(q));
}

const Eigen::MatrixXd& FirstOrderRetraction::taskJacobian(
    const Eigen::Ref<const Eigen::VectorXd>& q) {
  const core::Vector6d dx = displacement(q);
  core::computeFrameJacobian(*model_, data_, ee_frame_, j0_, core::JacobianAxes::World);
  // Eq. 5.13: J^t = diag(R_0^t, R_0^t) J^0
  const Eigen::Matrix3d rt = constraint_.frame.rotation.transpose();
  jtask_.topRows<3>() = rt * j0_.topRows<3>();
  const Eigen::Matrix3Xd w = rt * j0_.bottomRows<3>();
  // Eq. 5.15: angular velocity -> fixed-axis rpy rates (singular at pitch = +-pi/2)
  const double pitch = dx[4], yaw = dx[5];
  const double cp = std::max(std::abs(std::cos(pitch)), 1e-6) * (std::cos(pitch) < 0 ? -1 : 1);
  const double sp = std::sin(pitch), cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d e_rpy;
  e_rpy << cy / cp, sy / cp, 0, -sy, cy, 0, cy * sp / cp, sy * sp / cp, 1;
  jtask_.bottomRows<3>() = e_rpy * w;  // Eq. 5.16
  return jtask_;
}

RetractionStatus FirstOrderRetraction::project(Eigen::Ref<Eigen::VectorXd> q) {
  const int nq = model_->nq;
  if (q.size() != nq)
    throw std::invalid_argument("FirstOrderRetraction::project: q has wrong size");
  q_in_ = q;
  int rows = 0;
  for (bool b : constraint_.t_cc) rows += b ? 1 : 0;
  iterations_ = 0;
  if (rows == 0) return RetractionStatus::Converged;
  jc_.resize(rows, nq);
  ec_.resize(rows);
  double previous_error = std::numeric_limits<double>::infinity();
  int increases = 0;
  for (iterations_ = 0; iterations_ <= params_.max_iterations; ++iterations_) {
    const Eigen::MatrixXd& j = taskJacobian(q);
    const core::Vector6d dx =
        taskDisplacement(constraint_.frame, core::framePose(*model_, data_, ee_frame_));
    const core::Vector6d e = params_.improved
                                 ? nearestBoundError(constraint_, dx, params_.bound_margin)
                                 : boundedError(constraint_, dx);
    bool done = true;
    for (int i = 0, r = 0; i < 6; ++i) {
      if (!constraint_.t_cc[static_cast<std::size_t>(i)]) continue;
      double tol = params_.tolerance;
      if (params_.improved) {
        const double m =
            std::min(params_.bound_margin, 0.5 * (constraint_.upper[i] - constraint_.lower[i]));
        tol = std::max(tol, 0.5 * m);
      }
      if (std::abs(e[i]) > tol) done = false;
      ec_[r] = e[i];
      jc_.row(r++) = j.row(i);
    }
    if (done) return RetractionStatus::Converged;
    if (iterations_ == params_.max_iterations) break;
    const double err = ec_.norm();
    increases = err > previous_error ? increases + 1 : 0;
    if (increases >= params_.max_error_increases) return RetractionStatus::Diverged;
    previous_error = err;
    // Eq. 5.17: qdot = J^+ e (the error is current - target, so the correction is -J^+ e)
    if (params_.improved) {
      const Eigen::MatrixXd jjt = jc_ * jc_.transpose() + params_.damping * params_.damping *
                                                              Eigen::MatrixXd::Identity(rows, rows);
      dq_ = -(jc_.transpose() * jjt.ldlt().solve(ec_));
    } else {
      svd_.compute(jc_, Eigen::ComputeThinU | Eigen::ComputeThinV);
      dq_ = -svd_.solve(ec_);
    }
    const double n = dq_.norm();
    if (!std::isfinite(n)) return RetractionStatus::Diverged;
    if (n > params_.max_step) dq_ *= params_.max_step / n;
    q += dq_;
    if (params_.improved) {
      for (int k = 0; k < nq; ++k) {
        const double lo = model_->lower_limits[k], hi = model_->upper_limits[k];
        if (!std::isfinite(lo) || !std::isfinite(hi)) continue;
        if (hi - lo >= 2 * std::numbers::pi - 1e-6) {
          q[k] = lo + std::fmod(std::fmod(q[k] - lo, hi - lo) + (hi - lo), hi - lo);
        } else {
          q[k] = std::clamp(q[k], lo, hi);
        }
      }
    }
    if ((q - q_in_).norm() > params_.max_distance) return RetractionStatus::Diverged;
  }
  return RetractionStatus::MaxIterations;
}

}  // namespace mobimo::plan
