// mobimo.scene: planning scene files (YAML, docs/scenes.md): load, load the world only, validate.
#include "bindings.hpp"

#include <mobimo/collision/collision_world.hpp>
#include <mobimo/scene/scene.hpp>

namespace mobimo::python {

void addSceneObjects(const scene::Scene& s, collision::CollisionWorld& world) {
  for (const scene::Obstacle& o : s.obstacles) world.addObject(o.name, o.shape, o.pose);
  if (s.octomap)
    world.addObject("octomap", collision::OctoMap{*s.octomap, nullptr},
                    core::Transform::identity());
  for (const scene::AttachedObject& a : s.attached) {
    try {
      world.attachObject(a.name, a.link, a.shape, a.pose);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(s.source + ": attached object '" + a.name + "': " + e.what());
    }
  }
}

namespace {

std::optional<py::array_t<double>> eePose(const scene::Endpoint& e) {
  if (!e.ee_pose) return std::nullopt;
  return toMatrix(*e.ee_pose);
}

}  // namespace

void bindScene(py::module_& m) {
  m.doc() =
      "Planning scenes (docs/scenes.md): robot, obstacles, attached objects, start, goal "
      "and task constraint. Bad files raise SceneError ('file:line: reason').";
  py::class_<scene::Obstacle>(m, "Obstacle")
      .def_readonly("name", &scene::Obstacle::name)
      .def_readonly("shape", &scene::Obstacle::shape)
      .def_property_readonly("pose", [](const scene::Obstacle& o) { return toMatrix(o.pose); });
  py::class_<scene::AttachedObject>(m, "AttachedObject")
      .def_readonly("name", &scene::AttachedObject::name)
      .def_readonly("link", &scene::AttachedObject::link)
      .def_readonly("shape", &scene::AttachedObject::shape)
      .def_property_readonly(
          "pose", [](const scene::AttachedObject& o) { return toMatrix(o.pose); },
          "In the link frame.");
  py::class_<scene::Scene>(m, "Scene")
      .def_readonly("name", &scene::Scene::name)
      .def_readonly("source", &scene::Scene::source)
      .def_readonly("robot_path", &scene::Scene::robot_path)
      .def_readonly("bounds_min", &scene::Scene::bounds_min)
      .def_readonly("bounds_max", &scene::Scene::bounds_max)
      .def_readonly("obstacles", &scene::Scene::obstacles)
      .def_readonly("octomap", &scene::Scene::octomap)
      .def_readonly("attached", &scene::Scene::attached)
      .def_readonly("ee_link", &scene::Scene::ee_link)
      .def_property_readonly(
          "start_config", [](const scene::Scene& s) { return s.start.config; },
          "Start configuration (dim nq), or None when the start is a pose.")
      .def_property_readonly("goal_config", [](const scene::Scene& s) { return s.goal.config; })
      .def_property_readonly(
          "start_pose", [](const scene::Scene& s) { return eePose(s.start); },
          "Start end-effector pose (4x4), or None.")
      .def_property_readonly("goal_pose", [](const scene::Scene& s) { return eePose(s.goal); })
      .def_property_readonly("constrained",
                             [](const scene::Scene& s) { return s.constraint.has_value(); })
      .def("__repr__", [](const scene::Scene& s) {
        return "<mobimo.scene.Scene '" + s.name + "' " + std::to_string(s.obstacles.size()) +
               " obstacles>";
      });
  m.def("load", &scene::loadScene, py::arg("path"), py::arg("repository_root") = "",
        "Read a scene file; relative paths resolve against its folder, then repository_root.");
  m.def("load_world", &scene::loadSceneWorld, py::arg("path"), py::arg("repository_root") = "",
        "Only the world and attached objects of a scene file (robot and task may be absent).");
  m.def("parse", &scene::parseScene, py::arg("text"), py::arg("source") = "<string>",
        py::arg("base_dir") = ".", py::arg("repository_root") = "", "Parse scene text.");
  m.def(
      "validate",
      [](const scene::Scene& s, const RobotModel& robot) { scene::validateScene(s, robot.model); },
      py::arg("scene"), py::arg("model"),
      "Check the scene against a model (joint counts, link names); SceneError otherwise.");
}

}  // namespace mobimo::python
