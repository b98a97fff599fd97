#pragma once
// Informed sampling (Gammell et al. 2014; seed Eqs. 5.1-5.4): uniform samples in the prolate
// hyper-ellipsoid of configurations that can improve a solution of cost c_best.
#include <Eigen/Core>

#include <random>

namespace mobimo::plan {

/// A point in the unit n-ball. uniform = true: Gaussian direction, radius u^(1/n) (uniform in the
/// ball); false: radius u (the reference code's rule, denser near the centre).
Eigen::VectorXd sampleUnitBall(int n, std::mt19937_64& rng, bool uniform = true);

/// The ellipsoid {x : |x - a| + |x - b| <= c_best} with foci a, b (dim n) (Eqs. 5.1-5.4).
class InformedEllipsoid {
 public:
  InformedEllipsoid(const Eigen::VectorXd& focus_a, const Eigen::VectorXd& focus_b);
  /// c_min = |b - a| (the seed's c_HS).
  double minimumCost() const { return c_min_; }
  /// Eq. 5.1: R L x_ball + centre for c_best (>= c_min; clamped to it).
  Eigen::VectorXd sample(double c_best, std::mt19937_64& rng, bool uniform = true) const;
  /// True when |x - a| + |x - b| <= c_best (+ 1e-9).
  bool contains(const Eigen::VectorXd& x, double c_best) const;
  /// Lebesgue measure of the ellipsoid for c_best.
  double volume(double c_best) const;

 private:
  Eigen::VectorXd a_, b_, centre_;
  Eigen::MatrixXd rotation_;  ///< Eq. 5.2
  double c_min_ = 0.0;
};

}  // namespace mobimo::plan
