#pragma once
// First-order retraction (Stilman 2007; seed Eqs. 5.13-5.17): move a configuration onto the
// bounded task-constraint region by iterating qdot = J^+ e^b, with the task-frame Jacobian whose
// angular rows are mapped to fixed-axis RPY rates (J = E(q) J^t).
#include <mobimo/core/data.hpp>
#include <mobimo/plan/task_constraint.hpp>

#include <Eigen/SVD>

namespace mobimo::plan {

enum class RetractionStatus {
  Converged,      ///< every constrained coordinate within bounds (+ tolerance)
  MaxIterations,  ///< iteration budget used
  Diverged,       ///< the error grew for several iterations or q ran away (divergence check)
};

const char* toString(RetractionStatus status);

struct RetractionParams {
  /// Faithful mode (reference code): error to the task frame (Eq. 5.12), undamped SVD
  /// pseudo-inverse, stop when every error component < tolerance, no joint-limit clamping.
  /// Improved mode: error to the nearest bound (with `bound_margin` inside), damped
  /// pseudo-inverse, joint-limit clamping, stop at the validator's tolerance.
  bool improved = true;
  int max_iterations = 700;     ///< seed's reference code: 700
  double tolerance = 1e-4;      ///< [m or rad], faithful stop on |e^b_i|
  double bound_margin = 2e-3;   ///< [m or rad], improved: target inside the bounds by this
  double damping = 1e-3;        ///< improved: lambda of the damped pseudo-inverse
  double max_step = 0.2;        ///< [rad or m] largest joint change per iteration
  double max_distance = 2.0;    ///< divergence: |q - q_in| beyond this fails [rad or m]
  int max_error_increases = 5;  ///< divergence: iterations in a row with a growing error
};

/// Workspace for one model, end-effector frame and constraint; one per thread.
class FirstOrderRetraction {
 public:
  /// `ee_frame`: model frame index of the end effector. Allocates its buffers here.
  FirstOrderRetraction(const core::Model& model, int ee_frame, TaskConstraint constraint,
                       RetractionParams params = {});

  /// Retract q (dim model.nq) in place. Returns the status; q holds the last iterate.
  RetractionStatus project(Eigen::Ref<Eigen::VectorXd> q);
  /// Displacement dx of the end effector at q from the task frame (dim 6).
  core::Vector6d displacement(const Eigen::Ref<const Eigen::VectorXd>& q);
  /// constraintViolation at q [m or rad].
  double violation(const Eigen::Ref<const Eigen::VectorXd>& q);
  /// Eq. 5.16 at the last FK: the 6 x nq Jacobian of the task coordinates (x y z roll pitch yaw).
  const Eigen::MatrixXd& taskJacobian(const Eigen::Ref<const Eigen::VectorXd>& q);

  const TaskConstraint& constraint() const { return constraint_; }
  const RetractionParams& params() const { return params_; }
  int iterations() const { return iterations_; }  ///< of the last project()

 private:
  const core::Model* model_;
  int ee_frame_;
  TaskConstraint constraint_;
  RetractionParams params_;
  core::Data data_;
  core::Matrix6Xd j0_;
  Eigen::MatrixXd jtask_, jc_;
  Eigen::VectorXd ec_, dq_, q_in_;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd_;
  int iterations_ = 0;
};

}  // namespace mobimo::plan
