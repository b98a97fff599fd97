#pragma once
// The 19-DOF artificial model of the human upper body (seed Section 3.2.1, Eqs. 3.1-3.3).
//
// q^h = (q_spine, q_arm), dim 19:
//   spine (8): spine1..spine4 roll/pitch at the MVN joints jL5S1, jL4L3, jL1T12, jT9T8;
//   arm (11):  c7 roll/yaw (clavicle joint jT4Shoulder), shoulder pitch/roll and upper-arm roll
//              (jShoulder), elbow yaw/pitch and forearm roll (jElbow), wrist yaw/pitch/roll
//              (jWrist).
// The model is generated as a URDF string so all of core's kinematics applies. Frames follow the
// Xsens MVN segment axes: at q = 0 every segment frame is parallel to the hip (pelvis) frame,
// X forward, Y left, Z up (the MVN "identity" pose: arms horizontal, palms down). Joint axes in
// that pose (left arm; the right arm mirrors through the sagittal plane, so the same anatomical
// motion has the same sign on both sides):
//   spine roll +X (lateral bend), spine pitch +Y (flexion), c7 roll +X (elevation),
//   c7 yaw -Z (protraction), shoulder pitch -Y (flexion with the arm down), shoulder roll +X,
//   upper-arm roll +Y (long axis), elbow yaw -X (flexion), elbow pitch -Z,
//   forearm roll +Y (pronation/supination), wrist yaw +Z (deviation), wrist pitch -X (flexion),
//   wrist roll +Y.
// Link lengths come from the subject's T-pose (segment origins expressed in the parent segment).
// The end-effector frame ("hand" tip of the chain) is the hand frame moved along the hand's long
// axis by BodyDimensions::hand_length.
#include <mobimo/core/chain.hpp>
#include <mobimo/core/model.hpp>

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace mobimo::motor {

enum class Side { Left, Right };
/// "left" or "right".
std::string_view sideName(Side side);
/// Inverse of sideName; nullopt for anything else.
std::optional<Side> sideFromName(std::string_view name);

inline constexpr int kSpineDof = 8;
inline constexpr int kArmDof = 11;
inline constexpr int kUpperBodyDof = kSpineDof + kArmDof;  ///< 19

/// Joint (variable) names in model order, dim 19: spine1_roll, spine1_pitch, ..., spine4_pitch,
/// c7_roll, c7_yaw, shoulder_pitch, shoulder_roll, upperarm_roll, elbow_yaw, elbow_pitch,
/// forearm_roll, wrist_yaw, wrist_pitch, wrist_roll.
const std::array<std::string, kUpperBodyDof>& upperBodyJointNames();

/// The MVN segments the model is built from, in chain order (Pelvis is the root / hip frame).
enum class BodySegment : int { Pelvis, L5, L3, T12, T8, Shoulder, UpperArm, ForeArm, Hand };
inline constexpr int kBodySegmentCount = 9;
/// MVN segment name: "Pelvis", "L5", ..., "T8", "LeftShoulder", "LeftUpperArm", ...
std::string mvnSegmentName(BodySegment segment, Side side);

/// Subject measurements that scale the model.
struct BodyDimensions {
  /// Origin of each segment in its parent segment's frame [m], index BodySegment; entry 0
  /// (Pelvis) is unused. Parents: L5 <- Pelvis, L3 <- L5, T12 <- L3, T8 <- T12,
  /// Shoulder <- T8, UpperArm <- Shoulder, ForeArm <- UpperArm, Hand <- ForeArm.
  std::array<Eigen::Vector3d, kBodySegmentCount> offsets;
  /// Wrist to end-effector point along the hand's long axis [m] (> 0).
  double hand_length = 0.08;
  /// Average adult (MVN default segment lengths, 1.75 m subject) for `side`.
  static BodyDimensions standard(Side side);
  /// All lengths multiplied by `factor` (> 0).
  BodyDimensions scaled(double factor) const;
};

/// Human joint limits of the model [rad], dim 19 each (same for both sides).
const std::array<double, kUpperBodyDof>& upperBodyLowerLimits();
const std::array<double, kUpperBodyDof>& upperBodyUpperLimits();

/// The model of one subject and side. Read-only after construction.
struct UpperBodyModel {
  Side side = Side::Left;
  BodyDimensions dimensions;
  std::string urdf;  ///< the generated description
  core::Model model;
  core::Chain chain;  ///< "hip" -> "<side>_hand_tip", 19 variables in upperBodyJointNames order
  /// Chain element whose pose (ChainData::element_poses) is the frame of each segment; -1 for
  /// Pelvis (the chain root).
  std::array<int, kBodySegmentCount> segment_element{};
  /// Rotation from the chain element's (joint-axis-aligned) frame to the segment frame:
  /// segment rotation = element_poses[segment_element[s]].rotation * segment_alignment[s].
  std::array<Eigen::Matrix3d, kBodySegmentCount> segment_alignment{};
  /// Sign of each joint axis relative to the positive coordinate axis (dim 19, +-1) and the
  /// coordinate axis index (0 x, 1 y, 2 z) in the segment frame.
  std::array<int, kUpperBodyDof> axis_sign{};
  std::array<int, kUpperBodyDof> axis_index{};
};

/// URDF of the 19-DOF model for `dimensions` and `side` (links "hip", ..., "<side>_hand_tip").
std::string upperBodyUrdf(const BodyDimensions& dimensions, Side side);
/// Builds the model; throws std::invalid_argument for non-positive lengths.
UpperBodyModel buildUpperBodyModel(const BodyDimensions& dimensions, Side side);

}  // namespace mobimo::motor
