#pragma once
// The data the 3-D viewer draws for a reachability map (`mobimo view map.h5`, web/src/viewer.js):
// one cube per non-empty position voxel of the forward map, coloured by the voxel's highest
// Yoshikawa manipulability (Eq. 4.5) or by its reachability index (% of the roll-pitch-yaw bins
// reached, as `reach build --svg-color reachability` draws it, docs/reach.md), the robot at the
// chosen stance (seed Alg. 5) or standing at the origin, and the grasp when given.
//
// Everything is placed in the world frame of a stance query (the floor is z = 0): the stance
// frame (NAO: the support sole; omniRob: base_link) at the stance (x, y, yaw), or at the origin
// without one, and the voxels, which the map files in its root frame, carried along with it. An
// inverse map's voxels are its forward map's (the tip poses rebuilt from the stored entries).
//
//   reach::MapViewParams p;
//   p.stance = reach::MapViewStance{0.1, -0.4, 0.3, {}};
//   const reach::MapView v = reach::mapView("omnirob_irm.h5", p);
//   std::ofstream("view.json") << toJson(v).dump();
#include <mobimo/core/se3.hpp>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mobimo::reach {

struct ReachabilityMap;

/// A stance to show: the stance frame's floor pose and, when known, the whole-body configuration
/// (URDF joint name -> value, as `reach stance --json` prints it under "configuration").
struct MapViewStance {
  double x = 0.0, y = 0.0, yaw = 0.0;           ///< [m, m, rad]
  std::map<std::string, double> configuration;  ///< empty: the map's rest configuration
};

enum class MapViewColor {
  Manipulability,     ///< the highest Yoshikawa manipulability of the voxel's configurations
  ReachabilityIndex,  ///< % of the roll-pitch-yaw bins (map bin, or 0.3 rad) reached
};
/// "manipulability" or "reachability"; throws std::invalid_argument otherwise.
MapViewColor mapViewColorFromString(const std::string& text);

struct MapViewParams {
  MapViewColor color = MapViewColor::Manipulability;
  std::optional<MapViewStance> stance;
  /// Tip pose in the world (the floor is z = 0) to mark, e.g. the grasp of the stance query.
  std::optional<core::Transform> grasp;
};

/// One non-empty position voxel.
struct MapViewVoxel {
  std::uint64_t key = 0;                             ///< position voxel key (voxelOfCell)
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< world [m]
  double manipulability = 0.0;                       ///< highest w of its configurations (Eq. 4.5)
  double reachability = 0.0;                         ///< [%] of the roll-pitch-yaw bins reached
  std::uint32_t configurations = 0;                  ///< stored entries in the voxel
};

struct MapView {
  std::string title, summary;
  std::string kind;  ///< "rm" or "irm": what the file holds
  std::string robot_name, root, tip, stance_frame;
  std::string urdf_text;  ///< the map's own robot description (served as data/robot.urdf)
  double voxel_size = 0.0;
  double orientation_bin = 0.0;  ///< [rad] of the reachability index
  MapViewColor color = MapViewColor::Manipulability;
  std::vector<MapViewVoxel> voxels;                         ///< sorted by key
  std::vector<std::string> variable_names;                  ///< dim model.nq
  Eigen::VectorXd q;                                        ///< dim model.nq: the robot as drawn
  core::Transform model_root;                               ///< the URDF root link in the world
  core::Transform stance_world;                             ///< the stance frame in the world
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();  ///< the map's root frame, world
  bool has_stance = false;
  std::optional<core::Transform> grasp;
  Eigen::Vector3d bounds_min = Eigen::Vector3d::Zero(), bounds_max = Eigen::Vector3d::Zero();
};

/// The voxels of a map in its root frame (centre in `center`): highest manipulability and
/// reachability index per non-empty position voxel, sorted by voxel key. A forward map's voxels
/// come from its cell keys; `map` may also be an inverse map's forward map (entries reordered,
/// entry_cell holding inverse keys: pass `entry_cells_are_forward = false`), whose tip poses
/// are then rebuilt from the entries.
std::vector<MapViewVoxel> mapVoxels(const ReachabilityMap& map, bool entry_cells_are_forward);

/// Reads a map file (forward or inverse, format of docs/reach.md) and places it as described
/// above. Throws MapFileError naming the file (unreadable, corrupt, wrong kind) and
/// std::invalid_argument for a configuration naming a joint the robot does not have.
MapView mapView(const std::string& map_file, const MapViewParams& params = {});

/// Reads the stance of `reach stance --json` ({found, stance: [x, y, yaw], configuration}) or
/// "x,y,yaw". Throws std::invalid_argument naming the file and the cause (not JSON, no stance
/// found, a stance of the wrong size).
MapViewStance parseMapViewStance(const std::string& file_or_xyyaw);

/// The viewer's JSON: {kind: "map", map_kind, title, summary, robot_urdf: "data/robot.urdf",
/// frames: [{time: 0, joints, root, links: {ROOT: [x, y, z]}}], voxels: {size, color_by,
/// centers, manipulability, reachability, values (the colour's value scaled to [0, 1])},
/// stance?: {x, y, yaw, frame}, grasp?: [x, y, z], bounds}.
nlohmann::json toJson(const MapView& view);

}  // namespace mobimo::reach
