#pragma once
// What a motion-capture file holds and how its skeleton maps onto the body parts the imitation
// uses (`mobimo mocap info`), and the one way the commands open a recording.
#include <mobimo/imitation/mocap_frame.hpp>
#include <mobimo/imitation/skeleton_detection.hpp>

#include <nlohmann/json.hpp>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace mobimo::imitation {

/// How to open a recording: a BVH mapping file and unit override (both optional).
struct RecordingOptions {
  std::string mapping_file;      ///< BVH: config/mocap/*.yaml format; "" = detect
  double meters_per_unit = 0.0;  ///< BVH: > 0 skips the unit detection
};

/// Opens a .mvnx or .bvh file. A BVH skeleton that no convention and no structure explains is
/// refused here (MocapError: the conventions tried, the names each missed, the structural
/// reason), not later by the pipeline.
std::unique_ptr<MocapReader> openRecording(const std::string& path,
                                           const RecordingOptions& options = {});

/// The result of describeRecording().
struct RecordingInfo {
  MocapFormat format = MocapFormat::Mvnx;
  int version = 0;  ///< MVNX version; 0 for BVH
  std::int64_t frames = 0;
  double rate_hz = 0.0;
  double duration_s = 0.0;
  std::size_t segments = 0;
  std::string configuration;  ///< MVN "FullBody", ...; "" when none
  bool has_tpose = false;
  /// "mvn" for MVNX; for BVH the detected convention ("cmu", "mixamo", ..., "structure") or the
  /// given mapping's name
  std::string convention;
  std::array<std::string, kBodyPartCount> body_parts;  ///< segment name per BodyPart; "" = none
  std::string stripped_prefix;                         ///< BVH: the shared joint prefix removed
  std::vector<ConventionAttempt> tried;                ///< BVH: conventions tried before the match
  std::optional<double> meters_per_unit;               ///< BVH
  std::optional<double> rest_height_m;                 ///< BVH
};

/// Reads the whole file (every frame is validated). Throws MocapError on bad input or a
/// refused skeleton.
RecordingInfo describeRecording(const std::string& path, const RecordingOptions& options = {});

/// {format, frames, rate_hz, duration_s, segments, configuration, has_tpose, convention,
///  body_parts: {pelvis: name|null, ...}, tried: [{convention, missing}], ...}
nlohmann::json toJson(const RecordingInfo& info);

}  // namespace mobimo::imitation
