// Joint-weight learning, seed Algorithms 1-2, and the optional refinement.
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

}  // namespace

std::string_view learningMethodName(LearningMethod method) {
  return method == LearningMethod::Seed ? "seed" : "refined";
}

std::optional<LearningMethod> learningMethodFromName(std::string_view name) {
  if (name == "seed") return LearningMethod::Seed;
  if (name == "refined") return LearningMethod::Refined;
  return std::nullopt;
}

WeightLearningResult learnJointWeights(TrackingController& controller,
                                       const WeightLearningParams& params) {
  if (params.max_iterations < 0 || params.max_updates_per_joint < 0 ||
      !(params.initial_weight > 0.0) || !(params.refine_min_weight > 0.0) ||
      !(params.refine_max_weight >= params.refine_min_weight) || !(params.refine_min_step > 0.0) ||
      params.refine_max_sweeps < 0 || !(params.refine_tracking_slack >= 0.0))
    throw std::invalid_argument("learnJointWeights: invalid parameters");
  WeightLearningResult seed = learnSeed(controller, params);
  if (params.method == LearningMethod::Seed) return seed;
  const auto start = std::make_shared<const WeightLearningResult>(std::move(seed));
  WeightLearningResult result = refine(controller, *start, params);
  result.seed = start;
  return result;
}

}  // namespace mobimo::motor
