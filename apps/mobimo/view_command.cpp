// `mobimo view FILE`: a local page that shows one of mobimo's outputs in 3-D (web/src/viewer.js):
// an imitation trajectory (CSV) on the NAO, optionally beside the human skeleton of its
// recording, with the support polygon and the CoM projection per frame; a planned path
// (path.json) on the omniRob in its scene with the task-constraint deviation; a reachability map
// (map.h5) as voxels coloured by manipulability or reachability, the robot at a chosen stance.
// The kinematics (FK, CoM, support polygon, constraint deviation, the map's voxels) is the
// library's (imitation/trajectory_view, plan/path_view, reach/map_view), computed once; the page
// only draws it, and this file serves it.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli.hpp"
#include "mobimo/imitation/trajectory_view.hpp"
#include "mobimo/plan/path_view.hpp"
#ifdef MOBIMO_HAS_REACH
#include "mobimo/reach/map_view.hpp"
#endif
#include "cli_options.hpp"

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
  std::string stance, grasp, color = "manipulability";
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

// The view's data by the file's kind: the library computes it (imitation::trajectoryView,
// plan::pathView); this only picks the function.
json buildView(ViewOptions& o) {
  if (fs::is_directory(o.file)) throw InputError(o.file + ": is a directory, expected a file");
  if (!fs::exists(o.file)) throw InputError(o.file + ": no such file");
  std::string ext = fs::path(o.file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".csv") {
    if (o.robot.empty()) o.robot = "models/nao.urdf";
    return imitation::toJson(imitation::trajectoryView(o.file, o.robot, o.recording));
  }
  if (ext == ".json") {
    if (o.scene.empty()) throw InputError(o.file + ": a path needs its scene: --scene FILE");
    return plan::toJson(plan::pathView(o.file, o.scene));
  }
#ifdef MOBIMO_HAS_REACH
  if (ext == ".h5" || ext == ".hdf5") {
    reach::MapViewParams p;
    p.color = reach::mapViewColorFromString(o.color);
    if (!o.stance.empty()) p.stance = reach::parseMapViewStance(o.stance);
    if (!o.grasp.empty()) {
      const auto g = parseNumberList(o.grasp, 6, "--grasp");
      p.grasp = core::transformFromXyzRpy({g[0], g[1], g[2]}, {g[3], g[4], g[5]});
    }
    const reach::MapView v = reach::mapView(o.file, p);
    json j = reach::toJson(v);
    j["robot_urdf_text"] = v.urdf_text;  // served as data/robot.urdf, not sent to the page
    return j;
  }
#endif
  throw InputError(o.file + ": cannot view '" + ext +
                   "' files (an imitation trajectory .csv, a planned path .json or a "
                   "reachability map .h5)");
}

void serveView(const ViewOptions& o, json view) {
  if (!fs::is_regular_file(fs::path(o.web) / "viewer.html"))
    throw InputError("no viewer in '" + o.web + "' (build the front end: ./mobimo.sh build)");
  httplib::Server server;
  const std::string page = [&] {
    std::ifstream in(fs::path(o.web) / "viewer.html");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }();
  // a map carries its own robot description: the page loads it from data/robot.urdf
  const std::string urdf = view.value("robot_urdf_text", std::string());
  view.erase("robot_urdf_text");
  const std::string body = view.dump();
  server.Get("/", [&](const httplib::Request&, httplib::Response& res) {
    res.set_content(page, "text/html");
  });
  server.Get("/data/view.json", [&](const httplib::Request&, httplib::Response& res) {
    res.set_content(body, "application/json");
  });
  server.Get("/data/robot.urdf", [&](const httplib::Request&, httplib::Response& res) {
    if (urdf.empty()) res.status = 404;
    res.set_content(urdf, "application/xml");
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
      "  mobimo view omnirob_irm.h5 [--stance stance.json|x,y,yaw] [--grasp x,y,z,r,p,y]\n"
      "      [--color manipulability|reachability]   a reachability map's voxels (red low,\n"
      "      green high), the robot at the stance of `reach stance --json`, the grasp\n"
      "The kinematics is mobimo's (computed once here); --data-out writes it without serving.");
  view->add_option("FILE", o->file,
                   "trajectory .csv (imitate --out), path .json (plan --out), map .h5 (reach)")
      ->required();
  view->add_option("--robot", o->robot, "URDF of a trajectory (default models/nao.urdf)");
  view->add_option("--recording", o->recording, "the MVNX/BVH recording of a trajectory");
  view->add_option("--scene", o->scene, "the scene of a path");
  view->add_option("--stance", o->stance,
                   "a map's stance: the JSON of `reach stance --json` or x,y,yaw");
  view->add_option("--grasp", o->grasp, "a map's grasp to mark: x,y,z,roll,pitch,yaw [m, rad]");
  view->add_option("--color", o->color, "a map's voxel colour: manipulability or reachability")
      ->capture_default_str();
  view->add_option("--port", o->port, "HTTP port (0: any free port, printed on stderr)")
      ->capture_default_str();
  view->add_option("--bind", o->bind, "address to listen on")->capture_default_str();
  view->add_option("--web", o->web, "folder of the bundled front end")->capture_default_str();
  view->add_option("--models", o->models, "robot models served to the page")->capture_default_str();
  view->add_option("--data-out", o->data_out, "write the view's data (JSON) here and exit");
  view->callback([o, &context] {
    json data = buildView(*o);
    if (!o->data_out.empty()) {
      data.erase("robot_urdf_text");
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
