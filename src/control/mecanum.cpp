#include <mobimo/control/mecanum.hpp>

#include <algorithm>
#include <stdexcept>

namespace mobimo::control {

namespace {
void check(const MecanumParams& p) {
  if (!(p.wheel_radius > 0) || !(p.half_track > 0) || !(p.half_wheelbase > 0) ||
      !(p.max_wheel_speed > 0))
    throw std::invalid_argument("mecanum parameters must be positive");
}
}  // namespace

Eigen::Vector4d wheelSpeeds(const MecanumParams& p, const Eigen::Vector3d& t) {
  check(p);
  const double ab = p.half_track + p.half_wheelbase;
  return Eigen::Vector4d(t.x() + t.y() + ab * t.z(), t.x() - t.y() - ab * t.z(),
                         t.x() + t.y() - ab * t.z(), t.x() - t.y() + ab * t.z()) /
         p.wheel_radius;
}

Eigen::Vector3d baseTwist(const MecanumParams& p, const Eigen::Vector4d& w) {
  check(p);
  const double ab = p.half_track + p.half_wheelbase;
  return Eigen::Vector3d(w.sum(), w[0] - w[1] + w[2] - w[3], (w[0] - w[1] - w[2] + w[3]) / ab) *
         (p.wheel_radius / 4.0);
}

double limitTwist(const MecanumParams& p, Eigen::Vector3d& twist) {
  const double rim = wheelSpeeds(p, twist).cwiseAbs().maxCoeff() * p.wheel_radius;
  if (rim <= p.max_wheel_speed) return 1.0;
  const double scale = p.max_wheel_speed / rim;
  twist *= scale;
  return scale;
}

}  // namespace mobimo::control
