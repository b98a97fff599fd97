// mobimo.collision: shapes, the CollisionWorld of a robot (URDF geometry, SRDF allowed pairs,
// environment and attached objects) and its queries (FCL).
#include "bindings.hpp"

#include <mobimo/collision/collision_world.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/scene/scene.hpp>

#include <pybind11/stl.h>

namespace mobimo::python {

namespace {

namespace co = mobimo::collision;

// A world bound to its robot: the Model stays alive while the world refers to it, and update(q)
// runs FK in the world's own Data.
struct RobotWorld {
  RobotWorld(std::shared_ptr<RobotModel> r)
      : robot(std::move(r)),
        world(co::CollisionWorld::fromUrdfFile(robot->model, robot->urdf_path)),
        data(robot->model) {}
  std::shared_ptr<RobotModel> robot;
  co::CollisionWorld world;
  core::Data data;
};

co::CheckScope scopeFromName(const std::string& scope) {
  if (scope == "all") return co::CheckScope::All;
  if (scope == "self") return co::CheckScope::Self;
  if (scope == "environment") return co::CheckScope::Environment;
  throw std::invalid_argument("scope must be 'all', 'self' or 'environment', not '" + scope + "'");
}

void update(RobotWorld& w, const Eigen::Ref<const Eigen::VectorXd>& q) {
  checkSize(q, w.robot->model.nq, "q");
  core::forwardKinematics(w.robot->model, w.data, q);
  w.world.update(w.data);
}

bool inCollision(RobotWorld& w, const std::string& scope) {
  return w.world.inCollision(scopeFromName(scope));
}

std::vector<co::CollisionPair> collidingPairs(RobotWorld& w, const std::string& scope) {
  return w.world.collidingPairs(scopeFromName(scope));
}

co::DistanceResult minimumDistance(RobotWorld& w, const std::string& scope) {
  return w.world.minimumDistance(scopeFromName(scope));
}

void addObject(RobotWorld& w, const std::string& name, const co::Shape& shape,
               const Eigen::Matrix4d& pose) {
  w.world.addObject(name, shape, toTransform(pose));
}

void attachObject(RobotWorld& w, const std::string& name, const std::string& link,
                  const co::Shape& shape, const Eigen::Matrix4d& pose_in_link) {
  w.world.attachObject(name, link, shape, toTransform(pose_in_link));
}

void setObjectPose(RobotWorld& w, const std::string& name, const Eigen::Matrix4d& pose) {
  w.world.setObjectPose(name, toTransform(pose));
}

std::vector<py::array_t<double>> shapePoses(const RobotWorld& w, const std::string& name) {
  std::vector<py::array_t<double>> out;
  for (const core::Transform& t : w.world.shapePoses(name)) out.push_back(toMatrix(t));
  return out;
}

}  // namespace

void bindCollision(py::module_& m) {
  m.doc() =
      "Collision checking (FCL): the robot's URDF collision shapes, the SRDF's allowed pairs, "
      "environment objects and objects attached to links.";
  py::class_<co::Box>(m, "Box", "Box centred on its frame; full side lengths [m].")
      .def(py::init([](const Eigen::Vector3d& size) { return co::Box{size}; }), py::arg("size"))
      .def_readwrite("size", &co::Box::size);
  py::class_<co::Sphere>(m, "Sphere")
      .def(py::init([](double radius) { return co::Sphere{radius}; }), py::arg("radius"))
      .def_readwrite("radius", &co::Sphere::radius);
  py::class_<co::Cylinder>(m, "Cylinder", "Axis along z, centred on its frame.")
      .def(py::init([](double radius, double length) {
             return co::Cylinder{radius, length};
           }),
           py::arg("radius"), py::arg("length"))
      .def_readwrite("radius", &co::Cylinder::radius)
      .def_readwrite("length", &co::Cylinder::length);
  py::class_<co::Capsule>(m, "Capsule", "Cylinder of `length` capped by hemispheres, axis z.")
      .def(py::init([](double radius, double length) {
             return co::Capsule{radius, length};
           }),
           py::arg("radius"), py::arg("length"))
      .def_readwrite("radius", &co::Capsule::radius)
      .def_readwrite("length", &co::Capsule::length);
  py::class_<co::Mesh>(m, "Mesh", "Triangle mesh file read by assimp (STL, OBJ, DAE, ...).")
      .def(py::init([](const std::string& file, const Eigen::Vector3d& scale) {
             return co::Mesh{file, scale};
           }),
           py::arg("file"), py::arg("scale") = Eigen::Vector3d::Ones())
      .def_readwrite("file", &co::Mesh::file)
      .def_readwrite("scale", &co::Mesh::scale);
  py::class_<co::TriangleMesh>(m, "TriangleMesh", "Triangle mesh given in memory.")
      .def(py::init([](const std::vector<Eigen::Vector3d>& vertices,
                       const std::vector<std::array<int, 3>>& triangles) {
             return co::TriangleMesh{vertices, triangles};
           }),
           py::arg("vertices"), py::arg("triangles"))
      .def_readwrite("vertices", &co::TriangleMesh::vertices)
      .def_readwrite("triangles", &co::TriangleMesh::triangles);
  py::class_<co::OctoMap>(m, "OctoMap", "Occupancy octree read from a .bt or .ot file.")
      .def(py::init([](const std::string& file) {
             return co::OctoMap{file, nullptr};
           }),
           py::arg("file"))
      .def_readwrite("file", &co::OctoMap::file);

  py::class_<co::CollisionPair>(m, "CollisionPair")
      .def_readonly("first", &co::CollisionPair::first)
      .def_readonly("second", &co::CollisionPair::second)
      .def_readonly("environment", &co::CollisionPair::environment)
      .def("__repr__", [](const co::CollisionPair& p) {
        return "<CollisionPair " + p.first + " - " + p.second + ">";
      });
  py::class_<co::DistanceResult>(m, "DistanceResult")
      .def_readonly("distance", &co::DistanceResult::distance)
      .def_readonly("first", &co::DistanceResult::first)
      .def_readonly("second", &co::DistanceResult::second)
      .def_readonly("point_first", &co::DistanceResult::point_first)
      .def_readonly("point_second", &co::DistanceResult::point_second)
      .def_readonly("environment", &co::DistanceResult::environment);

  py::class_<RobotWorld>(
      m, "CollisionWorld",
      "The robot's collision geometry (URDF + SRDF) and the world around it. Call update(q) "
      "before a query. One per thread (queries reuse scratch buffers).")
      .def(py::init<std::shared_ptr<RobotModel>>(), py::arg("model"),
           "Geometry from the model's URDF, allowed pairs from the SRDF beside it.")
      .def(
          "add_scene", [](RobotWorld& w, const scene::Scene& s) { addSceneObjects(s, w.world); },
          py::arg("scene"), "Add a scene's obstacles, OctoMap and attached objects.")
      .def("update", &update, py::arg("q"), "Move the robot to configuration q.")
      .def("in_collision", &inCollision, py::arg("scope") = "all",
           "True when a checked pair intersects; scope 'all', 'self' or 'environment'.")
      .def("colliding_pairs", &collidingPairs, py::arg("scope") = "all")
      .def("minimum_distance", &minimumDistance, py::arg("scope") = "all")
      .def("add_object", &addObject, py::arg("name"), py::arg("shape"), py::arg("pose"),
           "Environment object with one shape at a world pose (4x4).")
      .def(
          "remove_object",
          [](RobotWorld& w, const std::string& n) { return w.world.removeObject(n); },
          py::arg("name"))
      .def("set_object_pose", &setObjectPose, py::arg("name"), py::arg("pose"))
      .def(
          "has_object",
          [](const RobotWorld& w, const std::string& n) { return w.world.hasObject(n); },
          py::arg("name"))
      .def_property_readonly("object_names",
                             [](const RobotWorld& w) { return w.world.objectNames(); })
      .def("attach_object", &attachObject, py::arg("name"), py::arg("link"), py::arg("shape"),
           py::arg("pose_in_link"), "Object fixed to a link (pose in the link frame).")
      .def(
          "detach_object",
          [](RobotWorld& w, const std::string& n) { return w.world.detachObject(n); },
          py::arg("name"))
      .def_property_readonly("attached_object_names",
                             [](const RobotWorld& w) { return w.world.attachedObjectNames(); })
      .def(
          "allow_collision",
          [](RobotWorld& w, const std::string& a, const std::string& b, bool allowed) {
            w.world.allowCollision(a, b, allowed);
          },
          py::arg("first"), py::arg("second"), py::arg("allowed") = true)
      .def(
          "is_collision_allowed",
          [](const RobotWorld& w, const std::string& a, const std::string& b) {
            return w.world.isCollisionAllowed(a, b);
          },
          py::arg("first"), py::arg("second"))
      .def_property_readonly("link_names", [](const RobotWorld& w) { return w.world.linkNames(); })
      .def(
          "checked_pairs",
          [](const RobotWorld& w, const std::string& scope) {
            return w.world.checkedPairs(scopeFromName(scope));
          },
          py::arg("scope") = "all")
      .def(
          "num_shape_pairs",
          [](const RobotWorld& w, const std::string& scope) {
            return w.world.numShapePairs(scopeFromName(scope));
          },
          py::arg("scope") = "all")
      .def("shape_poses", &shapePoses, py::arg("name"),
           "World pose (4x4) of every shape of a link or object after the last update.")
      .def_property(
          "broad_phase", [](const RobotWorld& w) { return w.world.broadPhase(); },
          [](RobotWorld& w, bool on) { w.world.setBroadPhase(on); });
}

}  // namespace mobimo::python
