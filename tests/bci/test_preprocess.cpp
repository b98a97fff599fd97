// Preprocessing against independent truths: the Butterworth magnitude formula, pandas' adjusted
// EWM written as explicit weighted sums, a resampled sinusoid, and block-size invariance.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "mobimo/bci/preprocess.hpp"

namespace mobimo::bci {
namespace {

TEST(Bandpass, MatchesTheButterworthMagnitudeAndFiltersASine) {
  const double fs = 250, lo = 4, hi = 38;
  const BandpassFilter f(1, fs, lo, hi, 4);
  // bilinear Butterworth: |H|^2 = 1/(1 + (tan(w/2)/tan(wc/2))^(2n)) for the low-pass and
  // 1/(1 + (tan(wc/2)/tan(w/2))^(2n)) for the high-pass
  const auto warp = [&](double hz) { return std::tan(std::numbers::pi * hz / fs); };
  for (const double hz : {1.0, 2.0, 4.0, 8.0, 12.0, 20.0, 38.0, 50.0, 80.0, 120.0}) {
    const double lp = 1 / std::sqrt(1 + std::pow(warp(hz) / warp(hi), 8));
    const double hp = 1 / std::sqrt(1 + std::pow(warp(lo) / warp(hz), 8));
    EXPECT_NEAR(f.magnitude(hz), lp * hp, 1e-6) << hz;
  }
  // a 60-Hz sine is attenuated by the formula's factor (steady state)
  BandpassFilter g(1, fs, lo, hi, 4);
  Eigen::MatrixXf x(1, 5000);
  for (long t = 0; t < x.cols(); ++t)
    x(0, t) = static_cast<float>(std::sin(2 * std::numbers::pi * 60 * t / fs));
  g.process(x);
  const double rms = std::sqrt(x.rightCols(2500).array().square().mean());
  EXPECT_NEAR(rms * std::sqrt(2.0), f.magnitude(60), 0.01 * f.magnitude(60) + 1e-4);
}

TEST(Standardizer, EqualsPandasAdjustedEwmWrittenOut) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(5.0, 3.0);
  const int len = 400;
  const double alpha = 0.05;  // larger than 1e-3 so the weights matter within 400 samples
  Eigen::MatrixXf x(2, len);
  for (long t = 0; t < len; ++t) {
    x(0, t) = static_cast<float>(n(rng));
    x(1, t) = static_cast<float>(100 + 10 * n(rng));
  }
  Eigen::MatrixXf y = x;
  ExponentialStandardizer s(2, alpha, 1e-4);
  s.process(y.leftCols(123));
  s.process(y.rightCols(len - 123));
  for (int c = 0; c < 2; ++c) {
    std::vector<double> mean(len), dm(len);
    for (int t = 0; t < len; ++t) {
      double num = 0, den = 0;
      for (int i = 0; i <= t; ++i) {
        const double w = std::pow(1 - alpha, t - i);
        num += w * x(c, i);
        den += w;
      }
      mean[static_cast<std::size_t>(t)] = num / den;
      dm[static_cast<std::size_t>(t)] = x(c, t) - mean[static_cast<std::size_t>(t)];
    }
    for (int t = 0; t < len; t += 7) {
      double num = 0, den = 0;
      for (int i = 0; i <= t; ++i) {
        const double w = std::pow(1 - alpha, t - i);
        num += w * dm[static_cast<std::size_t>(i)] * dm[static_cast<std::size_t>(i)];
        den += w;
      }
      const double expected =
          dm[static_cast<std::size_t>(t)] / std::max(1e-4, std::sqrt(num / den));
      EXPECT_NEAR(y(c, t), expected, 1e-3 * std::max(1.0, std::abs(expected))) << c << " " << t;
    }
  }
}

TEST(Resampler, HalvesTheRateOfASineAndFollowsItsPhase) {
  const double from = 500, to = 250, hz = 10;
  Eigen::MatrixXf x(1, 5000);
  for (long t = 0; t < x.cols(); ++t)
    x(0, t) = static_cast<float>(std::sin(2 * std::numbers::pi * hz * t / from));
  const Eigen::MatrixXf y = Resampler::resample(x, from, to);
  ASSERT_EQ(y.cols(), 2500);
  double worst = 0;
  for (long t = 100; t < 2400; ++t) {
    worst = std::max(worst, std::abs(y(0, t) - std::sin(2 * std::numbers::pi * hz * t / to)));
  }
  EXPECT_LT(worst, 0.01);
  // 975 -> 250 Hz (a channel of the shared BDF): ratio 10/39
  const Resampler r(1, 975, 250);
  EXPECT_EQ(r.up(), 10);
  EXPECT_EQ(r.down(), 39);
}

TEST(Preprocessor, AnySplitIntoBlocksGivesTheSameOutput) {
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0.0f, 20.0f);
  const std::vector<std::string> names = {"Fz", "C3", "Cz", "C4"};
  Eigen::MatrixXf x(4, 3000);
  for (long t = 0; t < x.cols(); ++t) {
    for (int c = 0; c < 4; ++c) x(c, t) = n(rng);
  }
  PreprocessOptions o;
  o.channels = {"C4", "C3"};
  o.rate_hz = 250;
  for (const double in_rate : {250.0, 500.0}) {
    Preprocessor whole(names, in_rate, o);
    const Eigen::MatrixXf a = whole.process(x);
    Preprocessor parts(names, in_rate, o);
    Eigen::MatrixXf b(2, 0);
    std::uniform_int_distribution<long> len(1, 97);
    for (long at = 0; at < x.cols();) {
      const long k = std::min(x.cols() - at, len(rng));
      const Eigen::MatrixXf y = parts.process(x.middleCols(at, k));
      Eigen::MatrixXf cat(2, b.cols() + y.cols());
      cat << b, y;
      b = cat;
      at += k;
    }
    ASSERT_EQ(a.cols(), b.cols());
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-4);
    EXPECT_EQ(whole.channels(), (std::vector<std::string>{"C4", "C3"}));
  }
  EXPECT_THROW(Preprocessor(names, 250,
                            [] {
                              PreprocessOptions p;
                              p.channels = {"Oz"};
                              return p;
                            }()),
               std::invalid_argument);
}

}  // namespace
}  // namespace mobimo::bci
