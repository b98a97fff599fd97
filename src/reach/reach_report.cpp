// The reach commands' results and JSON (include/mobimo/reach/reach_report.hpp).
#include <mobimo/reach/map_io.hpp>
#include <mobimo/reach/reach_report.hpp>
#include <mobimo/reach/reach_robot.hpp>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace mobimo::reach {

std::string checksumHex(std::uint64_t checksum) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(checksum));
  return text;
}

std::vector<std::string> tipJointToLock(const core::Model& model, const std::string& tip) {
  const core::Frame& frame = model.frames[static_cast<std::size_t>(model.frameIndex(tip))];
  const std::string& joint = model.bodies[static_cast<std::size_t>(frame.body)].joint_name;
  if (!joint.empty() && frame.parent_joint == joint) return {joint};
  return {};
}

void addSceneObjects(const scene::Scene& scene, collision::CollisionWorld& world) {
  for (const scene::Obstacle& o : scene.obstacles) world.addObject(o.name, o.shape, o.pose);
  if (scene.octomap)
    world.addObject("octomap", collision::OctoMap{*scene.octomap, nullptr},
                    core::Transform::identity());
  for (const scene::AttachedObject& a : scene.attached) {
    try {
      world.attachObject(a.name, a.link, a.shape, a.pose);
    } catch (const std::exception& e) {
      throw std::invalid_argument(scene.source + ": attached object '" + a.name + "': " + e.what());
    }
  }
}

nlohmann::json buildJson(const ReachabilityMap& map, const std::string& path, int ranks) {
  return {{"configs_sampled", map.configs_sampled},
          {"configs_valid", map.configs_valid},
          {"voxels", map.numVoxels()},
          {"entries", map.numEntries()},
          {"build_s", map.build_seconds},
          {"file_bytes", std::filesystem::file_size(path)},
          {"joints", map.joint_names},
          {"locked", map.locked},
          {"part_a_valid", map.a_samples.size()},
          {"part_a_sampled", map.a_sampled},
          {"part_b_valid", map.b_valid},
          {"part_b_sampled", map.b_sampled},
          {"cells", map.orientation_bin > 0 ? "voxel-orientation" : "voxel"},
          {"ranks", ranks},
          {"checksum", checksumHex(mapFileChecksum(path))}};
}

nlohmann::json invertJson(const InverseReachabilityMap& irm, const std::string& path,
                          double seconds) {
  return {{"voxels", irm.numVoxels()},
          {"configs", irm.map.numEntries()},
          {"memory_bytes", irm.memoryBytes()},
          {"bins", irm.bin_keys.size()},
          {"file_bytes", std::filesystem::file_size(path)},
          {"invert_s", seconds}};
}

StanceReport queryStance(StanceSelector& selector, const core::Transform& grasp,
                         const StanceParams& params, bool with_floor_candidates) {
  StanceReport report;
  report.stance = selector.select(grasp, params);
  if (with_floor_candidates) report.floor_candidates = selector.candidates(grasp, params);
  if (report.stance.found) {
    const core::Model& model = selector.robot().model();
    for (std::size_t k = 1; k < model.bodies.size(); ++k) {
      const core::Body& body = model.bodies[k];
      report.configuration[body.joint_name] =
          body.multiplier * report.stance.q[body.variable] + body.offset;
    }
  }
  return report;
}

nlohmann::json toJson(const StanceReport& report, const InverseReachabilityMap& irm) {
  const StanceResult& s = report.stance;
  nlohmann::json configuration = nlohmann::json::object();
  for (const auto& [joint, value] : report.configuration) configuration[joint] = value;
  nlohmann::json out = {{"found", s.found},
                        {"stance", s.found ? nlohmann::json{s.x, s.y, s.yaw} : nlohmann::json()},
                        {"stance_frame", irm.map.stance_frame},
                        {"configuration", configuration},
                        {"manipulability", s.manipulability},
                        {"refined", s.refined},
                        {"position_error_m", s.position_error_m},
                        {"orientation_error_rad", s.orientation_error_rad},
                        {"candidates", s.candidates},
                        {"query_ms", s.query_ms},
                        {"total_ms", s.total_ms}};
  if (report.floor_candidates) out["floor_candidates"] = report.floor_candidates->size();
  return out;
}

nlohmann::json toJson(const EvalResult& r, std::size_t memory_bytes) {
  nlohmann::json out = {{"irm_success", r.irm_success},
                        {"irm_refined_success", r.irm_refined_success},
                        {"rm_random_success", r.rm_random_success},
                        {"rm_random_candidates_success", r.rm_random_candidates_success},
                        {"candidates", r.candidates},
                        {"samples", r.samples},
                        {"query_ms_mean", r.query_ms_mean},
                        {"query_ms_p50", r.query_ms_p50},
                        {"query_ms_p99", r.query_ms_p99},
                        {"refined_ms_mean", r.refined_ms_mean},
                        {"refined_ms_p50", r.refined_ms_p50},
                        {"refined_ms_p99", r.refined_ms_p99},
                        {"memory_bytes", memory_bytes}};
  if (r.irm_faithful_success >= 0) {
    out["irm_faithful_success"] = r.irm_faithful_success;
    out["faithful_query_ms_mean"] = r.faithful_ms_mean;
    out["faithful_query_ms_p99"] = r.faithful_ms_p99;
  }
  return out;
}

MapFileInfo describeMapFile(const std::string& path) {
  MapFileInfo info;
  info.path = path;
  info.kind = mapFileKind(path);
  InverseReachabilityMap irm;
  if (info.kind == "irm")
    irm = loadInverseReachabilityMap(path);
  else
    irm.map = loadReachabilityMap(path);  // verifies the checksum
  const ReachabilityMap& map = irm.map;
  std::ostringstream steps;
  for (std::size_t i = 0; i < map.joint_names.size(); ++i)
    steps << (i ? "," : "") << map.joint_names[i] << "=" << map.steps[i];
  info.robot = map.robot_name;
  info.root = map.root;
  info.tip = map.tip;
  info.mode = toString(map.mode);
  info.stance_frame = map.stance_frame;
  info.steps = steps.str();
  info.voxel_size = map.voxel_size;
  info.orientation_bin = map.orientation_bin;
  info.build_s = map.build_seconds;
  info.configs_sampled = map.configs_sampled;
  info.configs_valid = map.configs_valid;
  info.entries = map.numEntries();
  info.voxels = map.numVoxels();
  info.memory_bytes = info.kind == "irm" ? irm.memoryBytes() : map.memoryBytes();
  info.file_bytes = std::filesystem::file_size(path);
  info.checksum = mapFileChecksum(path);
  return info;
}

nlohmann::json toJson(const MapFileInfo& info) {
  return {{"kind", info.kind},
          {"robot", info.robot},
          {"root", info.root},
          {"tip", info.tip},
          {"mode", info.mode},
          {"stance_frame", info.stance_frame},
          {"steps", info.steps},
          {"voxel_size", info.voxel_size},
          {"orientation_bin", info.orientation_bin},
          {"configs_sampled", info.configs_sampled},
          {"configs_valid", info.configs_valid},
          {"entries", info.entries},
          {"voxels", info.voxels},
          {"memory_bytes", info.memory_bytes},
          {"build_s", info.build_s},
          {"file_bytes", info.file_bytes},
          {"checksum", checksumHex(info.checksum)}};
}

}  // namespace mobimo::reach
