#pragma once
// A simulated omnidirectional base: the commanded twist goes through the mecanum wheels (Eq. A.1,
// wheel-speed limits), each wheel slips, the executed twist is noisy, and the pose estimate the
// controller sees carries a slowly varying error as a particle-filter localisation would.
// Deterministic for a seed (std::mt19937_64).
//
//   control::SimulatedBase base(world.noise, {}, start_pose);
//   base.step(twist, 0.05);                 // true pose advances
//   Eigen::Vector3d seen = base.estimate(); // what the tracker uses
#include <mobimo/control/mecanum.hpp>
#include <mobimo/world/world.hpp>

#include <random>

namespace mobimo::control {

class SimulatedBase {
 public:
  /// `pose`: true start pose (x, y, theta) [m, m, rad] in the map frame.
  SimulatedBase(const world::NoiseParams& noise, const MecanumParams& wheels,
                const Eigen::Vector3d& pose);

  /// Apply `command` (x_dot, y_dot, theta_dot) in the base frame for `dt` seconds: wheel speeds
  /// (Eq. A.1) limited to max_wheel_speed, per-wheel slip, twist noise, exact SE(2) integration
  /// of the executed twist, then the localisation error evolves (Gauss-Markov, time constant
  /// localisation_tau, stationary std localisation_xy / _theta). Returns the executed twist.
  Eigen::Vector3d step(const Eigen::Vector3d& command, double dt);

  const Eigen::Vector3d& pose() const { return pose_; }           ///< true pose
  Eigen::Vector3d estimate() const;                               ///< localisation estimate
  const Eigen::Vector4d& wheelSpeeds() const { return wheels_; }  ///< last commanded [rad/s]
  const MecanumParams& wheelParams() const { return params_; }
  /// Stop: zero wheel speeds (the pose stays).
  void brake() { wheels_.setZero(); }

 private:
  world::NoiseParams noise_;
  MecanumParams params_;
  Eigen::Vector3d pose_;
  Eigen::Vector3d estimate_error_ = Eigen::Vector3d::Zero();
  Eigen::Vector4d wheels_ = Eigen::Vector4d::Zero();
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

/// Pose after moving with constant body twist (x_dot, y_dot, theta_dot) for dt (exact on SE(2)).
Eigen::Vector3d integrateTwist(const Eigen::Vector3d& pose, const Eigen::Vector3d& twist,
                               double dt);

/// Angle wrapped into (-pi, pi].
double wrapAngle(double angle);

}  // namespace mobimo::control
