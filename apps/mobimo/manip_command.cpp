// mobimo ptrm build|bench, mobimo manip run: the PTRM road-map, its benchmark against OMPL's
// RRTConnect, and the manipulation skills in a world file.
#ifdef MOBIMO_HAS_MANIP
#include "cli.hpp"

#include <mobimo/manip/manip_session.hpp>
#include <mobimo/manip/ptrm_io.hpp>
#include <mobimo/manip/ptrm_svg.hpp>

#include <unistd.h>
#include <fstream>
#include <memory>

namespace mobimo::cli {
namespace {

void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out || !(out << text)) throw InputError(path + ": cannot write the file");
}

struct BuildOptions {
  manip::PtrmBuildRequest request;
  std::string out, svg;
  bool json = false;
};

void runBuild(const BuildOptions& o, Context& context) {
  if (o.out.empty()) throw InputError("ptrm build: --out FILE.h5 is required");
  const manip::PtrmMap map = manip::buildPtrmForRobot(o.request);
  manip::savePtrm(map, o.out);
  if (!o.svg.empty()) writeText(o.svg, manip::ptrmSvg(map));
  if (map.size() < static_cast<std::size_t>(o.request.nodes)) {
    std::cerr << "ptrm build: only " << map.size() << " of " << o.request.nodes
              << " nodes within the candidate budget\n";
    context.exit_code = 1;
  }
  if (o.json)
    printJson(manip::toJson(map, o.request, o.out));
  else
    std::cout << "PTRM '" << map.orientation_name << "': " << map.size() << " nodes, "
              << map.edgeCount() << " edges in " << map.build_s << " s -> " << o.out << "\n";
}

#ifdef MOBIMO_MANIP_HAS_WORLD

struct BenchOptions {
  manip::PtrmBenchRequest request;
  bool no_ompl = false, json = false, per_query = false;
};

void runBench(BenchOptions o, Context&) {
  o.request.ompl = !o.no_ompl;
  if (isatty(STDERR_FILENO))
    o.request.progress = [](int done, int total) {
      std::cerr << "\rquery " << done << " / " << total << (done == total ? "\n" : "")
                << std::flush;
    };
  const nlohmann::json j = manip::toJson(manip::runPtrmBench(o.request), o.per_query);
  if (o.json)
    printJson(j);
  else
    std::cout << j.dump(2) << "\n";
}

struct RunOptions {
  manip::ManipRunRequest request;
  std::string svg;
  bool json = false;
};

void runAction(const RunOptions& o, Context& context) {
  manip::ManipRun run = manip::runManipAction(o.request);
  if (!o.svg.empty())
    if (const auto svg = manip::manipRunSvg(run)) writeText(o.svg, *svg);
  const nlohmann::json j = manip::toJson(run);
  context.exit_code = run.result.ok() ? 0 : 1;
  if (o.json)
    printJson(j);
  else
    std::cout << j.dump(2) << "\n";
}

#endif

}  // namespace

void addManipCommand(CLI::App& app, Context& context) {
  CLI::App* ptrm = app.add_subcommand("ptrm", "Probabilistic task-space road-maps (seed 6.4.2)");
  ptrm->require_subcommand(1);

  auto b = std::make_shared<BuildOptions>();
  CLI::App* build = ptrm->add_subcommand("build", "Build a road-map of one tip orientation");
  build->add_option("--robot", b->request.robot, "URDF of the robot")->capture_default_str();
  build->add_option("--chain", b->request.chain, "arm chain ROOT:TIP")->capture_default_str();
  build->add_option("--orientation", b->request.orientation, "upright | horizontal | down")
      ->capture_default_str();
  build
      ->add_option("--reference", b->request.reference,
                   "link whose x is 'forward' and z 'up' for the orientation (if present)")
      ->capture_default_str();
  build->add_option("--nodes", b->request.nodes, "nodes to keep")->capture_default_str();
  build->add_option("--radius", b->request.radius, "edge radius [m]")->capture_default_str();
  build
      ->add_option("--min-height", b->request.min_height,
                   "lowest node height in the root frame [m]")
      ->capture_default_str();
  build->add_option("--seed", b->request.seed, "sampling seed")->capture_default_str();
  build->add_option("--threads", b->request.threads, "TBB threads (0: all cores)")
      ->capture_default_str();
  build->add_option("--out", b->out, "HDF5 file to write")->required();
  build->add_option("--svg", b->svg, "also draw the map (top and side view)");
  build->add_flag("--faithful", b->request.faithful,
                  "the seed's map: each node keeps its own IK solution, every pair within the "
                  "radius is an edge (default: consistent node configurations, pruned edges)");
  build->add_flag("--json", b->json, "print {nodes, edges, build_s, ...}");
  build->footer(
      "Tip poses with one fixed orientation are drawn uniformly in a ball around the shoulder\n"
      "(radius = the arm's straight length), kept when exact IK reaches them free of\n"
      "self-collision, and joined when closer than --radius (k-d tree). Example:\n"
      "  mobimo ptrm build --orientation upright --nodes 5000 --out upright.h5 --json");
  build->callback([b, &context] { runBuild(*b, context); });

#ifdef MOBIMO_MANIP_HAS_WORLD
  auto be = std::make_shared<BenchOptions>();
  CLI::App* bench = ptrm->add_subcommand("bench", "PTRM against OMPL RRTConnect on grasp queries");
  bench->add_option("FILE", be->request.file, "road-map (HDF5, from ptrm build)")->required();
  bench->add_option("--world", be->request.world, "world file (YAML)")->required();
  bench->add_option("--at", be->request.at,
                    "furniture to work at (default: the first with a surface)");
  bench->add_option("--queries", be->request.queries, "grasp queries")->capture_default_str();
  bench->add_option("--seed", be->request.seed, "query seed")->capture_default_str();
  bench->add_option("--ompl-time", be->request.ompl_time_s, "RRTConnect budget per query [s]")
      ->capture_default_str();
  bench
      ->add_option("--reach", be->request.standoff,
                   "arm base distance from the work point 0.15 m inside the front edge [m]")
      ->capture_default_str();
  bench->add_flag("--no-ompl", be->no_ompl, "PTRM only");
  bench->add_flag("--per-query", be->per_query, "also list every reachable query");
  bench->add_flag("--eager", be->request.eager,
                  "eager A* (edges checked as relaxed) instead of lazy");
  bench->add_flag("--faithful", be->request.faithful,
                  "the seed's query: eager A*, edges stepped from the previous IK solution");
  bench->add_flag("--json", be->json,
                  "print {success_rate, query_ms_p99, ompl_success_rate, ompl_query_ms_p99, ...}");
  bench->footer(
      "Each query puts a 7 x 12 cm cylinder on a random free spot of the furniture's surfaces,\n"
      "starts the arm at a random valid road-map node and asks for the object's pre-grasp\n"
      "poses. PTRM and RRTConnect (goals = IK solutions of the same poses, same collision\n"
      "checker and motion resolution) solve the same queries in the same process; rates are\n"
      "over the queries whose goals have a valid IK solution.");
  bench->callback([be, &context] { runBench(*be, context); });

  CLI::App* manip = app.add_subcommand("manip", "Manipulation skills in a world");
  manip->require_subcommand(1);
  auto ro = std::make_shared<RunOptions>();
  CLI::App* run = manip->add_subcommand("run", "Run one action: grasp|drop|pour|give|drink");
  run->add_option("--world", ro->request.world, "world file (YAML)")->required();
  run->add_option("--action", ro->request.action, "e.g. \"grasp omnirob g6 couch-table\"")
      ->required();
  run->add_option("--maps", ro->request.map_dir,
                  "folder with upright.h5 (built and cached there when missing)");
  run->add_option("--reach", ro->request.standoff,
                  "arm base distance from the object (person: hand or mouth) when the robot is "
                  "placed [m]")
      ->capture_default_str();
  run->add_option("--svg", ro->svg, "draw the chosen PTRM path over the map (Fig. 6.6)");
  run->add_flag("--json", ro->json, "print {status, reason, plan_ms, duration_s, changes, ...}");
  run->footer(
      "Actions take the knowledge base's arguments: grasp ROBOT OBJECT FURNITURE, drop ROBOT\n"
      "OBJECT FURNITURE, pour ROBOT FROM TO, give ROBOT OBJECT PERSON, drink ROBOT VESSEL\n"
      "PERSON. When the robot is not at the place the action needs, it is put in front of it\n"
      "(base_placed: true) as `approach` would. Exit 0 on success, 1 on a skill failure\n"
      "(status says which), 2 on bad input.");
  run->callback([ro, &context] { runAction(*ro, context); });
#endif
}

}  // namespace mobimo::cli
#endif
