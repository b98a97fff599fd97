#pragma once
// The data the 3-D viewer draws for an imitation trajectory (`mobimo view traj.csv`, web/src/
// viewer.js): per frame the joint values, the root pose that puts the lowest sole on the floor,
// the support polygon, the CoM projection with its stability margin, the world positions of the
// end frames (grippers, soles, head) and, with the recording, the human skeleton scaled to the
// robot beside it. All kinematics is mobimo's (core FK, CoM, support polygon); the page only
// draws it, so what it shows is what the library computed.
//
//   const TrajectoryView v = trajectoryView("traj.csv", "models/nao.urdf", "walk.mvnx");
//   std::ofstream("view.json") << toJson(v).dump();
#include <mobimo/core/se3.hpp>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mobimo::imitation {

struct TrajectoryViewFrame {
  double time = 0.0;                     ///< [s] the CSV's time column
  std::map<std::string, double> joints;  ///< the CSV's joint columns [rad]
  /// Root pose in the world: the robot hangs so that its lowest sole touches the floor z = 0.
  core::Transform root;
  std::vector<Eigen::Vector2d> support;  ///< support polygon (world x, y) of the soles within 5 mm
  bool double_support = false;           ///< two or more soles support
  Eigen::Vector2d com = Eigen::Vector2d::Zero();  ///< CoM projection (world x, y)
  bool stable = false;
  double margin_m = 0.0;  ///< signed distance of the CoM projection inside the polygon [m]
  /// World positions of l_gripper, r_gripper, l_sole, r_sole, Head (those the robot has).
  std::map<std::string, Eigen::Vector3d> links;
  /// The human's segment positions at this time (latest recording frame not after it), scaled
  /// to 0.55 m tall, 0.6 m to the robot's left, feet on the floor; nullopt without a recording.
  std::optional<std::vector<Eigen::Vector3d>> human;
};

struct TrajectoryView {
  std::string title, summary;
  std::string robot_urdf;  ///< "models/<file name>": where the page loads the robot from
  std::vector<TrajectoryViewFrame> frames;
  Eigen::Vector3d bounds_min = Eigen::Vector3d::Zero(), bounds_max = Eigen::Vector3d::Zero();
  bool has_recording = false;
  std::vector<std::array<int, 2>> human_bones;  ///< (parent, child) segment indices
};

/// Reads a trajectory CSV of `imitate --out` (header `time,<joint>...`, one row per frame) for
/// the robot `urdf_path` (SRDF beside it: the soles) and, when `recording_path` is not empty,
/// the recording it imitates (MVNX/BVH). Throws std::invalid_argument naming file and line
/// (unknown joint column, wrong value count, a value that is no finite number, no frames) and
/// the readers' errors for the model and the recording.
TrajectoryView trajectoryView(const std::string& csv_path, const std::string& urdf_path,
                              const std::string& recording_path = "");

/// The viewer's JSON: {kind: "imitation", title, summary, robot_urdf, frames: [{time, joints,
/// root (column-major 4x4), support, support_mode, com, stable, margin_m, links, human?}],
/// bounds, human_bones?, plot: the stability margin per frame}.
nlohmann::json toJson(const TrajectoryView& view);

}  // namespace mobimo::imitation
