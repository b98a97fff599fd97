#include <mobimo/core/se3.hpp>

#include <algorithm>
#include <cmath>

namespace mobimo::core {

Eigen::Matrix3d rotationFromRpy(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d r;
  r << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return r;
}

Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& r) {
  const double pitch = std::atan2(-r(2, 0), std::hypot(r(0, 0), r(1, 0)));
  if (std::abs(std::cos(pitch)) < 1e-12) {
    // gimbal lock: roll and yaw share one axis; put it all in yaw
    const double yaw = std::atan2(-r(0, 1), r(1, 1));
    return {0.0, pitch, yaw};
  }
  return {std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0))};
}

Transform transformFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  return {rotationFromRpy(rpy), xyz};
}

Eigen::Vector3d rotationError(const Eigen::Matrix3d& target, const Eigen::Matrix3d& current) {
  const Eigen::Matrix3d delta = target * current.transpose();
  // log map, robust near 0 and near pi
  const double cos_angle = std::clamp((delta.trace() - 1.0) * 0.5, -1.0, 1.0);
  const Eigen::Vector3d axis_sin(delta(2, 1) - delta(1, 2), delta(0, 2) - delta(2, 0),
                                 delta(1, 0) - delta(0, 1));  // 2 sin(angle) * axis
  if (cos_angle > 1.0 - 1e-10) return 0.5 * axis_sin;
  const double angle = std::acos(cos_angle);
  if (cos_angle > -0.999) return axis_sin * (angle / (2.0 * std::sin(angle)));
  // near pi: axis from the symmetric part
  Eigen::Vector3d axis;
  const Eigen::Matrix3d b = 0.5 * (delta + Eigen::Matrix3d::Identity());
  int k = 0;
  b.diagonal().maxCoeff(&k);
  axis = b.col(k) / std::sqrt(std::max(b(k, k), 1e-300));
  if (axis.dot(axis_sin) < 0) axis = -axis;
  return axis.normalized() * angle;
}

Vector6d poseError(const Transform& target, const Transform& current) {
  Vector6d e;
  e.head<3>() = target.translation - current.translation;
  e.tail<3>() = rotationError(target.rotation, current.rotation);
  return e;
}

Eigen::Matrix3d rotationAligningZTo(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d a = axis.normalized();
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), a).toRotationMatrix();
}

RotationShortcut classifyRotation(const Eigen::Matrix3d& r) {
  RotationShortcut shortcut;
  for (int col = 0; col < 3; ++col) {
    int found = -1;
    for (int row = 0; row < 3; ++row) {
      const double v = r(row, col);
      if (std::abs(std::abs(v) - 1.0) < 1e-12) {
        if (found >= 0) return {};
        found = row;
        shortcut.sign[static_cast<size_t>(col)] = v > 0 ? 1.0 : -1.0;
      } else if (std::abs(v) > 1e-12) {
        return {};
      }
    }
    if (found < 0) return {};
    shortcut.perm[static_cast<size_t>(col)] = static_cast<int8_t>(found);
  }
  shortcut.is_permutation = true;
  return shortcut;
}

}  // namespace mobimo::core
