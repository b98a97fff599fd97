#pragma once
// Shared pieces of the binding translation units (one per library module, python/src/*.cpp):
// the pose conversions between core::Transform and 4x4 NumPy arrays, the Model the Python side
// holds, JSON to Python objects, and the bind functions module.cpp calls.
#include <mobimo/core/data.hpp>
#include <mobimo/core/model.hpp>
#include <mobimo/core/semantic.hpp>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <nlohmann/json.hpp>

#include <memory>
#include <string>

namespace mobimo::collision {
class CollisionWorld;
}
namespace mobimo::scene {
struct Scene;
}

namespace mobimo::python {

namespace py = pybind11;

/// Release the GIL for the body of a long call (arguments are converted before, results after).
using ReleaseGil = py::call_guard<py::gil_scoped_release>;

/// The robot as Python sees it: the immutable core::Model, the SRDF beside the URDF, the file it
/// came from, and one Data for the convenience methods (Model.frame_pose and friends). Those run
/// under the GIL, so one Data is enough; free functions take an explicit Data, as in Pinocchio.
struct RobotModel {
  explicit RobotModel(const std::string& urdf_path);
  core::Model model;
  core::SemanticDescription semantic;
  std::string urdf_path;
  core::Data data;
};

/// A 4x4 homogeneous matrix (new NumPy array) of a transform.
py::array_t<double> toMatrix(const core::Transform& transform);
/// A transform from a 4x4 homogeneous matrix; std::invalid_argument (ValueError) unless the last
/// row is (0, 0, 0, 1) and the rotation block is orthonormal to 1e-6.
core::Transform toTransform(const Eigen::Ref<const Eigen::Matrix4d>& matrix);
/// A JSON value as the Python object json.loads would give.
py::object toPython(const nlohmann::json& value);
/// {URDF joint: value} of every moving joint at q (mimic joints included), as the CLI prints a
/// configuration.
py::dict jointPositions(const core::Model& model, const Eigen::Ref<const Eigen::VectorXd>& q);
/// Throws std::invalid_argument naming `what` when q does not have `size` entries.
void checkSize(const Eigen::Ref<const Eigen::VectorXd>& q, int size, const char* what);

/// (n, 3) array of base poses (x, y, theta), one a row.
Eigen::MatrixXd posesToArray(const std::vector<Eigen::Vector3d>& poses);
/// Base poses from an (n, 3) array; std::invalid_argument naming `what` on another shape.
std::vector<Eigen::Vector3d> posesFromArray(const Eigen::Ref<const Eigen::MatrixXd>& poses,
                                            const char* what);

/// Add a scene file's obstacles, OctoMap and attached objects to a world (as `reach stance
/// --scene` does); std::invalid_argument naming the scene and the object on a clash.
void addSceneObjects(const scene::Scene& scene, collision::CollisionWorld& world);

void bindCore(py::module_& m);
void bindCollision(py::module_& m);
void bindScene(py::module_& m);
void bindWorld(py::module_& m);
void bindPlan(py::module_& m);
void bindImitation(py::module_& m);
void bindMotor(py::module_& m);
void bindReach(py::module_& m);
void bindAssist(py::module_& m);
void bindControl(py::module_& m);
void bindNav(py::module_& m);
void bindManip(py::module_& m);
void bindBci(py::module_& m);

}  // namespace mobimo::python
