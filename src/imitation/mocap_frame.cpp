// Common frame helpers: body-part names, MVN segment names, opening a file by its extension.
#include <mobimo/imitation/bvh_reader.hpp>
#include <mobimo/imitation/mocap_frame.hpp>
#include <mobimo/imitation/mvnx_reader.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace mobimo::imitation {
namespace {

constexpr std::array<std::string_view, kBodyPartCount> kBodyPartNames = {
    "pelvis",     "head",     "left_shoulder", "right_shoulder", "left_hand",
    "right_hand", "left_hip", "right_hip",     "left_foot",      "right_foot"};

// MVN segment whose origin is each body part's point.
constexpr std::array<std::string_view, kBodyPartCount> kMvnBodyPartSegments = {
    "Pelvis",    "Head",         "LeftUpperArm",  "RightUpperArm", "LeftHand",
    "RightHand", "LeftUpperLeg", "RightUpperLeg", "LeftFoot",      "RightFoot"};

}  // namespace

std::string_view formatName(MocapFormat format) {
  switch (format) {
    case MocapFormat::Mvnx:
      return "mvnx";
    case MocapFormat::Bvh:
      return "bvh";
    case MocapFormat::Mxtp:
      return "mxtp";
  }
  return "unknown";
}

std::string_view bodyPartName(BodyPart part) {
  return kBodyPartNames[static_cast<std::size_t>(part)];
}

std::optional<BodyPart> bodyPartFromName(std::string_view name) {
  for (std::size_t i = 0; i < kBodyPartCount; ++i)
    if (kBodyPartNames[i] == name) return static_cast<BodyPart>(i);
  return std::nullopt;
}

std::optional<int> MocapMetadata::segmentIndex(std::string_view name) const {
  for (std::size_t i = 0; i < segment_names.size(); ++i)
    if (segment_names[i] == name) return static_cast<int>(i);
  return std::nullopt;
}

const MocapFrame* MocapMetadata::calibrationFrame(std::string_view type) const {
  for (const MocapFrame& frame : calibration)
    if (frame.type == type) return &frame;
  return nullptr;
}

const MocapFrame* MocapMetadata::reference() const {
  if (const MocapFrame* tpose = calibrationFrame("tpose")) return tpose;
  return calibrationFrame("rest");
}

void assignMvnBodyParts(MocapMetadata& metadata) {
  for (std::size_t i = 0; i < kBodyPartCount; ++i)
    metadata.body_parts[i] = metadata.segmentIndex(kMvnBodyPartSegments[i]).value_or(-1);
}

const std::vector<std::string>& mvnSegmentNames() {
  static const std::vector<std::string> names = {"Pelvis",
                                                 "L5",
                                                 "L3",
                                                 "T12",
                                                 "T8",
                                                 "Neck",
                                                 "Head",
                                                 "RightShoulder",
                                                 "RightUpperArm",
                                                 "RightForeArm",
                                                 "RightHand",
                                                 "LeftShoulder",
                                                 "LeftUpperArm",
                                                 "LeftForeArm",
                                                 "LeftHand",
                                                 "RightUpperLeg",
                                                 "RightLowerLeg",
                                                 "RightFoot",
                                                 "RightToe",
                                                 "LeftUpperLeg",
                                                 "LeftLowerLeg",
                                                 "LeftFoot",
                                                 "LeftToe"};
  return names;
}

std::unique_ptr<MocapReader> openMocapFile(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".mvnx") return std::make_unique<MvnxReader>(path);
  if (ext == ".bvh") return std::make_unique<BvhReader>(path);
  throw MocapError(path + ": unknown motion-capture format '" + ext + "' (expected .mvnx or .bvh)");
}

MocapRecording readAll(MocapReader& reader) {
  MocapRecording recording;
  recording.metadata = reader.metadata();
  MocapFrame frame;
  while (reader.next(frame)) recording.frames.push_back(frame);
  return recording;
}

MocapRecording loadMocapFile(const std::string& path) {
  const std::unique_ptr<MocapReader> reader = openMocapFile(path);
  return readAll(*reader);
}

}  // namespace mobimo::imitation
