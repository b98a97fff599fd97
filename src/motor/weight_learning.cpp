// Joint-weight learning, seed Algorithms 1-2.
#include <mobimo/motor/weight_learning.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mobimo::motor {

WeightLearningResult learnJointWeights(TrackingController& controller,
                                       const WeightLearningParams& params) {
  if (params.max_iterations < 0 || !(params.min_weight > 0.0) ||
      !(params.max_weight >= params.min_weight))
    throw std::invalid_argument("learnJointWeights: invalid parameters");
  const int n = kUpperBodyDof;
  // Alg. 1 line 1: initJointWeights
  Eigen::VectorXd w = Eigen::VectorXd::Constant(n, params.initial_weight);
  Eigen::VectorXd grad = Eigen::VectorXd::Constant(n, params.initial_gradient);
  Eigen::VectorXd inc = Eigen::VectorXd::Constant(n, params.initial_increment);
  Eigen::VectorXd previous = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  const int runs_before = controller.runs();
  controller.run(w);
  bool stale = false;  // w changed since the last run
  WeightLearningResult result;
  for (int iteration = 0; iteration < params.max_iterations; ++iteration) {
    ++result.iterations;
    bool changed = false;
    for (int joint = 0; joint < n; ++joint) {
      for (int updates = 0;; ++updates) {
        if (stale) {  // Alg. 1 line 5: runControlJWDLS
          controller.run(w);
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
        const double next =
            std::clamp(w[joint] + grad[joint] * inc[joint], params.min_weight, params.max_weight);
        if (next == w[joint]) break;  // pinned at a bound: nothing left to try
        w[joint] = next;
        stale = changed = true;
        ++result.updates;
      }
    }
    if (!changed) break;  // a sweep without updates: every later sweep is identical
  }
  if (stale) controller.run(w);
  result.weights = w;
  result.controller_runs = controller.runs() - runs_before;
  result.tracking_error_m = controller.meanTrackingError();
  result.joint_rmse_rad = controller.totalJointRmse();
  result.joint_rmse = controller.jointRmse();
  return result;
}

}  // namespace mobimo::motor
