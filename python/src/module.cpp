// The extension module mobimo._mobimo: one submodule per library module, and the library's
// exception types as Python exceptions (subclasses of RuntimeError) with the same one-line
// messages. std::invalid_argument becomes ValueError, other std::exception RuntimeError
// (pybind11's own translation).
#include "bindings.hpp"

#include <mobimo/assist/pddl.hpp>
#include <mobimo/collision/shapes.hpp>
#include <mobimo/imitation/mocap_frame.hpp>
#include <mobimo/manip/ptrm_io.hpp>
#include <mobimo/plan/robot_problem.hpp>
#include <mobimo/reach/map_io.hpp>
#include <mobimo/scene/scene.hpp>
#include <mobimo/world/world.hpp>

PYBIND11_MODULE(_mobimo, m) {
  namespace py = pybind11;
  namespace mp = mobimo::python;
  m.doc() = "mobimo: motion imitation and motion generation for mobile robots (C++20 core).";
  py::register_exception<mobimo::core::ModelError>(m, "ModelError", PyExc_RuntimeError);
  py::register_exception<mobimo::collision::GeometryError>(m, "GeometryError", PyExc_RuntimeError);
  py::register_exception<mobimo::scene::SceneError>(m, "SceneError", PyExc_RuntimeError);
  py::register_exception<mobimo::plan::ProblemError>(m, "ProblemError", PyExc_RuntimeError);
  py::register_exception<mobimo::imitation::MocapError>(m, "MocapError", PyExc_RuntimeError);
  py::register_exception<mobimo::reach::MapFileError>(m, "MapFileError", PyExc_RuntimeError);
  py::register_exception<mobimo::assist::PddlError>(m, "PddlError", PyExc_RuntimeError);
  py::register_exception<mobimo::world::WorldError>(m, "WorldError", PyExc_RuntimeError);
  py::register_exception<mobimo::manip::PtrmFileError>(m, "PtrmFileError", PyExc_RuntimeError);

  // lower modules first: later ones use their types in signatures
  py::module_ core = m.def_submodule("core");
  mp::bindCore(core);
  py::module_ collision = m.def_submodule("collision");
  mp::bindCollision(collision);
  py::module_ scene = m.def_submodule("scene");
  mp::bindScene(scene);
  py::module_ world = m.def_submodule("world");
  mp::bindWorld(world);
  py::module_ imitation = m.def_submodule("imitation");
  mp::bindImitation(imitation);
  py::module_ motor = m.def_submodule("motor");
  mp::bindMotor(motor);
  py::module_ reach = m.def_submodule("reach");
  mp::bindReach(reach);
  py::module_ plan = m.def_submodule("plan");
  mp::bindPlan(plan);
  py::module_ assist = m.def_submodule("assist");
  mp::bindAssist(assist);
  py::module_ control = m.def_submodule("control");
  mp::bindControl(control);
  py::module_ nav = m.def_submodule("nav");
  mp::bindNav(nav);
  py::module_ manip = m.def_submodule("manip");
  mp::bindManip(manip);
}
