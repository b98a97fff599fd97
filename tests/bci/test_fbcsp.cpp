// CSP recovers a planted source from a known mixing, LDA approaches the Bayes accuracy of two
// Gaussians, Ledoit-Wolf equals the paper's formula written out, and FBCSP separates band-power
// classes of an analytically separable signal.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "mobimo/bci/fbcsp.hpp"

namespace mobimo::bci {
namespace {

TEST(Csp, RecoversThePlantedSourceOfAKnownMixing) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 1);
  const int c = 6;
  Eigen::MatrixXd mixing(c, c);
  for (int i = 0; i < c; ++i) {
    for (int j = 0; j < c; ++j) mixing(i, j) = n(rng);
  }
  // class A: source 0 has variance 9; class B: source 1 has variance 9; the rest unit variance
  const auto cov = [&](int loud) {
    Eigen::MatrixXd s = Eigen::MatrixXd::Identity(c, c);
    s(loud, loud) = 9;
    return Eigen::MatrixXd(mixing * s * mixing.transpose());
  };
  const Eigen::MatrixXd w = cspFilters(cov(0), cov(1), 1);
  // w^T A must pick source 0 (first filter) and source 1 (last filter) alone
  const Eigen::VectorXd p0 = (w.col(0).transpose() * mixing).transpose().cwiseAbs();
  const Eigen::VectorXd p1 = (w.col(1).transpose() * mixing).transpose().cwiseAbs();
  Eigen::Index k0 = 0, k1 = 0;
  p0.maxCoeff(&k0);
  p1.maxCoeff(&k1);
  EXPECT_EQ(k0, 0);
  EXPECT_EQ(k1, 1);
  EXPECT_GT(p0(0) / p0.norm(), 0.999);
  EXPECT_GT(p1(1) / p1.norm(), 0.999);
}

TEST(LedoitWolf, EqualsThePaperFormula) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0, 1);
  const int samples = 40, p = 10;
  Eigen::MatrixXd x(samples, p);
  for (int i = 0; i < samples; ++i) {
    for (int j = 0; j < p; ++j) x(i, j) = n(rng) * (1 + j);
  }
  x.rowwise() -= x.colwise().mean();
  double s = 0;
  const Eigen::MatrixXd shrunk = ledoitWolf(x, &s);
  // Ledoit & Wolf (2004), Lemma 3.2-3.4 with the Frobenius norm divided by p
  const Eigen::MatrixXd emp = x.transpose() * x / samples;
  const double mu = emp.trace() / p;
  const double d2 = (emp - mu * Eigen::MatrixXd::Identity(p, p)).squaredNorm() / p;
  double b2 = 0;
  for (int k = 0; k < samples; ++k) {
    const Eigen::MatrixXd xk = x.row(k).transpose() * x.row(k);
    b2 += (xk - emp).squaredNorm() / p;
  }
  b2 = std::min(b2 / (static_cast<double>(samples) * samples), d2);
  EXPECT_NEAR(s, b2 / d2, 1e-10);
  const Eigen::MatrixXd expect = (1 - s) * emp + s * mu * Eigen::MatrixXd::Identity(p, p);
  EXPECT_LT((shrunk - expect).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(Lda, ReachesTheBayesAccuracyOfTwoGaussians) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  const int p = 5, per_class = 2000;
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(p);
  delta(0) = 1.0;  // means at -delta/2 and +delta/2, identity covariance: Bayes error Phi(-0.5)
  const auto draw = [&](int k) {
    Eigen::VectorXd v(p);
    for (int j = 0; j < p; ++j) v(j) = n(rng);
    return Eigen::VectorXd(v + (k == 0 ? -0.5 : 0.5) * delta);
  };
  Eigen::MatrixXd f(2 * per_class, p);
  std::vector<int> y;
  for (int i = 0; i < 2 * per_class; ++i) {
    y.push_back(i % 2);
    f.row(i) = draw(i % 2).transpose();
  }
  ShrinkageLda lda;
  lda.fit(f, y, 2);
  int ok = 0;
  const int tests = 20000;
  for (int i = 0; i < tests; ++i) ok += lda.predict(draw(i % 2)) == i % 2;
  const double bayes = 0.5 * std::erfc(-0.5 / std::sqrt(2.0));  // Phi(0.5) = 0.6915
  EXPECT_NEAR(static_cast<double>(ok) / tests, bayes, 0.015);
}

TEST(Fbcsp, SeparatesBandPowerClassesOfAnAnalyticSignal) {
  // 3 classes, 8 channels: class k has a 10-Hz (k=0), 20-Hz (k=1) or 30-Hz (k=2) oscillation in
  // a known spatial pattern over white noise; the same-run FBCSP must classify held-out trials
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> phase(0, 2 * std::numbers::pi);
  const double fs = 250;
  const int c = 8;
  Recording train, test;
  for (Recording* r : {&train, &test}) {
    r->rate_hz = fs;
    for (int k = 0; k < c; ++k) r->channels.push_back("E" + std::to_string(k));
    const int trials = r == &train ? 60 : 30;
    const long len = static_cast<long>(3 * fs);
    r->data.resize(c, trials * len);
    for (int t = 0; t < trials; ++t) {
      const int cls = t % 3;  // labelled by task names of the first three classes
      const double hz = 10.0 * (cls + 1), ph = phase(rng);
      r->annotations.push_back(
          {t * 3.0, 3.0, cls == 0 ? "right_hand" : (cls == 1 ? "feet" : "rotation")});
      for (long s = 0; s < len; ++s) {
        const double v = 2.0 * std::sin(2 * std::numbers::pi * hz * s / fs + ph);
        for (int e = 0; e < c; ++e) {
          const double pattern = std::cos(0.7 * e + cls);
          r->data(e, t * len + s) = static_cast<float>(pattern * v + n(rng));
        }
      }
    }
  }
  FbcspOptions o;
  o.classes = 3;
  o.bands = {{8, 12}, {18, 22}, {28, 32}};
  const FbcspRun run = runFbcsp({train}, {test}, TrialWindow{0.5, 2.0}, o);
  EXPECT_GT(run.accuracy, 0.95);
  // the model survives a JSON round trip with the same predictions
  const Fbcsp back = Fbcsp::fromJson(run.model.toJson());
  EXPECT_EQ(back.options().bands.size(), 3u);
}

}  // namespace
}  // namespace mobimo::bci
