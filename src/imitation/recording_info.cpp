// mocap info: the recording's header, its frame count, and the skeleton's mapping.
#include <mobimo/imitation/bvh_reader.hpp>
#include <mobimo/imitation/recording_info.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace mobimo::imitation {

namespace {

bool isBvh(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".bvh";
}

}  // namespace

std::unique_ptr<MocapReader> openRecording(const std::string& path,
                                           const RecordingOptions& options) {
  if (!isBvh(path)) {
    if (!options.mapping_file.empty() || options.meters_per_unit > 0.0)
      throw MocapError(path + ": --mapping and --unit apply to BVH files only");
    return openMocapFile(path);
  }
  BvhOptions bvh;
  if (!options.mapping_file.empty()) bvh.mapping = loadBvhMapping(options.mapping_file);
  if (options.meters_per_unit > 0.0) bvh.meters_per_unit = options.meters_per_unit;
  auto reader = std::make_unique<BvhReader>(path, bvh);
  if (!reader->mapping()) throw MocapError(path + ": " + reader->detection().refusal());
  return reader;
}

RecordingInfo describeRecording(const std::string& path, const RecordingOptions& options) {
  const std::unique_ptr<MocapReader> reader = openRecording(path, options);
  RecordingInfo info;
  MocapFrame frame;
  double first_time = 0.0, last_time = 0.0;
  while (reader->next(frame)) {
    if (info.frames == 0) first_time = frame.time;
    last_time = frame.time;
    ++info.frames;
  }
  const MocapMetadata& meta = reader->metadata();
  info.format = meta.format;
  info.version = meta.version;
  info.rate_hz = meta.frame_rate;
  info.duration_s = info.frames == 0     ? 0.0
                    : info.rate_hz > 0.0 ? static_cast<double>(info.frames) / info.rate_hz
                                         : last_time - first_time;
  info.segments = meta.segment_names.size();
  info.configuration = meta.configuration;
  info.has_tpose = meta.reference() != nullptr;
  for (std::size_t p = 0; p < kBodyPartCount; ++p)
    if (meta.body_parts[p] >= 0)
      info.body_parts[p] = meta.segment_names[static_cast<std::size_t>(meta.body_parts[p])];
  info.convention = "mvn";
  if (const auto* bvh = dynamic_cast<const BvhReader*>(reader.get())) {
    info.convention = bvh->detection().convention;
    info.stripped_prefix = bvh->detection().stripped_prefix;
    info.tried = bvh->detection().tried;
    info.meters_per_unit = bvh->metersPerUnit();
    info.rest_height_m = bvh->restHeight();
  }
  return info;
}

nlohmann::json toJson(const RecordingInfo& info) {
  nlohmann::json out = {
      {"format", std::string(formatName(info.format))},
      {"frames", info.frames},
      {"rate_hz", info.rate_hz},
      {"segments", info.segments},
      {"configuration",
       info.configuration.empty() ? nlohmann::json(nullptr) : nlohmann::json(info.configuration)},
      {"has_tpose", info.has_tpose},
      {"duration_s", info.duration_s},
      {"convention", info.convention}};
  if (info.format == MocapFormat::Mvnx) out["version"] = info.version;
  nlohmann::json parts = nlohmann::json::object();
  for (std::size_t p = 0; p < kBodyPartCount; ++p)
    parts[std::string(bodyPartName(static_cast<BodyPart>(p)))] =
        info.body_parts[p].empty() ? nlohmann::json(nullptr) : nlohmann::json(info.body_parts[p]);
  out["body_parts"] = parts;
  if (info.format == MocapFormat::Bvh) {
    out["mapping"] = info.convention;  // the name, as before the conventions (kept for scripts)
    out["stripped_prefix"] = info.stripped_prefix;
    nlohmann::json tried = nlohmann::json::array();
    for (const ConventionAttempt& a : info.tried)
      tried.push_back({{"convention", a.convention}, {"missing", a.missing}});
    out["tried"] = tried;
    if (info.meters_per_unit) out["meters_per_unit"] = *info.meters_per_unit;
    if (info.rest_height_m) out["rest_height_m"] = *info.rest_height_m;
  }
  return out;
}

}  // namespace mobimo::imitation
