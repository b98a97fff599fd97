#include <mobimo/control/simulated_base.hpp>

#include <cmath>
#include <numbers>

namespace mobimo::control {

double wrapAngle(double a) {
  a = std::fmod(a + std::numbers::pi, 2 * std::numbers::pi);
  if (a <= 0) a += 2 * std::numbers::pi;
  return a - std::numbers::pi;
}

Eigen::Vector3d integrateTwist(const Eigen::Vector3d& pose, const Eigen::Vector3d& twist,
                               double dt) {
  const double w = twist.z(), th = pose.z(), dth = w * dt;
  // displacement in the start frame of a constant twist: V(dth) (vx, vy) dt
  double a, b;  // sin(dth)/dth, (1 - cos(dth))/dth
  if (std::abs(dth) < 1e-9) {
    a = 1.0 - dth * dth / 6.0;
    b = dth / 2.0;
  } else {
    a = std::sin(dth) / dth;
    b = (1.0 - std::cos(dth)) / dth;
  }
  const double lx = (a * twist.x() - b * twist.y()) * dt;
  const double ly = (b * twist.x() + a * twist.y()) * dt;
  const double c = std::cos(th), s = std::sin(th);
  return {pose.x() + c * lx - s * ly, pose.y() + s * lx + c * ly, wrapAngle(th + dth)};
}

SimulatedBase::SimulatedBase(const world::NoiseParams& noise, const MecanumParams& wheels,
                             const Eigen::Vector3d& pose)
    : noise_(noise), params_(wheels), pose_(pose), rng_(noise.seed) {
  // the estimate error starts in its stationary distribution
  estimate_error_ =
      Eigen::Vector3d(noise_.localisation_xy * gauss_(rng_), noise_.localisation_xy * gauss_(rng_),
                      noise_.localisation_theta * gauss_(rng_));
}

Eigen::Vector3d SimulatedBase::estimate() const {
  return {pose_.x() + estimate_error_.x(), pose_.y() + estimate_error_.y(),
          wrapAngle(pose_.z() + estimate_error_.z())};
}

Eigen::Vector3d SimulatedBase::step(const Eigen::Vector3d& command, double dt) {
  if (!(dt > 0)) throw std::invalid_argument("SimulatedBase::step: dt must be positive");
  Eigen::Vector3d twist = command;
  limitTwist(params_, twist);
  wheels_ = control::wheelSpeeds(params_, twist);
  Eigen::Vector4d actual = wheels_;
  for (int i = 0; i < 4; ++i) actual[i] *= 1.0 - noise_.slip * uniform_(rng_);
  Eigen::Vector3d executed = baseTwist(params_, actual);
  for (int i = 0; i < 3; ++i) executed[i] *= 1.0 + noise_.velocity * gauss_(rng_);
  pose_ = integrateTwist(pose_, executed, dt);
  // first-order Gauss-Markov error: stationary std sigma, correlation time tau
  const double phi = noise_.localisation_tau > 0 ? std::exp(-dt / noise_.localisation_tau) : 0.0;
  const double drive = std::sqrt(1.0 - phi * phi);
  estimate_error_.x() = phi * estimate_error_.x() + drive * noise_.localisation_xy * gauss_(rng_);
  estimate_error_.y() = phi * estimate_error_.y() + drive * noise_.localisation_xy * gauss_(rng_);
  estimate_error_.z() =
      phi * estimate_error_.z() + drive * noise_.localisation_theta * gauss_(rng_);
  return executed;
}

}  // namespace mobimo::control
