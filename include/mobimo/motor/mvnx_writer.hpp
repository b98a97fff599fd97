#pragma once
// An MVNX version 4 writer (Xsens MVN Open XML): header, segments, joints, calibration frames
// ("identity", "tpose") and normal frames with orientation, position and optionally jointAngle.
// Files it writes are read back by mobimo::imitation::MvnxReader.
#include <mobimo/motor/motion_mapping.hpp>

#include <string>
#include <vector>

namespace mobimo::motor {

/// One frame: a pose per segment of MvnxDocument::segment_names.
using MvnxFramePoses = std::vector<SegmentPose>;

struct MvnxDocument {
  double frame_rate = 120.0;                ///< [Hz], > 0
  std::string configuration = "UpperBody";  ///< MVN configuration attribute
  std::string label = "mobimo";             ///< subject label
  std::string comment;                      ///< written into <comment>
  /// Segment names in file order (ids 1..n); by default the 23 MVN segments.
  std::vector<std::string> segment_names;
  /// Parent of each segment (index, -1 for the root), dim segment_names; defines <joints>.
  std::vector<int> segment_parents;
  /// Joint names (one per non-root segment, file order of <joints>), dim segments - 1.
  std::vector<std::string> joint_names;
  MvnxFramePoses identity_pose;  ///< "identity" calibration frame, dim segments (may be empty)
  MvnxFramePoses tpose;          ///< "tpose" calibration frame, dim segments (may be empty)
  std::vector<MvnxFramePoses> frames;  ///< normal frames
  /// Optional jointAngle per normal frame [deg], 3 per joint: empty or dim frames.
  std::vector<std::vector<double>> joint_angles_deg;
};

/// An empty document with the 23 MVN segments, their parents and the 22 MVN joint names.
MvnxDocument mvnDocumentSkeleton(double frame_rate);

/// Writes `document` to `path`; throws std::invalid_argument on inconsistent sizes and
/// std::runtime_error when the file cannot be written.
void writeMvnx(const std::string& path, const MvnxDocument& document);

}  // namespace mobimo::motor
