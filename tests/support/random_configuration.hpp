#pragma once
// Uniform random configurations inside joint limits, shared by the tests (continuous joints,
// which have infinite limits, are drawn in [-pi, pi]).
#include <mobimo/core/chain.hpp>
#include <mobimo/core/model.hpp>

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <random>

namespace mobimo::test_support {

inline Eigen::VectorXd randomConfiguration(const Eigen::VectorXd& lower,
                                           const Eigen::VectorXd& upper, std::mt19937_64& rng) {
  Eigen::VectorXd q(lower.size());
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    const double lo = std::isfinite(lower[i]) ? lower[i] : -std::numbers::pi;
    const double hi = std::isfinite(upper[i]) ? upper[i] : std::numbers::pi;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

inline Eigen::VectorXd randomConfiguration(const core::Model& model, std::mt19937_64& rng) {
  return randomConfiguration(model.lower_limits, model.upper_limits, rng);
}

inline Eigen::VectorXd randomConfiguration(const core::Chain& chain, std::mt19937_64& rng) {
  return randomConfiguration(chain.lowerLimits(), chain.upperLimits(), rng);
}

}  // namespace mobimo::test_support
