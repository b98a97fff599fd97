#pragma once
// Inverse kinematics on a Chain (tip pose in the chain root frame).
//
// Three solvers, all free functions over (Chain, ChainData, IkWorkspace):
//  - solveDls: damped least squares with joint-limit weighting (seed Eqs. 2.7-2.10), the
//    real-time imitation solver; fixed-iteration or to-tolerance mode.
//  - solveWeightedDls / weightedDlsVelocity: weighted DLS with variable damping and a null-space
//    joint-limit task (seed Eqs. 3.7-3.16); the velocity form is the motor-control controller.
//  - solveExact: Levenberg-Marquardt with error-dependent damping (Sugihara 2011), joint-limit
//    clamping with an active set, and seeded random restarts; for planning and reachability.
//
// A task selects task coordinates of the tip: position (3-D), position + one tip axis aligned with
// a direction (5-D), full pose (6-D) or any subset of (x, y, z, roll, pitch, yaw).
// Solves and steps allocate nothing: every buffer lives in the IkWorkspace, sized once.
// Expected failures are IkStatus values; wrong dimensions throw std::invalid_argument.
#include <mobimo/core/chain.hpp>

#include <Eigen/Cholesky>
#include <cstdint>

namespace mobimo::core {

/// Largest chain the IK workspace supports (fixed-capacity buffers, no heap in solves).
inline constexpr int kIkMaxDof = 32;

/// Joint-space vector with static storage: dim chain.dof() <= kIkMaxDof.
using IkJointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kIkMaxDof, 1>;
/// Task-space vector with static storage: dim m <= 6 (task dimension).
using IkTaskVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
/// m x m task-space matrix (m <= 6).
using IkTaskMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
/// m x dof task Jacobian.
using IkTaskJacobian = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, kIkMaxDof>;
/// m x 6 projection from the 6-D tip error / twist onto the task coordinates.
using IkTaskSelection = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, 6, 6>;

enum class TaskType {
  Position,      ///< 3-D: tip origin at target.translation
  PositionAxis,  ///< 5-D: tip origin at target.translation, tip_axis along target_direction
  Pose,          ///< 6-D: tip frame equal to target
  Masked,        ///< any subset of (x, y, z, roll, pitch, yaw) given by IkTask::mask
};

/// Bits of IkTask::mask. Rows of the 6-D pose error (target - current): x, y, z [m] and the
/// rotation-vector components [rad] about x ("roll"), y ("pitch"), z ("yaw"). Leaving out a
/// rotation bit leaves rotation about that axis free (e.g. only roll+pitch: any rotation about z).
enum TaskCoordinate : std::uint8_t {
  kTaskX = 1,
  kTaskY = 2,
  kTaskZ = 4,
  kTaskRoll = 8,
  kTaskPitch = 16,
  kTaskYaw = 32,
  kTaskPosition = 7,      ///< x | y | z
  kTaskOrientation = 56,  ///< roll | pitch | yaw
  kTaskAll = 63,
};

/// Axes in which the coordinates of a Masked task are taken.
enum class TaskAxes {
  Root,    ///< chain root axes (the Jacobian's axes)
  Target,  ///< axes of the target frame (e.g. "free yaw about the target z axis")
};

/// What the tip must reach. Every quantity is in the chain root frame unless stated.
struct IkTask {
  TaskType type = TaskType::Pose;
  Transform target;  ///< desired tip pose; Position and PositionAxis read only translation [m]
  /// PositionAxis: axis in the tip frame (dim 3, normalized by the solvers) that must point
  /// along target_direction.
  Eigen::Vector3d tip_axis = Eigen::Vector3d::UnitZ();
  /// PositionAxis: desired direction of tip_axis in the root frame (dim 3, non-zero).
  Eigen::Vector3d target_direction = Eigen::Vector3d::UnitZ();
  std::uint8_t mask = kTaskAll;    ///< Masked: TaskCoordinate bits, not 0
  TaskAxes axes = TaskAxes::Root;  ///< Masked: axes of the coordinates

  static IkTask position(const Eigen::Vector3d& position);
  static IkTask positionAxis(const Eigen::Vector3d& position, const Eigen::Vector3d& direction,
                             const Eigen::Vector3d& tip_axis = Eigen::Vector3d::UnitZ());
  static IkTask pose(const Transform& target);
  static IkTask masked(const Transform& target, std::uint8_t mask, TaskAxes axes = TaskAxes::Root);
  /// Number of task coordinates m (3, 5, 6 or the number of mask bits).
  int dimension() const;
};

enum class IkStatus {
  Converged,      ///< errors within the tolerances
  MaxIterations,  ///< iteration budget used (DLS fixed mode: the run ended outside tolerance)
  MaxRestarts,    ///< exact solver: every restart used without reaching the tolerances
};

const char* toString(IkStatus status);

struct IkResult {
  IkStatus status = IkStatus::MaxIterations;
  int iterations = 0;                  ///< iterations (Jacobian evaluations) over all attempts
  int restarts = 0;                    ///< exact solver: random restarts used
  double position_error_m = 0.0;       ///< norm of the task's linear error rows [m]
  double orientation_error_rad = 0.0;  ///< norm of the task's angular error rows [rad]
  bool converged() const { return status == IkStatus::Converged; }
};

/// Scratch memory and state for one chain; one per thread. Allocates at construction only.
/// Fields are scratch for the solvers; callers read them for diagnostics only.
struct IkWorkspace {
  /// Buffers sized for `chain`; throws std::invalid_argument if chain.dof() is 0 or exceeds
  /// kIkMaxDof. `seed` seeds the restart generator of solveExact.
  explicit IkWorkspace(const Chain& chain, std::uint64_t seed = 0x6d6f62696d6fULL);

  /// Reseed the random-restart generator.
  void seed(std::uint64_t value);
  /// Uniform sample in [0, 1) from the workspace generator.
  double uniform();
  /// Forget the joint-limit gradient history of the DLS weighting (Eq. 2.9); call when the next
  /// solve does not continue the previous motion.
  void resetHistory();

  int dof = 0;
  IkJointVector lower, upper;  ///< dim dof: limits of the last solve's chain [rad or m]
  /// Task set up by the last solve.
  int task_dim = 0;           ///< m
  int task_linear_rows = 0;   ///< first rows of the task that are linear [m]; the rest are [rad]
  IkTaskSelection selection;  ///< m x 6
  Eigen::Vector3d tip_axis, target_direction;  ///< unit, PositionAxis
  /// Joint-space scratch, dim dof.
  IkJointVector q, q_trial, q_best, dq, z, inverse_weights, gradient;
  /// |dH/dq| of the previous DLS iteration (Eq. 2.9), dim dof; persists between solves.
  IkJointVector previous_abs_gradient;
  /// Task-space scratch.
  Vector6d error6;                   ///< 6-D tip error (target - current) [m, rad]
  IkTaskVector error, rhs, y;        ///< dim m
  IkTaskJacobian jacobian;           ///< m x dof task Jacobian
  IkTaskJacobian weighted_jacobian;  ///< m x dof, columns scaled by the joint weights
  IkTaskMatrix normal, system;       ///< m x m: J W J^T and J W J^T + damping
  Eigen::LLT<IkTaskMatrix> llt;

 private:
  std::uint64_t rng_[4] = {0, 0, 0, 0};
};

// ---------------------------------------------------------------------------------------------
// Eq. 2.7-2.10: DLS with joint-limit weighting

enum class DlsMode {
  FixedIterations,  ///< run exactly max_iterations steps (bounded real-time cost)
  ToTolerance,      ///< stop at the tolerances, at most max_iterations steps
};

/// Parameters of solveDls; defaults are the seed's arm settings (docs/algorithms.md §1).
struct DlsParams {
  DlsMode mode = DlsMode::FixedIterations;
  int max_iterations = 30;
  double damping = 0.3;                  ///< lambda of Eq. 2.7 (lambda^2 is added)
  double position_tolerance = 1e-3;      ///< [m]
  double orientation_tolerance = 0.033;  ///< [rad]
  bool joint_limit_weighting = true;     ///< W of Eqs. 2.8-2.10; false gives W = I
  /// Improvement over Eq. 2.9 (off = faithful): also weight a joint whose candidate step moves
  /// it towards its nearer limit, although |dH/dq| fell in the previous step (the faithful rule
  /// lets such a joint take one unweighted step through its limit). Costs a second solve when
  /// it triggers.
  bool predictive_weighting = false;
  bool clamp_to_limits = true;  ///< clamp q into the limits after every step

  static DlsParams arm() { return {}; }  ///< 30 fixed iterations
  static DlsParams leg() {               ///< 5 fixed iterations
    DlsParams p;
    p.max_iterations = 5;
    return p;
  }
  /// Until 1 mm / 0.033 rad (the seed's stabilization setting).
  static DlsParams toTolerance(int max_iterations = 2000) {
    DlsParams p;
    p.mode = DlsMode::ToTolerance;
    p.max_iterations = max_iterations;
    return p;
  }
};

/// Gradient dH/dq_j of the joint-limit criterion (Eq. 2.10) at q in [lower, upper] [1/rad];
/// +-inf at a limit, 0 for an unlimited joint.
double jointLimitCriterionGradient(double q, double lower, double upper);

/// Iterate Eq. 2.7 from q (dim chain.dof(), [rad or m]) towards the task; q is overwritten with
/// the result. ws.previous_abs_gradient carries Eq. 2.9's history across calls.
IkResult solveDls(const Chain& chain, ChainData& data, IkWorkspace& ws, const IkTask& task,
                  Eigen::Ref<Eigen::VectorXd> q, const DlsParams& params = {});

/// One step of Eq. 2.7 at q (dim dof): qdot (dim dof) = W^-1 J^T (J W^-1 J^T + lambda^2 I)^-1 e.
/// Updates the Eq. 2.9 history. Returns the errors at q.
IkResult dlsStep(const Chain& chain, ChainData& data, IkWorkspace& ws, const IkTask& task,
                 const Eigen::Ref<const Eigen::VectorXd>& q, const DlsParams& params,
                 Eigen::Ref<Eigen::VectorXd> qdot);

// ---------------------------------------------------------------------------------------------
// Eq. 3.7-3.16: weighted DLS, variable damping, null-space joint-limit task

/// Parameters of the weighted DLS controller and solver; defaults from docs/algorithms.md §2.
struct WeightedDlsParams {
  double max_damping = 0.04;                 ///< lambda_max of Eq. 3.9
  double manipulability_threshold = 0.0008;  ///< epsilon of Eq. 3.9 (on sqrt(det(Jw Jw^T)))
  double joint_limit_margin = 0.2;           ///< gamma of Eqs. 3.11-3.12, in [0, 0.5]
  /// Scale k of the null-space motion -k (I - Jw+ Jw) z: z of Eq. 3.10 is the gradient of a
  /// cost, so the motion follows -z (away from the limits). 0 disables the null-space task.
  double nullspace_gain = 1.0;
  Vector6d gain = Vector6d::Ones();  ///< K of Eq. 3.7: diagonal over (x, y, z, rx, ry, rz), root
  /// W_q of Eq. 3.15: diagonal joint weights, dim chain.dof(), >= 0; empty means identity.
  Eigen::VectorXd joint_weights;
  // solveWeightedDls only: q <- q + step * qdot with zero task velocity.
  int max_iterations = 500;
  double step = 1.0;                     ///< integration step [s] per iteration
  double position_tolerance = 1e-3;      ///< [m]
  double orientation_tolerance = 0.033;  ///< [rad]
  bool clamp_to_limits = true;
};

/// Diagnostics of one weighted DLS step.
struct WeightedDlsStepInfo {
  double manipulability = 0.0;    ///< sigma = sqrt(det(Jw Jw^T)) of the task Jacobian
  double damping_squared = 0.0;   ///< lambda^2 of Eq. 3.9
  double position_error_m = 0.0;  ///< task error at q, as in IkResult
  double orientation_error_rad = 0.0;
};

/// Null-space joint-limit gradient z_i of Eq. 3.10 (dimensionless): (q - q_hat)/range beyond the
/// activation thresholds of Eqs. 3.11-3.12, 0 inside them and for unlimited joints.
double jointLimitAvoidanceGradient(double q, double lower, double upper, double gamma);

/// The controller of Eq. 3.7 with Eqs. 3.8-3.16 at q (dim dof):
///   qdot = W_q [ Jw+ (S (xdot_d + K e)) - k (I - Jw+ Jw) z ],  Jw = S J W_q,
///   Jw+ = Jw^T (Jw Jw^T + lambda^2 I)^-1,
/// with S the task selection and e the tip error towards task.target.
/// task_velocity: desired tip twist (dim 6: [m/s; rad/s], root axes, reference point at the tip).
/// qdot: joint velocities (dim dof) [rad/s or m/s]. Allocates nothing.
WeightedDlsStepInfo weightedDlsVelocity(const Chain& chain, ChainData& data, IkWorkspace& ws,
                                        const IkTask& task, const Vector6d& task_velocity,
                                        const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const WeightedDlsParams& params,
                                        Eigen::Ref<Eigen::VectorXd> qdot);

/// IK by integrating weightedDlsVelocity with zero task velocity from q (dim dof) until the
/// tolerances; q is overwritten with the result.
IkResult solveWeightedDls(const Chain& chain, ChainData& data, IkWorkspace& ws, const IkTask& task,
                          Eigen::Ref<Eigen::VectorXd> q, const WeightedDlsParams& params = {});

// ---------------------------------------------------------------------------------------------
// Exact solver: Levenberg-Marquardt with random restarts

struct ExactIkParams {
  double position_tolerance = 1e-6;     ///< [m]
  double orientation_tolerance = 1e-6;  ///< [rad]
  int max_iterations = 40;              ///< per attempt
  int max_restarts = 200;               ///< random restarts after the first attempt (0: none)
  /// LM damping mu = f * (error_damping * 0.5 |e|^2 + damping_floor) (Sugihara 2011) with an
  /// adaptive factor f in [0.01, ...): x4 after a rejected step (the cost did not decrease),
  /// halved after an accepted one. Cost and damping use the weighted error (orientation_weight).
  double error_damping = 0.1;
  double damping_floor = 1e-6;
  /// Weight of angular error rows against linear rows [m/rad] in the least-squares cost.
  double orientation_weight = 1.0;
  /// Attempt is abandoned when an accepted step reduces the cost by less than this fraction
  /// for `stall_iterations` iterations in a row.
  double stall_ratio = 0.1;
  int stall_iterations = 3;
};

/// Solve the task from q (dim dof; the first attempt's seed), then from uniform random seeds
/// in the limits drawn from ws. q is overwritten with the solution, or with the best
/// configuration found when the status is not Converged. On return `data` holds the FK of q.
IkResult solveExact(const Chain& chain, ChainData& data, IkWorkspace& ws, const IkTask& task,
                    Eigen::Ref<Eigen::VectorXd> q, const ExactIkParams& params = {});

}  // namespace mobimo::core
