// mobimo ptrm build|bench, mobimo manip run: the PTRM road-map, its benchmark against OMPL's
// RRTConnect, and the manipulation skills in a world file.
#ifdef MOBIMO_HAS_MANIP
#include "cli.hpp"

#include <mobimo/collision/collision_world.hpp>
#include <mobimo/manip/ptrm.hpp>
#include <mobimo/manip/ptrm_bench.hpp>
#include <mobimo/manip/ptrm_io.hpp>
#include <mobimo/manip/ptrm_svg.hpp>
#ifdef MOBIMO_MANIP_HAS_WORLD
#include <mobimo/manip/skills.hpp>
#include <mobimo/world/world_collision.hpp>
#endif

#include <unistd.h>
#include <fstream>
#include <memory>
#include <sstream>

namespace mobimo::cli {
namespace {

std::pair<std::string, std::string> splitChain(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw InputError("--chain: expected ROOT:TIP, got '" + text + "'");
  return {text.substr(0, colon), text.substr(colon + 1)};
}

void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out || !(out << text)) throw InputError(path + ": cannot write the file");
}

// The robot of a map: model, chain and its collision world (self-collision only).
struct Arm {
  explicit Arm(const std::string& urdf, const std::string& chain_spec)
      : model(core::buildModelFromUrdfFile(urdf)),
        chain(model, splitChain(chain_spec).first, splitChain(chain_spec).second),
        world(collision::CollisionWorld::fromUrdfFile(model, urdf)) {}
  core::Model model;
  core::Chain chain;
  collision::CollisionWorld world;
};

struct BuildOptions {
  std::string robot = "models/omnirob.urdf", chain = "lwr_link_0:tcp", reference = "base_link";
  std::string orientation = "upright", out, svg;
  int nodes = 5000, threads = 0;
  double radius = 0.10, min_height = -0.6;
  std::uint64_t seed = 1;
  bool json = false, faithful = false;
};

void runBuild(const BuildOptions& o, Context& context) {
  if (o.out.empty()) throw InputError("ptrm build: --out FILE.h5 is required");
  if (o.nodes < 2) throw InputError("--nodes: must be >= 2");
  if (!(o.radius > 0)) throw InputError("--radius: must be > 0");
  Arm arm(o.robot, o.chain);
  manip::PtrmBuildOptions options;
  options.orientation_name = o.orientation;
  options.orientation =
      manip::presetOrientation(arm.model, arm.chain, o.orientation,
                               arm.model.findFrame(o.reference) ? o.reference : std::string());
  options.nodes = o.nodes;
  options.edge_radius = o.radius;
  options.seed = o.seed;
  options.min_height = o.min_height;
  options.threads = o.threads;
  options.consistent_configurations = !o.faithful;
  options.prune_edges = !o.faithful;
  const manip::PtrmMap map = manip::buildPtrm(arm.model, arm.chain, arm.world, options);
  manip::savePtrm(map, o.out);
  if (!o.svg.empty()) writeText(o.svg, manip::ptrmSvg(map));
  nlohmann::json j = {{"nodes", map.size()},
                      {"edges", map.edgeCount()},
                      {"build_s", map.build_s},
                      {"candidates", map.candidates},
                      {"orientation", map.orientation_name},
                      {"edge_radius_m", map.edge_radius},
                      {"mean_degree", map.size() ? 2.0 * map.edgeCount() / map.size() : 0.0},
                      {"chain", map.root + ":" + map.tip},
                      {"variant", o.faithful ? "faithful" : "improved"},
                      {"out", o.out}};
  if (map.size() < static_cast<std::size_t>(o.nodes)) {
    std::cerr << "ptrm build: only " << map.size() << " of " << o.nodes
              << " nodes within the candidate budget\n";
    context.exit_code = 1;
  }
  if (o.json)
    printJson(j);
  else
    std::cout << "PTRM '" << map.orientation_name << "': " << map.size() << " nodes, "
              << map.edgeCount() << " edges in " << map.build_s << " s -> " << o.out << "\n";
}

#ifdef MOBIMO_MANIP_HAS_WORLD

std::function<void(int, int)> progressCounter() {
  if (!isatty(STDERR_FILENO)) return {};
  return [](int done, int total) {
    std::cerr << "\rquery " << done << " / " << total << (done == total ? "\n" : "") << std::flush;
  };
}

struct BenchOptions {
  std::string file, world, at, svg;
  int queries = 100;
  std::uint64_t seed = 1;
  double ompl_time = 1.0, standoff = 0.70;
  bool no_ompl = false, eager = false, faithful = false, json = false, per_query = false;
};

void runBench(const BenchOptions& o, Context&) {
  if (o.world.empty()) throw InputError("ptrm bench: --world FILE is required");
  if (o.queries < 1) throw InputError("--queries: must be >= 1");
  manip::PtrmMap map;
  try {
    map = manip::loadPtrm(o.file);
  } catch (const manip::PtrmFileError& e) {
    throw InputError(e.what());
  }
  manip::ManipSetup setup = manip::ManipSetup::fromWorldFile(o.world, "");
  try {
    manip::checkPtrmFitsChain(map, setup.model(), setup.chain());
  } catch (const std::invalid_argument& e) {
    throw InputError(o.file + ": " + e.what());
  }
  const world::Furniture& furniture = setup.furnitureForBench(o.at);
  world::WorldState state = setup.initialState();
  state.base_pose = manip::standoffBasePose(setup, furniture, o.standoff);
  manip::ArmChecker checker = setup.makeChecker(state);
  manip::PlacementProbe probe(collision::Cylinder{0.035, 0.12});
  world::addEnvironment(probe.world(), state);
  manip::PtrmBenchOptions options;
  options.queries = o.queries;
  options.seed = o.seed;
  options.ompl = !o.no_ompl;
  options.ompl_options.time_s = o.ompl_time;
  options.ptrm.search = o.eager || o.faithful ? manip::PtrmSearch::Eager : manip::PtrmSearch::Lazy;
  options.ptrm.node_configurations = !o.faithful && map.consistent_configurations;
  options.progress = progressCounter();
  const auto surfaces = manip::furnitureSurfaces(furniture);
  const manip::PtrmBenchResult r = manip::benchPtrm(map, checker, probe, surfaces, options);
  nlohmann::json j = {
      {"queries", o.queries},
      {"reachable", r.reachable},
      {"success_rate", r.success_rate},
      {"query_ms_p50", r.query_ms_p50},
      {"query_ms_p99", r.query_ms_p99},
      {"query_ms_max", r.query_ms_max},
      {"solved_query_ms_p99", r.solved_query_ms_p99},
      {"query_cpu_ms_p50", r.query_cpu_ms_p50},
      {"query_cpu_ms_p99", r.query_cpu_ms_p99},
      {"ompl_query_cpu_ms_p50", r.ompl_query_cpu_ms_p50},
      {"ompl_query_cpu_ms_p99", r.ompl_query_cpu_ms_p99},
      {"fallbacks", r.ptrm_fallbacks},
      {"ompl_max_tilt_rad_p50", r.ompl_max_tilt_rad_p50},
      {"ompl_max_tilt_rad_max", r.ompl_max_tilt_rad_max},
      {"straight_line_rate", r.straight_line_rate},
      {"search", options.ptrm.search == manip::PtrmSearch::Eager ? "eager" : "lazy"},
      {"node_configurations", options.ptrm.node_configurations},
      {"ompl_success_rate", r.ompl_success_rate},
      {"ompl_query_ms_p50", r.ompl_query_ms_p50},
      {"ompl_query_ms_p99", r.ompl_query_ms_p99},
      {"ompl_query_ms_max", r.ompl_query_ms_max},
      {"ompl_time_budget_s", o.ompl_time},
      {"furniture", furniture.name},
      {"nodes", map.size()}};
  if (o.per_query)
    for (const auto& q : r.queries)
      if (q.reachable)
        j["per_query"].push_back({{"ms", q.ptrm_ms},
                                  {"solved", q.ptrm_solved},
                                  {"straight", q.ptrm_straight},
                                  {"edges", q.ptrm_edges_checked},
                                  {"searches", q.ptrm_searches},
                                  {"ompl_ms", q.ompl_ms},
                                  {"fallback", q.ptrm_fallback},
                                  {"cpu_ms", q.ptrm_cpu_ms},
                                  {"ompl_tilt", q.ompl_max_tilt_rad},
                                  {"ompl", q.ompl_solved},
                                  {"reason", q.ptrm_reason}});
  if (o.no_ompl)
    for (const char* k : {"ompl_success_rate", "ompl_query_ms_p50", "ompl_query_ms_p99",
                          "ompl_query_ms_max", "ompl_query_cpu_ms_p50", "ompl_query_cpu_ms_p99",
                          "ompl_max_tilt_rad_p50", "ompl_max_tilt_rad_max"})
      j[k] = nullptr;
  if (o.json)
    printJson(j);
  else
    std::cout << j.dump(2) << "\n";
}

struct RunOptions {
  std::string world, action, map_dir, svg;
  double standoff = 0.70;
  bool json = false;
};

void runAction(const RunOptions& o, Context& context) {
  if (o.world.empty()) throw InputError("manip run: --world FILE is required");
  manip::ManipSetup setup = manip::ManipSetup::fromWorldFile(o.world, o.map_dir);
  world::WorldState state = setup.initialState();
  const manip::ManipAction action = manip::parseAction(o.action, state);  // throws InputError-like
  bool placed = false;
  if (state.at != action.place) {
    manip::moveBase(
        setup, state,
        manip::standoffBasePoseFor(setup, state, action.place, o.standoff,
                                   action.verb == "pour" ? action.target : action.object,
                                   action.verb == "drink"));
    state.at = action.place;
    placed = true;
  }
  world::SkillHooks hooks;
  manip::SkillReport report;
  const world::SkillResult result = manip::runAction(setup, state, action, hooks, &report);
  if (!o.svg.empty() && report.path.solved())
    writeText(o.svg, manip::ptrmSvg(setup.map(report.orientation),
                                    {20000, &report.path, "PTRM path: " + o.action}));
  nlohmann::json j = {
      {"action", o.action},
      {"status", world::toString(result.status)},
      {"reason", result.reason},
      {"plan_ms", result.plan_ms},
      {"duration_s", result.duration_s},
      {"base_placed", placed},
      {"path_length_m", report.path_length_m},
      {"max_tracking_error_m", report.max_tracking_error_m},
      {"attached", state.attached() ? nlohmann::json(*state.attached()) : nlohmann::json(nullptr)}};
  for (const auto& [name, value] : report.changes) j["changes"][name] = value;
  context.exit_code = result.ok() ? 0 : 1;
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
  build->add_option("--robot", b->robot, "URDF of the robot")->capture_default_str();
  build->add_option("--chain", b->chain, "arm chain ROOT:TIP")->capture_default_str();
  build->add_option("--orientation", b->orientation, "upright | horizontal | down")
      ->capture_default_str();
  build
      ->add_option("--reference", b->reference,
                   "link whose x is 'forward' and z 'up' for the orientation (if present)")
      ->capture_default_str();
  build->add_option("--nodes", b->nodes, "nodes to keep")->capture_default_str();
  build->add_option("--radius", b->radius, "edge radius [m]")->capture_default_str();
  build->add_option("--min-height", b->min_height, "lowest node height in the root frame [m]")
      ->capture_default_str();
  build->add_option("--seed", b->seed, "sampling seed")->capture_default_str();
  build->add_option("--threads", b->threads, "TBB threads (0: all cores)")->capture_default_str();
  build->add_option("--out", b->out, "HDF5 file to write")->required();
  build->add_option("--svg", b->svg, "also draw the map (top and side view)");
  build->add_flag("--faithful", b->faithful,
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
  bench->add_option("FILE", be->file, "road-map (HDF5, from ptrm build)")->required();
  bench->add_option("--world", be->world, "world file (YAML)")->required();
  bench->add_option("--at", be->at, "furniture to work at (default: the first with a surface)");
  bench->add_option("--queries", be->queries, "grasp queries")->capture_default_str();
  bench->add_option("--seed", be->seed, "query seed")->capture_default_str();
  bench->add_option("--ompl-time", be->ompl_time, "RRTConnect budget per query [s]")
      ->capture_default_str();
  bench
      ->add_option("--reach", be->standoff,
                   "arm base distance from the work point 0.15 m inside the front edge [m]")
      ->capture_default_str();
  bench->add_flag("--no-ompl", be->no_ompl, "PTRM only");
  bench->add_flag("--per-query", be->per_query, "also list every reachable query");
  bench->add_flag("--eager", be->eager, "eager A* (edges checked as relaxed) instead of lazy");
  bench->add_flag("--faithful", be->faithful,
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
  run->add_option("--world", ro->world, "world file (YAML)")->required();
  run->add_option("--action", ro->action, "e.g. \"grasp omnirob g6 couch-table\"")->required();
  run->add_option("--maps", ro->map_dir,
                  "folder with upright.h5 (built and cached there when missing)");
  run->add_option("--reach", ro->standoff,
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
