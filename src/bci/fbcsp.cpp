#include "mobimo/bci/fbcsp.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mobimo/bci/preprocess.hpp"

namespace mobimo::bci {

Eigen::MatrixXd ledoitWolf(const Eigen::MatrixXd& x, double* shrinkage_out) {
  const double n = static_cast<double>(x.rows());
  const long p = x.cols();
  if (x.rows() < 2) throw std::invalid_argument("Ledoit-Wolf needs at least two samples");
  const Eigen::MatrixXd s = x.transpose() * x / n;
  const double mu = s.trace() / static_cast<double>(p);
  const Eigen::MatrixXd x2 = x.array().square().matrix();
  const double beta_sum = (x2.transpose() * x2).sum();
  const double delta_sum = (x.transpose() * x).array().square().sum() / (n * n);
  double beta = (beta_sum / n - delta_sum) / (static_cast<double>(p) * n);
  double delta =
      (delta_sum - 2 * mu * s.trace() + static_cast<double>(p) * mu * mu) / static_cast<double>(p);
  beta = std::min(beta, delta);
  const double shrink = beta <= 0 || delta <= 0 ? 0.0 : beta / delta;
  if (shrinkage_out != nullptr) *shrinkage_out = shrink;
  Eigen::MatrixXd out = (1 - shrink) * s;
  out.diagonal().array() += shrink * mu;
  return out;
}

void ShrinkageLda::fit(const Eigen::MatrixXd& f, const std::vector<int>& labels, int classes) {
  const long n = f.rows(), p = f.cols();
  if (n != static_cast<long>(labels.size())) throw std::invalid_argument("LDA: labels size");
  Eigen::MatrixXd means = Eigen::MatrixXd::Zero(classes, p);
  std::vector<int> count(static_cast<std::size_t>(classes), 0);
  for (long i = 0; i < n; ++i) {
    means.row(labels[static_cast<std::size_t>(i)]) += f.row(i);
    ++count[static_cast<std::size_t>(labels[static_cast<std::size_t>(i)])];
  }
  for (int k = 0; k < classes; ++k) {
    if (count[static_cast<std::size_t>(k)] == 0)
      throw std::invalid_argument("LDA: a class has no trials");
    means.row(k) /= count[static_cast<std::size_t>(k)];
  }
  Eigen::MatrixXd centred(n, p);
  for (long i = 0; i < n; ++i)
    centred.row(i) = f.row(i) - means.row(labels[static_cast<std::size_t>(i)]);
  const Eigen::MatrixXd cov = ledoitWolf(centred, &shrinkage);
  const Eigen::LDLT<Eigen::MatrixXd> solver(cov);
  weights = solver.solve(means.transpose()).transpose();  // classes x p
  bias.resize(classes);
  for (int k = 0; k < classes; ++k) bias(k) = -0.5 * weights.row(k).dot(means.row(k));
}

int ShrinkageLda::predict(const Eigen::VectorXd& f) const {
  Eigen::Index best = 0;
  scores(f).maxCoeff(&best);
  return static_cast<int>(best);
}

Eigen::MatrixXd cspFilters(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, int pairs) {
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(a, a + b);
  if (es.info() != Eigen::Success) throw std::runtime_error("CSP: eigenproblem failed");
  const long c = a.rows();
  if (2 * pairs > c) throw std::invalid_argument("CSP: more filter pairs than channels");
  Eigen::MatrixXd w(c, 2 * pairs);
  // eigenvalues ascending: the last `pairs` maximise class variance, the first minimise it
  for (int k = 0; k < pairs; ++k) {
    w.col(k) = es.eigenvectors().col(c - 1 - k);
    w.col(pairs + k) = es.eigenvectors().col(k);
  }
  return w;
}

std::vector<Recording> filterBank(const Recording& recording, const FbcspOptions& options) {
  std::vector<Recording> out;
  for (const auto& [lo, hi] : options.bands) {
    Recording r = recording;
    BandpassFilter f(static_cast<int>(r.data.rows()), r.rate_hz, lo, hi, 4);
    f.process(r.data);
    out.push_back(std::move(r));
  }
  return out;
}

namespace {
Eigen::MatrixXd normalisedCov(const Eigen::MatrixXf& x) {
  Eigen::MatrixXd d = x.cast<double>();
  d.colwise() -= d.rowwise().mean();
  Eigen::MatrixXd c = d * d.transpose();
  return c / c.trace();
}
}  // namespace

void Fbcsp::fit(const std::vector<Trials>& banded) {
  if (banded.size() != options_.bands.size())
    throw std::invalid_argument("FBCSP: one trial set per band");
  const std::size_t n = banded.front().size();
  filters_.clear();
  for (const Trials& t : banded) {
    const long c = t.x.front().rows();
    std::vector<Eigen::MatrixXd> class_cov(static_cast<std::size_t>(options_.classes),
                                           Eigen::MatrixXd::Zero(c, c));
    std::vector<int> count(static_cast<std::size_t>(options_.classes), 0);
    for (std::size_t i = 0; i < t.size(); ++i) {
      class_cov[static_cast<std::size_t>(t.y[i])] += normalisedCov(t.x[i]);
      ++count[static_cast<std::size_t>(t.y[i])];
    }
    for (int k = 0; k < options_.classes; ++k) {
      if (count[static_cast<std::size_t>(k)] == 0)
        throw std::invalid_argument("FBCSP: a class has no trials");
      class_cov[static_cast<std::size_t>(k)] /= count[static_cast<std::size_t>(k)];
    }
    Eigen::MatrixXd w(c, options_.classes * 2 * options_.pairs);
    for (int k = 0; k < options_.classes; ++k) {
      Eigen::MatrixXd rest = Eigen::MatrixXd::Zero(c, c);
      for (int j = 0; j < options_.classes; ++j) {
        if (j != k) rest += class_cov[static_cast<std::size_t>(j)] / (options_.classes - 1);
      }
      w.middleCols(k * 2 * options_.pairs, 2 * options_.pairs) =
          cspFilters(class_cov[static_cast<std::size_t>(k)], rest, options_.pairs);
    }
    filters_.push_back(w);
  }
  Eigen::MatrixXd f(static_cast<long>(n), 0);
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<const Eigen::MatrixXf*> bands;
    for (const Trials& t : banded) bands.push_back(&t.x[i]);
    const Eigen::VectorXd v = features(bands);
    if (f.cols() == 0) f.resize(static_cast<long>(n), v.size());
    f.row(static_cast<long>(i)) = v.transpose();
  }
  lda_.fit(f, banded.front().y, options_.classes);
}

Eigen::VectorXd Fbcsp::features(const std::vector<const Eigen::MatrixXf*>& bands) const {
  const long per_band = filters_.front().cols();
  Eigen::VectorXd out(static_cast<long>(bands.size()) * per_band);
  const long group = 2 * options_.pairs;
  for (std::size_t b = 0; b < bands.size(); ++b) {
    Eigen::MatrixXd z = filters_[b].transpose() * bands[b]->cast<double>();
    z.colwise() -= z.rowwise().mean();
    const Eigen::VectorXd var = z.rowwise().squaredNorm();
    for (long g = 0; g < per_band; g += group) {
      const double total = var.segment(g, group).sum();
      for (long k = 0; k < group; ++k) {
        out(static_cast<long>(b) * per_band + g + k) =
            std::log(std::max(1e-12, var(g + k) / total));
      }
    }
  }
  return out;
}

int Fbcsp::predict(const std::vector<const Eigen::MatrixXf*>& bands) const {
  return lda_.predict(features(bands));
}

std::vector<int> Fbcsp::predictAll(const std::vector<Trials>& banded) const {
  std::vector<int> out;
  for (std::size_t i = 0; i < banded.front().size(); ++i) {
    std::vector<const Eigen::MatrixXf*> bands;
    for (const Trials& t : banded) bands.push_back(&t.x[i]);
    out.push_back(predict(bands));
  }
  return out;
}

namespace {
nlohmann::json matrixJson(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (long r = 0; r < m.rows(); ++r) {
    std::vector<double> row(static_cast<std::size_t>(m.cols()));
    for (long c = 0; c < m.cols(); ++c) row[static_cast<std::size_t>(c)] = m(r, c);
    rows.push_back(row);
  }
  return rows;
}
Eigen::MatrixXd jsonMatrix(const nlohmann::json& j) {
  const long r = static_cast<long>(j.size());
  const long c = r == 0 ? 0 : static_cast<long>(j.at(0).size());
  Eigen::MatrixXd m(r, c);
  for (long i = 0; i < r; ++i) {
    if (static_cast<long>(j.at(static_cast<std::size_t>(i)).size()) != c)
      throw std::invalid_argument("ragged matrix");
    for (long k = 0; k < c; ++k)
      m(i, k) = j.at(static_cast<std::size_t>(i)).at(static_cast<std::size_t>(k)).get<double>();
  }
  return m;
}
}  // namespace

nlohmann::json Fbcsp::toJson() const {
  nlohmann::json j;
  j["bands"] = options_.bands;
  j["pairs"] = options_.pairs;
  j["classes"] = options_.classes;
  j["filters"] = nlohmann::json::array();
  for (const auto& f : filters_) j["filters"].push_back(matrixJson(f));
  j["lda_weights"] = matrixJson(lda_.weights);
  j["lda_bias"] = std::vector<double>(lda_.bias.data(), lda_.bias.data() + lda_.bias.size());
  j["shrinkage"] = lda_.shrinkage;
  return j;
}

Fbcsp Fbcsp::fromJson(const nlohmann::json& j) {
  FbcspOptions o;
  o.bands = j.at("bands").get<std::vector<std::pair<double, double>>>();
  o.pairs = j.at("pairs").get<int>();
  o.classes = j.at("classes").get<int>();
  Fbcsp f(o);
  for (const auto& m : j.at("filters")) f.filters_.push_back(jsonMatrix(m));
  f.lda_.weights = jsonMatrix(j.at("lda_weights"));
  const auto b = j.at("lda_bias").get<std::vector<double>>();
  f.lda_.bias = Eigen::Map<const Eigen::VectorXd>(b.data(), static_cast<long>(b.size()));
  f.lda_.shrinkage = j.at("shrinkage").get<double>();
  if (f.filters_.size() != o.bands.size() || f.lda_.weights.rows() != o.classes) {
    throw std::invalid_argument("FBCSP model: sizes do not match its bands and classes");
  }
  return f;
}

FbcspRun runFbcsp(const std::vector<Recording>& train, const std::vector<Recording>& test,
                  const TrialWindow& window, const FbcspOptions& options) {
  const auto banded = [&](const std::vector<Recording>& recs) {
    std::vector<Trials> out(options.bands.size());
    for (const Recording& r : recs) {
      const std::vector<Recording> bank = filterBank(r, options);
      for (std::size_t b = 0; b < bank.size(); ++b) append(out[b], cutTrials(bank[b], window));
    }
    return out;
  };
  FbcspRun run{{}, {}, 0.0, Fbcsp(options)};
  run.model.fit(banded(train));
  const std::vector<Trials> t = banded(test);
  run.predicted = run.model.predictAll(t);
  run.truth = t.front().y;
  long correct = 0;
  for (std::size_t i = 0; i < run.truth.size(); ++i) correct += run.predicted[i] == run.truth[i];
  run.accuracy = static_cast<double>(correct) / static_cast<double>(run.truth.size());
  return run;
}

}  // namespace mobimo::bci
