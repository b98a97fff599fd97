#pragma once
// Head gaze (beyond the seed, its outlook in Section 2.7; issue 18): the robot's head yaw and
// pitch follow the direction in which the human head looks, relative to the human torso.
//
// Human side (HumanGaze): at the reference posture (T-pose / rest) the head looks along the
// reference forward direction (horizontal, perpendicular to the hip line). That direction is
// stored in the head segment's own axes and in the torso's (the chest: the deepest segment both
// shoulders hang from); per frame the head's gaze is expressed in the torso's forward / left /
// up axes. Only orientations are used, so the gaze does not depend on the skeleton's naming or
// on its segment axes. The NAO's head has no roll: the roll of the human head is ignored.
//
// Robot side: gaze (yaw, pitch) = HeadYaw, HeadPitch, whose axes (URDF z then y) give the
// direction Rz(yaw) Ry(pitch) x in the torso frame: positive yaw looks left, positive pitch
// down. The pipeline clamps them to the joint limits and moves them at most at the URDF
// velocity limits (imitation_pipeline.cpp, steerHead).
#include <mobimo/imitation/mocap_frame.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>

namespace mobimo::imitation {

struct HeadGazeParams {
  /// Beyond the seed (default off: the head stays at the reference posture, the output before
  /// issue 18's gaze; `imitate --head-gaze`): the head yaw and pitch follow the human head.
  bool follow_head_gaze = false;
  std::string head_yaw_joint = "HeadYaw";      ///< URDF joint about the torso's z axis
  std::string head_pitch_joint = "HeadPitch";  ///< URDF joint about the head's y axis
};

/// Gaze angles [rad]: yaw about the torso's up axis (positive left), pitch down from the
/// torso's horizontal plane (positive down, as the NAO's HeadPitch).
struct GazeAngles {
  double yaw = 0.0;
  double pitch = 0.0;
};

/// Unit gaze direction in the torso frame (x forward, y left, z up) of `angles`.
Eigen::Vector3d gazeDirection(const GazeAngles& angles);
/// The angles of a gaze direction (need not be unit; its roll is undefined and ignored).
GazeAngles gazeAngles(const Eigen::Vector3d& direction);
/// Angle [rad] between two gaze directions given by their angles.
double gazeAngleBetween(const GazeAngles& a, const GazeAngles& b);

/// The human head's gaze relative to the torso (the deepest segment both shoulders hang from;
/// MVN's T8 for a source without a hierarchy), per frame.
class HumanGaze {
 public:
  /// Calibrates on the reference posture. Throws ImitationError naming the source when the
  /// skeleton has no head, no shoulders, no hips or no segment both shoulders hang from.
  void calibrate(const MocapMetadata& metadata, const MocapFrame& reference);
  bool calibrated() const { return head_ >= 0; }
  /// The gaze of `frame` relative to its torso (requires calibrate()).
  GazeAngles operator()(const MocapFrame& frame) const;
  int torsoSegment() const { return torso_; }

 private:
  int head_ = -1, torso_ = -1;
  Eigen::Vector3d gaze_in_head_ = Eigen::Vector3d::UnitX();      ///< reference forward, head axes
  Eigen::Vector3d forward_in_torso_ = Eigen::Vector3d::UnitX();  ///< torso axes
  Eigen::Vector3d up_in_torso_ = Eigen::Vector3d::UnitZ();
};

}  // namespace mobimo::imitation
