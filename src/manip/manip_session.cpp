// The work behind `mobimo ptrm` and `mobimo manip`: build, bench, run, and their JSON.
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/manip/manip_session.hpp>
#include <mobimo/manip/ptrm_io.hpp>
#include <mobimo/manip/ptrm_svg.hpp>
#ifdef MOBIMO_MANIP_HAS_WORLD
#include <mobimo/world/world_collision.hpp>
#endif

#include <stdexcept>

namespace mobimo::manip {
namespace {

std::pair<std::string, std::string> splitChain(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw std::invalid_argument("--chain: expected ROOT:TIP, got '" + text + "'");
  return {text.substr(0, colon), text.substr(colon + 1)};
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

}  // namespace

PtrmMap buildPtrmForRobot(const PtrmBuildRequest& r) {
  if (r.nodes < 2) throw std::invalid_argument("--nodes: must be >= 2");
  if (!(r.radius > 0)) throw std::invalid_argument("--radius: must be > 0");
  const Arm arm(r.robot, r.chain);
  PtrmBuildOptions options;
  options.orientation_name = r.orientation;
  options.orientation =
      presetOrientation(arm.model, arm.chain, r.orientation,
                        arm.model.findFrame(r.reference) ? r.reference : std::string());
  options.nodes = r.nodes;
  options.edge_radius = r.radius;
  options.seed = r.seed;
  options.min_height = r.min_height;
  options.threads = r.threads;
  options.consistent_configurations = !r.faithful;
  options.prune_edges = !r.faithful;
  return buildPtrm(arm.model, arm.chain, arm.world, options);
}

nlohmann::json toJson(const PtrmMap& map, const PtrmBuildRequest& request, const std::string& out) {
  return {{"nodes", map.size()},
          {"edges", map.edgeCount()},
          {"build_s", map.build_s},
          {"candidates", map.candidates},
          {"orientation", map.orientation_name},
          {"edge_radius_m", map.edge_radius},
          {"mean_degree", map.size() ? 2.0 * map.edgeCount() / map.size() : 0.0},
          {"chain", map.root + ":" + map.tip},
          {"variant", request.faithful ? "faithful" : "improved"},
          {"out", out}};
}

#ifdef MOBIMO_MANIP_HAS_WORLD

PtrmBenchRun runPtrmBench(const PtrmBenchRequest& request) {
  if (request.world.empty()) throw std::invalid_argument("ptrm bench: --world FILE is required");
  if (request.queries < 1) throw std::invalid_argument("--queries: must be >= 1");
  PtrmBenchRun run;
  run.request = request;
  const PtrmMap map = loadPtrm(request.file);
  ManipSetup setup = ManipSetup::fromWorldFile(request.world, "");
  try {
    checkPtrmFitsChain(map, setup.model(), setup.chain());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(request.file + ": " + e.what());
  }
  const world::Furniture& furniture = setup.furnitureForBench(request.at);
  world::WorldState state = setup.initialState();
  state.base_pose = standoffBasePose(setup, furniture, request.standoff);
  ArmChecker checker = setup.makeChecker(state);
  PlacementProbe probe(collision::Cylinder{0.035, 0.12});
  world::addEnvironment(probe.world(), state);
  PtrmBenchOptions options;
  options.queries = request.queries;
  options.seed = request.seed;
  options.ompl = request.ompl;
  options.ompl_options.time_s = request.ompl_time_s;
  options.ptrm.search = request.eager || request.faithful ? PtrmSearch::Eager : PtrmSearch::Lazy;
  options.ptrm.node_configurations = !request.faithful && map.consistent_configurations;
  options.progress = request.progress;
  run.query = options.ptrm;
  run.furniture = furniture.name;
  run.nodes = map.size();
  run.result = benchPtrm(map, checker, probe, furnitureSurfaces(furniture), options);
  return run;
}

nlohmann::json toJson(const PtrmBenchRun& run, bool per_query) {
  const PtrmBenchResult& r = run.result;
  nlohmann::json j = {{"queries", run.request.queries},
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
                      {"search", run.query.search == PtrmSearch::Eager ? "eager" : "lazy"},
                      {"node_configurations", run.query.node_configurations},
                      {"ompl_success_rate", r.ompl_success_rate},
                      {"ompl_query_ms_p50", r.ompl_query_ms_p50},
                      {"ompl_query_ms_p99", r.ompl_query_ms_p99},
                      {"ompl_query_ms_max", r.ompl_query_ms_max},
                      {"ompl_time_budget_s", run.request.ompl_time_s},
                      {"furniture", run.furniture},
                      {"nodes", run.nodes}};
  if (per_query)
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
  if (!run.request.ompl)
    for (const char* k : {"ompl_success_rate", "ompl_query_ms_p50", "ompl_query_ms_p99",
                          "ompl_query_ms_max", "ompl_query_cpu_ms_p50", "ompl_query_cpu_ms_p99",
                          "ompl_max_tilt_rad_p50", "ompl_max_tilt_rad_max"})
      j[k] = nullptr;
  return j;
}

ManipRun runManipAction(const ManipRunRequest& request) {
  if (request.world.empty()) throw std::invalid_argument("manip run: --world FILE is required");
  ManipRun run;
  run.action = request.action;
  run.setup =
      std::make_unique<ManipSetup>(ManipSetup::fromWorldFile(request.world, request.map_dir));
  run.state = std::make_unique<world::WorldState>(run.setup->initialState());
  world::WorldState& state = *run.state;
  const ManipAction action = parseAction(request.action, state);
  if (state.at != action.place) {
    moveBase(*run.setup, state,
             standoffBasePoseFor(*run.setup, state, action.place, request.standoff,
                                 action.verb == "pour" ? action.target : action.object,
                                 action.verb == "drink"));
    state.at = action.place;
    run.base_placed = true;
  }
  run.result = runAction(*run.setup, state, action, {}, &run.report);
  return run;
}

std::optional<std::string> manipRunSvg(ManipRun& run) {
  if (!run.report.path.solved()) return std::nullopt;
  return ptrmSvg(run.setup->map(run.report.orientation),
                 {20000, &run.report.path, "PTRM path: " + run.action});
}

nlohmann::json toJson(const ManipRun& run) {
  const world::WorldState& state = *run.state;
  nlohmann::json j = {
      {"action", run.action},
      {"status", world::toString(run.result.status)},
      {"reason", run.result.reason},
      {"plan_ms", run.result.plan_ms},
      {"duration_s", run.result.duration_s},
      {"base_placed", run.base_placed},
      {"path_length_m", run.report.path_length_m},
      {"max_tracking_error_m", run.report.max_tracking_error_m},
      {"attached", state.attached() ? nlohmann::json(*state.attached()) : nlohmann::json(nullptr)}};
  for (const auto& [name, value] : run.report.changes) j["changes"][name] = value;
  return j;
}

#endif

}  // namespace mobimo::manip
