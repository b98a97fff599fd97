// Welch t-test, one-way ANOVA and Pearson correlation against values computed by hand.
#include <mobimo/motor/statistics.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace mobimo::motor {
namespace {

TEST(MotorStatistics, StudentTailMatchesTheTable) {
  // t-table critical values of the two-sided 5 % level
  EXPECT_NEAR(studentTwoSidedP(2.228139, 10.0), 0.05, 1e-6);
  EXPECT_NEAR(studentTwoSidedP(-2.570582, 5.0), 0.05, 1e-6);
  EXPECT_NEAR(studentTwoSidedP(1.959964, 1e7), 0.05, 1e-6);  // normal limit
  EXPECT_DOUBLE_EQ(studentTwoSidedP(0.0, 3.0), 1.0);
}

TEST(MotorStatistics, WelchEqualVariances) {
  // means 3 and 5, variances 2.5 and 2.5: se = sqrt(2.5/5 + 2.5/5) = 1, t = -2,
  // df = (0.5 + 0.5)^2 / (0.25/4 + 0.25/4) = 8; P(|T_8| > 2) = 0.080516 (integral of the density)
  const double a[] = {1, 2, 3, 4, 5}, b[] = {3, 4, 5, 6, 7};
  const TTestResult r = welchTTest(a, b);
  EXPECT_DOUBLE_EQ(r.mean_a, 3.0);
  EXPECT_DOUBLE_EQ(r.mean_b, 5.0);
  EXPECT_NEAR(r.t, -2.0, 1e-12);
  EXPECT_NEAR(r.df, 8.0, 1e-12);
  EXPECT_NEAR(r.p, 0.0805162, 1e-6);
}

TEST(MotorStatistics, WelchUnequalVariances) {
  // var a = 5/3, var b = 20/3, n = 4: va = 5/12, vb = 5/3, t = -2.5 / sqrt(25/12) = -sqrt(3),
  // df = (25/12)^2 / ((5/12)^2/3 + (5/3)^2/3) = 75/17 = 4.411765; p = 0.151581
  const double a[] = {1, 2, 3, 4}, b[] = {2, 4, 6, 8};
  const TTestResult r = welchTTest(a, b);
  EXPECT_NEAR(r.t, -std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(r.df, 75.0 / 17.0, 1e-12);
  EXPECT_NEAR(r.p, 0.1515805, 1e-6);
  // swapping the samples flips t only
  const TTestResult s = welchTTest(b, a);
  EXPECT_NEAR(s.t, std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(s.p, r.p, 1e-15);
}

TEST(MotorStatistics, WelchDegenerateAndBadInput) {
  const double a[] = {1, 1, 1}, b[] = {2, 2}, c[] = {1, 1};
  const TTestResult r = welchTTest(a, b);
  EXPECT_TRUE(std::isinf(r.t));
  EXPECT_DOUBLE_EQ(r.p, 0.0);
  EXPECT_DOUBLE_EQ(welchTTest(a, c).p, 1.0);
  const double one[] = {1};
  EXPECT_THROW(welchTTest(one, b), std::invalid_argument);
}

TEST(MotorStatistics, AnovaTextbookExample) {
  // The textbook example of one-way ANOVA (Wikipedia "One-way analysis of variance"):
  // means 5, 9, 10, grand mean 8; SSB = 6 (9 + 1 + 4) = 84, SSW = 68; F = 42 / (68/15) = 9.2647
  // with (2, 15) degrees of freedom; p = 0.0023988 (integral of the F density)
  const AnovaResult r =
      oneWayAnova({{6, 8, 4, 5, 3, 4}, {8, 12, 9, 11, 6, 8}, {13, 9, 11, 8, 7, 12}});
  EXPECT_NEAR(r.f, 42.0 / (68.0 / 15.0), 1e-12);
  EXPECT_DOUBLE_EQ(r.df_between, 2.0);
  EXPECT_DOUBLE_EQ(r.df_within, 15.0);
  EXPECT_NEAR(r.p, 0.0023988, 1e-6);
  EXPECT_THROW(oneWayAnova({{1, 2}}), std::invalid_argument);
  EXPECT_THROW(oneWayAnova({{1}, {2}}), std::invalid_argument);
}

TEST(MotorStatistics, AnovaOfTwoGroupsIsTheSquaredPooledT) {
  // with two groups F equals the square of the pooled-variance t; equal variances and sizes
  // make Welch's t the pooled t: t = -2, so F = 4 and the p-values agree
  const AnovaResult r = oneWayAnova({{1, 2, 3, 4, 5}, {3, 4, 5, 6, 7}});
  EXPECT_NEAR(r.f, 4.0, 1e-12);
  EXPECT_NEAR(r.p, 0.0805162, 1e-6);
}

TEST(MotorStatistics, PearsonByHand) {
  // x = 1..5, y = 2 4 5 4 5: sxy = 6, sxx = 10, syy = 6, r = 6 / sqrt(60) = 0.774597,
  // t = r sqrt(3 / (1 - r^2)) = 2.121320, df = 3, p = 0.124027
  const double x[] = {1, 2, 3, 4, 5}, y[] = {2, 4, 5, 4, 5};
  const CorrelationResult r = pearsonCorrelation(x, y);
  EXPECT_NEAR(r.r, 6.0 / std::sqrt(60.0), 1e-12);
  EXPECT_NEAR(r.t, 2.1213203, 1e-6);
  EXPECT_DOUBLE_EQ(r.df, 3.0);
  EXPECT_NEAR(r.p, 0.1240271, 1e-6);
  const double z[] = {5, 4, 3, 2, 1};
  EXPECT_NEAR(pearsonCorrelation(x, z).r, -1.0, 1e-12);
  EXPECT_DOUBLE_EQ(pearsonCorrelation(x, z).p, 0.0);
  EXPECT_THROW(pearsonCorrelation(x, std::span<const double>(y, 4)), std::invalid_argument);
}

}  // namespace
}  // namespace mobimo::motor
