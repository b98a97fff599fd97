// The viewer's data of a reachability map (include/mobimo/reach/map_view.hpp).
#include <mobimo/core/kinematics.hpp>
#include <mobimo/reach/inverse_reachability_map.hpp>
#include <mobimo/reach/map_io.hpp>
#include <mobimo/reach/map_view.hpp>
#include <mobimo/reach/reach_robot.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

namespace mobimo::reach {
namespace {

using nlohmann::json;

json pointJson(const Eigen::Vector3d& p) {
  return {p.x(), p.y(), p.z()};
}

json matrixJson(const core::Transform& t) {  // column-major 4x4 (three.js Matrix4.fromArray)
  json m = json::array();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      m.push_back(c < 3 ? (r < 3 ? t.rotation(r, c) : 0.0) : (r < 3 ? t.translation[r] : 1.0));
  return m;
}

// The orientation bin of the reachability index: the map's own, else 0.3 rad (as the pictures,
// docs/reach.md), and the number of roll x pitch x yaw bins it divides the rotations into.
double indexBin(const ReachabilityMap& map) {
  return map.orientation_bin > 0.0 ? map.orientation_bin : 0.3;
}
double binCount(double bin) {
  const double nr = std::ceil(2.0 * std::numbers::pi / bin);
  const double np = std::ceil(std::numbers::pi / bin) + 1.0;
  return nr * np * nr;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

}  // namespace

MapViewColor mapViewColorFromString(const std::string& text) {
  if (text == "manipulability") return MapViewColor::Manipulability;
  if (text == "reachability") return MapViewColor::ReachabilityIndex;
  throw std::invalid_argument("unknown voxel colour '" + text +
                              "' (manipulability or reachability)");
}

std::vector<MapViewVoxel> mapVoxels(const ReachabilityMap& map, bool entry_cells_are_forward) {
  const double bin = indexBin(map);
  // A binned forward map's cell already holds the orientation bin; otherwise the tip pose is
  // rebuilt from the entry (the per-part tables: one transform product per entry).
  const bool rebuild = !entry_cells_are_forward || map.orientation_bin <= 0.0;
  std::unique_ptr<ReachRobot> robot;
  if (rebuild) robot = std::make_unique<ReachRobot>(map);
  struct Accumulator {
    float w = 0.0f;
    std::uint32_t count = 0;
    std::unordered_set<std::uint64_t> bins;
  };
  std::unordered_map<std::uint64_t, Accumulator> by_voxel;
  for (std::size_t e = 0; e < map.numEntries(); ++e) {
    std::uint64_t voxel = 0, orientation = 0;
    if (rebuild) {
      const std::uint64_t cell = cellKey(robot->tipInRoot(e), map.voxel_size, bin);
      voxel = voxelOfCell(cell);
      orientation = cell & 0xffff;
      if (entry_cells_are_forward) voxel = voxelOfCell(map.entry_cell[e]);
    } else {
      voxel = voxelOfCell(map.entry_cell[e]);
      orientation = map.entry_cell[e] & 0xffff;
    }
    Accumulator& a = by_voxel[voxel];
    a.w = std::max(a.w, map.entry_w[e]);
    a.count += 1;
    a.bins.insert(orientation);
  }
  std::vector<MapViewVoxel> voxels;
  voxels.reserve(by_voxel.size());
  const double bins = binCount(bin);
  for (const auto& [key, a] : by_voxel) {
    MapViewVoxel v;
    v.key = key;
    v.center = voxelCenter(key, map.voxel_size);
    v.manipulability = a.w;
    v.reachability = 100.0 * static_cast<double>(a.bins.size()) / bins;
    v.configurations = a.count;
    voxels.push_back(v);
  }
  std::sort(voxels.begin(), voxels.end(),
            [](const MapViewVoxel& a, const MapViewVoxel& b) { return a.key < b.key; });
  return voxels;
}

MapView mapView(const std::string& map_file, const MapViewParams& params) {
  MapView view;
  view.kind = mapFileKind(map_file);
  // the inverse map keeps its forward map (entries reordered); only that part is drawn
  std::optional<InverseReachabilityMap> irm;
  std::optional<ReachabilityMap> rm;
  if (view.kind == "irm")
    irm = loadInverseReachabilityMap(map_file);
  else
    rm = loadReachabilityMap(map_file);
  const ReachabilityMap& map = irm ? irm->map : *rm;
  view.robot_name = map.robot_name;
  view.root = map.root;
  view.tip = map.tip;
  view.stance_frame = map.stance_frame;
  view.urdf_text = map.urdf_text;
  view.voxel_size = map.voxel_size;
  view.orientation_bin = indexBin(map);
  view.color = params.color;
  view.voxels = mapVoxels(map, !irm);

  const ReachRobot robot(map);
  const core::Model& model = robot.model();
  view.variable_names = model.variable_names;
  view.q = robot.restConfiguration();
  view.has_stance = params.stance.has_value();
  const MapViewStance stance = params.stance.value_or(MapViewStance{});
  view.stance_world = StanceSelector::stancePose(stance.x, stance.y, stance.yaw);
  if (stance.configuration.empty()) {
    robot.placeBase(view.q, view.stance_world);
  } else {
    for (const auto& [joint, value] : stance.configuration) {
      const int v = model.variableIndex(joint);
      if (v < 0)
        throw std::invalid_argument("stance configuration: robot '" + model.name +
                                    "' has no joint '" + joint + "'");
      // a mimic joint names its master's variable: only the master's own value is taken
      if (model.variable_names[static_cast<std::size_t>(v)] == joint) view.q[v] = value;
    }
  }
  view.model_root = robot.modelRootInWorld(view.q, view.stance_world);
  // voxels are filed in the root frame; the root is fixed to the stance frame
  const core::Transform root_world = view.stance_world * map.stance_in_root.inverse();
  view.root_position = root_world.translation;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (MapViewVoxel& v : view.voxels) {
    v.center = root_world * v.center;
    lo = lo.cwiseMin(v.center);
    hi = hi.cwiseMax(v.center);
  }
  for (const Eigen::Vector3d& p : {view.stance_world.translation, root_world.translation}) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  view.grasp = params.grasp;
  if (params.grasp) {
    lo = lo.cwiseMin(params.grasp->translation);
    hi = hi.cwiseMax(params.grasp->translation);
  }
  view.bounds_min = lo - Eigen::Vector3d::Constant(map.voxel_size);
  view.bounds_max = hi + Eigen::Vector3d::Constant(map.voxel_size);

  const std::string file_name = std::filesystem::path(map_file).filename().string();
  view.title = (view.kind == "irm" ? "Inverse reachability map " : "Reachability map ") +
               file_name + ": " + map.robot_name + " " + map.root + " -> " + map.tip;
  view.summary =
      std::to_string(view.voxels.size()) + " voxels of " + fixed(map.voxel_size, 3) + " m, " +
      std::to_string(map.numEntries()) + " configurations; colour: " +
      (params.color == MapViewColor::Manipulability
           ? std::string("highest manipulability (Eq. 4.5)")
           : "reachability index (% of " + fixed(view.orientation_bin, 2) +
                 " rad roll-pitch-yaw bins)") +
      ", red low, green high" +
      (view.has_stance ? "; " + map.stance_frame + " at the stance (" + fixed(stance.x, 3) + ", " +
                             fixed(stance.y, 3) + ") m, yaw " + fixed(stance.yaw, 3) + " rad"
                       : "");
  return view;
}

MapViewStance parseMapViewStance(const std::string& file_or_xyyaw) {
  MapViewStance s;
  if (!std::filesystem::exists(file_or_xyyaw)) {
    // "x,y,yaw"
    std::vector<double> values;
    std::stringstream in(file_or_xyyaw);
    std::string item;
    while (std::getline(in, item, ',')) {
      std::size_t used = 0;
      double v = 0.0;
      try {
        v = std::stod(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != item.size() || !std::isfinite(v))
        throw std::invalid_argument("--stance '" + file_or_xyyaw +
                                    "': neither a file nor x,y,yaw (bad number '" + item + "')");
      values.push_back(v);
    }
    if (values.size() != 3)
      throw std::invalid_argument("--stance '" + file_or_xyyaw +
                                  "': neither a file nor x,y,yaw (3 numbers)");
    s.x = values[0];
    s.y = values[1];
    s.yaw = values[2];
    return s;
  }
  std::ifstream in(file_or_xyyaw);
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw std::invalid_argument(file_or_xyyaw + ": not JSON (" + std::string(e.what()) + ")");
  }
  if (!j.is_object() || !j.contains("stance"))
    throw std::invalid_argument(file_or_xyyaw + ": expected the JSON of `reach stance --json`");
  if (j["stance"].is_null())
    throw std::invalid_argument(file_or_xyyaw + ": the stance query found no stance");
  const json& st = j["stance"];
  if (!st.is_array() || st.size() != 3 ||
      !std::all_of(st.begin(), st.end(), [](const json& v) { return v.is_number(); }))
    throw std::invalid_argument(file_or_xyyaw + ": \"stance\" must be [x, y, yaw]");
  s.x = st[0].get<double>();
  s.y = st[1].get<double>();
  s.yaw = st[2].get<double>();
  if (!std::isfinite(s.x) || !std::isfinite(s.y) || !std::isfinite(s.yaw))
    throw std::invalid_argument(file_or_xyyaw + ": \"stance\" is not finite");
  if (j.contains("configuration")) {
    if (!j["configuration"].is_object())
      throw std::invalid_argument(file_or_xyyaw + ": \"configuration\" must be an object");
    for (const auto& [joint, value] : j["configuration"].items()) {
      if (!value.is_number() || !std::isfinite(value.get<double>()))
        throw std::invalid_argument(file_or_xyyaw + ": configuration of '" + joint +
                                    "' is not a finite number");
      s.configuration[joint] = value.get<double>();
    }
  }
  return s;
}

json toJson(const MapView& view) {
  json joints = json::object();
  for (std::size_t v = 0; v < view.variable_names.size(); ++v)
    joints[view.variable_names[v]] = view.q[static_cast<Eigen::Index>(v)];
  json centers = json::array(), manipulability = json::array(), reachability = json::array(),
       values = json::array();
  double top = 0.0, bottom = std::numeric_limits<double>::infinity();
  const auto value_of = [&](const MapViewVoxel& v) {
    return view.color == MapViewColor::Manipulability ? v.manipulability : v.reachability;
  };
  for (const MapViewVoxel& v : view.voxels) {
    top = std::max(top, value_of(v));
    bottom = std::min(bottom, value_of(v));
  }
  for (const MapViewVoxel& v : view.voxels) {
    centers.push_back(pointJson(v.center));
    manipulability.push_back(v.manipulability);
    reachability.push_back(v.reachability);
    // the colour scale spans the map's own range, as in the pictures (red low, green high)
    values.push_back(top > bottom ? (value_of(v) - bottom) / (top - bottom) : 1.0);
  }
  json frame = {{"time", 0.0},
                {"joints", joints},
                {"root", matrixJson(view.model_root)},
                {"links", {{view.root, pointJson(view.root_position)}}}};
  json out = {{"kind", "map"},
              {"map_kind", view.kind},
              {"title", view.title},
              {"summary", view.summary},
              {"robot_urdf", "data/robot.urdf"},
              {"frames", json::array({frame})},
              {"voxels",
               {{"size", view.voxel_size},
                {"color_by",
                 view.color == MapViewColor::Manipulability ? "manipulability" : "reachability"},
                {"range", {view.voxels.empty() ? 0.0 : bottom, top}},
                {"centers", centers},
                {"manipulability", manipulability},
                {"reachability", reachability},
                {"values", values}}},
              {"bounds", {pointJson(view.bounds_min), pointJson(view.bounds_max)}}};
  if (view.has_stance) {
    const double yaw =
        std::atan2(view.stance_world.rotation(1, 0), view.stance_world.rotation(0, 0));
    out["stance"] = {{"x", view.stance_world.translation.x()},
                     {"y", view.stance_world.translation.y()},
                     {"yaw", yaw},
                     {"frame", view.stance_frame}};
  }
  if (view.grasp) out["grasp"] = pointJson(view.grasp->translation);
  return out;
}

}  // namespace mobimo::reach
