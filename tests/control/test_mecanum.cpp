// Eq. A.1 against hand-computed wheel vectors, the forward/inverse round trip and the limit.
#include <mobimo/control/mecanum.hpp>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <random>

namespace mc = mobimo::control;

TEST(Mecanum, KnownWheelVectors) {
  const mc::MecanumParams p{0.1, 0.25, 0.35, 1.4};  // r, a, b: a + b = 0.6
  // forward 1 m/s: every wheel at v / r = 10 rad/s
  EXPECT_TRUE(mc::wheelSpeeds(p, {1, 0, 0}).isApprox(Eigen::Vector4d(10, 10, 10, 10)));
  // sideways 1 m/s: the rows' y signs (+, -, +, -)
  EXPECT_TRUE(mc::wheelSpeeds(p, {0, 1, 0}).isApprox(Eigen::Vector4d(10, -10, 10, -10)));
  // turning 1 rad/s: (a + b) / r = 6 rad/s with signs (+, -, -, +)
  EXPECT_TRUE(mc::wheelSpeeds(p, {0, 0, 1}).isApprox(Eigen::Vector4d(6, -6, -6, 6)));
  // linear in the twist
  EXPECT_TRUE(mc::wheelSpeeds(p, {0.5, -0.2, 0.3})
                  .isApprox(Eigen::Vector4d(5 - 2 + 1.8, 5 + 2 - 1.8, 5 - 2 - 1.8, 5 + 2 + 1.8)));
}

TEST(Mecanum, ForwardInverseRoundTrip) {
  const mc::MecanumParams p;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d t(u(rng), u(rng), u(rng));
    EXPECT_LT((mc::baseTwist(p, mc::wheelSpeeds(p, t)) - t).norm(), 1e-12);
  }
  // inconsistent wheel speeds: the least-squares twist (normal equations of Eq. A.1's matrix)
  Eigen::Matrix<double, 4, 3> m;
  const double ab = p.half_track + p.half_wheelbase;
  m << 1, 1, ab, 1, -1, -ab, 1, 1, -ab, 1, -1, ab;
  m /= p.wheel_radius;
  const Eigen::Vector4d w(3, -1, 2, 5);
  const Eigen::Vector3d ls = (m.transpose() * m).ldlt().solve(m.transpose() * w);
  EXPECT_LT((mc::baseTwist(p, w) - ls).norm(), 1e-12);
}

TEST(Mecanum, LimitKeepsDirectionAndCapsEveryWheel) {
  const mc::MecanumParams p;
  Eigen::Vector3d t(2.0, 1.0, 0.5);
  const Eigen::Vector3d before = t;
  const double s = mc::limitTwist(p, t);
  EXPECT_LT(s, 1.0);
  EXPECT_NEAR(mc::wheelSpeeds(p, t).cwiseAbs().maxCoeff() * p.wheel_radius, 1.4, 1e-12);
  EXPECT_LT((t - s * before).norm(), 1e-12);
  Eigen::Vector3d slow(0.2, 0, 0);
  EXPECT_EQ(mc::limitTwist(p, slow), 1.0);
  // pure forward motion reaches exactly the base's 1.4 m/s
  Eigen::Vector3d fast(3.0, 0, 0);
  mc::limitTwist(p, fast);
  EXPECT_NEAR(fast.x(), 1.4, 1e-12);
}
