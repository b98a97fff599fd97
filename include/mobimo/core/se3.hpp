#pragma once
// Rigid transforms and rotation helpers used everywhere in mobimo.
//
// A `Transform` is a rotation matrix and a translation kept apart (no 4x4 affine products):
// composing two costs 36 multiply-adds instead of 64, which matters in every FK step.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>

namespace mobimo::core {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
/// 6 x n Jacobian: rows 0-2 linear velocity [m/s], rows 3-5 angular velocity [rad/s].
using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// A rigid transform: x_parent = rotation * x_child + translation.
struct Transform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  static Transform identity() { return {}; }
  Transform operator*(const Transform& other) const {
    return {rotation * other.rotation, rotation * other.translation + translation};
  }
  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const {
    return rotation * point + translation;
  }
  Transform inverse() const {
    const Eigen::Matrix3d rt = rotation.transpose();
    return {rt, -(rt * translation)};
  }
  Eigen::Isometry3d isometry() const {
    Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
    iso.linear() = rotation;
    iso.translation() = translation;
    return iso;
  }
  static Transform fromIsometry(const Eigen::Isometry3d& iso) {
    return {iso.linear(), iso.translation()};
  }
};

/// Rotation from fixed-axis roll-pitch-yaw [rad]: R = Rz(yaw) * Ry(pitch) * Rx(roll) (URDF rpy).
Eigen::Matrix3d rotationFromRpy(double roll, double pitch, double yaw);
inline Eigen::Matrix3d rotationFromRpy(const Eigen::Vector3d& rpy) {
  return rotationFromRpy(rpy.x(), rpy.y(), rpy.z());
}
/// Fixed-axis roll-pitch-yaw [rad] of a rotation; pitch in [-pi/2, pi/2].
Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& rotation);
/// Transform from xyz [m] and fixed-axis rpy [rad].
Transform transformFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

/// Orientation error as a rotation vector [rad]: the rotation that takes `current` to `target`,
/// expressed in the frame where both are given (log map of target * current^T).
Eigen::Vector3d rotationError(const Eigen::Matrix3d& target, const Eigen::Matrix3d& current);

/// 6-D pose error [m, rad]: (target position - current position, rotationError).
Vector6d poseError(const Transform& target, const Transform& current);

/// A rotation mapping +z onto `axis` (unit); identity for +z. Used to align joint axes with z.
Eigen::Matrix3d rotationAligningZTo(const Eigen::Vector3d& axis);

/// A constant rotation seen as "column j is sign[j] * unit axis perm[j]" when it is a signed
/// permutation (entries 0 or +-1 to 1e-12): then A * R is a column shuffle, no products.
/// Nearly every joint placement of a real robot is one once joint axes are aligned with z.
struct RotationShortcut {
  bool is_permutation = false;
  std::array<int8_t, 3> perm{0, 1, 2};
  std::array<double, 3> sign{1, 1, 1};
};
RotationShortcut classifyRotation(const Eigen::Matrix3d& rotation);

/// Skew-symmetric cross-product matrix: skew(a) * b == a.cross(b).
inline Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}

}  // namespace mobimo::core
