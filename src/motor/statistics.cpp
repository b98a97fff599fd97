// Welch t-test, one-way ANOVA and Pearson correlation (Boost.Math distributions).
#include <mobimo/motor/statistics.hpp>

#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace mobimo::motor {

double mean(std::span<const double> x) {
  if (x.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  for (double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

double sampleVariance(std::span<const double> x) {
  if (x.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  const double m = mean(x);
  double sum = 0.0;
  for (double v : x) sum += (v - m) * (v - m);
  return sum / static_cast<double>(x.size() - 1);
}

double sampleStandardDeviation(std::span<const double> x) {
  return std::sqrt(sampleVariance(x));
}

double studentTwoSidedP(double t, double df) {
  if (!(df > 0.0)) throw std::invalid_argument("studentTwoSidedP: df must be > 0");
  if (std::isnan(t)) return std::numeric_limits<double>::quiet_NaN();
  if (std::isinf(t)) return 0.0;
  const boost::math::students_t_distribution<double> dist(df);
  return 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(t)));
}

TTestResult welchTTest(std::span<const double> a, std::span<const double> b) {
  if (a.size() < 2 || b.size() < 2)
    throw std::invalid_argument("welchTTest: each sample needs at least 2 values (got " +
                                std::to_string(a.size()) + " and " + std::to_string(b.size()) +
                                ")");
  TTestResult r;
  r.mean_a = mean(a);
  r.mean_b = mean(b);
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  const double va = sampleVariance(a) / na, vb = sampleVariance(b) / nb;
  const double diff = r.mean_a - r.mean_b;
  if (va + vb == 0.0) {
    r.df = na + nb - 2.0;
    r.t = diff == 0.0 ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), diff);
    r.p = diff == 0.0 ? 1.0 : 0.0;
    return r;
  }
  r.t = diff / std::sqrt(va + vb);
  r.df = (va + vb) * (va + vb) / (va * va / (na - 1.0) + vb * vb / (nb - 1.0));
  r.p = studentTwoSidedP(r.t, r.df);
  return r;
}

AnovaResult oneWayAnova(const std::vector<std::vector<double>>& groups) {
  if (groups.size() < 2) throw std::invalid_argument("oneWayAnova: needs at least 2 groups");
  double total = 0.0;
  size_t n = 0;
  for (const auto& g : groups) {
    if (g.empty()) throw std::invalid_argument("oneWayAnova: a group is empty");
    for (double v : g) total += v;
    n += g.size();
  }
  const size_t k = groups.size();
  if (n <= k) throw std::invalid_argument("oneWayAnova: needs more values than groups");
  const double grand = total / static_cast<double>(n);
  double ss_between = 0.0, ss_within = 0.0;
  for (const auto& g : groups) {
    const double m = mean(g);
    ss_between += static_cast<double>(g.size()) * (m - grand) * (m - grand);
    for (double v : g) ss_within += (v - m) * (v - m);
  }
  AnovaResult r;
  r.df_between = static_cast<double>(k - 1);
  r.df_within = static_cast<double>(n - k);
  const double ms_between = ss_between / r.df_between, ms_within = ss_within / r.df_within;
  if (ms_within == 0.0) {
    r.f = ms_between == 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
    r.p = ms_between == 0.0 ? 1.0 : 0.0;
    return r;
  }
  r.f = ms_between / ms_within;
  const boost::math::fisher_f_distribution<double> dist(r.df_between, r.df_within);
  r.p = boost::math::cdf(boost::math::complement(dist, r.f));
  return r;
}

CorrelationResult pearsonCorrelation(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size() || x.size() < 3)
    throw std::invalid_argument("pearsonCorrelation: needs two samples of the same size >= 3");
  CorrelationResult r;
  r.n = static_cast<int>(x.size());
  r.df = r.n - 2.0;
  const double mx = mean(x), my = mean(y);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (sxx == 0.0 || syy == 0.0) return r;
  r.r = std::clamp(sxy / std::sqrt(sxx * syy), -1.0, 1.0);
  if (std::abs(r.r) == 1.0) {
    r.t = std::copysign(std::numeric_limits<double>::infinity(), r.r);
    r.p = 0.0;
    return r;
  }
  r.t = r.r * std::sqrt(r.df / (1.0 - r.r * r.r));
  r.p = studentTwoSidedP(r.t, r.df);
  return r;
}

}  // namespace mobimo::motor
