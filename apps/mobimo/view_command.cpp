// `mobimo view FILE`: a local page that shows one of mobimo's outputs in 3-D (web/src/viewer.js):
// an imitation trajectory (CSV) on the NAO, optionally beside the human skeleton of its
// recording, with the support polygon and the CoM projection per frame; a planned path
// (path.json) on the omniRob in its scene with the task-constraint deviation. The kinematics
// (FK, CoM, support polygon, constraint deviation) is the library's (imitation/trajectory_view,
// plan/path_view), computed once; the page only draws it, and this file serves it.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli.hpp"
#include "mobimo/imitation/trajectory_view.hpp"
#include "mobimo/plan/path_view.hpp"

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
