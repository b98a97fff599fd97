// The viewer's data of an imitation trajectory (include/mobimo/imitation/trajectory_view.hpp).
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/model.hpp>
#include <mobimo/core/semantic.hpp>
#include <mobimo/core/stability.hpp>
#include <mobimo/imitation/mocap_frame.hpp>
#include <mobimo/imitation/trajectory_view.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mobimo::imitation {
namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  return cells;
}

double parseNumber(const std::string& text, const std::string& where) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(v))
    throw std::invalid_argument(where + ": '" + text + "' is not a finite number");
  return v;
}

// The human of `frame` at the robot's scale: 0.55 m tall, 0.6 m to its left, feet on the floor.
std::vector<Eigen::Vector3d> scaledHuman(const MocapFrame& frame) {
  double lo = 1e9, hi = -1e9;
  for (const auto& s : frame.segments) {
    lo = std::min(lo, s.position.z());
    hi = std::max(hi, s.position.z());
  }
  const double scale = 0.55 / std::max(0.5, hi - lo);
  const Eigen::Vector3d pelvis =
      frame.segments.empty() ? Eigen::Vector3d::Zero() : frame.segments[0].position;
  std::vector<Eigen::Vector3d> points;
  for (const auto& s : frame.segments)
    points.emplace_back((s.position.x() - pelvis.x()) * scale,
                        (s.position.y() - pelvis.y()) * scale + 0.6, (s.position.z() - lo) * scale);
  return points;
}

}  // namespace

TrajectoryView trajectoryView(const std::string& csv_path, const std::string& urdf_path,
                              const std::string& recording_path) {
  namespace fs = std::filesystem;
  const core::Model model = core::buildModelFromUrdfFile(urdf_path);
  const core::SemanticDescription semantic = core::loadSemanticDescriptionFor(urdf_path);
  const std::vector<core::Sole> soles = core::resolveSoles(model, semantic.soles);
  std::ifstream in(csv_path);
  if (!in) throw std::invalid_argument(csv_path + ": cannot read the trajectory");
  std::string line;
  if (!std::getline(in, line))
    throw std::invalid_argument(csv_path + ":1: empty file, expected a CSV header");
  const std::vector<std::string> header = splitCsv(line);
  if (header.empty() || header[0] != "time")
    throw std::invalid_argument(
        csv_path + ":1: the header must start with 'time' (a trajectory CSV of imitate)");
  struct Column {
    std::string joint;
    int variable;
    bool drives_q;  // a mimic joint follows its master: its column does not set q
  };
  std::vector<Column> columns;
  for (std::size_t c = 1; c < header.size(); ++c) {
    const auto variable = model.findVariable(header[c]);
    if (!variable)
      throw std::invalid_argument(csv_path + ":1: column '" + header[c] + "' is no joint of " +
                                  urdf_path);
    const bool mimic = std::find(model.mimic_joints.begin(), model.mimic_joints.end(), header[c]) !=
                       model.mimic_joints.end();
    columns.push_back({header[c], *variable, !mimic});
  }
  std::optional<MocapRecording> human;
  if (!recording_path.empty()) human = loadMocapFile(recording_path);

  TrajectoryView view;
  core::Data data(model);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  std::size_t human_k = 0;
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = splitCsv(line);
    const std::string where = csv_path + ":" + std::to_string(row);
    if (cells.size() != header.size())
      throw std::invalid_argument(where + ": " + std::to_string(cells.size()) +
                                  " values, expected " + std::to_string(header.size()));
    TrajectoryViewFrame f;
    q.setZero();
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const double v = parseNumber(cells[c + 1], where);
      f.joints[columns[c].joint] = v;
      if (columns[c].drives_q) q[columns[c].variable] = v;
    }
    core::forwardKinematics(model, data, q);
    double floor_z = 1e9;
    for (const core::Sole& s : soles)
      floor_z = std::min(floor_z, core::framePose(model, data, s.frame).translation.z());
    f.root.translation.z() = -floor_z;
    std::vector<core::Sole> support;
    for (const core::Sole& s : soles)
      if (core::framePose(model, data, s.frame).translation.z() - floor_z < 0.005)
        support.push_back(s);
    const core::SupportPolygon polygon = core::supportPolygon(model, data, support);
    const core::StabilityResult stability = core::checkStaticStability(model, data, support);
    for (int i = 0; i < polygon.size; ++i)
      f.support.push_back(polygon.vertices[static_cast<std::size_t>(i)]);
    f.double_support = support.size() >= 2;
    f.com = stability.com.head<2>();
    f.stable = stability.stable;
    f.margin_m = stability.margin_m;
    for (const char* frame : {"l_gripper", "r_gripper", "l_sole", "r_sole", "Head"})
      if (const auto index = model.findFrame(frame))
        f.links[frame] = f.root * core::framePose(model, data, *index).translation;
    f.time = parseNumber(cells[0], where);
    if (human && !human->frames.empty()) {
      while (human_k + 1 < human->frames.size() && human->frames[human_k + 1].time <= f.time)
        ++human_k;
      f.human = scaledHuman(human->frames[human_k]);
    }
    for (const auto& [name, p] : f.links) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    view.frames.push_back(std::move(f));
  }
  if (view.frames.empty()) throw std::invalid_argument(csv_path + ": no frames after the header");
  view.has_recording = human.has_value();
  view.title = "Imitation: " + fs::path(csv_path).filename().string();
  view.summary = std::to_string(view.frames.size()) + " frames on " + model.name +
                 "; blue: support polygon, yellow: CoM projection (red: unstable)" +
                 (human ? "; orange: the human, scaled" : "");
  view.robot_urdf = "models/" + fs::path(urdf_path).filename().string();
  view.bounds_min = lo;
  view.bounds_max = hi + Eigen::Vector3d(0, human ? 0.6 : 0, 0);
  if (human)
    for (std::size_t i = 0; i < human->metadata.segment_parents.size(); ++i)
      if (human->metadata.segment_parents[i] >= 0)
        view.human_bones.push_back({human->metadata.segment_parents[i], static_cast<int>(i)});
  return view;
}

nlohmann::json toJson(const TrajectoryView& view) {
  using nlohmann::json;
  const auto point = [](const Eigen::Vector3d& p) { return json{p.x(), p.y(), p.z()}; };
  json frames = json::array(), margins = json::array();
  for (const TrajectoryViewFrame& f : view.frames) {
    json matrix = json::array();  // column-major 4x4 (three.js Matrix4.fromArray)
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        matrix.push_back(c < 3 ? (r < 3 ? f.root.rotation(r, c) : 0.0)
                               : (r < 3 ? f.root.translation[r] : 1.0));
    json support = json::array(), links = json::object(), joints = json::object();
    for (const Eigen::Vector2d& v : f.support) support.push_back({v.x(), v.y()});
    for (const auto& [name, p] : f.links) links[name] = point(p);
    for (const auto& [name, v] : f.joints) joints[name] = v;
    json entry = {{"time", f.time},
                  {"joints", joints},
                  {"root", matrix},
                  {"support", support},
                  {"support_mode", f.double_support ? "double" : "single"},
                  {"com", {f.com.x(), f.com.y()}},
                  {"stable", f.stable},
                  {"margin_m", f.margin_m},
                  {"links", links}};
    if (f.human) {
      json points = json::array();
      for (const Eigen::Vector3d& p : *f.human) points.push_back(point(p));
      entry["human"] = points;
    }
    margins.push_back(f.margin_m);
    frames.push_back(std::move(entry));
  }
  json out = {
      {"kind", "imitation"},     {"title", view.title},
      {"summary", view.summary}, {"robot_urdf", view.robot_urdf},
      {"frames", frames},        {"bounds", {point(view.bounds_min), point(view.bounds_max)}}};
  if (view.has_recording) {
    json bones = json::array();
    for (const auto& b : view.human_bones) bones.push_back({b[0], b[1]});
    out["human_bones"] = bones;
  }
  out["plot"] = {{"title", "CoM projection inside the support polygon [m] (< 0: outside)"},
                 {"lines", {{{"label", "margin"}, {"values", margins}}}}};
  return out;
}

}  // namespace mobimo::imitation
