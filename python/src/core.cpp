// mobimo.core: Model (URDF + SRDF), Data, forward kinematics, frame Jacobians, centre of mass,
// chains and their IK solvers, static stability, manipulability, pose helpers.
#include "bindings.hpp"

#include <mobimo/core/chain.hpp>
#include <mobimo/core/ik.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/manipulability.hpp>
#include <mobimo/core/stability.hpp>

#include <time.h>

#include <cmath>
#include <stdexcept>

namespace mobimo::python {

RobotModel::RobotModel(const std::string& path)
    : model(core::buildModelFromUrdfFile(path)),
      semantic(core::loadSemanticDescriptionFor(path)),
      urdf_path(path),
      data(model) {}

py::array_t<double> toMatrix(const core::Transform& t) {
  py::array_t<double> out({4, 4});
  auto m = out.mutable_unchecked<2>();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = t.rotation(r, c);
    m(r, 3) = t.translation[r];
    m(3, r) = 0.0;
  }
  m(3, 3) = 1.0;
  return out;
}

core::Transform toTransform(const Eigen::Ref<const Eigen::Matrix4d>& matrix) {
  if (!matrix.allFinite() || std::abs(matrix(3, 0)) > 1e-12 || std::abs(matrix(3, 1)) > 1e-12 ||
      std::abs(matrix(3, 2)) > 1e-12 || std::abs(matrix(3, 3) - 1.0) > 1e-12)
    throw std::invalid_argument("pose: a 4x4 homogeneous matrix needs the last row (0, 0, 0, 1)");
  core::Transform t;
  t.rotation = matrix.topLeftCorner<3, 3>();
  t.translation = matrix.topRightCorner<3, 1>();
  if (!(t.rotation.transpose() * t.rotation).isIdentity(1e-6) || t.rotation.determinant() < 0)
    throw std::invalid_argument("pose: the rotation block is not a rotation (R^T R != I)");
  return t;
}

py::object toPython(const nlohmann::json& value) {
  return py::module_::import("json").attr("loads")(value.dump());
}

void checkSize(const Eigen::Ref<const Eigen::VectorXd>& q, int size, const char* what) {
  if (q.size() != size)
    throw std::invalid_argument(std::string(what) + " has " + std::to_string(q.size()) +
                                " entries, expected " + std::to_string(size));
}

py::dict jointPositions(const core::Model& model, const Eigen::Ref<const Eigen::VectorXd>& q) {
  checkSize(q, model.nq, "q");
  py::dict out;
  for (std::size_t k = 1; k < model.bodies.size(); ++k) {
    const core::Body& body = model.bodies[k];
    out[py::str(body.joint_name)] = body.multiplier * q[body.variable] + body.offset;
  }
  return out;
}

namespace {

// A chain with the buffers its queries and IK solves use (one per thread, as in C++).
struct ChainSolver {
  ChainSolver(const RobotModel& robot, const std::string& root, const std::string& tip,
              const std::vector<std::string>& locked, std::uint64_t seed)
      : chain(robot.model, root, tip, locked), data(chain), ws(chain, seed) {}
  core::Chain chain;
  core::ChainData data;
  core::IkWorkspace ws;
};

core::JacobianAxes axesFromName(const std::string& axes) {
  if (axes == "world") return core::JacobianAxes::World;
  if (axes == "local") return core::JacobianAxes::Local;
  throw std::invalid_argument("axes must be 'world' or 'local', not '" + axes + "'");
}

// FK of the convenience methods: q checked, Data of the model filled.
const core::Data& fk(RobotModel& m, const Eigen::Ref<const Eigen::VectorXd>& q) {
  checkSize(q, m.model.nq, "q");
  core::forwardKinematics(m.model, m.data, q);
  return m.data;
}

py::array_t<double> framePoseOf(RobotModel& m, const Eigen::Ref<const Eigen::VectorXd>& q,
                                const std::string& frame) {
  const int index = m.model.frameIndex(frame);
  return toMatrix(core::framePose(m.model, fk(m, q), index));
}

py::array_t<double> framePoseAt(RobotModel& m, const Eigen::Ref<const Eigen::VectorXd>& q,
                                int frame) {
  if (frame < 0 || frame >= static_cast<int>(m.model.frames.size()))
    throw std::invalid_argument("frame index " + std::to_string(frame) + " out of range");
  return toMatrix(core::framePose(m.model, fk(m, q), frame));
}

py::array_t<double> framePoses(RobotModel& m, const Eigen::Ref<const Eigen::VectorXd>& q) {
  fk(m, q);
  core::updateFramePoses(m.model, m.data);
  const auto n = static_cast<py::ssize_t>(m.data.frame_poses.size());
  py::array_t<double> out({n, py::ssize_t{4}, py::ssize_t{4}});
  auto a = out.mutable_unchecked<3>();
  for (py::ssize_t f = 0; f < n; ++f) {
    const core::Transform& t = m.data.frame_poses[static_cast<std::size_t>(f)];
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        a(f, r, c) = r < 3 ? (c < 3 ? t.rotation(r, c) : t.translation[r]) : (c == 3 ? 1.0 : 0.0);
  }
  return out;
}

core::Matrix6Xd frameJacobianOf(RobotModel& m, const Eigen::Ref<const Eigen::VectorXd>& q,
                                const std::string& frame, const std::string& axes) {
  const int index = m.model.frameIndex(frame);
  core::Matrix6Xd jacobian(6, m.model.nq);
  core::computeFrameJacobian(m.model, fk(m, q), index, jacobian, axesFromName(axes));
  return jacobian;
}

Eigen::Matrix3Xd comJacobianOf(RobotModel& m, const Eigen::Ref<const Eigen::VectorXd>& q) {
  Eigen::Matrix3Xd jacobian(3, m.model.nq);
  core::computeCenterOfMassJacobian(m.model, fk(m, q), jacobian);
  return jacobian;
}

std::vector<core::Sole> solesOf(const RobotModel& m, const std::vector<std::string>& links) {
  std::vector<core::SoleRectangle> chosen;
  for (const core::SoleRectangle& s : m.semantic.soles)
    if (links.empty() || std::find(links.begin(), links.end(), s.link) != links.end())
      chosen.push_back(s);
  if (chosen.empty()) throw std::invalid_argument(m.urdf_path + ": no SRDF sole of those links");
  if (!links.empty() && chosen.size() != links.size())
    throw std::invalid_argument(m.urdf_path + ": some of the soles are not in the SRDF");
  return core::resolveSoles(m.model, chosen);
}

core::StabilityResult stabilityOf(RobotModel& m, const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const std::vector<std::string>& soles, double margin) {
  const std::vector<core::Sole> resolved = solesOf(m, soles);
  return core::checkStaticStability(m.model, fk(m, q), resolved, margin);
}

Eigen::MatrixX2d supportPolygonOf(RobotModel& m, const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const std::vector<std::string>& soles) {
  const std::vector<core::Sole> resolved = solesOf(m, soles);
  const core::SupportPolygon polygon = core::supportPolygon(m.model, fk(m, q), resolved);
  Eigen::MatrixX2d out(polygon.size, 2);
  for (int i = 0; i < polygon.size; ++i)
    out.row(i) = polygon.vertices[static_cast<std::size_t>(i)].transpose();
  return out;
}

// The C++ side of the FK overhead benchmark: `calls` times FK + frame pose + the 16 numbers
// copied out, in one C++ loop; thread CPU ns per call (python/bench/bench_fk.py times its loop
// with the same clock).
double benchmarkFramePose(RobotModel& m, const Eigen::Ref<const Eigen::VectorXd>& q,
                          const std::string& frame, long calls) {
  if (calls <= 0) throw std::invalid_argument("calls must be > 0");
  checkSize(q, m.model.nq, "q");
  const int index = m.model.frameIndex(frame);
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  double sink = 0.0;
  const auto cpu_ns = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) * 1e9 + static_cast<double>(ts.tv_nsec);
  };
  const double t0 = cpu_ns();
  for (long i = 0; i < calls; ++i) {
    core::forwardKinematics(m.model, m.data, q);
    const core::Transform t = core::framePose(m.model, m.data, index);
    out.topLeftCorner<3, 3>() = t.rotation;
    out.topRightCorner<3, 1>() = t.translation;
    sink += out(0, 3);
  }
  const double t1 = cpu_ns();
  if (!std::isfinite(sink)) throw std::runtime_error("benchmark: non-finite pose");
  return (t1 - t0) / static_cast<double>(calls);
}

Eigen::VectorXd copyOf(const Eigen::Ref<const Eigen::VectorXd>& q, const core::Chain& chain) {
  checkSize(q, chain.dof(), "q (chain variables)");
  return q;
}

std::pair<Eigen::VectorXd, core::IkResult> solveExactOf(ChainSolver& s, const core::IkTask& task,
                                                        const Eigen::Ref<const Eigen::VectorXd>& q0,
                                                        const core::ExactIkParams& params) {
  Eigen::VectorXd q = copyOf(q0, s.chain);
  const core::IkResult r = core::solveExact(s.chain, s.data, s.ws, task, q, params);
  return {q, r};
}

std::pair<Eigen::VectorXd, core::IkResult> solveDlsOf(ChainSolver& s, const core::IkTask& task,
                                                      const Eigen::Ref<const Eigen::VectorXd>& q0,
                                                      const core::DlsParams& params) {
  Eigen::VectorXd q = copyOf(q0, s.chain);
  const core::IkResult r = core::solveDls(s.chain, s.data, s.ws, task, q, params);
  return {q, r};
}

std::pair<Eigen::VectorXd, core::IkResult> solveWeightedOf(
    ChainSolver& s, const core::IkTask& task, const Eigen::Ref<const Eigen::VectorXd>& q0,
    const core::WeightedDlsParams& params) {
  Eigen::VectorXd q = copyOf(q0, s.chain);
  const core::IkResult r = core::solveWeightedDls(s.chain, s.data, s.ws, task, q, params);
  return {q, r};
}

Eigen::VectorXd weightedVelocityOf(ChainSolver& s, const core::IkTask& task,
                                   const core::Vector6d& task_velocity,
                                   const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const core::WeightedDlsParams& params) {
  checkSize(q, s.chain.dof(), "q (chain variables)");
  Eigen::VectorXd qdot(s.chain.dof());
  core::weightedDlsVelocity(s.chain, s.data, s.ws, task, task_velocity, q, params, qdot);
  return qdot;
}

void bindIk(py::module_& m) {
  py::enum_<core::TaskType>(m, "TaskType")
      .value("Position", core::TaskType::Position)
      .value("PositionAxis", core::TaskType::PositionAxis)
      .value("Pose", core::TaskType::Pose)
      .value("Masked", core::TaskType::Masked);
  py::enum_<core::TaskAxes>(m, "TaskAxes")
      .value("Root", core::TaskAxes::Root)
      .value("Target", core::TaskAxes::Target);
  py::enum_<core::IkStatus>(m, "IkStatus")
      .value("Converged", core::IkStatus::Converged)
      .value("MaxIterations", core::IkStatus::MaxIterations)
      .value("MaxRestarts", core::IkStatus::MaxRestarts);
  py::enum_<core::DlsMode>(m, "DlsMode")
      .value("FixedIterations", core::DlsMode::FixedIterations)
      .value("ToTolerance", core::DlsMode::ToTolerance);
  // mask bits of IkTask.masked
  m.attr("TASK_X") = int{core::kTaskX};
  m.attr("TASK_Y") = int{core::kTaskY};
  m.attr("TASK_Z") = int{core::kTaskZ};
  m.attr("TASK_ROLL") = int{core::kTaskRoll};
  m.attr("TASK_PITCH") = int{core::kTaskPitch};
  m.attr("TASK_YAW") = int{core::kTaskYaw};
  m.attr("TASK_POSITION") = int{core::kTaskPosition};
  m.attr("TASK_ORIENTATION") = int{core::kTaskOrientation};

  py::class_<core::IkTask>(m, "IkTask",
                           "What the tip must reach, in the chain root frame: position (3-D), "
                           "position + axis (5-D), pose (6-D) or a masked subset.")
      .def_static("position", &core::IkTask::position, py::arg("position"),
                  "3-D task: tip origin at `position` [m].")
      .def_static("position_axis", &core::IkTask::positionAxis, py::arg("position"),
                  py::arg("direction"), py::arg("tip_axis") = Eigen::Vector3d::UnitZ(),
                  "5-D task: tip origin at `position`, `tip_axis` (tip frame) along `direction`.")
      .def_static(
          "pose",
          [](const Eigen::Matrix4d& target) { return core::IkTask::pose(toTransform(target)); },
          py::arg("target"), "6-D task: tip frame equal to the 4x4 `target`.")
      .def_static(
          "masked",
          [](const Eigen::Matrix4d& target, int mask, core::TaskAxes axes) {
            if (mask <= 0 || mask > core::kTaskAll)
              throw std::invalid_argument("mask must be a non-empty set of TASK_* bits");
            return core::IkTask::masked(toTransform(target), static_cast<std::uint8_t>(mask), axes);
          },
          py::arg("target"), py::arg("mask"), py::arg("axes") = core::TaskAxes::Root,
          "Any subset (TASK_* bits) of x, y, z, roll, pitch, yaw of the 4x4 `target`.")
      .def_readonly("type", &core::IkTask::type)
      .def_property_readonly("dimension", &core::IkTask::dimension);

  py::class_<core::IkResult>(m, "IkResult")
      .def_readonly("status", &core::IkResult::status)
      .def_readonly("iterations", &core::IkResult::iterations)
      .def_readonly("restarts", &core::IkResult::restarts)
      .def_readonly("position_error_m", &core::IkResult::position_error_m)
      .def_readonly("orientation_error_rad", &core::IkResult::orientation_error_rad)
      .def_property_readonly("converged", &core::IkResult::converged);

  py::class_<core::DlsParams>(m, "DlsParams", "Damped least squares (seed Eqs. 2.7-2.10).")
      .def(py::init<>())
      .def_static("arm", &core::DlsParams::arm)
      .def_static("leg", &core::DlsParams::leg)
      .def_static("to_tolerance", &core::DlsParams::toTolerance, py::arg("max_iterations") = 2000)
      .def_readwrite("mode", &core::DlsParams::mode)
      .def_readwrite("max_iterations", &core::DlsParams::max_iterations)
      .def_readwrite("damping", &core::DlsParams::damping)
      .def_readwrite("position_tolerance", &core::DlsParams::position_tolerance)
      .def_readwrite("orientation_tolerance", &core::DlsParams::orientation_tolerance)
      .def_readwrite("joint_limit_weighting", &core::DlsParams::joint_limit_weighting)
      .def_readwrite("predictive_weighting", &core::DlsParams::predictive_weighting)
      .def_readwrite("clamp_to_limits", &core::DlsParams::clamp_to_limits);

  py::class_<core::WeightedDlsParams>(m, "WeightedDlsParams",
                                      "Weighted DLS with variable damping (seed Eqs. 3.7-3.16).")
      .def(py::init<>())
      .def_readwrite("max_damping", &core::WeightedDlsParams::max_damping)
      .def_readwrite("manipulability_threshold", &core::WeightedDlsParams::manipulability_threshold)
      .def_readwrite("joint_limit_margin", &core::WeightedDlsParams::joint_limit_margin)
      .def_readwrite("nullspace_gain", &core::WeightedDlsParams::nullspace_gain)
      .def_readwrite("gain", &core::WeightedDlsParams::gain)
      .def_readwrite("joint_weights", &core::WeightedDlsParams::joint_weights)
      .def_readwrite("max_iterations", &core::WeightedDlsParams::max_iterations)
      .def_readwrite("step", &core::WeightedDlsParams::step)
      .def_readwrite("position_tolerance", &core::WeightedDlsParams::position_tolerance)
      .def_readwrite("orientation_tolerance", &core::WeightedDlsParams::orientation_tolerance)
      .def_readwrite("clamp_to_limits", &core::WeightedDlsParams::clamp_to_limits);

  py::class_<core::ExactIkParams>(m, "ExactIkParams",
                                  "Levenberg-Marquardt with joint limits and random restarts.")
      .def(py::init<>())
      .def_readwrite("position_tolerance", &core::ExactIkParams::position_tolerance)
      .def_readwrite("orientation_tolerance", &core::ExactIkParams::orientation_tolerance)
      .def_readwrite("max_iterations", &core::ExactIkParams::max_iterations)
      .def_readwrite("max_restarts", &core::ExactIkParams::max_restarts)
      .def_readwrite("error_damping", &core::ExactIkParams::error_damping)
      .def_readwrite("damping_floor", &core::ExactIkParams::damping_floor)
      .def_readwrite("orientation_weight", &core::ExactIkParams::orientation_weight)
      .def_readwrite("stall_ratio", &core::ExactIkParams::stall_ratio)
      .def_readwrite("stall_iterations", &core::ExactIkParams::stall_iterations);
}

}  // namespace

void bindCore(py::module_& m) {
  m.doc() =
      "Kinematics: Model (immutable, from a URDF and the SRDF beside it), Data (per-query "
      "buffers), forward kinematics, frame Jacobians, centre of mass, chains and IK. q is a NumPy "
      "vector in URDF joint order (Model.variable_names); poses are 4x4 homogeneous arrays.";

  py::class_<core::StabilityResult>(m, "StabilityResult")
      .def_readonly("stable", &core::StabilityResult::stable)
      .def_readonly("margin_m", &core::StabilityResult::margin_m)
      .def_readonly("com", &core::StabilityResult::com);

  py::class_<RobotModel, std::shared_ptr<RobotModel>>(
      m, "Model",
      "A robot from a URDF file (+ the SRDF beside it). Fixed joints are folded; mimic joints "
      "share their master's variable. The convenience methods (frame_pose, ...) use one Data "
      "held by the Model; for several threads make a Data each and use the free functions.")
      .def(py::init<const std::string&>(), py::arg("urdf_path"),
           "Parse a URDF file; RuntimeError (ModelError) naming the file and the problem.")
      .def_property_readonly("name", [](const RobotModel& r) { return r.model.name; })
      .def_property_readonly(
          "nq", [](const RobotModel& r) { return r.model.nq; },
          "Number of independent joint variables.")
      .def_property_readonly("urdf_path", [](const RobotModel& r) { return r.urdf_path; })
      .def_property_readonly(
          "variable_names", [](const RobotModel& r) { return r.model.variable_names; },
          "URDF joint owning each entry of q (dim nq).")
      .def_property_readonly(
          "lower_limits",
          [](const RobotModel& r) -> const Eigen::VectorXd& { return r.model.lower_limits; },
          py::return_value_policy::reference_internal, "[rad or m], -inf for continuous joints.")
      .def_property_readonly(
          "upper_limits",
          [](const RobotModel& r) -> const Eigen::VectorXd& { return r.model.upper_limits; },
          py::return_value_policy::reference_internal, "[rad or m], +inf for continuous joints.")
      .def_property_readonly(
          "velocity_limits",
          [](const RobotModel& r) -> const Eigen::VectorXd& { return r.model.velocity_limits; },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "effort_limits",
          [](const RobotModel& r) -> const Eigen::VectorXd& { return r.model.effort_limits; },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "total_mass", [](const RobotModel& r) { return r.model.total_mass; }, "[kg]")
      .def_property_readonly("mimic_joints",
                             [](const RobotModel& r) { return r.model.mimic_joints; })
      .def_property_readonly(
          "frame_names",
          [](const RobotModel& r) {
            std::vector<std::string> names;
            for (const core::Frame& f : r.model.frames) names.push_back(f.name);
            return names;
          },
          "Every URDF link, URDF order (the frame indices).")
      .def_property_readonly(
          "groups",
          [](const RobotModel& r) {
            std::vector<std::tuple<std::string, std::string, std::string>> groups;
            for (const core::ChainGroup& g : r.semantic.groups)
              groups.emplace_back(g.name, g.base_link, g.tip_link);
            return groups;
          },
          "SRDF chains as (name, base_link, tip_link).")
      .def_property_readonly(
          "soles",
          [](const RobotModel& r) {
            std::vector<std::string> links;
            for (const core::SoleRectangle& s : r.semantic.soles) links.push_back(s.link);
            return links;
          },
          "Links with an SRDF sole rectangle.")
      .def(
          "frame_index",
          [](const RobotModel& r, const std::string& link) { return r.model.frameIndex(link); },
          py::arg("link"), "Frame index of a link; ValueError naming it when unknown.")
      .def(
          "variable_index",
          [](const RobotModel& r, const std::string& joint) {
            return r.model.variableIndex(joint);
          },
          py::arg("joint"), "Index into q of a joint (a mimic joint gives its master's).")
      .def(
          "neutral", [](const RobotModel& r) { return r.model.neutralConfiguration(); },
          "Middle of each limited range, 0 for continuous joints.")
      .def(
          "clamp",
          [](const RobotModel& r, const Eigen::VectorXd& q) {
            checkSize(q, r.model.nq, "q");
            return r.model.clampToLimits(q);
          },
          py::arg("q"), "q clamped into the joint limits.")
      .def("frame_pose", &framePoseOf, py::arg("q"), py::arg("frame"),
           "World pose (4x4) of a frame at configuration q (FK, then the frame).")
      .def("frame_pose", &framePoseAt, py::arg("q"), py::arg("frame"))
      .def("frame_poses", &framePoses, py::arg("q"),
           "World poses of every frame at q: array (len(frame_names), 4, 4).")
      .def("frame_jacobian", &frameJacobianOf, py::arg("q"), py::arg("frame"),
           py::arg("axes") = "world",
           "Geometric Jacobian (6 x nq, linear rows first) of the frame origin; axes 'world' or "
           "'local'.")
      .def(
          "center_of_mass",
          [](RobotModel& r, const Eigen::Ref<const Eigen::VectorXd>& q) {
            return core::centerOfMass(r.model, fk(r, q));
          },
          py::arg("q"), "World centre of mass [m].")
      .def("com_jacobian", &comJacobianOf, py::arg("q"), "CoM Jacobian (3 x nq), world axes.")
      .def("static_stability", &stabilityOf, py::arg("q"),
           py::arg("soles") = std::vector<std::string>{}, py::arg("margin") = 0.01,
           "CoM projection against the support polygon of the SRDF soles (all, or those named).")
      .def("support_polygon", &supportPolygonOf, py::arg("q"),
           py::arg("soles") = std::vector<std::string>{},
           "Support polygon (k x 2, counter-clockwise, world xy) of the soles at q.")
      .def(
          "joint_positions",
          [](const RobotModel& r, const Eigen::Ref<const Eigen::VectorXd>& q) {
            return jointPositions(r.model, q);
          },
          py::arg("q"), "{URDF joint: value} for every moving joint, mimic joints included.")
      .def("__repr__", [](const RobotModel& r) {
        return "<mobimo.core.Model '" + r.model.name + "' nq=" + std::to_string(r.model.nq) +
               " frames=" + std::to_string(r.model.frames.size()) + ">";
      });

  py::class_<core::Data>(m, "Data", "Per-query buffers of one Model (one per thread).")
      .def(py::init([](const RobotModel& r) { return core::Data(r.model); }), py::arg("model"))
      .def_readonly("q", &core::Data::q, "Configuration of the last forward_kinematics.");

  m.def(
      "forward_kinematics",
      [](const RobotModel& r, core::Data& data, const Eigen::Ref<const Eigen::VectorXd>& q) {
        checkSize(q, r.model.nq, "q");
        if (data.body_poses.size() != r.model.bodies.size())
          throw std::invalid_argument("data belongs to another model");
        core::forwardKinematics(r.model, data, q);
      },
      py::arg("model"), py::arg("data"), py::arg("q"), "Fill data for configuration q.");
  m.def(
      "frame_pose",
      [](const RobotModel& r, const core::Data& data, const std::string& frame) {
        return toMatrix(core::framePose(r.model, data, r.model.frameIndex(frame)));
      },
      py::arg("model"), py::arg("data"), py::arg("frame"),
      "World pose (4x4) of a frame after forward_kinematics.");
  m.def(
      "frame_jacobian",
      [](const RobotModel& r, const core::Data& data, const std::string& frame,
         const std::string& axes) {
        core::Matrix6Xd jacobian(6, r.model.nq);
        core::computeFrameJacobian(r.model, data, r.model.frameIndex(frame), jacobian,
                                   axesFromName(axes));
        return jacobian;
      },
      py::arg("model"), py::arg("data"), py::arg("frame"), py::arg("axes") = "world",
      "Frame Jacobian (6 x nq) after forward_kinematics.");
  m.def(
      "center_of_mass",
      [](const RobotModel& r, const core::Data& data) { return core::centerOfMass(r.model, data); },
      py::arg("model"), py::arg("data"), "World centre of mass after forward_kinematics.");
  m.def(
      "subtree_center_of_mass",
      [](const RobotModel& r, const core::Data& data, const std::string& frame) {
        return core::subtreeCenterOfMass(r.model, data, r.model.frameIndex(frame));
      },
      py::arg("model"), py::arg("data"), py::arg("frame"),
      "(mass [kg], world CoM [m]) of the subtree rooted at the body of `frame`.");
  m.def("manipulability", &core::yoshikawaManipulability, py::arg("jacobian"),
        "Yoshikawa manipulability sqrt(det(J J^T)) (seed Eq. 4.5).");
  m.def("benchmark_frame_pose", &benchmarkFramePose, py::arg("model"), py::arg("q"),
        py::arg("frame"), py::arg("calls"),
        "C++ loop of `calls` FK + frame-pose calls; thread CPU ns per call (the FK overhead "
        "benchmark, python/bench/bench_fk.py).");

  m.def(
      "pose_from_xyz_rpy",
      [](const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
        return toMatrix(core::transformFromXyzRpy(xyz, rpy));
      },
      py::arg("xyz"), py::arg("rpy"), "4x4 pose from xyz [m] and fixed-axis rpy [rad] (URDF).");
  m.def(
      "xyz_rpy",
      [](const Eigen::Matrix4d& pose) {
        const core::Transform t = toTransform(pose);
        return std::make_pair(Eigen::Vector3d(t.translation), core::rpyFromRotation(t.rotation));
      },
      py::arg("pose"), "(xyz, rpy) of a 4x4 pose.");
  m.def(
      "pose_error",
      [](const Eigen::Matrix4d& target, const Eigen::Matrix4d& current) {
        return core::poseError(toTransform(target), toTransform(current));
      },
      py::arg("target"), py::arg("current"),
      "6-D error (target - current position, rotation vector) [m, rad].");

  bindIk(m);
  py::class_<ChainSolver>(
      m, "Chain",
      "The serial path between two frames (also across the root), with its own variables "
      "(dim dof) and the buffers of its IK solvers. One per thread.")
      .def(py::init<const RobotModel&, const std::string&, const std::string&,
                    const std::vector<std::string>&, std::uint64_t>(),
           py::arg("model"), py::arg("root"), py::arg("tip"),
           py::arg("locked") = std::vector<std::string>{}, py::arg("seed") = 0x6d6f62696d6fULL,
           "Chain root -> tip; joints in `locked` are frozen at 0. ValueError on unknown names.")
      .def_property_readonly("dof", [](const ChainSolver& s) { return s.chain.dof(); })
      .def_property_readonly("root", [](const ChainSolver& s) { return s.chain.rootName(); })
      .def_property_readonly("tip", [](const ChainSolver& s) { return s.chain.tipName(); })
      .def_property_readonly("joint_names",
                             [](const ChainSolver& s) { return s.chain.jointNames(); })
      .def_property_readonly(
          "variables", [](const ChainSolver& s) { return s.chain.variables(); },
          "Model variable index of each chain variable.")
      .def_property_readonly("lower_limits",
                             [](const ChainSolver& s) { return s.chain.lowerLimits(); })
      .def_property_readonly("upper_limits",
                             [](const ChainSolver& s) { return s.chain.upperLimits(); })
      .def(
          "gather",
          [](const ChainSolver& s, const Eigen::Ref<const Eigen::VectorXd>& q) {
            return s.chain.gather(q);
          },
          py::arg("q_model"), "Chain variables taken from a full configuration.")
      .def(
          "scatter",
          [](const ChainSolver& s, const Eigen::Ref<const Eigen::VectorXd>& q_chain,
             Eigen::VectorXd q_model) {
            s.chain.scatter(copyOf(q_chain, s.chain), q_model);
            return q_model;
          },
          py::arg("q_chain"), py::arg("q_model"),
          "A copy of q_model with the chain variables written in.")
      .def(
          "forward",
          [](ChainSolver& s, const Eigen::Ref<const Eigen::VectorXd>& q) {
            checkSize(q, s.chain.dof(), "q (chain variables)");
            return toMatrix(core::chainForwardKinematics(s.chain, s.data, q));
          },
          py::arg("q"), "Tip pose (4x4) in the root frame.")
      .def(
          "jacobian",
          [](ChainSolver& s, const Eigen::Ref<const Eigen::VectorXd>& q) {
            checkSize(q, s.chain.dof(), "q (chain variables)");
            core::chainForwardKinematics(s.chain, s.data, q);
            return core::Matrix6Xd(core::chainJacobian(s.chain, s.data));
          },
          py::arg("q"), "Tip Jacobian (6 x dof), root axes, reference point at the tip.")
      .def(
          "seed", [](ChainSolver& s, std::uint64_t value) { s.ws.seed(value); }, py::arg("value"),
          "Reseed the random restarts of solve_exact.")
      .def(
          "reset_history", [](ChainSolver& s) { s.ws.resetHistory(); },
          "Forget the DLS joint-limit gradient history (Eq. 2.9).")
      .def("solve_exact", &solveExactOf, py::arg("task"), py::arg("q0"),
           py::arg("params") = core::ExactIkParams{},
           "Levenberg-Marquardt from q0, then random restarts: (q, IkResult).")
      .def("solve_dls", &solveDlsOf, py::arg("task"), py::arg("q0"),
           py::arg("params") = core::DlsParams{}, "DLS (seed Eqs. 2.7-2.10): (q, IkResult).")
      .def("solve_weighted_dls", &solveWeightedOf, py::arg("task"), py::arg("q0"),
           py::arg("params") = core::WeightedDlsParams{},
           "Weighted DLS (seed Eqs. 3.7-3.16) integrated to the tolerances: (q, IkResult).")
      .def("weighted_dls_velocity", &weightedVelocityOf, py::arg("task"), py::arg("task_velocity"),
           py::arg("q"), py::arg("params") = core::WeightedDlsParams{},
           "Joint velocities of the controller of seed Eq. 3.7 at q.");
}

}  // namespace mobimo::python
