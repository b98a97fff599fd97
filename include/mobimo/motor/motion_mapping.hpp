#pragma once
// Mapping of recorded motions onto the 19-DOF model (seed Section 3.2.2).
//
// Relative rotations between consecutive segments are decomposed into the model's joint axes
// (Euler angles in the axis order of each joint group; the spine and clavicle drop their third
// rotation). Each decomposition is taken relative to the *model's* parent orientation, so a
// rotation a 2-DOF joint cannot represent is passed on to the next joint instead of accumulating.
// Angle branches are chosen for continuity with the previous frame (first frame: nearest to the
// middle of the joint limits). The hand pose in the hip frame is the FK of the mapped
// configuration; its velocity the backward difference at the file rate.
#include <mobimo/motor/upper_body_model.hpp>

#include <Eigen/Geometry>

#include <array>
#include <string>
#include <vector>

namespace mobimo::motor {

/// Pose of one segment: origin [m] and orientation (segment -> world), world Z-up.
struct SegmentPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

/// Poses of the model's segments (index BodySegment).
using BodySegmentPoses = std::array<SegmentPose, kBodySegmentCount>;

/// The part of a recording the motor analysis uses.
struct UpperBodyRecording {
  std::string source;                    ///< file name (for messages)
  Side side = Side::Left;                ///< arm the segments belong to
  double frame_rate = 0.0;               ///< [Hz], > 0
  BodySegmentPoses tpose;                ///< reference (T-pose) posture
  std::vector<BodySegmentPoses> frames;  ///< normal frames, dim >= 2
};

/// Model dimensions from the T-pose: each segment origin in its parent segment's frame; the hand
/// length is 0.35 x the forearm length (the palm centre; MVN files give no finger segment).
BodyDimensions dimensionsFromTpose(const UpperBodyRecording& recording);

/// Reference trajectories for the tracking controller (the x_e^h and q^h of the seed).
struct MappedMotion {
  double dt = 0.0;                    ///< sample period [s]
  Eigen::MatrixXd q;                  ///< joint trajectory q^h [rad], 19 x frames
  std::vector<core::Transform> hand;  ///< end-effector pose in the hip frame, dim frames
  /// Backward-difference twist of the hand [m/s; rad/s], hip axes, 6 x frames; column 0 is 0.
  Eigen::Matrix<double, 6, Eigen::Dynamic> hand_velocity;
  int frames() const { return static_cast<int>(q.cols()); }
};

/// Fills motion.hand and motion.hand_velocity by FK of motion.q (19 x frames) with `model`.
void computeHandTrajectory(const UpperBodyModel& model, MappedMotion& motion);

/// Maps every frame of `recording` onto `model`. Throws std::invalid_argument for a recording
/// with fewer than 2 frames or no frame rate.
MappedMotion mapRecording(const UpperBodyModel& model, const UpperBodyRecording& recording);

/// Joint angles of one relative rotation for joint group `segment` (L5 ... Hand) of `model`'s
/// side: the angles (dim 2 or 3, written into q at the group's joints) whose product of axis
/// rotations is closest to `relative`, choosing the branch nearest `reference` (dim 19).
/// Returns the rotation the model's joints actually realise.
Eigen::Matrix3d decomposeJointRotation(const UpperBodyModel& model, BodySegment segment,
                                       const Eigen::Matrix3d& relative,
                                       const Eigen::Ref<const Eigen::VectorXd>& reference,
                                       Eigen::Ref<Eigen::VectorXd> q);

/// Segment frames (world) of `model` at configuration q (dim 19) for a hip pose `hip`
/// (the inverse of the mapping; used to write synthetic recordings).
BodySegmentPoses segmentPoses(const UpperBodyModel& model, core::ChainData& data,
                              const core::Transform& hip,
                              const Eigen::Ref<const Eigen::VectorXd>& q);

#ifdef MOBIMO_MOTOR_HAS_MVNX_READER
/// Reads an MVNX file with the shared imitation reader and keeps the model's segments of `side`.
/// Throws imitation::MocapError (names file and line) on bad input or missing segments.
UpperBodyRecording loadUpperBodyRecording(const std::string& path, Side side);
#endif

}  // namespace mobimo::motor
