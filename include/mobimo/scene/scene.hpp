#pragma once
// Scene files (YAML, format in docs/scenes.md): robot, world obstacles, attached objects, start and goal
// (configuration or end-effector pose) and an optional task constraint.
//
//   scene::Scene s = scene::loadScene("scenes/plan/liquid_transport.yaml");
//   core::Model model = core::buildModelFromUrdfFile(s.robot_path);
//   collision::CollisionWorld world = scene::buildCollisionWorld(s, model);
//
// Every length in metres, every angle in radians, every pose in the world frame unless stated.
// Unknown keys, wrong types and bad values throw SceneError whose message names the file and line.
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/collision/shapes.hpp>
#include <mobimo/core/model.hpp>

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace mobimo::scene {

/// Bad scene input; the message is "file:line: reason".
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An environment object: one shape at a world pose.
struct Obstacle {
  std::string name;
  collision::Shape shape;
  core::Transform pose;  ///< world
};

/// An object fixed to a robot link.
struct AttachedObject {
  std::string name;
  std::string link;
  collision::Shape shape;
  core::Transform pose;  ///< in the link frame
};

/// A tree root: a joint configuration or an end-effector pose (exactly one is set).
struct Endpoint {
  std::optional<Eigen::VectorXd> config;   ///< dim model.nq, URDF joint order [m or rad]
  std::optional<core::Transform> ee_pose;  ///< world pose of task.ee_link
};

/// Task constraint of docs/scenes.md (seed Eqs. 5.5-5.6).
struct ConstraintSpec {
  bool frame_is_start = true;  ///< task frame = end-effector pose at the start
  core::Transform frame;       ///< task frame (world) when frame_is_start is false
  std::array<bool, 6> t_cc{};  ///< constrained coordinates x, y, z, roll, pitch, yaw
  /// [neg, pos] admissible displacement per coordinate [m or rad], neg <= pos.
  std::array<std::array<double, 2>, 6> bounds{};
};

struct Scene {
  std::string name;
  std::string source;      ///< the scene file (as given)
  std::string robot_path;  ///< URDF path, resolved (scene folder, then repository root)
  Eigen::Vector3d bounds_min = Eigen::Vector3d(-10, -10, 0);  ///< [m] world sampling bounds
  Eigen::Vector3d bounds_max = Eigen::Vector3d(10, 10, 3);
  std::vector<Obstacle> obstacles;
  std::optional<std::string> octomap;  ///< resolved path of an OctoMap file
  std::vector<AttachedObject> attached;
  std::string ee_link;
  Endpoint start, goal;
  std::optional<ConstraintSpec> constraint;
};

/// Read a scene file. `repository_root` is the second place where relative paths are looked
/// up (the first is the scene file's folder); empty means the current directory.
Scene loadScene(const std::string& path, const std::string& repository_root = "");

/// Only the world (bounds, obstacles, octomap) and the attached objects of a scene file, for
/// tools that bring their own robot and task (`reach stance --scene`): `robot` and `task` may be
/// absent (read and checked when present); same checks and messages as loadScene.
Scene loadSceneWorld(const std::string& path, const std::string& repository_root = "");

/// Parse scene text; `source` names it in messages, `base_dir` resolves relative paths.
Scene parseScene(const std::string& text, const std::string& source = "<string>",
                 const std::string& base_dir = ".", const std::string& repository_root = "");

/// Check the scene against the model (joint count of configs, link names); throws SceneError.
void validateScene(const Scene& scene, const core::Model& model);

/// The collision world of the scene: robot geometry and ACM from robot_path (+ SRDF), every
/// obstacle, the OctoMap and the attached objects. Throws SceneError on bad geometry.
collision::CollisionWorld buildCollisionWorld(const Scene& scene, const core::Model& model);

}  // namespace mobimo::scene
