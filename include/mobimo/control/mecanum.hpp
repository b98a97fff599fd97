#pragma once
// Mecanum wheel kinematics of the omniRob base (seed Appendix A.2, Eq. A.1):
//
//   psi_dot = (1/r) [[1,  1,  (a+b)],
//                    [1, -1, -(a+b)],
//                    [1,  1, -(a+b)],
//                    [1, -1,  (a+b)]] (x_dot, y_dot, theta_dot)^T
//
// r wheel radius, a and b half the track and half the wheelbase; the twist is in the base frame.
// The columns of the matrix are orthogonal, so the forward map (wheel speeds -> twist) is its
// least-squares inverse (r/4) [sum, alternating sum, signed sum / (a+b)].
#include <Eigen/Core>

namespace mobimo::control {

struct MecanumParams {
  double wheel_radius = 0.0925;   ///< r [m]
  double half_track = 0.268;      ///< a [m] (wheel contact points 0.536 m apart across)
  double half_wheelbase = 0.378;  ///< b [m] (0.756 m apart along)
  double max_wheel_speed = 1.4;   ///< [m/s] rim speed r |psi_dot_i| of every wheel (base 1.4 m/s)
};

/// Eq. A.1: wheel angular speeds [rad/s] (dim 4) for a base twist (x_dot, y_dot, theta_dot)
/// [m/s, m/s, rad/s] in the base frame.
Eigen::Vector4d wheelSpeeds(const MecanumParams& params, const Eigen::Vector3d& twist);

/// The inverse: base twist (dim 3) produced by wheel angular speeds (dim 4), least squares when
/// the four speeds are not consistent (wheels slipping against each other).
Eigen::Vector3d baseTwist(const MecanumParams& params, const Eigen::Vector4d& wheel_speeds);

/// Scale the twist down (direction kept) so that no wheel exceeds max_wheel_speed; returns the
/// scale factor applied in (0, 1].
double limitTwist(const MecanumParams& params, Eigen::Vector3d& twist);

}  // namespace mobimo::control
