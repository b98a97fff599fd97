// mobimo nav: SE(2) base planning on a grid map (BI²RRT* + shortcut), tracking on the simulated
// base, and the random-pairs benchmark (docs/navigation.md).
#if defined(MOBIMO_HAS_NAV) && defined(MOBIMO_HAS_NAV_COMMAND)
#include "cli.hpp"
#include "cli_options.hpp"

#include <mobimo/nav/nav_session.hpp>

#include <cstdio>
#include <memory>

namespace mobimo::cli {
namespace {

struct NavOptions {
  std::string map, world, robot = "models/omnirob.urdf", from, to, svg, travel_pose;
  std::string irm, target, object, holding;
  double resolution = 0.05;
  int pairs = 20;
  std::uint64_t seed = 1;
  double time_limit = 1.0, refine = 0.0, clearance = 0.04;
  bool json = false, faithful = false, carrot = false, octomap = false, per_pair = false;
};

nav::NavSession makeSession(const NavOptions& o) {
  nav::NavSessionOptions s;
  s.map = o.map;
  s.world = o.world;
  s.robot = o.robot;
  if (!o.travel_pose.empty()) {
    const std::vector<double> v = parseNumberList(o.travel_pose, "--travel-pose");
    s.travel_pose =
        Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  }
  s.clearance = o.clearance;
  s.time_limit_s = o.time_limit;
  s.refine_s = o.refine;
  s.faithful = o.faithful;
  s.carrot = o.carrot;
  return nav::NavSession::fromFiles(s);
}

int runPlanOrRun(const NavOptions& o, bool execute) {
  const nav::NavSession session = makeSession(o);
  nav::NavQueryOptions q;
  q.from = Eigen::Vector3d(parseNumberList(o.from, 3, "--from").data());
  q.to = Eigen::Vector3d(parseNumberList(o.to, 3, "--to").data());
  nav::checkInsideMap(session, q.from, "--from", o.map);
  nav::checkInsideMap(session, q.to, "--to", o.map);
  q.seed = o.seed;
  q.octomap = o.octomap;
  q.execute = execute;
  q.keep_trees = !o.svg.empty();
  const nav::NavQuery query = nav::runNavQuery(session, q);
  if (!o.svg.empty()) nav::writeNavQuerySvg(session, query, q, o.svg);
  if (o.json) {
    printJson(nav::toJson(query, session));
  } else if (query.ok()) {
    std::printf("solved in %.1f ms, %.2f m, %zu waypoints", query.plan.plan_ms,
                query.plan.path_length_m, query.plan.path.size());
    if (execute)
      std::printf("; tracked in %.1f s, final error %.4f m / %.4f rad, max tracking error %.3f m",
                  query.track.duration_s, query.track.final_error_m, query.track.final_error_rad,
                  query.track.max_tracking_error_m);
    std::printf("\n");
  } else {
    std::printf("not solved: %s\n",
                query.reason.empty() ? "the goal was not reached" : query.reason.c_str());
  }
  return query.ok() ? 0 : 1;
}

int runBench(const NavOptions& o) {
  if (o.pairs <= 0) throw InputError("--pairs must be positive");
  const nav::NavSession session = makeSession(o);
  nav::NavBenchParams params;
  params.pairs = o.pairs;
  params.seed = o.seed;
  params.noise = session.noise;
  params.progress = [](double f) {
    std::fprintf(stderr, "\rnav bench: %3.0f %%", 100 * f);
    if (f >= 1) std::fprintf(stderr, "\n");
  };
  const nav::NavBenchResult r = nav::runNavBench(*session.navigator, params);
  nlohmann::json result = nav::toJson(r, session);
  if (o.per_pair)
    for (const nav::NavBenchPair& p : r.pair_results)
      result["per_pair"].push_back({{"start", {p.start.x(), p.start.y(), p.start.z()}},
                                    {"goal", {p.goal.x(), p.goal.y(), p.goal.z()}},
                                    {"plan_ms", p.plan_ms},
                                    {"plan_cpu_ms", p.plan_cpu_ms},
                                    {"iterations", p.iterations},
                                    {"solved", p.solved}});
  if (o.json)
    printJson(result);
  else
    std::cout << result.dump(2) << "\n";
  return 0;
}

int runApproach(const NavOptions& o) {
  nav::NavApproachOptions a{
      o.world,
      o.irm,
      o.target,
      o.object,
      o.holding,
      o.resolution,
      o.clearance,
      o.carrot,
      [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); }};
  const nav::NavApproachRun run = nav::runNavApproach(a);
  if (o.json)
    printJson(nav::toJson(run));
  else
    std::cout << world::toString(run.result.status)
              << (run.result.ok() ? "" : ": " + run.result.reason) << "\n";
  return run.result.ok() ? 0 : 1;
}

void commonOptions(CLI::App* cmd, NavOptions& o) {
  cmd->add_option("--map", o.map, "grid map: map_server YAML (+ PGM), e.g. from `world map`")
      ->required();
  cmd->add_option("--world", o.world,
                  "world file: robot, travel pose and noise from it (default: omniRob, defaults)");
  cmd->add_option("--robot", o.robot, "robot URDF when no --world (default models/omnirob.urdf)");
  cmd->add_option("--travel-pose", o.travel_pose, "arm joints while driving, comma separated");
  cmd->add_option("--seed", o.seed, "planner (and pair) seed");
  cmd->add_option("--time-limit", o.time_limit, "planning budget without a solution [s] (1)");
  cmd->add_option("--refine", o.refine, "refinement after the first solution [s] (0)");
  cmd->add_option("--clearance", o.clearance, "extra distance from obstacles [m] (0.04)");
  cmd->add_flag("--faithful", o.faithful, "the seed's planner settings, no shortcutting");
  cmd->add_flag("--carrot", o.carrot, "improved target selection of the tracker");
  cmd->add_flag("--json", o.json, "print one JSON object");
}

}  // namespace

void addNavCommand(CLI::App& app, Context& context) {
  CLI::App* group = app.add_subcommand(
      "nav",
      "Base navigation on a grid map: plan (BI²RRT* + shortcut), run (track on the simulated "
      "base), bench (random pairs), approach (base pose from the IRM); see docs/navigation.md");
  group->footer(
      "Examples:\n"
      "  mobimo world map worlds/apartment.yaml --resolution 0.05 --out map.yaml\n"
      "  mobimo nav plan --map map.yaml --from 5.5,12.6,0 --to 12,6,1.57 --json --svg plan.svg\n"
      "  mobimo nav run --map map.yaml --world worlds/apartment.yaml --from 5.5,12.6,0 "
      "--to 12,6,1.57 --json\n"
      "  mobimo nav bench --map map.yaml --world worlds/apartment.yaml --pairs 1000 --seed 1 "
      "--json\n"
      "Poses are x,y,theta in the map frame [m, m, rad]; the arm is checked in its travel pose.");
  group->require_subcommand(1);
  auto o = std::make_shared<NavOptions>();
  for (const bool execute : {false, true}) {
    CLI::App* cmd = group->add_subcommand(
        execute ? "run" : "plan",
        execute ? "Plan, then track the path with the seed's waypoint tracker on the simulated "
                  "mecanum base (noise of --world): {solved, plan_ms, path_length_m, duration_s, "
                  "final_error_m, final_error_rad, max_tracking_error_m}"
                : "Plan a base path (x, y, theta) for base and arm in travel pose; --svg draws the "
                  "map, both trees and the path (Fig. 6.5)");
    commonOptions(cmd, *o);
    cmd->add_option("--from", o->from, "start pose x,y,theta [m, m, rad]")->required();
    cmd->add_option("--to", o->to, "goal pose x,y,theta [m, m, rad]")->required();
    cmd->add_option("--svg", o->svg, "write the picture here");
    cmd->add_flag("--octomap", o->octomap,
                  "check poses with FCL against the map extruded to an OctoMap (seed; slower)");
    cmd->callback([o, execute, &context] { context.exit_code = runPlanOrRun(*o, execute); });
  }
  CLI::App* bench = group->add_subcommand(
      "bench",
      "Random free start/goal pairs: plan, validate (independent validator), track: "
      "{pairs, solved_rate, plan_ms_p99, final_error_m_max, final_error_rad_max, "
      "collisions}");
  commonOptions(bench, *o);
  bench->add_option("--pairs", o->pairs, "number of random pairs (20)");
  bench->add_flag("--per-pair", o->per_pair, "also list every pair (start, goal, plan times)");
  bench->callback([o, &context] { context.exit_code = runBench(*o); });

  CLI::App* approach = group->add_subcommand(
      "approach",
      "The approach skill: a base pose from the inverse reachability map (`reach invert`) for "
      "the grasp (--object), drop (--holding) or hand-over pose, then move there");
  approach->add_option("--world", o->world, "world file")->required();
  approach->add_option("--irm", o->irm, "omniRob inverse reachability map (HDF5)")->required();
  approach->add_option("--target", o->target, "furniture or person to approach")->required();
  approach->add_option("--object", o->object, "object to grasp next (on the target)");
  approach->add_option("--holding", o->holding, "object in the gripper (to drop or hand over)");
  approach->add_option("--resolution", o->resolution, "grid cell size [m] (0.05)");
  approach->add_option("--clearance", o->clearance, "extra distance from obstacles [m] (0.04)");
  approach->add_flag("--carrot", o->carrot, "improved target selection of the tracker");
  approach->add_flag("--json", o->json, "print one JSON object");
  approach->callback([o, &context] { context.exit_code = runApproach(*o); });
}

}  // namespace mobimo::cli
#endif
