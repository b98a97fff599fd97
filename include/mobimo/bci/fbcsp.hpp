#pragma once
// The classical peer: filter-bank common spatial patterns (Ang et al. 2008) with shrinkage LDA.
// Nine causal Butterworth bands 4-8, 8-12, ..., 36-40 Hz; per band and class a one-versus-rest
// CSP (generalised eigenproblem C_k w = lambda (C_k + C_rest) w on trace-normalised trial
// covariances) keeping the `pairs` largest and smallest filters; features are the log of each
// filter's variance share; a linear discriminant with a Ledoit-Wolf shrunk pooled covariance
// classifies them (all features, no mutual-information selection: the shrinkage regularises).
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "mobimo/bci/signal.hpp"
#include "mobimo/bci/trials.hpp"

namespace mobimo::bci {

/// Ledoit-Wolf shrinkage of the covariance of the rows of `x` (n samples x p features, centred
/// by the caller): (1 - s) S + s mu I with s from Ledoit & Wolf (2004), as scikit-learn does.
Eigen::MatrixXd ledoitWolf(const Eigen::MatrixXd& centred, double* shrinkage = nullptr);

/// Multiclass LDA with shrinkage: scores w_k^T x + b_k, equal priors.
struct ShrinkageLda {
  Eigen::MatrixXd weights;  ///< classes x features
  Eigen::VectorXd bias;
  double shrinkage = 0.0;
  void fit(const Eigen::MatrixXd& features, const std::vector<int>& labels, int classes);
  Eigen::VectorXd scores(const Eigen::VectorXd& f) const { return weights * f + bias; }
  int predict(const Eigen::VectorXd& f) const;
};

/// CSP filters for one two-class problem: columns = spatial filters, the `pairs` with the
/// largest then the `pairs` with the smallest generalised eigenvalues.
Eigen::MatrixXd cspFilters(const Eigen::MatrixXd& class_cov, const Eigen::MatrixXd& rest_cov,
                           int pairs);

struct FbcspOptions {
  std::vector<std::pair<double, double>> bands = {{4, 8},   {8, 12},  {12, 16}, {16, 20}, {20, 24},
                                                  {24, 28}, {28, 32}, {32, 36}, {36, 40}};
  int pairs = 2;
  int classes = 5;
};

/// Band-filtered copies of a recording (causal, the same filters online and offline).
std::vector<Recording> filterBank(const Recording& recording, const FbcspOptions& options);

class Fbcsp {
 public:
  explicit Fbcsp(FbcspOptions options = {}) : options_(std::move(options)) {}
  /// `banded[b]` are the trials of band b (cut from filterBank outputs at the same windows).
  void fit(const std::vector<Trials>& banded);
  Eigen::VectorXd features(const std::vector<const Eigen::MatrixXf*>& trial_bands) const;
  int predict(const std::vector<const Eigen::MatrixXf*>& trial_bands) const;
  /// Accuracy and predictions over banded trials.
  std::vector<int> predictAll(const std::vector<Trials>& banded) const;
  const FbcspOptions& options() const { return options_; }
  nlohmann::json toJson() const;
  static Fbcsp fromJson(const nlohmann::json& j);

 private:
  FbcspOptions options_;
  std::vector<Eigen::MatrixXd> filters_;  // per band: channels x (classes * 2 * pairs)
  ShrinkageLda lda_;
};

/// The whole peer on recordings: filter bank, trials cut at `window`, fit on `train`, predict
/// `test`; returns the predicted labels and the true ones.
struct FbcspRun {
  std::vector<int> predicted, truth;
  double accuracy = 0.0;
  Fbcsp model;
};
FbcspRun runFbcsp(const std::vector<Recording>& train, const std::vector<Recording>& test,
                  const TrialWindow& window, const FbcspOptions& options = {});

}  // namespace mobimo::bci
