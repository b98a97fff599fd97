// Joint-weight learning, seed Algorithms 1-2, and the optional refinements.
#include <mobimo/motor/weight_learning.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mobimo::motor {
namespace {

void fillMetrics(const TrackingController& controller, WeightLearningResult& result) {
  result.tracking_error_m = controller.meanTrackingError();
  result.joint_rmse_rad = controller.meanJointRmse();
  result.joint_rmse_all_rad = controller.totalJointRmse();
  result.joint_mean_abs_rad = controller.meanAbsoluteJointError();
  result.joint_rmse = controller.jointRmse();
}

// Algorithms 1-2 of the seed.
WeightLearningResult learnSeed(TrackingController& controller, const WeightLearningParams& params) {
  const int n = kUpperBodyDof;
  // Alg. 1 line 1: initJointWeights
  Eigen::VectorXd w = Eigen::VectorXd::Constant(n, params.initial_weight);
  Eigen::VectorXd grad = Eigen::VectorXd::Constant(n, params.initial_gradient);
  Eigen::VectorXd inc = Eigen::VectorXd::Constant(n, params.initial_increment);
  Eigen::VectorXd previous = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  const int runs_before = controller.runs();
  // Eqs. 3.13-3.16 see a weight through its magnitude (see the header)
  controller.run(w.cwiseAbs());
  bool stale = false;  // w changed since the last run
  WeightLearningResult result;
  for (int iteration = 0; iteration < params.max_iterations; ++iteration) {
    ++result.iterations;
    bool changed = false;
    for (int joint = 0; joint < n; ++joint) {
      for (int updates = 0;; ++updates) {
        if (stale) {  // Alg. 1 line 5: runControlJWDLS
          controller.run(w.cwiseAbs());
          stale = false;
        }
        // Alg. 2
        const double rmse = controller.jointRmse(joint);
        const double delta = rmse - previous[joint];
        previous[joint] = rmse;
        if (rmse < params.rmse_threshold || std::abs(delta) < params.drmse_threshold ||
            updates >= params.max_updates_per_joint)
          break;  // weightUpdate = FALSE: next joint
        if (delta > 0.0) {
          grad[joint] = -grad[joint];
          inc[joint] *= params.increment_scale;
        }
        w[joint] += grad[joint] * inc[joint];  // line 10, unbounded
        stale = changed = true;
        ++result.updates;
      }
    }
    if (!changed) break;  // a sweep without updates: every later sweep is identical
  }
  if (stale) controller.run(w.cwiseAbs());
  result.method = LearningMethod::Seed;
  result.weights = w.cwiseAbs();
  result.controller_runs = controller.runs() - runs_before;
  fillMetrics(controller, result);
  return result;
}

// Pattern search on the log weights minimizing the mean joint residual, from `start`.
WeightLearningResult refine(TrackingController& controller, const WeightLearningResult& start,
                            const WeightLearningParams& params) {
  const int n = kUpperBodyDof;
  const int runs_before = controller.runs();
  const double low = std::log(params.refine_min_weight), high = std::log(params.refine_max_weight);
  const double tracking_limit = (1.0 + params.refine_tracking_slack) * start.tracking_error_m;
  Eigen::VectorXd log_w(n);
  for (int j = 0; j < n; ++j)
    log_w[j] =
        std::clamp(std::log(std::max(start.weights[j], params.refine_min_weight)), low, high);
  Eigen::VectorXd trial(n), weights(n);
  auto evaluate = [&](const Eigen::VectorXd& l, double& tracking) {
    weights = l.array().exp().matrix();
    controller.run(weights);
    tracking = controller.meanTrackingError();
    return controller.meanJointRmse();
  };
  double tracking = 0.0;
  double best = evaluate(log_w, tracking);
  WeightLearningResult result;
  result.updates = start.updates;
  result.iterations = start.iterations;
  for (double step = params.refine_initial_step; step >= params.refine_min_step; step *= 0.5) {
    for (int sweep = 0; sweep < params.refine_max_sweeps; ++sweep) {
      ++result.iterations;
      bool improved = false;
      for (int j = 0; j < n; ++j) {
        for (const double direction : {1.0, -1.0}) {
          trial = log_w;
          trial[j] = std::clamp(trial[j] + direction * step, low, high);
          if (trial[j] == log_w[j]) continue;
          const double value = evaluate(trial, tracking);
          if (value < best && tracking <= tracking_limit) {
            best = value;
            log_w = trial;
            improved = true;
            ++result.updates;
            break;
          }
        }
      }
      if (!improved) break;
    }
  }
  result.weights = log_w.array().exp().matrix();
  controller.run(result.weights);
  result.method = LearningMethod::Refined;
  result.controller_runs = start.controller_runs + controller.runs() - runs_before;
  fillMetrics(controller, result);
  return result;
}

// q^c - q^h of the controller's last run, column by column, over sqrt(entries): its squared norm
// is the squared RMS over all joints and frames.
void residual(const TrackingController& controller, Eigen::VectorXd& r) {
  const Eigen::MatrixXd& q_c = controller.jointTrajectory();
  const Eigen::MatrixXd& q_h = controller.reference().q;
  r = (q_c - q_h).reshaped() / std::sqrt(static_cast<double>(q_c.size()));
}

// Levenberg-Marquardt on the log weights from `start`: the residual is the whole joint
// trajectory (not a per-joint summary), its Jacobian forward differences of the controller.
WeightLearningResult leastSquares(TrackingController& controller, const WeightLearningResult& start,
                                  const WeightLearningParams& params) {
  const int n = kUpperBodyDof;
  const int runs_before = controller.runs();
  const double low = std::log(params.refine_min_weight), high = std::log(params.refine_max_weight);
  Eigen::VectorXd x(n);
  for (int j = 0; j < n; ++j)
    x[j] = std::clamp(std::log(std::max(start.weights[j], params.refine_min_weight)), low, high);
  Eigen::VectorXd r, r_trial, r_step, step(n), x_trial(n);
  controller.run(x.array().exp().matrix());
  residual(controller, r);
  double cost = r.squaredNorm();
  Eigen::MatrixXd jacobian(r.size(), n);
  double damping = 1e-3;
  WeightLearningResult result;
  result.updates = start.updates;
  result.iterations = start.iterations;
  for (int iteration = 0; iteration < params.lsq_max_iterations; ++iteration) {
    ++result.iterations;
    for (int j = 0; j < n; ++j) {  // forward differences, stepping inwards at a bound
      x_trial = x;
      const double h = x[j] + params.lsq_difference_step <= high ? params.lsq_difference_step
                                                                 : -params.lsq_difference_step;
      x_trial[j] += h;
      controller.run(x_trial.array().exp().matrix());
      residual(controller, r_step);
      jacobian.col(j) = (r_step - r) / h;
    }
    const Eigen::MatrixXd normal = jacobian.transpose() * jacobian;
    const Eigen::VectorXd gradient = jacobian.transpose() * r;
    bool accepted = false;
    for (int attempt = 0; attempt < 12 && !accepted; ++attempt) {
      Eigen::MatrixXd system = normal;
      system.diagonal() += damping * (normal.diagonal().array() + 1e-12).matrix();
      step = system.ldlt().solve(-gradient);
      x_trial = (x + step).cwiseMax(low).cwiseMin(high);
      controller.run(x_trial.array().exp().matrix());
      residual(controller, r_trial);
      const double trial_cost = r_trial.squaredNorm();
      if (trial_cost < cost) {
        const double decrease = (cost - trial_cost) / cost;
        x = x_trial;
        r = r_trial;
        cost = trial_cost;
        damping = std::max(damping / 3.0, 1e-9);
        accepted = true;
        ++result.updates;
        if (decrease < params.lsq_relative_tolerance) iteration = params.lsq_max_iterations;
      } else {
        damping *= 10.0;
      }
    }
    if (!accepted) break;  // no step lowers the residual: a minimum at this resolution
  }
  result.weights = x.array().exp().matrix();
  controller.run(result.weights);
  result.method = LearningMethod::LeastSquares;
  result.controller_runs = start.controller_runs + controller.runs() - runs_before;
  fillMetrics(controller, result);
  return result;
}

}  // namespace

std::string_view learningMethodName(LearningMethod method) {
  switch (method) {
    case LearningMethod::Seed:
      return "seed";
    case LearningMethod::Refined:
      return "refined";
    case LearningMethod::LeastSquares:
      return "least-squares";
  }
  return "seed";
}

std::optional<LearningMethod> learningMethodFromName(std::string_view name) {
  for (const LearningMethod method :
       {LearningMethod::Seed, LearningMethod::Refined, LearningMethod::LeastSquares}) {
    if (name == learningMethodName(method)) return method;
  }
  return std::nullopt;
}

WeightLearningResult learnJointWeights(TrackingController& controller,
                                       const WeightLearningParams& params) {
  if (params.max_iterations < 0 || params.max_updates_per_joint < 0 ||
      !(params.initial_weight > 0.0) || !(params.refine_min_weight > 0.0) ||
      !(params.refine_max_weight >= params.refine_min_weight) || !(params.refine_min_step > 0.0) ||
      params.refine_max_sweeps < 0 || !(params.refine_tracking_slack >= 0.0) ||
      params.lsq_max_iterations < 0 || !(params.lsq_difference_step > 0.0) ||
      !(params.lsq_relative_tolerance >= 0.0))
    throw std::invalid_argument("learnJointWeights: invalid parameters");
  WeightLearningResult seed = learnSeed(controller, params);
  if (params.method == LearningMethod::Seed) return seed;
  const auto start = std::make_shared<const WeightLearningResult>(std::move(seed));
  WeightLearningResult result = params.method == LearningMethod::Refined
                                    ? refine(controller, *start, params)
                                    : leastSquares(controller, *start, params);
  result.seed = start;
  return result;
}

}  // namespace mobimo::motor
