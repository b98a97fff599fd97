#pragma once
// Group statistics for the joint-weight study: Welch's t-test, one-way ANOVA and Pearson
// correlation, with p-values from Boost.Math's Student t and Fisher F distributions.
#include <span>
#include <vector>

namespace mobimo::motor {

/// Sample mean; NaN for an empty sample.
double mean(std::span<const double> x);
/// Sample variance with n - 1 in the denominator; NaN for fewer than 2 values.
double sampleVariance(std::span<const double> x);
/// Sample standard deviation (sqrt of sampleVariance).
double sampleStandardDeviation(std::span<const double> x);

/// Two-sided p-value of a Student t statistic with df (> 0) degrees of freedom.
double studentTwoSidedP(double t, double df);

struct TTestResult {
  double t = 0.0;   ///< (mean a - mean b) / sqrt(var a / n_a + var b / n_b)
  double df = 0.0;  ///< Welch-Satterthwaite degrees of freedom
  double p = 1.0;   ///< two-sided
  double mean_a = 0.0, mean_b = 0.0;
};
/// Welch's unequal-variance t-test of a against b (each at least 2 values; throws
/// std::invalid_argument otherwise). Two constant samples: t = +-inf and p = 0 when the means
/// differ, t = 0 and p = 1 when they are equal (df = n_a + n_b - 2).
TTestResult welchTTest(std::span<const double> a, std::span<const double> b);

struct AnovaResult {
  double f = 0.0;           ///< between-group mean square / within-group mean square
  double df_between = 0.0;  ///< k - 1
  double df_within = 0.0;   ///< N - k
  double p = 1.0;           ///< upper tail of F(df_between, df_within)
};
/// One-way ANOVA over k >= 2 groups with N > k values in total, each group non-empty; throws
/// std::invalid_argument otherwise. Zero within-group variance: F = +inf, p = 0 (or F = 0, p = 1
/// when all means are equal too).
AnovaResult oneWayAnova(const std::vector<std::vector<double>>& groups);

struct CorrelationResult {
  double r = 0.0;   ///< Pearson correlation coefficient
  double t = 0.0;   ///< r sqrt((n - 2) / (1 - r^2))
  double df = 0.0;  ///< n - 2
  double p = 1.0;   ///< two-sided
  int n = 0;
};
/// Pearson correlation of paired samples (same size >= 3; throws std::invalid_argument
/// otherwise). A constant sample gives r = 0, p = 1.
CorrelationResult pearsonCorrelation(std::span<const double> x, std::span<const double> y);

}  // namespace mobimo::motor
