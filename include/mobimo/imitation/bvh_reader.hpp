#pragma once
// BVH (Biovision hierarchy) for any skeleton, converted to the common frame type.
//
// The hierarchy (joints, offsets, channels in any order, End Sites) is parsed first; motion lines
// are then read one frame at a time. Every joint and End Site becomes a segment of the frame
// (End Sites are named "<parent>_End"), posed by forward kinematics: a joint's local transform
// is translation (its position channels where it has them, else its OFFSET) then the rotation
// channels in the order listed (intrinsic, degrees). BVH is Y-up with the character facing +Z and
// its left along +X; frames are turned to mobimo's Z-up, X-forward, Y-left world and scaled to
// metres.
//
// Units: `BvhOptions::meters_per_unit` when given, else detected from the height of the rest
// skeleton (all rotations zero): the unit among metres, centimetres, millimetres, inches, feet
// and the CMU/ASF unit (inch / 0.45) that makes the subject closest to 1.7 m tall.
//
// The rest pose (all rotations zero, feet on the floor) is the reference posture, stored as the
// "rest" calibration frame. A mapping file names the skeleton's pelvis, head, shoulders, hands,
// hips and feet; without one, the shipped conventions (config/mocap/*.yaml, compiled in: CMU,
// Mixamo, Xsens MVN, OptiTrack Motive, Rokoko, LAFAN1, Blender/MakeHuman game rigs, ...) are
// tried in turn, then the structure of the rest skeleton (skeleton_detection.hpp), so the usual
// files need no flags.
#include <mobimo/imitation/mocap_frame.hpp>
#include <mobimo/imitation/skeleton_detection.hpp>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace mobimo::imitation {

/// Names of a skeleton's joints for each BodyPart (the mapping file). File format (a YAML subset):
///   name: cmu
///   order: 0                                 # conventions are tried by order (default 50)
///   require: LHipJoint RHipJoint lowerback   # extra joints that identify the skeleton
///   namespace: mixamorig                     # optional: names only behind a prefix "mixamorig*:"
///   pelvis: Hips
///   left_hand: LeftWrist
///   ...
struct BvhMapping {
  std::string name;
  std::vector<std::string> require;  ///< joints that must exist for auto-selection
  std::string name_space;  ///< the `namespace` key: match only behind a shared prefix starting so
  int order = 50;          ///< auto-selection tries lower orders first
  std::array<std::string, kBodyPartCount> joints;  ///< by BodyPart; "" = not mapped
};

/// Parses a mapping file; throws MocapError naming file and line.
BvhMapping loadBvhMapping(const std::string& path);
/// Parses mapping text (`source` names it in errors).
BvhMapping parseBvhMapping(const std::string& text, const std::string& source);
/// The mappings shipped in config/mocap/ (compiled into the library), by order then file name.
const std::vector<BvhMapping>& builtinBvhMappings();

/// One BVH joint (or End Site) of the hierarchy.
struct BvhJoint {
  enum class Channel : std::uint8_t {
    Xposition,
    Yposition,
    Zposition,
    Xrotation,
    Yrotation,
    Zrotation
  };
  std::string name;
  int parent = -1;                                   ///< joint index; -1 for a root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< [file units], BVH axes
  std::vector<Channel> channels;                     ///< in file order
  int first_channel = 0;                             ///< index of channels[0] in a motion line
  bool end_site = false;
};

struct BvhOptions {
  std::optional<double> meters_per_unit;  ///< skip unit detection
  std::optional<BvhMapping> mapping;      ///< skip mapping auto-selection
};

class BvhReader final : public MocapReader {
 public:
  /// Opens `path` and reads the hierarchy and the motion header; throws MocapError.
  explicit BvhReader(const std::string& path, BvhOptions options = {});
  ~BvhReader() override;
  BvhReader(const BvhReader&) = delete;
  BvhReader& operator=(const BvhReader&) = delete;

  const MocapMetadata& metadata() const override;
  bool next(MocapFrame& frame) override;

  const std::vector<BvhJoint>& joints() const;  ///< segments of the frames, same order
  double metersPerUnit() const;                 ///< the given or detected unit [m]
  double restHeight() const;                    ///< rest-skeleton height [m]
  /// The mapping in use (given, auto-selected or found by structure, named "structure"; its
  /// joint names as in the file, any shared prefix included), or nullopt when none matched
  /// (body_parts -1; detection().refusal() says why).
  const std::optional<BvhMapping>& mapping() const;
  /// How the mapping was found: the convention, the conventions tried before it and what each
  /// missed (empty `tried` when a mapping was given).
  const SkeletonDetection& detection() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mobimo::imitation
