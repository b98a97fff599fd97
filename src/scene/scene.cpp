// Scene files (YAML) -> Scene -> CollisionWorld.
#include <mobimo/scene/scene.hpp>
#include <mobimo/scene/yaml_fields.hpp>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>
#include <system_error>

namespace mobimo::scene {
namespace {

namespace fs = std::filesystem;

struct Parser : YamlFields<SceneError> {
  std::string base_dir;
  std::string repository_root;
  bool world_only = false;  // robot and task optional (loadSceneWorld)

  std::string text(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) fail(node, what + " must be a string");
    return node.as<std::string>();
  }

  Eigen::VectorXd vector(const YAML::Node& node, const std::string& what, int size = -1) const {
    if (!node.IsSequence()) fail(node, what + " must be a list of numbers");
    if (size >= 0 && static_cast<int>(node.size()) != size)
      fail(node, what + " needs " + std::to_string(size) + " numbers, got " +
                     std::to_string(node.size()));
    Eigen::VectorXd v(static_cast<Eigen::Index>(node.size()));
    for (std::size_t i = 0; i < node.size(); ++i)
      v[static_cast<Eigen::Index>(i)] = number(node[i], what);
    return v;
  }

  core::Transform pose(const YAML::Node& node, const std::string& what) const {
    checkKeys(node, what, {"xyz", "rpy"});
    const Eigen::Vector3d xyz = node["xyz"] ? Eigen::Vector3d(vector(node["xyz"], what + ".xyz", 3))
                                            : Eigen::Vector3d::Zero();
    const Eigen::Vector3d rpy = node["rpy"] ? Eigen::Vector3d(vector(node["rpy"], what + ".rpy", 3))
                                            : Eigen::Vector3d::Zero();
    return core::transformFromXyzRpy(xyz, rpy);
  }

  std::string resolve(const YAML::Node& node, const std::string& file) const {
    // a name the file system refuses (too long, ...) is a file not found, not an escape of
    // std::filesystem's error (found by fuzz_scene)
    const auto exists = [](const fs::path& candidate) {
      std::error_code ec;
      return fs::exists(candidate, ec);
    };
    const fs::path p(file);
    if (p.is_absolute()) {
      if (!exists(p)) fail(node, "file not found: " + file);
      return file;
    }
    const fs::path local = fs::path(base_dir) / p;
    if (exists(local)) return local.string();
    const fs::path repo = (repository_root.empty() ? fs::path(".") : fs::path(repository_root)) / p;
    if (exists(repo)) return repo.string();
    fail(node, "file not found: " + file + " (looked in " + base_dir + " and " +
                   (repository_root.empty() ? std::string(".") : repository_root) + ")");
  }

  double positive(const YAML::Node& node, const char* key, const std::string& what) const {
    const double v = number(require(node, key, what), what + "." + key);
    if (!(v > 0)) fail(node[key], what + "." + key + " must be positive");
    return v;
  }

  collision::Shape shape(const YAML::Node& node, const std::string& what) const {
    const std::string type = text(require(node, "type", what), what + ".type");
    if (type == "box") {
      const Eigen::Vector3d size = vector(require(node, "size", what), what + ".size", 3);
      if ((size.array() <= 0).any()) fail(node["size"], what + ".size must be positive");
      return collision::Box{size};
    }
    if (type == "cylinder")
      return collision::Cylinder{positive(node, "radius", what), positive(node, "length", what)};
    if (type == "capsule")
      return collision::Capsule{positive(node, "radius", what), positive(node, "length", what)};
    if (type == "sphere") return collision::Sphere{positive(node, "radius", what)};
    if (type == "mesh") {
      collision::Mesh mesh;
      mesh.file = resolve(node["file"], text(require(node, "file", what), what + ".file"));
      if (node["scale"]) mesh.scale = vector(node["scale"], what + ".scale", 3);
      return mesh;
    }
    fail(node["type"], what + ".type '" + type + "' is not box, cylinder, capsule, sphere or mesh");
  }

  void checkShapeKeys(const YAML::Node& node, const std::string& what, bool attached) const {
    if (attached)
      checkKeys(node, what,
                {"name", "link", "type", "size", "radius", "length", "file", "scale", "pose"});
    else
      checkKeys(node, what, {"name", "type", "size", "radius", "length", "file", "scale", "pose"});
  }

  Endpoint endpoint(const YAML::Node& node, const std::string& what) const {
    checkKeys(node, what, {"config", "ee_pose"});
    Endpoint e;
    if (node["config"]) e.config = vector(node["config"], what + ".config");
    if (node["ee_pose"]) e.ee_pose = pose(node["ee_pose"], what + ".ee_pose");
    if (e.config.has_value() == e.ee_pose.has_value())
      fail(node, what + " needs exactly one of 'config' and 'ee_pose'");
    return e;
  }

  ConstraintSpec constraint(const YAML::Node& node) const {
    const std::string what = "task.constraint";
    checkKeys(node, what, {"frame", "t_cc", "bounds"});
    ConstraintSpec c;
    if (node["frame"]) {
      const YAML::Node f = node["frame"];
      if (f.IsScalar()) {
        if (f.as<std::string>() != "start")
          fail(f, "task.constraint.frame must be 'start' or a pose");
        c.frame_is_start = true;
      } else {
        c.frame_is_start = false;
        c.frame = pose(f, what + ".frame");
      }
    }
    const Eigen::VectorXd t = vector(require(node, "t_cc", what), what + ".t_cc", 6);
    for (int i = 0; i < 6; ++i) {
      if (t[i] != 0.0 && t[i] != 1.0) fail(node["t_cc"], what + ".t_cc entries must be 0 or 1");
      c.t_cc[static_cast<std::size_t>(i)] = t[i] == 1.0;
    }
    const YAML::Node b = require(node, "bounds", what);
    if (!b.IsSequence() || b.size() != 6) fail(b, what + ".bounds needs 6 [neg, pos] pairs");
    for (std::size_t i = 0; i < 6; ++i) {
      const Eigen::VectorXd pair = vector(b[i], what + ".bounds", 2);
      if (pair[0] > pair[1]) fail(b[i], what + ".bounds: neg > pos");
      c.bounds[i] = {pair[0], pair[1]};
    }
    return c;
  }

  Scene scene(const YAML::Node& root) const {
    if (!root.IsMap()) fail(root, "a scene must be a mapping");
    checkKeys(root, "the scene", {"name", "robot", "world", "attached", "task"});
    Scene s;
    s.source = source;
    s.name = root["name"] ? text(root["name"], "name") : fs::path(source).stem().string();
    if (!world_only || root["robot"]) {
      const YAML::Node robot = require(root, "robot", "the scene");
      s.robot_path = resolve(robot, text(robot, "robot"));
    }
    std::set<std::string> names;
    if (const YAML::Node world = root["world"]) {
      checkKeys(world, "world", {"bounds", "obstacles", "octomap"});
      if (const YAML::Node b = world["bounds"]) {
        checkKeys(b, "world.bounds", {"min", "max"});
        s.bounds_min = vector(require(b, "min", "world.bounds"), "world.bounds.min", 3);
        s.bounds_max = vector(require(b, "max", "world.bounds"), "world.bounds.max", 3);
        if ((s.bounds_min.array() > s.bounds_max.array()).any()) fail(b, "world.bounds: min > max");
      }
      if (const YAML::Node obstacles = world["obstacles"]) {
        if (!obstacles.IsSequence()) fail(obstacles, "world.obstacles must be a list");
        for (const YAML::Node& o : obstacles) {
          checkShapeKeys(o, "an obstacle", false);
          Obstacle ob;
          ob.name = text(require(o, "name", "an obstacle"), "obstacle name");
          if (!names.insert(ob.name).second) fail(o, "duplicate object name '" + ob.name + "'");
          ob.shape = shape(o, "obstacle " + ob.name);
          ob.pose = o["pose"] ? pose(o["pose"], "obstacle " + ob.name + ".pose")
                              : core::Transform::identity();
          s.obstacles.push_back(std::move(ob));
        }
      }
      if (world["octomap"])
        s.octomap = resolve(world["octomap"], text(world["octomap"], "octomap"));
    }
    if (const YAML::Node attached = root["attached"]) {
      if (!attached.IsSequence()) fail(attached, "attached must be a list");
      for (const YAML::Node& o : attached) {
        checkShapeKeys(o, "an attached object", true);
        AttachedObject ob;
        ob.name = text(require(o, "name", "an attached object"), "attached object name");
        if (!names.insert(ob.name).second) fail(o, "duplicate object name '" + ob.name + "'");
        ob.link = text(require(o, "link", "attached object " + ob.name), "link");
        ob.shape = shape(o, "attached object " + ob.name);
        ob.pose = o["pose"] ? pose(o["pose"], "attached object " + ob.name + ".pose")
                            : core::Transform::identity();
        s.attached.push_back(std::move(ob));
      }
    }
    if (world_only && !root["task"]) return s;
    const YAML::Node task = require(root, "task", "the scene");
    checkKeys(task, "task", {"ee_link", "start", "goal", "constraint"});
    s.ee_link = text(require(task, "ee_link", "task"), "task.ee_link");
    s.start = endpoint(require(task, "start", "task"), "task.start");
    s.goal = endpoint(require(task, "goal", "task"), "task.goal");
    if (task["constraint"]) s.constraint = constraint(task["constraint"]);
    return s;
  }
};

}  // namespace

namespace {

Scene parseWith(const Parser& parser, const std::string& text) {
  const auto where = [&](const YAML::Mark& mark) {
    return parser.source + (mark.line >= 0 ? ":" + std::to_string(mark.line + 1) : "");
  };
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw SceneError(where(e.mark) + ": " + e.msg);
  }
  try {
    return parser.scene(root);
  } catch (const YAML::Exception& e) {
    throw SceneError(where(e.mark) + ": " + e.msg);
  }
}

std::string readSceneFile(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw SceneError(path + ": is a directory, not a scene file");
  std::ifstream in(path);
  if (!in) throw SceneError(path + ": cannot read the scene file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

std::string folderOf(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

}  // namespace

Scene parseScene(const std::string& text, const std::string& source, const std::string& base_dir,
                 const std::string& repository_root) {
  return parseWith(Parser{{source}, base_dir, repository_root}, text);
}

Scene loadScene(const std::string& path, const std::string& repository_root) {
  const std::string text = readSceneFile(path);
  return parseWith(Parser{{path}, folderOf(path), repository_root}, text);
}

Scene loadSceneWorld(const std::string& path, const std::string& repository_root) {
  const std::string text = readSceneFile(path);
  Parser parser{{path}, folderOf(path), repository_root};
  parser.world_only = true;
  return parseWith(parser, text);
}

void validateScene(const Scene& scene, const core::Model& model) {
  const auto check = [&](const Endpoint& e, const char* what) {
    if (e.config && e.config->size() != model.nq)
      throw SceneError(scene.source + ": task." + what + ".config has " +
                       std::to_string(e.config->size()) + " values, the robot has " +
                       std::to_string(model.nq) + " joints");
  };
  check(scene.start, "start");
  check(scene.goal, "goal");
  if (!model.findFrame(scene.ee_link))
    throw SceneError(scene.source + ": task.ee_link '" + scene.ee_link + "' is not a robot link");
  for (const AttachedObject& a : scene.attached)
    if (!model.findFrame(a.link))
      throw SceneError(scene.source + ": attached object " + a.name + ": unknown link '" + a.link +
                       "'");
}

collision::CollisionWorld buildCollisionWorld(const Scene& scene, const core::Model& model) {
  validateScene(scene, model);
  try {
    collision::CollisionWorld world =
        collision::CollisionWorld::fromUrdfFile(model, scene.robot_path);
    for (const Obstacle& o : scene.obstacles) world.addObject(o.name, o.shape, o.pose);
    if (scene.octomap)
      world.addObject("octomap", collision::OctoMap{*scene.octomap, nullptr},
                      core::Transform::identity());
    for (const AttachedObject& a : scene.attached)
      world.attachObject(a.name, a.link, a.shape, a.pose);
    return world;
  } catch (const SceneError&) {
    throw;
  } catch (const std::exception& e) {
    throw SceneError(scene.source + ": " + e.what());
  }
}

}  // namespace mobimo::scene
