// `mobimo view FILE`: a local page that shows one of mobimo's outputs in 3-D (web/src/viewer.js):
// an imitation trajectory (CSV) on the NAO, optionally beside the human skeleton of its
// recording, with the support polygon and the CoM projection per frame; a planned path
// (path.json) on the omniRob in its scene with the task-constraint deviation. The kinematics
// (FK, CoM, support polygon, constraint deviation) is mobimo's own, computed here once; the page
// only draws it, so what it shows is what the library computed.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli.hpp"
#include "mobimo/core/kinematics.hpp"
#include "mobimo/core/model.hpp"
#include "mobimo/core/semantic.hpp"
#include "mobimo/core/stability.hpp"
#include "mobimo/imitation/mocap_frame.hpp"
#include "mobimo/plan/task_constraint.hpp"
#include "mobimo/scene/scene.hpp"

// after Eigen: httplib pulls in <resolv.h>, whose `_res` macro breaks Eigen's products
#include <httplib.h>

namespace mobimo::cli {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

struct ViewOptions {
  std::string file;
  std::string robot;
  std::string recording;
  std::string scene;
  std::string bind = "127.0.0.1";
  int port = 8720;
  std::string data_out;
#ifdef MOBIMO_WEB_DIR
  std::string web = MOBIMO_WEB_DIR;
#else
  std::string web;
#endif
  std::string models = "models";
};

// Column-major 4x4 of a transform (three.js Matrix4.fromArray).
json matrixJson(const core::Transform& t) {
  json m = json::array();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      m.push_back(c < 3 ? (r < 3 ? t.rotation(r, c) : 0.0) : (r < 3 ? t.translation[r] : 1.0));
  return m;
}

json pointJson(const Eigen::Vector3d& p) {
  return {p.x(), p.y(), p.z()};
}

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
    throw InputError(where + ": '" + text + "' is not a finite number");
  return v;
}

// Imitation trajectory (`imitate --out traj.csv`): header `time,<joint>...`, one row per frame.
json trajectoryView(const ViewOptions& o) {
  const core::Model model = core::buildModelFromUrdfFile(o.robot);
  const core::SemanticDescription semantic = core::loadSemanticDescriptionFor(o.robot);
  const std::vector<core::Sole> soles = core::resolveSoles(model, semantic.soles);
  std::ifstream in(o.file);
  if (!in) throw InputError(o.file + ": cannot read the trajectory");
  std::string line;
  if (!std::getline(in, line)) throw InputError(o.file + ":1: empty file, expected a CSV header");
  const std::vector<std::string> header = splitCsv(line);
  if (header.empty() || header[0] != "time")
    throw InputError(o.file +
                     ":1: the header must start with 'time' (a trajectory CSV of imitate)");
  std::vector<std::pair<int, std::string>> columns;  // variable, joint name
  for (std::size_t c = 1; c < header.size(); ++c) {
    const auto variable = model.findVariable(header[c]);
    if (!variable)
      throw InputError(o.file + ":1: column '" + header[c] + "' is no joint of " + o.robot);
    columns.emplace_back(*variable, header[c]);
  }
  std::optional<imitation::MocapRecording> human;
  if (!o.recording.empty()) human = imitation::loadMocapFile(o.recording);

  core::Data data(model);
  json frames = json::array();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  std::size_t human_k = 0;
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = splitCsv(line);
    const std::string where = o.file + ":" + std::to_string(row);
    if (cells.size() != header.size())
      throw InputError(where + ": " + std::to_string(cells.size()) + " values, expected " +
                       std::to_string(header.size()));
    Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq);
    json joints = json::object();
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const double v = parseNumber(cells[c + 1], where);
      joints[columns[c].second] = v;
      if (model.findVariable(columns[c].second) &&
          std::find(model.mimic_joints.begin(), model.mimic_joints.end(), columns[c].second) ==
              model.mimic_joints.end())
        q[columns[c].first] = v;
    }
    core::forwardKinematics(model, data, q);
    // The root hangs so that the lowest sole touches the floor; soles within 5 mm of it support.
    double floor_z = 1e9;
    for (const core::Sole& s : soles)
      floor_z = std::min(floor_z, core::framePose(model, data, s.frame).translation.z());
    core::Transform root;
    root.translation.z() = -floor_z;
    std::vector<core::Sole> support;
    for (const core::Sole& s : soles)
      if (core::framePose(model, data, s.frame).translation.z() - floor_z < 0.005)
        support.push_back(s);
    const core::SupportPolygon polygon = core::supportPolygon(model, data, support);
    const core::StabilityResult stability = core::checkStaticStability(model, data, support);
    json polygon_json = json::array();
    for (int i = 0; i < polygon.size; ++i)
      polygon_json.push_back({polygon.vertices[static_cast<std::size_t>(i)].x(),
                              polygon.vertices[static_cast<std::size_t>(i)].y()});
    json links = json::object();  // mobimo's FK of the end frames, for the page's tests
    for (const char* frame : {"l_gripper", "r_gripper", "l_sole", "r_sole", "Head"})
      if (const auto f = model.findFrame(frame))
        links[frame] = pointJson(root * core::framePose(model, data, *f).translation);
    const double t = parseNumber(cells[0], where);
    json f = {{"time", t},
              {"joints", joints},
              {"root", matrixJson(root)},
              {"support", polygon_json},
              {"support_mode", support.size() >= 2 ? "double" : "single"},
              {"com", {stability.com.x(), stability.com.y()}},
              {"stable", stability.stable},
              {"margin_m", stability.margin_m},
              {"links", links}};
    if (human && !human->frames.empty()) {
      while (human_k + 1 < human->frames.size() && human->frames[human_k + 1].time <= t) ++human_k;
      // the human at the robot's scale, 0.6 m to its left, feet on the floor
      const imitation::MocapFrame& h = human->frames[human_k];
      double h_lo = 1e9, h_hi = -1e9;
      for (const auto& s : h.segments) {
        h_lo = std::min(h_lo, s.position.z());
        h_hi = std::max(h_hi, s.position.z());
      }
      const double scale = 0.55 / std::max(0.5, h_hi - h_lo);
      const Eigen::Vector3d pelvis =
          h.segments.empty() ? Eigen::Vector3d::Zero() : h.segments[0].position;
      json points = json::array();
      for (const auto& s : h.segments)
        points.push_back(pointJson(Eigen::Vector3d((s.position.x() - pelvis.x()) * scale,
                                                   (s.position.y() - pelvis.y()) * scale + 0.6,
                                                   (s.position.z() - h_lo) * scale)));
      f["human"] = points;
    }
    for (const auto& [name, p] : links.items())
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], p[static_cast<std::size_t>(k)].get<double>());
        hi[k] = std::max(hi[k], p[static_cast<std::size_t>(k)].get<double>());
      }
    frames.push_back(std::move(f));
  }
  if (frames.empty()) throw InputError(o.file + ": no frames after the header");
  json view = {{"kind", "imitation"},
               {"title", "Imitation: " + fs::path(o.file).filename().string()},
               {"summary", std::to_string(frames.size()) + " frames on " + model.name +
                               "; blue: support polygon, yellow: CoM projection (red: unstable)" +
                               (human ? "; orange: the human, scaled" : "")},
               {"robot_urdf", "models/" + fs::path(o.robot).filename().string()},
               {"frames", frames},
               {"bounds", {pointJson(lo), pointJson(hi + Eigen::Vector3d(0, human ? 0.6 : 0, 0))}}};
  if (human) {
    json bones = json::array();
    for (std::size_t i = 0; i < human->metadata.segment_parents.size(); ++i)
      if (human->metadata.segment_parents[i] >= 0)
        bones.push_back({human->metadata.segment_parents[i], static_cast<int>(i)});
    view["human_bones"] = bones;
  }
  json margins = json::array();
  for (const auto& f : frames) margins.push_back(f["margin_m"]);
  view["plot"] = {{"title", "CoM projection inside the support polygon [m] (< 0: outside)"},
                  {"lines", {{{"label", "margin"}, {"values", margins}}}}};
  return view;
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
    j = {{"matrix", matrixJson(pose)},
         {"type", "cylinder"},
         {"radius", c->radius},
         {"length", c->length}};
  } else if (const auto* k = std::get_if<collision::Capsule>(&shape)) {
    j = {{"matrix", matrixJson(pose)},
         {"type", "capsule"},
         {"radius", k->radius},
         {"length", k->length + 2 * k->radius}};
  } else {
    j["type"] = "unsupported";
  }
  return j;
}

// A planned path (`plan --out path.json`) in its scene: the waypoints, densified for playback.
json pathView(const ViewOptions& o) {
  if (o.scene.empty()) throw InputError(o.file + ": a path needs its scene: --scene FILE");
  const scene::Scene s = scene::loadScene(o.scene);
  const core::Model model = core::buildModelFromUrdfFile(s.robot_path);
  std::ifstream in(o.file);
  if (!in) throw InputError(o.file + ": cannot read the path");
  json file;
  try {
    file = json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(o.file + ": not JSON (" + std::string(e.what()) + ")");
  }
  if (!file.contains("waypoints") || !file["waypoints"].is_array() || file["waypoints"].empty())
    throw InputError(o.file + ": no 'waypoints' (a path file of `mobimo plan --out`)");
  std::optional<plan::TaskConstraint> constraint;
  if (file.value("task_frame", json()).is_object() && file.contains("bounds") &&
      file["bounds"].size() == 6) {
    plan::TaskConstraint c;
    const auto& tf = file["task_frame"];
    const auto xyz = tf.at("xyz").get<std::vector<double>>();
    const auto rpy = tf.at("rpy").get<std::vector<double>>();
    c.frame.translation = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
    c.frame.rotation = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                        Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                           .toRotationMatrix();
    for (int i = 0; i < 6; ++i) {
      c.t_cc[static_cast<std::size_t>(i)] =
          file["t_cc"][static_cast<std::size_t>(i)].get<int>() != 0;
      c.lower[i] = file["bounds"][static_cast<std::size_t>(i)][0].get<double>();
      c.upper[i] = file["bounds"][static_cast<std::size_t>(i)][1].get<double>();
    }
    constraint = c;
  }
  const int ee = model.frameIndex(s.ee_link);
  std::vector<Eigen::VectorXd> waypoints;
  for (const auto& w : file["waypoints"]) {
    const auto v = w.get<std::vector<double>>();
    if (static_cast<int>(v.size()) != model.nq)
      throw InputError(o.file + ": a waypoint has " + std::to_string(v.size()) +
                       " values, the robot " + std::to_string(model.nq));
    waypoints.push_back(Eigen::Map<const Eigen::VectorXd>(v.data(), model.nq));
  }
  core::Data data(model);
  json frames = json::array();
  json deviation[6] = {json::array(), json::array(), json::array(),
                       json::array(), json::array(), json::array()};
  Eigen::Vector3d lo = s.bounds_min, hi = s.bounds_max;
  lo.z() = 0;
  double t = 0;
  constexpr int kSteps = 10;  // playback frames per path segment
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const int steps = i + 1 < waypoints.size() ? kSteps : 1;
    for (int k = 0; k < steps; ++k, t += 0.1) {
      const Eigen::VectorXd q =
          i + 1 < waypoints.size()
              ? Eigen::VectorXd(waypoints[i] +
                                (waypoints[i + 1] - waypoints[i]) * (double(k) / steps))
              : waypoints[i];
      core::forwardKinematics(model, data, q);
      const core::Transform ee_pose = core::framePose(model, data, ee);
      json joints = json::object();
      for (int v = 0; v < model.nq; ++v)
        joints[model.variable_names[static_cast<std::size_t>(v)]] = q[v];
      json f = {{"time", t},
                {"joints", joints},
                {"links", {{s.ee_link, pointJson(ee_pose.translation)}}}};
      if (constraint) {
        const core::Vector6d dx = plan::taskDisplacement(constraint->frame, ee_pose);
        f["deviation"] = plan::constraintViolation(*constraint, dx);
        for (int c = 0; c < 6; ++c) deviation[c].push_back(dx[c]);
      }
      frames.push_back(std::move(f));
    }
  }
  json obstacles = json::array();
  for (const scene::Obstacle& ob : s.obstacles) obstacles.push_back(shapeJson(ob.shape, ob.pose));
  json view = {{"kind", "path"},
               {"title", "Path: " + fs::path(o.file).filename().string() + " in " + s.name},
               {"summary", std::to_string(waypoints.size()) + " waypoints on " + model.name},
               {"robot_urdf", "models/" + fs::path(s.robot_path).filename().string()},
               {"frames", frames},
               {"obstacles", obstacles},
               {"bounds", {pointJson(lo), pointJson(hi)}}};
  if (constraint) {
    static const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
    json lines = json::array();
    for (int c = 0; c < 6; ++c)
      if (constraint->t_cc[static_cast<std::size_t>(c)])
        lines.push_back({{"label", names[c]}, {"values", deviation[c]}});
    view["plot"] = {{"title", "end-effector displacement in the task frame (Fig. 5.6)"},
                    {"lines", lines}};
  }
  return view;
}

json buildView(ViewOptions& o) {
  if (fs::is_directory(o.file)) throw InputError(o.file + ": is a directory, expected a file");
  if (!fs::exists(o.file)) throw InputError(o.file + ": no such file");
  std::string ext = fs::path(o.file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".csv") {
    if (o.robot.empty()) o.robot = "models/nao.urdf";
    return trajectoryView(o);
  }
  if (ext == ".json") return pathView(o);
  throw InputError(o.file + ": cannot view '" + ext +
                   "' files (an imitation trajectory .csv or a planned path .json)");
}

void serveView(const ViewOptions& o, const json& view) {
  if (!fs::is_regular_file(fs::path(o.web) / "viewer.html"))
    throw InputError("no viewer in '" + o.web + "' (build the front end: ./mobimo.sh build)");
  httplib::Server server;
  const std::string page = [&] {
    std::ifstream in(fs::path(o.web) / "viewer.html");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }();
  const std::string body = view.dump();
  server.Get("/", [&](const httplib::Request&, httplib::Response& res) {
    res.set_content(page, "text/html");
  });
  server.Get("/data/view.json", [&](const httplib::Request&, httplib::Response& res) {
    res.set_content(body, "application/json");
  });
  server.set_mount_point("/web", (fs::path(o.web) / "web").string());
  server.set_mount_point("/models", o.models);
  const int port = o.port == 0 ? server.bind_to_any_port(o.bind)
                               : (server.bind_to_port(o.bind, o.port) ? o.port : -1);
  if (port <= 0) throw InputError("cannot listen on " + o.bind + ":" + std::to_string(o.port));
  std::cerr << "mobimo view: http://" << o.bind << ":" << port << "/ (Ctrl-C stops)" << std::endl;
  server.listen_after_bind();
}

}  // namespace

void addViewCommand(CLI::App& app, Context& context) {
  auto o = std::make_shared<ViewOptions>();
  CLI::App* view = app.add_subcommand(
      "view",
      "Show an output in 3-D in the browser: a local page at http://127.0.0.1:PORT/.\n"
      "  mobimo view traj.csv [--recording walk.mvnx]   the NAO playing an imitation, the human\n"
      "      beside it, support polygon and CoM projection per frame (scrub, speed)\n"
      "  mobimo view path.json --scene scenes/plan/liquid_transport.yaml   the omniRob following\n"
      "      a planned path in its scene, the task-frame displacement plotted under it\n"
      "The kinematics is mobimo's (computed once here); --data-out writes it without serving.");
  view->add_option("FILE", o->file, "trajectory .csv (imitate --out) or path .json (plan --out)")
      ->required();
  view->add_option("--robot", o->robot, "URDF of a trajectory (default models/nao.urdf)");
  view->add_option("--recording", o->recording, "the MVNX/BVH recording of a trajectory");
  view->add_option("--scene", o->scene, "the scene of a path");
  view->add_option("--port", o->port, "HTTP port (0: any free port, printed on stderr)")
      ->capture_default_str();
  view->add_option("--bind", o->bind, "address to listen on")->capture_default_str();
  view->add_option("--web", o->web, "folder of the bundled front end")->capture_default_str();
  view->add_option("--models", o->models, "robot models served to the page")->capture_default_str();
  view->add_option("--data-out", o->data_out, "write the view's data (JSON) here and exit");
  view->callback([o, &context] {
    const json data = buildView(*o);
    if (!o->data_out.empty()) {
      std::ofstream out(o->data_out);
      if (!out) throw InputError(o->data_out + ": cannot write");
      out << data.dump() << "\n";
      context.exit_code = 0;
      return;
    }
    serveView(*o, data);
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli
