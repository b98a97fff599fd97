#pragma once
// The data the 3-D viewer draws for a planned path (`mobimo view path.json --scene S`,
// web/src/viewer.js): the waypoints densified for playback (10 frames per segment, 0.1 s
// apart), per frame the joint values, the end effector's world position and, when the path
// carries its task constraint, the end effector's displacement in the task frame (Eq. 5.7) and
// its violation of the bounds (Eqs. 5.9-5.12); the scene's obstacles. All kinematics is mobimo's
// own FK; the page only draws it.
//
//   const PathView v = pathView("path.json", "scenes/plan/liquid_transport.yaml");
//   std::ofstream("view.json") << toJson(v).dump();
#include <mobimo/plan/task_constraint.hpp>
#include <mobimo/scene/scene.hpp>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace mobimo::plan {

struct PathViewFrame {
  double time = 0.0;                                      ///< [s] playback time
  Eigen::VectorXd q;                                      ///< dim model.nq
  Eigen::Vector3d ee_position = Eigen::Vector3d::Zero();  ///< world [m]
  core::Vector6d displacement = core::Vector6d::Zero();   ///< task-frame dx (with a constraint)
  double violation = 0.0;  ///< constraintViolation(constraint, dx) (with a constraint)
};

struct PathView {
  std::string title, summary;
  std::string robot_urdf;  ///< "models/<file name>": where the page loads the robot from
  std::string ee_link;
  std::vector<std::string> variable_names;  ///< dim model.nq
  std::size_t waypoints = 0;
  std::vector<PathViewFrame> frames;
  std::vector<scene::Obstacle> obstacles;
  Eigen::Vector3d bounds_min = Eigen::Vector3d::Zero(), bounds_max = Eigen::Vector3d::Zero();
  std::optional<TaskConstraint> constraint;  ///< from the path file's task_frame and bounds
};

/// Frames of playback per path segment.
inline constexpr int kPathViewStepsPerSegment = 10;

/// Reads a path file of `plan --out` ({waypoints: [[...]...], task_frame?: {xyz, rpy}, t_cc?,
/// bounds?}) and the scene it was planned in. Throws std::invalid_argument naming the file (not
/// JSON, no waypoints, a waypoint of the wrong size) and the scene's errors.
PathView pathView(const std::string& path_file, const std::string& scene_file);

/// The viewer's JSON: {kind: "path", title, summary, robot_urdf, frames: [{time, joints, links:
/// {ee: [x, y, z]}, deviation?}], obstacles: [{matrix, type, ...}], bounds, plot? (the
/// constrained coordinates' displacement, Fig. 5.6)}.
nlohmann::json toJson(const PathView& view);

}  // namespace mobimo::plan
