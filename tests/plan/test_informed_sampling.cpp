// Informed sampling: samples stay in the ellipsoid and are uniform.
#include <mobimo/plan/informed_sampling.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace mobimo;

TEST(InformedSampling, UniformBallRadius) {
  std::mt19937_64 rng(3);
  for (int n : {2, 3, 8}) {
    const int samples = 20000;
    int inner = 0, inner_faithful = 0;
    const double r = 0.8;
    for (int i = 0; i < samples; ++i) {
      const Eigen::VectorXd x = plan::sampleUnitBall(n, rng, true);
      EXPECT_LE(x.norm(), 1.0 + 1e-12);
      inner += x.norm() < r ? 1 : 0;
      inner_faithful += plan::sampleUnitBall(n, rng, false).norm() < r ? 1 : 0;
    }
    // uniform: P(|x| < r) = r^n; 5 sigma of the binomial
    const double p = std::pow(r, n);
    const double sigma = std::sqrt(p * (1 - p) / samples);
    EXPECT_NEAR(static_cast<double>(inner) / samples, p, 5 * sigma) << "n = " << n;
    // the reference rule (radius u) is not uniform: P = r
    EXPECT_NEAR(static_cast<double>(inner_faithful) / samples, r, 0.02) << "n = " << n;
  }
}

TEST(InformedSampling, SamplesStayInTheEllipsoidAndFillItUniformly) {
  std::mt19937_64 rng(5);
  for (int n : {2, 8}) {
    Eigen::VectorXd a = Eigen::VectorXd::Zero(n), b = Eigen::VectorXd::Zero(n);
    a[0] = -1.0, b[0] = 2.0;
    if (n > 1) b[1] = 1.0;
    const plan::InformedEllipsoid e(a, b);
    const double c_best = 1.3 * e.minimumCost();
    const int samples = 20000;
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(n);
    int inner = 0;
    const double c_inner = 0.5 * (c_best + e.minimumCost());
    for (int i = 0; i < samples; ++i) {
      const Eigen::VectorXd x = e.sample(c_best, rng);
      EXPECT_TRUE(e.contains(x, c_best));
      mean += x;
      inner += e.contains(x, c_inner) ? 1 : 0;
    }
    mean /= samples;
    EXPECT_LT((mean - 0.5 * (a + b)).norm(), 0.05) << "n = " << n;
    // uniform: the share inside a smaller confocal ellipsoid is the volume ratio
    const double p = e.volume(c_inner) / e.volume(c_best);
    const double sigma = std::sqrt(p * (1 - p) / samples);
    EXPECT_NEAR(static_cast<double>(inner) / samples, p, 5 * sigma) << "n = " << n;
  }
}
