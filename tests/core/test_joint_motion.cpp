// The FK step's shortcuts against plain Eigen and libm: polynomial sin/cos, the signed
// permutation shortcut, and the fused joint-motion step.
#include "../../src/core/joint_motion.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>

using namespace mobimo::core;

namespace {

TEST(FastSinCos, MatchesLibmToAFewUlpsOverTheWorkingRange) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> angle(-60.0, 60.0);
  double worst = 0.0;
  for (int i = 0; i < 1000000; ++i) {
    const double x = angle(rng);
    double s = 0, c = 0;
    detail::fastSinCos(x, s, c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  EXPECT_LT(worst, 1e-15);
  // quadrant boundaries, zero, and the libm fallback beyond |x| = 1e5
  for (const double x : {0.0, -0.0, M_PI / 4, -M_PI / 4, M_PI / 2, M_PI, -M_PI, 3 * M_PI / 4,
                         1e5 - 1, 1e5 + 1, -2e7}) {
    double s = 0, c = 0;
    detail::fastSinCos(x, s, c);
    EXPECT_NEAR(s, std::sin(x), 4e-16 * std::max(1.0, std::abs(x) / 1e4)) << x;
    EXPECT_NEAR(c, std::cos(x), 4e-16 * std::max(1.0, std::abs(x) / 1e4)) << x;
  }
  double s = 0, c = 0;
  detail::fastSinCos(std::numeric_limits<double>::quiet_NaN(), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}

TEST(RotationShortcut, RecognisesSignedPermutationsOnly) {
  const RotationShortcut identity = classifyRotation(Eigen::Matrix3d::Identity());
  EXPECT_TRUE(identity.is_permutation);
  const RotationShortcut quarter = classifyRotation(rotationFromRpy(M_PI / 2, 0, 0));
  ASSERT_TRUE(quarter.is_permutation);  // cos(pi/2) = 6e-17 counts as 0
  EXPECT_EQ(quarter.perm[1], 2);
  EXPECT_EQ(quarter.sign[2], -1.0);
  EXPECT_FALSE(classifyRotation(rotationFromRpy(0.3, 0, 0)).is_permutation);
  EXPECT_FALSE(classifyRotation(rotationFromRpy(M_PI / 2, 1e-9, 0)).is_permutation);
}

TEST(ComposeJointMotion, EqualsTheEigenProduct) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-3, 3);
  const auto random_transform = [&] {
    return Transform{rotationFromRpy(u(rng), u(rng), u(rng)),
                     Eigen::Vector3d(u(rng), u(rng), u(rng))};
  };
  for (int i = 0; i < 2000; ++i) {
    const Transform parent = random_transform();
    Transform fixed = random_transform();
    if (i % 2 == 0)  // every other case a signed permutation, as robots have
      fixed.rotation = rotationFromRpy(M_PI / 2 * (i % 4), -M_PI / 2, M_PI * (i % 3));
    const RotationShortcut shortcut = classifyRotation(fixed.rotation);
    const double value = u(rng);
    for (const JointType type : {JointType::Revolute, JointType::Prismatic}) {
      Transform motion;
      if (type == JointType::Revolute)
        motion.rotation = Eigen::AngleAxisd(value, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      else
        motion.translation.z() = value;
      const Transform expected = parent * fixed * motion;
      Transform out;
      detail::composeJointMotion(parent, fixed, shortcut, type, value, out);
      EXPECT_LT((out.rotation - expected.rotation).cwiseAbs().maxCoeff(), 1e-14);
      EXPECT_LT((out.translation - expected.translation).cwiseAbs().maxCoeff(), 1e-14);
    }
    Transform product;
    detail::composeTransforms(parent, fixed, product);
    const Transform expected = parent * fixed;
    EXPECT_LT((product.rotation - expected.rotation).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((product.translation - expected.translation).cwiseAbs().maxCoeff(), 1e-14);
  }
}

}  // namespace
