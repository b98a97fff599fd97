#include <mobimo/core/ik.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace mobimo::core {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string chainLabel(const Chain& chain) {
  return chain.rootName() + " -> " + chain.tipName();
}

// Misuse checks shared by every entry point (messages built only when throwing).
void checkSizes(const char* fn, const Chain& chain, const ChainData& data, const IkWorkspace& ws,
                Eigen::Index q_size) {
  const int n = chain.dof();
  if (ws.dof != n)
    throw std::invalid_argument(std::string(fn) + ": IkWorkspace has " + std::to_string(ws.dof) +
                                " dof, chain " + chainLabel(chain) + " has " + std::to_string(n));
  if (data.jacobian.cols() != n)
    throw std::invalid_argument(std::string(fn) + ": ChainData was built for another chain than " +
                                chainLabel(chain));
  if (q_size != n)
    throw std::invalid_argument(std::string(fn) + ": q has " + std::to_string(q_size) +
                                " values, chain " + chainLabel(chain) + " has " +
                                std::to_string(n));
}

Eigen::Vector3d unitOrThrow(const Eigen::Vector3d& v, const char* what) {
  const double norm = v.norm();
  if (!(norm > 1e-12) || !std::isfinite(norm))
    throw std::invalid_argument(std::string("IkTask: ") + what + " must be a non-zero vector");
  return v / norm;
}

// Per solve: the chain's limits (a workspace may serve several chains of equal dof) and the
// task rows: ws.selection / task_dim / task_linear_rows.
void setupTask(const Chain& chain, const IkTask& task, IkWorkspace& ws) {
  ws.lower = chain.lowerLimits();
  ws.upper = chain.upperLimits();
  IkTaskSelection& s = ws.selection;
  switch (task.type) {
    case TaskType::Position:
      ws.task_dim = 3;
      ws.task_linear_rows = 3;
      s.setZero(3, 6);
      s.leftCols<3>().setIdentity();
      break;
    case TaskType::Pose:
      ws.task_dim = 6;
      ws.task_linear_rows = 3;
      s.setIdentity(6, 6);
      break;
    case TaskType::PositionAxis: {
      ws.tip_axis = unitOrThrow(task.tip_axis, "tip_axis");
      ws.target_direction = unitOrThrow(task.target_direction, "target_direction");
      // angular rows: the two directions perpendicular to the target direction
      const Eigen::Vector3d b1 = ws.target_direction.unitOrthogonal();
      const Eigen::Vector3d b2 = ws.target_direction.cross(b1);
      ws.task_dim = 5;
      ws.task_linear_rows = 3;
      s.setZero(5, 6);
      s.block<3, 3>(0, 0).setIdentity();
      s.block<1, 3>(3, 3) = b1.transpose();
      s.block<1, 3>(4, 3) = b2.transpose();
      break;
    }
    case TaskType::Masked: {
      if (task.mask == 0 || task.mask > kTaskAll)
        throw std::invalid_argument(
            "IkTask: mask must select 1..6 of the bits x y z roll pitch yaw");
      const int m = std::popcount(static_cast<unsigned>(task.mask));
      ws.task_dim = m;
      ws.task_linear_rows = std::popcount(static_cast<unsigned>(task.mask & kTaskPosition));
      s.setZero(m, 6);
      int row = 0;
      for (int i = 0; i < 6; ++i) {
        if (!(task.mask & (1u << i))) continue;
        const int block = i < 3 ? 0 : 3;
        if (task.axes == TaskAxes::Root)
          s(row, i) = 1.0;
        else  // component along the target frame axis: R_target.col(k)^T * v
          s.block<1, 3>(row, block) = task.target.rotation.col(i - block).transpose();
        ++row;
      }
      break;
    }
  }
}

// 6-D tip error (target - current) in root axes into ws.error6, then the task error e = S e6.
void computeError6(const IkTask& task, IkWorkspace& ws, const Transform& tip) {
  Vector6d& e6 = ws.error6;
  e6.head<3>() = task.target.translation - tip.translation;
  switch (task.type) {
    case TaskType::Position:
      e6.tail<3>().setZero();
      break;
    case TaskType::Pose:
      e6.tail<3>() = rotationError(task.target.rotation, tip.rotation);
      break;
    case TaskType::Masked:
      if (task.mask & kTaskOrientation)
        e6.tail<3>() = rotationError(task.target.rotation, tip.rotation);
      else
        e6.tail<3>().setZero();
      break;
    case TaskType::PositionAxis: {
      // rotation vector of the shortest rotation taking the tip axis onto the target direction
      const Eigen::Vector3d a = tip.rotation * ws.tip_axis;
      const Eigen::Vector3d& d = ws.target_direction;
      const Eigen::Vector3d c = a.cross(d);
      const double s = c.norm(), cos_angle = a.dot(d);
      const double angle = std::atan2(s, cos_angle);
      if (s > 1e-12)
        e6.tail<3>() = c * (angle / s);
      else if (cos_angle < 0.0)
        e6.tail<3>() = a.unitOrthogonal() * std::numbers::pi;  // opposite: any perpendicular
      else
        e6.tail<3>().setZero();
      break;
    }
  }
}

void computeTaskError(const IkTask& task, IkWorkspace& ws, const Transform& tip,
                      IkTaskVector& error) {
  computeError6(task, ws, tip);
  error.noalias() = ws.selection.lazyProduct(ws.error6);
}

double linearNorm(const IkWorkspace& ws, const IkTaskVector& e) {
  return e.head(ws.task_linear_rows).norm();
}
double angularNorm(const IkWorkspace& ws, const IkTaskVector& e) {
  return e.tail(ws.task_dim - ws.task_linear_rows).norm();
}

// Task Jacobian (m x dof) at the last FK of `data`.
void computeTaskJacobian(const Chain& chain, ChainData& data, IkWorkspace& ws) {
  const Matrix6Xd& j6 = chainJacobian(chain, data);
  ws.jacobian.noalias() = ws.selection.lazyProduct(j6);
}

void clampInto(IkJointVector& q, const IkWorkspace& ws) {
  q = q.cwiseMax(ws.lower).cwiseMin(ws.upper);
}

// Factor ws.system; if it is singular (no damping at a singularity) retry with `fallback` added.
void factorSystem(IkWorkspace& ws, double fallback) {
  ws.llt.compute(ws.system);
  if (ws.llt.info() != Eigen::Success) {
    ws.system.diagonal().array() += std::max(fallback, 1e-12);
    ws.llt.compute(ws.system);
  }
}

// Eq. 2.7 at the FK currently in data (error in ws.error): fills ws.dq.
void dlsStepAtCurrent(const Chain& chain, ChainData& data, IkWorkspace& ws, const IkJointVector& q,
                      const DlsParams& params) {
  computeTaskJacobian(chain, data, ws);
  const int n = ws.dof;
  // Eq. 2.9: weight a joint only while |dH/dq| grows (moving towards a limit)
  for (int j = 0; j < n; ++j) {
    ws.gradient[j] = 0.0;
    if (!params.joint_limit_weighting) {
      ws.inverse_weights[j] = 1.0;
      continue;
    }
    const double lo = ws.lower[j], hi = ws.upper[j];
    double qj = q[j];
    if (std::isfinite(lo) && std::isfinite(hi)) {
      // evaluate just inside the range so a joint at its limit stays finite and can leave it
      const double margin = 1e-6 * (hi - lo);
      qj = std::clamp(qj, lo + margin, hi - margin);
    }
    ws.gradient[j] = jointLimitCriterionGradient(qj, lo, hi);
    const double abs_gradient = std::abs(ws.gradient[j]);
    ws.inverse_weights[j] =
        abs_gradient >= ws.previous_abs_gradient[j] ? 1.0 / (1.0 + abs_gradient) : 1.0;
    ws.previous_abs_gradient[j] = abs_gradient;
  }
  // qdot = W^-1 J^T (J W^-1 J^T + lambda^2 I)^-1 e
  auto solve = [&] {
    ws.weighted_jacobian.noalias() = ws.jacobian * ws.inverse_weights.head(n).asDiagonal();
    ws.normal.noalias() = ws.weighted_jacobian.lazyProduct(ws.jacobian.transpose());
    ws.system = ws.normal;
    ws.system.diagonal().array() += params.damping * params.damping;
    factorSystem(ws, 1e-9);
    ws.y = ws.error;
    ws.llt.solveInPlace(ws.y);
    ws.dq.noalias() = ws.weighted_jacobian.transpose().lazyProduct(ws.y);
  };
  solve();
  if (params.joint_limit_weighting && params.predictive_weighting) {
    // |dH/dq| grows along the step when the step and dH/dq have the same sign
    bool changed = false;
    for (int j = 0; j < n; ++j) {
      if (ws.inverse_weights[j] == 1.0 && ws.gradient[j] * ws.dq[j] > 0.0) {
        ws.inverse_weights[j] = 1.0 / (1.0 + std::abs(ws.gradient[j]));
        changed = true;
      }
    }
    if (changed) solve();
  }
}

// Yoshikawa manipulability of ws.weighted_jacobian given normal = Jw Jw^T.
double manipulabilityOf(IkWorkspace& ws) {
  const int m = ws.task_dim, n = ws.dof;
  double det = 0.0;
  if (m <= n) {
    det = ws.normal.determinant();
  } else {  // n < m <= 6: sqrt(det(Jw^T Jw))
    ws.system.noalias() = ws.weighted_jacobian.transpose().lazyProduct(ws.weighted_jacobian);
    det = ws.system.determinant();
  }
  return std::sqrt(std::max(det, 0.0));
}

// Eqs. 3.7-3.16 at q; the task must be set up. Writes qdot (any vector of dim dof).
template <typename Out>
WeightedDlsStepInfo weightedVelocityImpl(const Chain& chain, ChainData& data, IkWorkspace& ws,
                                         const IkTask& task, const Vector6d& task_velocity,
                                         const Eigen::Ref<const Eigen::VectorXd>& q,
                                         const WeightedDlsParams& params, Out& qdot) {
  const int n = ws.dof;
  const bool weighted = params.joint_weights.size() != 0;
  const Transform& tip = chainForwardKinematics(chain, data, q);
  computeTaskError(task, ws, tip, ws.error);
  computeTaskJacobian(chain, data, ws);

  WeightedDlsStepInfo info;
  info.position_error_m = linearNorm(ws, ws.error);
  info.orientation_error_rad = angularNorm(ws, ws.error);

  // Eq. 3.14: Jw = J W_q
  if (weighted)
    ws.weighted_jacobian.noalias() = ws.jacobian * params.joint_weights.asDiagonal();
  else
    ws.weighted_jacobian = ws.jacobian;
  ws.normal.noalias() = ws.weighted_jacobian.lazyProduct(ws.weighted_jacobian.transpose());

  // Eq. 3.9: damping only below the manipulability threshold
  info.manipulability = manipulabilityOf(ws);
  const double eps = params.manipulability_threshold;
  if (info.manipulability < eps) {
    const double ratio = info.manipulability / eps;
    info.damping_squared = (1.0 - ratio * ratio) * params.max_damping * params.max_damping;
  }
  ws.system = ws.normal;
  ws.system.diagonal().array() += info.damping_squared;
  factorSystem(ws, params.max_damping * params.max_damping);

  // primary task: Jw+ S (xdot_d + K e)  (Eqs. 3.7, 3.13)
  ws.error6 = task_velocity + params.gain.cwiseProduct(ws.error6);
  ws.rhs.noalias() = ws.selection.lazyProduct(ws.error6);
  ws.y = ws.rhs;
  ws.llt.solveInPlace(ws.y);
  ws.dq.noalias() = ws.weighted_jacobian.transpose().lazyProduct(ws.y);

  // null-space joint-limit task: -k (I - Jw+ Jw) z  (Eqs. 3.10-3.12)
  if (params.nullspace_gain != 0.0) {
    bool active = false;
    for (int j = 0; j < n; ++j) {
      ws.z[j] = -params.nullspace_gain * jointLimitAvoidanceGradient(q[j], ws.lower[j], ws.upper[j],
                                                                     params.joint_limit_margin);
      active = active || ws.z[j] != 0.0;
    }
    if (active) {
      ws.y.noalias() = ws.weighted_jacobian.lazyProduct(ws.z);
      ws.llt.solveInPlace(ws.y);
      ws.dq += ws.z;
      ws.dq.noalias() -= ws.weighted_jacobian.transpose().lazyProduct(ws.y);
    }
  }
  // Eq. 3.16: qdot = W_q qdot_w
  if (weighted)
    qdot = params.joint_weights.cwiseProduct(ws.dq);
  else
    qdot = ws.dq;
  return info;
}

void checkWeights(const WeightedDlsParams& params, const Chain& chain) {
  const Eigen::Index size = params.joint_weights.size();
  if (size != 0 && size != chain.dof())
    throw std::invalid_argument("WeightedDlsParams: joint_weights has " + std::to_string(size) +
                                " values, chain " + chainLabel(chain) + " has " +
                                std::to_string(chain.dof()));
  if (size != 0 && (params.joint_weights.array() < 0.0).any())
    throw std::invalid_argument("WeightedDlsParams: joint_weights must be >= 0");
}

std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

IkTask IkTask::position(const Eigen::Vector3d& position) {
  IkTask task;
  task.type = TaskType::Position;
  task.target.translation = position;
  return task;
}

IkTask IkTask::positionAxis(const Eigen::Vector3d& position, const Eigen::Vector3d& direction,
                            const Eigen::Vector3d& tip_axis) {
  IkTask task;
  task.type = TaskType::PositionAxis;
  task.target.translation = position;
  task.target_direction = direction;
  task.tip_axis = tip_axis;
  return task;
}

IkTask IkTask::pose(const Transform& target) {
  IkTask task;
  task.type = TaskType::Pose;
  task.target = target;
  return task;
}

IkTask IkTask::masked(const Transform& target, std::uint8_t mask, TaskAxes axes) {
  IkTask task;
  task.type = TaskType::Masked;
  task.target = target;
  task.mask = mask;
  task.axes = axes;
  return task;
}

int IkTask::dimension() const {
  switch (type) {
    case TaskType::Position:
      return 3;
    case TaskType::PositionAxis:
      return 5;
    case TaskType::Pose:
      return 6;
    case TaskType::Masked:
      return std::popcount(static_cast<unsigned>(mask & kTaskAll));
  }
  return 0;
}

const char* toString(IkStatus status) {
  switch (status) {
    case IkStatus::Converged:
      return "converged";
    case IkStatus::MaxIterations:
      return "max-iterations";
    case IkStatus::MaxRestarts:
      return "max-restarts";
  }
  return "?";
}

IkWorkspace::IkWorkspace(const Chain& chain, std::uint64_t seed_value) : dof(chain.dof()) {
  if (dof <= 0 || dof > kIkMaxDof)
    throw std::invalid_argument("IkWorkspace: chain " + chainLabel(chain) + " has " +
                                std::to_string(dof) + " dof; supported 1.." +
                                std::to_string(kIkMaxDof));
  lower = chain.lowerLimits();
  upper = chain.upperLimits();
  for (IkJointVector* v :
       {&q, &q_trial, &q_best, &dq, &z, &inverse_weights, &gradient, &previous_abs_gradient})
    v->setZero(dof);
  error6.setZero();
  seed(seed_value);
}

void IkWorkspace::seed(std::uint64_t value) {
  for (std::uint64_t& s : rng_) s = splitmix64(value);
}

double IkWorkspace::uniform() {
  // xoshiro256**
  auto rotl = [](std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); };
  const std::uint64_t result = rotl(rng_[1] * 5, 7) * 9;
  const std::uint64_t t = rng_[1] << 17;
  rng_[2] ^= rng_[0];
  rng_[3] ^= rng_[1];
  rng_[1] ^= rng_[2];
  rng_[0] ^= rng_[3];
  rng_[2] ^= t;
  rng_[3] = rotl(rng_[3], 45);
  return static_cast<double>(result >> 11) * 0x1.0p-53;
}

void IkWorkspace::resetHistory() {
  previous_abs_gradient.setZero(dof);
}

// ---------------------------------------------------------------------------------------------
// DLS (Eqs. 2.7-2.10)

double jointLimitCriterionGradient(double q, double lower, double upper) {
  if (!std::isfinite(lower) || !std::isfinite(upper) || !(upper > lower)) return 0.0;
  const double range = upper - lower;
  const double to_upper = upper - q, to_lower = q - lower;
  const double denominator = 4.0 * to_upper * to_upper * to_lower * to_lower;
  const double numerator = range * range * (2.0 * q - upper - lower);
  if (denominator <= 0.0) return numerator >= 0.0 ? kInf : -kInf;
  return numerator / denominator;
}

IkResult dlsStep(const Chain& chain, ChainData& data, IkWorkspace& ws, const IkTask& task,
                 const Eigen::Ref<const Eigen::VectorXd>& q, const DlsParams& params,
                 Eigen::Ref<Eigen::VectorXd> qdot) {
  checkSizes("dlsStep", chain, data, ws, q.size());
  if (qdot.size() != chain.dof())
    throw std::invalid_argument("dlsStep: qdot has " + std::to_string(qdot.size()) + " values");
  setupTask(chain, task, ws);
  ws.q = q;
  const Transform& tip = chainForwardKinematics(chain, data, ws.q);
  computeTaskError(task, ws, tip, ws.error);
  IkResult result;
  result.position_error_m = linearNorm(ws, ws.error);
  result.orientation_error_rad = angularNorm(ws, ws.error);
  result.status = result.position_error_m <= params.position_tolerance &&
                          result.orientation_error_rad <= params.orientation_tolerance
                      ? IkStatus::Converged
                      : IkStatus::MaxIterations;
  dlsStepAtCurrent(chain, data, ws, ws.q, params);
  qdot = ws.dq;
  return result;
}

IkResult solveDls(const Chain& chain, ChainData& data, IkWorkspace& ws, const IkTask& task,
                  Eigen::Ref<Eigen::VectorXd> q, const DlsParams& params) {
  checkSizes("solveDls", chain, data, ws, q.size());
  if (params.max_iterations < 0)
    throw std::invalid_argument("DlsParams: max_iterations must be >= 0");
  setupTask(chain, task, ws);
  ws.q = q;
  if (params.clamp_to_limits) clampInto(ws.q, ws);

  IkResult result;
  auto within = [&] {
    result.position_error_m = linearNorm(ws, ws.error);
    result.orientation_error_rad = angularNorm(ws, ws.error);
    return result.position_error_m <= params.position_tolerance &&
           result.orientation_error_rad <= params.orientation_tolerance;
  };
  const bool to_tolerance = params.mode == DlsMode::ToTolerance;
  bool converged = false;
  for (;;) {
    const Transform& tip = chainForwardKinematics(chain, data, ws.q);
    computeTaskError(task, ws, tip, ws.error);
    converged = within();
    if ((to_tolerance && converged) || result.iterations == params.max_iterations) break;
    dlsStepAtCurrent(chain, data, ws, ws.q, params);
    ws.q += ws.dq;
    if (params.clamp_to_limits) clampInto(ws.q, ws);
    ++result.iterations;
  }
  result.status = converged ? IkStatus::Converged : IkStatus::MaxIterations;
  q = ws.q;
  return result;
}

// ---------------------------------------------------------------------------------------------
// Weighted DLS (Eqs. 3.7-3.16)

double jointLimitAvoidanceGradient(double q, double lower, double upper, double gamma) {
  if (!std::isfinite(lower) || !std::isfinite(upper) || !(upper > lower)) return 0.0;
  const double range = upper - lower;
  const double hat_max = upper - gamma * range, hat_min = lower + gamma * range;  // 3.11-3.12
  if (q > hat_max) return (q - hat_max) / range;
  if (q < hat_min) return (q - hat_min) / range;
  return 0.0;
}

WeightedDlsStepInfo weightedDlsVelocity(const Chain& chain, ChainData& data, IkWorkspace& ws,
                                        const IkTask& task, const Vector6d& task_velocity,
                                        const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const WeightedDlsParams& params,
                                        Eigen::Ref<Eigen::VectorXd> qdot) {
  checkSizes("weightedDlsVelocity", chain, data, ws, q.size());
  if (qdot.size() != chain.dof())
    throw std::invalid_argument("weightedDlsVelocity: qdot has " + std::to_string(qdot.size()) +
                                " values, chain has " + std::to_string(chain.dof()));
  checkWeights(params, chain);
  setupTask(chain, task, ws);
  return weightedVelocityImpl(chain, data, ws, task, task_velocity, q, params, qdot);
}

IkResult solveWeightedDls(const Chain& chain, ChainData& data, IkWorkspace& ws, const IkTask& task,
                          Eigen::Ref<Eigen::VectorXd> q, const WeightedDlsParams& params) {
  checkSizes("solveWeightedDls", chain, data, ws, q.size());
  checkWeights(params, chain);
  setupTask(chain, task, ws);
  ws.q = q;
  if (params.clamp_to_limits) clampInto(ws.q, ws);
  const Vector6d zero = Vector6d::Zero();
  IkResult result;
  for (;;) {
    const WeightedDlsStepInfo info =
        weightedVelocityImpl(chain, data, ws, task, zero, ws.q, params, ws.q_trial);
    result.position_error_m = info.position_error_m;
    result.orientation_error_rad = info.orientation_error_rad;
    if (info.position_error_m <= params.position_tolerance &&
        info.orientation_error_rad <= params.orientation_tolerance) {
      result.status = IkStatus::Converged;
      break;
    }
    if (result.iterations == params.max_iterations) {
      result.status = IkStatus::MaxIterations;
      break;
    }
    ws.q += params.step * ws.q_trial;
    if (params.clamp_to_limits) clampInto(ws.q, ws);
    ++result.iterations;
  }
  q = ws.q;
  return result;
}

// ---------------------------------------------------------------------------------------------
// Exact solver: Levenberg-Marquardt with error-dependent damping and random restarts

namespace {

// The LM loop with task-space buffers of compile-time size M (3, 5, 6 or Dynamic up to 6).
template <int M>
IkResult solveExactImpl(const Chain& chain, ChainData& data, IkWorkspace& ws, const IkTask& task,
                        Eigen::Ref<Eigen::VectorXd> q, const ExactIkParams& params) {
  constexpr int kMax = M == Eigen::Dynamic ? 6 : M;
  using Vec = Eigen::Matrix<double, M, 1, 0, kMax, 1>;
  using Mat = Eigen::Matrix<double, M, M, 0, kMax, kMax>;
  using Jac = Eigen::Matrix<double, M, Eigen::Dynamic, 0, kMax, kIkMaxDof>;
  using Sel = Eigen::Matrix<double, M, 6, 0, kMax, 6>;

  const int n = ws.dof, m = ws.task_dim, lin = ws.task_linear_rows;
  const double w_rot = params.orientation_weight;
  // task rows, angular rows pre-scaled by the orientation weight (cost = 0.5 |S_w e6|^2)
  Sel selection = ws.selection;
  selection.bottomRows(m - lin) *= w_rot;
  Vec error(m), error_trial(m), y(m);
  Mat normal(m, m), system(m, m);
  Jac jacobian(m, n);
  Eigen::LLT<Mat> llt(m);

  // FK + task error at qv into e; returns the cost, fills the unweighted error norms
  auto evaluate = [&](const IkJointVector& qv, Vec& e, double& pos, double& rot) {
    computeError6(task, ws, chainForwardKinematics(chain, data, qv));
    e.noalias() = selection.lazyProduct(ws.error6);
    pos = e.head(lin).norm();
    rot = e.tail(m - lin).norm() / w_rot;
    return 0.5 * e.squaredNorm();
  };
  auto within = [&](double pos, double rot) {
    return pos <= params.position_tolerance && rot <= params.orientation_tolerance;
  };

  IkResult result;
  double best_cost = kInf, best_pos = kInf, best_rot = kInf;
  ws.q = q;
  clampInto(ws.q, ws);

  for (int attempt = 0;; ++attempt) {
    double pos = 0.0, rot = 0.0;
    double cost = evaluate(ws.q, error, pos, rot);
    double damping_factor = 1.0;
    int slow = 0;
    for (int it = 0; it < params.max_iterations && !within(pos, rot); ++it) {
      ++result.iterations;
      // task Jacobian at ws.q (data holds its FK)
      jacobian.noalias() = selection.lazyProduct(chainJacobian(chain, data));
      // active set: a joint at a limit whose descent direction points outwards does not move
      ws.gradient.noalias() = jacobian.transpose().lazyProduct(error);
      for (int j = 0; j < n; ++j) {
        if ((ws.q[j] <= ws.lower[j] && ws.gradient[j] < 0.0) ||
            (ws.q[j] >= ws.upper[j] && ws.gradient[j] > 0.0))
          jacobian.col(j).setZero();
      }
      normal.noalias() = jacobian.lazyProduct(jacobian.transpose());

      bool accepted = false;
      double trial_cost = kInf, trial_pos = 0.0, trial_rot = 0.0;
      for (int tries = 0; tries < 8 && !accepted; ++tries) {
        // Sugihara: damping grows with the cost, times a factor raised on rejection
        const double mu = damping_factor * (params.error_damping * cost + params.damping_floor);
        system = normal;
        system.diagonal().array() += mu;
        llt.compute(system);
        if (llt.info() != Eigen::Success) {
          system.diagonal().array() += 1e-9;
          llt.compute(system);
        }
        y = error;
        llt.solveInPlace(y);
        ws.q_trial = ws.q;
        ws.q_trial.noalias() += jacobian.transpose().lazyProduct(y);
        clampInto(ws.q_trial, ws);
        trial_cost = evaluate(ws.q_trial, error_trial, trial_pos, trial_rot);
        if (trial_cost < cost) {
          accepted = true;
          damping_factor = std::max(0.5 * damping_factor, 0.01);
        } else {
          damping_factor *= 4.0;
        }
      }
      if (!accepted) break;  // no descent left from here: restart
      slow = trial_cost > (1.0 - params.stall_ratio) * cost ? slow + 1 : 0;
      ws.q.swap(ws.q_trial);
      error.swap(error_trial);
      cost = trial_cost;
      pos = trial_pos;
      rot = trial_rot;
      if (slow >= params.stall_iterations) break;
    }
    if (within(pos, rot)) {
      // data holds the FK of ws.q: the last evaluation was ws.q or an accepted trial
      result.status = IkStatus::Converged;
      result.position_error_m = pos;
      result.orientation_error_rad = rot;
      q = ws.q;
      return result;
    }
    if (cost < best_cost) {
      best_cost = cost;
      best_pos = pos;
      best_rot = rot;
      ws.q_best = ws.q;
    }
    if (attempt == params.max_restarts) break;
    // random restart: uniform in the limits, [-pi, pi) for unlimited joints
    ++result.restarts;
    for (int j = 0; j < n; ++j) {
      const bool limited = std::isfinite(ws.lower[j]) && std::isfinite(ws.upper[j]);
      const double lo = limited ? ws.lower[j] : -std::numbers::pi;
      const double hi = limited ? ws.upper[j] : std::numbers::pi;
      ws.q[j] = lo + (hi - lo) * ws.uniform();
    }
  }
  result.status = params.max_restarts > 0 ? IkStatus::MaxRestarts : IkStatus::MaxIterations;
  result.position_error_m = best_pos;
  result.orientation_error_rad = best_rot;
  q = ws.q_best;
  chainForwardKinematics(chain, data, ws.q_best);
  return result;
}

}  // namespace

IkResult solveExact(const Chain& chain, ChainData& data, IkWorkspace& ws, const IkTask& task,
                    Eigen::Ref<Eigen::VectorXd> q, const ExactIkParams& params) {
  checkSizes("solveExact", chain, data, ws, q.size());
  if (params.max_iterations < 1 || params.max_restarts < 0)
    throw std::invalid_argument("ExactIkParams: max_iterations >= 1 and max_restarts >= 0");
  if (!(params.orientation_weight > 0.0))
    throw std::invalid_argument("ExactIkParams: orientation_weight must be > 0");
  setupTask(chain, task, ws);
  switch (ws.task_dim) {
    case 3:
      return solveExactImpl<3>(chain, data, ws, task, q, params);
    case 5:
      return solveExactImpl<5>(chain, data, ws, task, q, params);
    case 6:
      return solveExactImpl<6>(chain, data, ws, task, q, params);
    default:
      return solveExactImpl<Eigen::Dynamic>(chain, data, ws, task, q, params);
  }
}

}  // namespace mobimo::core
