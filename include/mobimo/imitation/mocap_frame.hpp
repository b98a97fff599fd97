#pragma once
// The common motion-capture frame: what every input (MVNX, BVH, live MXTP) turns into.
//
// Conventions for every source: world frame Z-up, X forward, Y left (Xsens convention), positions
// in metres, orientations as unit quaternions rotating segment axes into world axes. Segment i of
// a frame is `MocapMetadata::segment_names[i]`.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace mobimo::imitation {

/// Bad motion-capture input (file or stream). The message names the source and, where there is
/// one, the line: "test.mvnx:1234: frame 17 has 22 segment positions, expected 23".
class MocapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class MocapFormat { Mvnx, Bvh, Mxtp };
/// "mvnx", "bvh" or "mxtp".
std::string_view formatName(MocapFormat format);

/// One segment (MVNX) or joint (BVH) of a frame.
struct SegmentPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< segment origin [m], world, Z-up
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< segment -> world
};

/// Foot contacts as MVN reports them (`footContacts`, 1 = in contact).
struct FootContacts {
  bool left_heel = false;
  bool left_toe = false;
  bool right_heel = false;
  bool right_toe = false;
  bool left() const { return left_heel || left_toe; }
  bool right() const { return right_heel || right_toe; }
};

/// One sample of a recording or stream. Readers reuse a frame's buffers between calls, so a
/// reading loop allocates nothing after the first frame.
struct MocapFrame {
  double time = 0.0;  ///< [s] since the first normal frame (index / frame rate when known)
  int64_t index = 0;  ///< sample index in the source (MVNX `index`, BVH line, MXTP sample counter)
  /// "normal" for motion frames; MVNX calibration frames are "identity", "tpose", "tpose-isb" or
  /// "npose"; a BVH rest pose (all rotations zero) is "rest".
  std::string type = "normal";
  std::vector<SegmentPose> segments;  ///< dim metadata.segment_names.size()
  /// Joint angles [rad], 3 per joint (MVN's ZXY Euler angles of `jointAngle`, MXTP type 20);
  /// dim 3 * metadata.joint_names.size(), or empty when the source has none.
  std::vector<double> joint_angles;
  std::optional<Eigen::Vector3d> center_of_mass;  ///< [m], world, Z-up
  std::optional<FootContacts> foot_contacts;
};

/// Named body points every consumer needs, independent of the skeleton's naming.
/// Shoulder/hip mean the shoulder/hip joint (for MVN: the origin of LeftUpperArm/LeftUpperLeg);
/// hand/foot mean the wrist/ankle (MVN LeftHand/LeftFoot origin).
enum class BodyPart : std::size_t {
  Pelvis,
  Head,
  LeftShoulder,
  RightShoulder,
  LeftHand,
  RightHand,
  LeftHip,
  RightHip,
  LeftFoot,
  RightFoot,
};
inline constexpr std::size_t kBodyPartCount = 10;
/// "pelvis", "head", "left_shoulder", ... (the keys of the BVH mapping files).
std::string_view bodyPartName(BodyPart part);
/// Inverse of bodyPartName; nullopt for an unknown key.
std::optional<BodyPart> bodyPartFromName(std::string_view name);

/// What a recording or stream contains, known before its first normal frame.
struct MocapMetadata {
  MocapFormat format = MocapFormat::Mvnx;
  std::string source;         ///< file path or "udp://host:port"
  int version = 0;            ///< MVNX version (3 or 4); 0 for other formats
  double frame_rate = 0.0;    ///< [Hz]; 0 when unknown
  std::string configuration;  ///< MVN "FullBody", "UpperBody", ...; "" when the file has none
  std::vector<std::string> segment_names;
  /// Parent segment of each segment (index, -1 for the root); dim segment_names.size().
  std::vector<int> segment_parents;
  std::vector<std::string> joint_names;  ///< joints of frame.joint_angles, file order
  std::optional<int64_t> frame_count;    ///< number of normal frames when the header says so
  /// Calibration frames read before the first normal frame (MVNX identity/tpose/tpose-isb/npose,
  /// BVH rest pose), in file order.
  std::vector<MocapFrame> calibration;
  /// Segment index of each BodyPart; -1 where the skeleton has no such point.
  std::array<int, kBodyPartCount> body_parts{-1, -1, -1, -1, -1, -1, -1, -1, -1, -1};

  /// Segment index by name, or nullopt.
  std::optional<int> segmentIndex(std::string_view name) const;
  /// Calibration frame by type ("tpose", "identity", ...), or nullptr.
  const MocapFrame* calibrationFrame(std::string_view type) const;
  /// The reference posture: the MVNX "tpose" frame, else a BVH "rest" frame, else nullptr.
  const MocapFrame* reference() const;
  /// True for MVN upper-body recordings, whose leg segments only copy the pelvis.
  bool upperBodyOnly() const { return configuration == "UpperBody"; }
  int bodyPart(BodyPart part) const { return body_parts[static_cast<std::size_t>(part)]; }
};

/// Fills metadata.body_parts from Xsens MVN segment names (Pelvis, Head, LeftUpperArm, LeftHand,
/// LeftUpperLeg, LeftFoot, ...); parts whose segment is missing stay -1.
void assignMvnBodyParts(MocapMetadata& metadata);

/// The 23 segments of the Xsens MVN body model, in MVN order (segment id = index + 1).
const std::vector<std::string>& mvnSegmentNames();

/// A source of frames read one at a time. Memory stays bounded by one frame however long the
/// recording is.
class MocapReader {
 public:
  virtual ~MocapReader() = default;
  virtual const MocapMetadata& metadata() const = 0;
  /// Reads the next normal frame into `frame` (reusing its buffers); false at the end.
  /// Throws MocapError naming file and line on bad input.
  virtual bool next(MocapFrame& frame) = 0;
};

/// Opens a recording by its extension (.mvnx, .bvh; case-insensitive). Throws MocapError for an
/// unknown extension or an unreadable file.
std::unique_ptr<MocapReader> openMocapFile(const std::string& path);

/// A whole recording in memory (for short files and tests; prefer MocapReader for long ones).
struct MocapRecording {
  MocapMetadata metadata;
  std::vector<MocapFrame> frames;
};
/// Reads every frame of `reader` (or of a file) into memory.
MocapRecording readAll(MocapReader& reader);
MocapRecording loadMocapFile(const std::string& path);

}  // namespace mobimo::imitation
