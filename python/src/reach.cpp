// mobimo.reach: reachability maps (seed Alg. 3), their inversion (Alg. 4), stance selection
// (Alg. 5), HDF5 storage.
#include "bindings.hpp"

#include <mobimo/reach/inverse_reachability_map.hpp>
#include <mobimo/reach/map_io.hpp>
#include <mobimo/reach/reachability_map.hpp>
#include <mobimo/scene/scene.hpp>

#include <cstdio>

namespace mobimo::python {

namespace {

namespace re = mobimo::reach;

re::ReachabilityMap build(const std::string& urdf, const std::string& root, const std::string& tip,
                          const std::string& mode, const std::string& steps, double voxel,
                          double orientation_bin, std::optional<std::vector<std::string>> locked,
                          const std::string& swing_sole, const Eigen::Vector3d& swing_offset,
                          const std::string& stance_frame, double margin, bool self_collision) {
  re::BuildParams p;
  p.root = root;
  p.tip = tip;
  p.mode = re::reachModeFromString(mode);
  p.steps = re::parseStepSpec(steps);
  p.voxel_size = voxel;
  p.orientation_bin = orientation_bin;
  p.swing_sole = swing_sole;
  p.swing_offset.translation = swing_offset;
  p.stance_frame = stance_frame;
  p.stability_margin = margin;
  p.self_collision = self_collision;
  if (locked) {
    p.locked = *locked;
  } else {  // as `reach build --lock auto`: the joint whose child is the tip (a gripper)
    const core::Model model = core::buildModelFromUrdfFile(urdf);
    const core::Frame& frame = model.frames[static_cast<std::size_t>(model.frameIndex(tip))];
    const std::string& joint = model.bodies[static_cast<std::size_t>(frame.body)].joint_name;
    if (!joint.empty() && frame.parent_joint == joint) p.locked.push_back(joint);
  }
  return re::buildReachabilityMap(urdf, p);
}

std::string checksumHex(const std::string& path) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx",
                static_cast<unsigned long long>(re::mapFileChecksum(path)));
  return text;
}

re::StanceResult select(re::StanceSelector& s, const Eigen::Matrix4d& grasp,
                        const std::string& method, double tolerance, bool refine,
                        int max_candidates, bool use_scene) {
  re::StanceParams p;
  if (method == "indexed")
    p.method = re::StanceMethod::Indexed;
  else if (method == "faithful")
    p.method = re::StanceMethod::Faithful;
  else
    throw std::invalid_argument("method must be 'indexed' or 'faithful', not '" + method + "'");
  p.roll_pitch_tolerance = tolerance;
  p.refine = refine;
  p.max_candidates = max_candidates;
  p.scene = use_scene;
  const core::Transform target = toTransform(grasp);
  py::gil_scoped_release release;
  return s.select(target, p);
}

}  // namespace

void bindReach(py::module_& m) {
  m.doc() =
      "Reachability (seed Chapter 4): forward maps (Alg. 3), inverse maps (Alg. 4), "
      "stance selection (Alg. 5), HDF5 files. Builds and queries release the GIL.";
  py::class_<re::ReachabilityMap>(m, "ReachabilityMap")
      .def_readonly("robot_name", &re::ReachabilityMap::robot_name)
      .def_readonly("root", &re::ReachabilityMap::root)
      .def_readonly("tip", &re::ReachabilityMap::tip)
      .def_readonly("stance_frame", &re::ReachabilityMap::stance_frame)
      .def_property_readonly("mode",
                             [](const re::ReachabilityMap& r) { return re::toString(r.mode); })
      .def_readonly("locked", &re::ReachabilityMap::locked)
      .def_readonly("voxel_size", &re::ReachabilityMap::voxel_size)
      .def_readonly("orientation_bin", &re::ReachabilityMap::orientation_bin)
      .def_readonly("joint_names", &re::ReachabilityMap::joint_names)
      .def_readonly("configs_sampled", &re::ReachabilityMap::configs_sampled)
      .def_readonly("configs_valid", &re::ReachabilityMap::configs_valid)
      .def_readonly("build_seconds", &re::ReachabilityMap::build_seconds)
      .def_property_readonly("num_entries", &re::ReachabilityMap::numEntries)
      .def_property_readonly("num_voxels", &re::ReachabilityMap::numVoxels)
      .def_property_readonly("memory_bytes", &re::ReachabilityMap::memoryBytes)
      .def_property_readonly(
          "manipulability",
          [](const re::ReachabilityMap& r) {
            return Eigen::Map<const Eigen::VectorXf>(r.entry_w.data(),
                                                     static_cast<Eigen::Index>(r.entry_w.size()))
                .cast<double>()
                .eval();
          },
          "Yoshikawa manipulability of every entry (Eq. 4.5).")
      .def("chain_configuration", &re::ReachabilityMap::chainConfiguration, py::arg("entry"),
           "Chain joint values (dim len(joint_names)) of an entry.");

  py::class_<re::InverseReachabilityMap>(m, "InverseReachabilityMap")
      .def_readonly("map", &re::InverseReachabilityMap::map, "The forward map, entries reordered.")
      .def_readonly("tilt_bin", &re::InverseReachabilityMap::tilt_bin)
      .def_property_readonly("num_voxels", &re::InverseReachabilityMap::numVoxels)
      .def_property_readonly("num_bins",
                             [](const re::InverseReachabilityMap& i) { return i.bin_keys.size(); })
      .def_property_readonly("memory_bytes", &re::InverseReachabilityMap::memoryBytes);

  m.def("build", &build, py::arg("urdf"), py::arg("root"), py::arg("tip"), py::arg("mode") = "arm",
        py::arg("steps") = "default=0.3", py::arg("voxel") = 0.02, py::arg("orientation_bin") = 0.0,
        py::arg("locked") = std::nullopt, py::arg("swing_sole") = "",
        py::arg("swing_offset") = Eigen::Vector3d(0, 0.1, 0), py::arg("stance_frame") = "",
        py::arg("margin") = 0.01, py::arg("self_collision") = true, ReleaseGil(),
        "Build a forward map (Alg. 3) of the chain root -> tip, as `mobimo reach build`: mode "
        "'arm' or 'double-support', steps 'NAME=VALUE,...' [rad], orientation_bin 0 keeps every "
        "configuration (the seed), > 0 the best per position x orientation cell; locked None: "
        "the joint whose child is the tip.");
  m.def(
      "invert",
      [](const re::ReachabilityMap& map, double tilt_bin) {
        return re::invertReachabilityMap(map, tilt_bin);
      },
      py::arg("map"), py::arg("tilt_bin") = 0.1, ReleaseGil(),
      "The inverse map (Alg. 4) of a copy of `map`.");
  m.def("save", &re::saveReachabilityMap, py::arg("map"), py::arg("path"), ReleaseGil());
  m.def("save_inverse", &re::saveInverseReachabilityMap, py::arg("irm"), py::arg("path"),
        ReleaseGil());
  m.def("load", &re::loadReachabilityMap, py::arg("path"), ReleaseGil(),
        "Read a forward map (MapFileError on a bad, corrupt or inverse file).");
  m.def("load_inverse", &re::loadInverseReachabilityMap, py::arg("path"), ReleaseGil());
  m.def("file_kind", &re::mapFileKind, py::arg("path"), "'rm' or 'irm'.");
  m.def("file_checksum", &checksumHex, py::arg("path"),
        "The stored content checksum (16 hex digits, as `mobimo reach build --json`).");

  py::class_<re::StanceResult>(m, "StanceResult")
      .def_readonly("found", &re::StanceResult::found)
      .def_readonly("x", &re::StanceResult::x)
      .def_readonly("y", &re::StanceResult::y)
      .def_readonly("yaw", &re::StanceResult::yaw)
      .def_readonly("q", &re::StanceResult::q, "Whole-body configuration (dim nq).")
      .def_readonly("manipulability", &re::StanceResult::manipulability)
      .def_readonly("entry", &re::StanceResult::entry)
      .def_readonly("refined", &re::StanceResult::refined)
      .def_readonly("position_error_m", &re::StanceResult::position_error_m)
      .def_readonly("orientation_error_rad", &re::StanceResult::orientation_error_rad)
      .def_readonly("candidates", &re::StanceResult::candidates)
      .def_readonly("query_ms", &re::StanceResult::query_ms)
      .def_readonly("total_ms", &re::StanceResult::total_ms);

  py::class_<re::StanceSelector>(
      m, "StanceSelector",
      "Stance queries on one inverse map (kept alive by the selector). One per thread.")
      .def(py::init<const re::InverseReachabilityMap&>(), py::arg("irm"), py::keep_alive<1, 2>())
      .def("select", &select, py::arg("grasp"), py::arg("method") = "indexed",
           py::arg("tolerance") = 0.1, py::arg("refine") = true, py::arg("max_candidates") = 16,
           py::arg("scene") = true,
           "Best stance for a 4x4 grasp pose of the tip (world, floor z = 0), as `mobimo reach "
           "stance`: method 'indexed' (floor-invariant bins) or 'faithful' (Alg. 5).")
      .def(
          "add_scene",
          [](re::StanceSelector& s, const std::string& path) {
            addSceneObjects(scene::loadSceneWorld(path), s.robot().world());
          },
          py::arg("path"), "Obstacles, OctoMap and attached objects of a scene file.")
      .def(
          "tip_in_world",
          [](const re::StanceSelector& s, const Eigen::VectorXd& q, double x, double y,
             double yaw) {
            return toMatrix(s.tipInWorld(q, re::StanceSelector::stancePose(x, y, yaw)));
          },
          py::arg("q"), py::arg("x"), py::arg("y"), py::arg("yaw"),
          "Tip pose (4x4) of q with the stance frame at floor pose (x, y, yaw).")
      .def(
          "joint_positions",
          [](re::StanceSelector& s, const Eigen::Ref<const Eigen::VectorXd>& q) {
            return jointPositions(s.robot().model(), q);
          },
          py::arg("q"), "{URDF joint: value} of a configuration of the map's robot.")
      .def_property_readonly(
          "variable_names", [](re::StanceSelector& s) { return s.robot().model().variable_names; });
}

}  // namespace mobimo::python
