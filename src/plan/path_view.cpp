// The viewer's data of a planned path (include/mobimo/plan/path_view.hpp).
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/model.hpp>
#include <mobimo/plan/path_view.hpp>

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace mobimo::plan {
namespace {

using nlohmann::json;

json matrixJson(const core::Transform& t) {  // column-major 4x4 (three.js Matrix4.fromArray)
  json m = json::array();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      m.push_back(c < 3 ? (r < 3 ? t.rotation(r, c) : 0.0) : (r < 3 ? t.translation[r] : 1.0));
  return m;
}

json pointJson(const Eigen::Vector3d& p) {
  return {p.x(), p.y(), p.z()};
}

json shapeJson(const collision::Shape& shape, const core::Transform& pose) {
  json j = {{"matrix", matrixJson(pose)}};
  if (const auto* b = std::get_if<collision::Box>(&shape)) {
    j["type"] = "box";
    j["size"] = pointJson(b->size);
  } else if (const auto* s = std::get_if<collision::Sphere>(&shape)) {
    j["type"] = "sphere";
    j["radius"] = s->radius;
  } else if (const auto* c = std::get_if<collision::Cylinder>(&shape)) {
    j["type"] = "cylinder";
    j["radius"] = c->radius;
    j["length"] = c->length;
  } else if (const auto* k = std::get_if<collision::Capsule>(&shape)) {
    j["type"] = "capsule";  // three.js's capsule length counts both caps
    j["radius"] = k->radius;
    j["length"] = k->length + 2 * k->radius;
  } else {
    j["type"] = "unsupported";
  }
  return j;
}

// The task constraint a path file carries (plan --out writes it for constrained scenes).
std::optional<TaskConstraint> constraintOfPathFile(const json& file) {
  if (!file.value("task_frame", json()).is_object() || !file.contains("bounds") ||
      file["bounds"].size() != 6)
    return std::nullopt;
  TaskConstraint c;
  const auto& tf = file["task_frame"];
  const auto xyz = tf.at("xyz").get<std::vector<double>>();
  const auto rpy = tf.at("rpy").get<std::vector<double>>();
  c.frame.translation = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  c.frame.rotation = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    c.t_cc[k] = file["t_cc"][k].get<int>() != 0;
    c.lower[i] = file["bounds"][k][0].get<double>();
    c.upper[i] = file["bounds"][k][1].get<double>();
  }
  return c;
}

}  // namespace

PathView pathView(const std::string& path_file, const std::string& scene_file) {
  namespace fs = std::filesystem;
  const scene::Scene s = scene::loadScene(scene_file);
  const core::Model model = core::buildModelFromUrdfFile(s.robot_path);
  std::ifstream in(path_file);
  if (!in) throw std::invalid_argument(path_file + ": cannot read the path");
  json file;
  try {
    file = json::parse(in);
  } catch (const json::exception& e) {
    throw std::invalid_argument(path_file + ": not JSON (" + std::string(e.what()) + ")");
  }
  if (!file.contains("waypoints") || !file["waypoints"].is_array() || file["waypoints"].empty())
    throw std::invalid_argument(path_file +
                                ": no 'waypoints' (a path file of `mobimo plan --out`)");
  PathView view;
  view.constraint = constraintOfPathFile(file);
  const int ee = model.frameIndex(s.ee_link);
  std::vector<Eigen::VectorXd> waypoints;
  for (const auto& w : file["waypoints"]) {
    const auto v = w.get<std::vector<double>>();
    if (static_cast<int>(v.size()) != model.nq)
      throw std::invalid_argument(path_file + ": a waypoint has " + std::to_string(v.size()) +
                                  " values, the robot " + std::to_string(model.nq));
    waypoints.push_back(Eigen::Map<const Eigen::VectorXd>(v.data(), model.nq));
  }
  core::Data data(model);
  double t = 0;
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const int steps = i + 1 < waypoints.size() ? kPathViewStepsPerSegment : 1;
    for (int k = 0; k < steps; ++k, t += 0.1) {
      PathViewFrame f;
      f.time = t;
      f.q = i + 1 < waypoints.size()
                ? Eigen::VectorXd(waypoints[i] +
                                  (waypoints[i + 1] - waypoints[i]) * (double(k) / steps))
                : waypoints[i];
      core::forwardKinematics(model, data, f.q);
      const core::Transform ee_pose = core::framePose(model, data, ee);
      f.ee_position = ee_pose.translation;
      if (view.constraint) {
        f.displacement = taskDisplacement(view.constraint->frame, ee_pose);
        f.violation = constraintViolation(*view.constraint, f.displacement);
      }
      view.frames.push_back(std::move(f));
    }
  }
  view.title = "Path: " + fs::path(path_file).filename().string() + " in " + s.name;
  view.summary = std::to_string(waypoints.size()) + " waypoints on " + model.name;
  view.robot_urdf = "models/" + fs::path(s.robot_path).filename().string();
  view.ee_link = s.ee_link;
  view.variable_names = model.variable_names;
  view.waypoints = waypoints.size();
  view.obstacles = s.obstacles;
  view.bounds_min = s.bounds_min;
  view.bounds_min.z() = 0;
  view.bounds_max = s.bounds_max;
  return view;
}

json toJson(const PathView& view) {
  json frames = json::array();
  json deviation[6] = {json::array(), json::array(), json::array(),
                       json::array(), json::array(), json::array()};
  for (const PathViewFrame& f : view.frames) {
    json joints = json::object();
    for (std::size_t v = 0; v < view.variable_names.size(); ++v)
      joints[view.variable_names[v]] = f.q[static_cast<Eigen::Index>(v)];
    json entry = {{"time", f.time},
                  {"joints", joints},
                  {"links", {{view.ee_link, pointJson(f.ee_position)}}}};
    if (view.constraint) {
      entry["deviation"] = f.violation;
      for (int c = 0; c < 6; ++c) deviation[c].push_back(f.displacement[c]);
    }
    frames.push_back(std::move(entry));
  }
  json obstacles = json::array();
  for (const scene::Obstacle& ob : view.obstacles)
    obstacles.push_back(shapeJson(ob.shape, ob.pose));
  json out = {{"kind", "path"},
              {"title", view.title},
              {"summary", view.summary},
              {"robot_urdf", view.robot_urdf},
              {"frames", frames},
              {"obstacles", obstacles},
              {"bounds", {pointJson(view.bounds_min), pointJson(view.bounds_max)}}};
  if (view.constraint) {
    static const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
    json lines = json::array();
    for (int c = 0; c < 6; ++c)
      if (view.constraint->t_cc[static_cast<std::size_t>(c)])
        lines.push_back({{"label", names[c]}, {"values", deviation[c]}});
    out["plot"] = {{"title", "end-effector displacement in the task frame (Fig. 5.6)"},
                   {"lines", lines}};
  }
  return out;
}

}  // namespace mobimo::plan
