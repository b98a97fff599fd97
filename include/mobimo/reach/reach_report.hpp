#pragma once
// The reach commands' results as data, and their JSON (what `mobimo reach build|invert|stance|
// eval|info` print; the Python bindings and the web server call the same functions):
//
//   const MapFileInfo info = describeMapFile("omnirob_irm.h5");   // verifies the checksum
//   StanceSelector selector(irm);
//   addSceneObjects(scene::loadSceneWorld("kitchen.yaml"), selector.robot().world());
//   const StanceReport r = queryStance(selector, grasp, params, /*floor_candidates=*/true);
//   nlohmann::json j = toJson(r, irm);
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/reach/inverse_reachability_map.hpp>
#include <mobimo/reach/reachability_map.hpp>
#include <mobimo/scene/scene.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mobimo::reach {

/// A 64-bit checksum as 16 lower-case hex digits (how files and the CLI show it).
std::string checksumHex(std::uint64_t checksum);

/// The joints `reach build --lock auto` freezes at 0: the joint whose child is the tip (a
/// gripper's finger joint moves the tip frame without moving the TCP's reach); empty otherwise.
/// Throws std::invalid_argument (Model::frameIndex) when the model has no link `tip`.
std::vector<std::string> tipJointToLock(const core::Model& model, const std::string& tip);

/// Adds a scene's world to a stance query's collision world: its obstacles and OctoMap as
/// environment objects, its attached objects fixed to the robot's links. Throws
/// std::invalid_argument naming the scene file and the object when a link is not the robot's.
void addSceneObjects(const scene::Scene& scene, collision::CollisionWorld& world);

/// What `reach build` reports of a saved map: counts of the build and of the file
/// (file_bytes, checksum of the file at `path`), the cell kind and the number of processes.
nlohmann::json buildJson(const ReachabilityMap& map, const std::string& path, int ranks);

/// What `reach invert` reports: voxels, configs, memory_bytes, bins, file_bytes, invert_s.
nlohmann::json invertJson(const InverseReachabilityMap& irm, const std::string& path,
                          double seconds);

/// A stance query's answer with what a caller needs to use it.
struct StanceReport {
  StanceResult stance;
  /// URDF joint name -> position of the whole-body configuration (mimic joints included, as
  /// multiplier * q + offset); empty when no stance was found.
  std::map<std::string, double> configuration;
  /// Every floor candidate of Alg. 5 (StanceSelector::candidates), when asked for.
  std::optional<std::vector<StanceCandidate>> floor_candidates;
};

/// selector.select(grasp, params), the configuration by joint name and, with
/// `with_floor_candidates`, every candidate of the faithful scan (for the picture).
StanceReport queryStance(StanceSelector& selector, const core::Transform& grasp,
                         const StanceParams& params, bool with_floor_candidates);

/// {found, stance: [x, y, yaw] | null, stance_frame, configuration, manipulability, refined,
/// position_error_m, orientation_error_rad, candidates, query_ms, total_ms, floor_candidates?}.
nlohmann::json toJson(const StanceReport& report, const InverseReachabilityMap& irm);

/// The experiment's success rates and query times plus the map's memory; the faithful query's
/// figures only when it ran (result.irm_faithful_success >= 0).
nlohmann::json toJson(const EvalResult& result, std::size_t memory_bytes);

/// A map file as `reach info` shows it (loading it verifies the stored checksum).
struct MapFileInfo {
  std::string path;
  std::string kind;  ///< "rm" or "irm"
  std::string robot, root, tip, mode, stance_frame;
  std::string steps;  ///< "joint=step,..." in map order
  double voxel_size = 0.0, orientation_bin = 0.0, build_s = 0.0;
  std::uint64_t configs_sampled = 0, configs_valid = 0;
  std::size_t entries = 0, voxels = 0;
  std::size_t memory_bytes = 0;  ///< in memory as loaded (with the IRM's indexes)
  std::uintmax_t file_bytes = 0;
  std::uint64_t checksum = 0;
};

/// Loads the map (forward or inverse) at `path`; throws MapFileError (corrupt, wrong version).
MapFileInfo describeMapFile(const std::string& path);

nlohmann::json toJson(const MapFileInfo& info);

}  // namespace mobimo::reach
