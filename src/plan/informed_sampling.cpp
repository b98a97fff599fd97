// Informed sampling (seed Eqs. 5.1-5.4).
#include <mobimo/plan/informed_sampling.hpp>

#include <Eigen/LU>
#include <Eigen/SVD>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace mobimo::plan {

Eigen::VectorXd sampleUnitBall(int n, std::mt19937_64& rng, bool uniform) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd x(n);
  double norm = 0.0;
  do {
    for (int i = 0; i < n; ++i) x[i] = gauss(rng);
    norm = x.norm();
  } while (norm < 1e-12);
  const double u = unit(rng);
  const double r = uniform ? std::pow(u, 1.0 / n) : u;
  return x * (r / norm);
}

InformedEllipsoid::InformedEllipsoid(const Eigen::VectorXd& focus_a, const Eigen::VectorXd& focus_b)
    : a_(focus_a), b_(focus_b) {
  if (a_.size() != b_.size() || a_.size() == 0)
    throw std::invalid_argument("InformedEllipsoid: foci of different or zero dimension");
  const int n = static_cast<int>(a_.size());
  centre_ = 0.5 * (a_ + b_);
  c_min_ = (b_ - a_).norm();
  rotation_ = Eigen::MatrixXd::Identity(n, n);
  if (c_min_ > 1e-12) {
    // Eqs. 5.2-5.3: M = a1 I1^T, R = U diag(1, ..., det U det V) V^T
    const Eigen::VectorXd a1 = (b_ - a_) / c_min_;
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
    m.col(0) = a1;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
    d[n - 1] = svd.matrixU().determinant() * svd.matrixV().determinant();
    rotation_ = svd.matrixU() * d.asDiagonal() * svd.matrixV().transpose();
  }
}

Eigen::VectorXd InformedEllipsoid::sample(double c_best, std::mt19937_64& rng, bool uniform) const {
  const int n = static_cast<int>(a_.size());
  c_best = std::max(c_best, c_min_);
  // Eq. 5.4: L = diag(c/2, sqrt(c^2 - c_min^2)/2, ...)
  Eigen::VectorXd l =
      Eigen::VectorXd::Constant(n, 0.5 * std::sqrt(c_best * c_best - c_min_ * c_min_));
  l[0] = 0.5 * c_best;
  return rotation_ * (l.asDiagonal() * sampleUnitBall(n, rng, uniform)) + centre_;
}

bool InformedEllipsoid::contains(const Eigen::VectorXd& x, double c_best) const {
  return (x - a_).norm() + (x - b_).norm() <= c_best + 1e-9;
}

double InformedEllipsoid::volume(double c_best) const {
  const int n = static_cast<int>(a_.size());
  c_best = std::max(c_best, c_min_);
  const double unit_ball = std::pow(std::numbers::pi, 0.5 * n) / std::tgamma(0.5 * n + 1);
  const double minor = 0.5 * std::sqrt(c_best * c_best - c_min_ * c_min_);
  return unit_ball * 0.5 * c_best * std::pow(minor, n - 1);
}

}  // namespace mobimo::plan
