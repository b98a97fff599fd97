// Configuration-space helpers shared by the tree planners and the validators.
#include <mobimo/plan/planning_problem.hpp>

#include <cmath>

namespace mobimo::plan {

Eigen::VectorXd ConfigurationSpace::difference(const Eigen::VectorXd& a,
                                               const Eigen::VectorXd& b) const {
  Eigen::VectorXd d = b - a;
  for (int i = 0; i < dim(); ++i) {
    if (!wraps[static_cast<std::size_t>(i)]) continue;
    const double range = upper[i] - lower[i];
    d[i] = std::remainder(d[i], range);
  }
  return d;
}

double ConfigurationSpace::distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  return difference(a, b).norm();
}

std::pair<double, double> ConfigurationSpace::edgeCost(const Eigen::VectorXd& a,
                                                       const Eigen::VectorXd& b) const {
  const Eigen::VectorXd d = difference(a, b);
  double p = 0, r = 0;
  for (int i = 0; i < dim(); ++i) (prismatic[static_cast<std::size_t>(i)] ? p : r) += d[i] * d[i];
  return {std::sqrt(p), std::sqrt(r)};
}

void ConfigurationSpace::normalize(Eigen::VectorXd& q) const {
  for (int i = 0; i < dim(); ++i) {
    if (!wraps[static_cast<std::size_t>(i)]) continue;
    const double range = upper[i] - lower[i];
    double v = std::fmod(q[i] - lower[i], range);
    if (v < 0) v += range;
    q[i] = lower[i] + v;
  }
}

Eigen::VectorXd ConfigurationSpace::interpolate(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                                                double t) const {
  Eigen::VectorXd q = a + t * difference(a, b);
  normalize(q);
  return q;
}

bool ConfigurationSpace::inBounds(const Eigen::VectorXd& q) const {
  for (int i = 0; i < dim(); ++i) {
    if (wraps[static_cast<std::size_t>(i)]) continue;
    if (q[i] < lower[i] - 1e-9 || q[i] > upper[i] + 1e-9) return false;
  }
  return true;
}

double pathCost(const ConfigurationSpace& space, const std::vector<Eigen::VectorXd>& path) {
  double c = 0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const auto [p, r] = space.edgeCost(path[i - 1], path[i]);
    c += p + r;
  }
  return c;
}

int firstInvalidSegment(const PlanningProblem& problem, const std::vector<Eigen::VectorXd>& path,
                        double resolution) {
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!problem.is_valid(path[i])) return static_cast<int>(i == 0 ? 0 : i - 1);
    if (i == 0) continue;
    const double d = problem.space.distance(path[i - 1], path[i]);
    const int steps = static_cast<int>(std::ceil(d / resolution));
    for (int s = 1; s < steps; ++s)
      if (!problem.is_valid(
              problem.space.interpolate(path[i - 1], path[i], static_cast<double>(s) / steps)))
        return static_cast<int>(i - 1);
  }
  return -1;
}

}  // namespace mobimo::plan
