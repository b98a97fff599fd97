// mobimo nav: SE(2) base planning on a grid map (BI²RRT* + shortcut), tracking on the simulated
// base, and the random-pairs benchmark (docs/navigation.md).
#if defined(MOBIMO_HAS_NAV) && defined(MOBIMO_HAS_NAV_COMMAND)
#include "cli.hpp"

#include <mobimo/nav/nav_bench.hpp>
#include <mobimo/nav/nav_svg.hpp>
#include <mobimo/reach/map_io.hpp>

#include <cstdio>
#include <memory>
#include <sstream>

namespace mobimo::cli {
namespace {

struct NavOptions {
  std::string map, world, robot = "models/omnirob.urdf", from, to, svg, travel_pose;
  std::string irm, target, object, holding;
  double resolution = 0.05;
  int pairs = 20;
  std::uint64_t seed = 1;
  double time_limit = 1.0, refine = 0.0, clearance = 0.04;
  bool json = false, faithful = false, carrot = false, octomap = false;
};

Eigen::Vector3d parsePose(const std::string& text, const char* option) {
  std::stringstream in(text);
  std::vector<double> v;
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError(std::string(option) + ": '" + text + "' is not x,y,theta (numbers)");
    }
  }
  if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
    throw InputError(std::string(option) + ": '" + text + "' is not x,y,theta");
  return {v[0], v[1], v[2]};
}

Eigen::VectorXd parseVector(const std::string& text) {
  std::stringstream in(text);
  std::vector<double> v;
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      v.push_back(std::stod(item));
    } catch (const std::exception&) {
      throw InputError("--travel-pose: '" + text + "' is not a list of numbers");
    }
  }
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// Everything a query needs: the map, the robot's footprint in its travel pose, the noise.
struct Setup {
  world::NoiseParams noise;
  std::unique_ptr<nav::Navigator> nav;
  std::unique_ptr<core::Model> model;
  std::string urdf;
  Eigen::VectorXd q_travel;
};

Setup makeSetup(const NavOptions& o) {
  Setup s;
  world::OccupancyGrid grid;
  try {
    grid = world::loadOccupancyGrid(o.map);
  } catch (const world::WorldError& e) {
    throw InputError(e.what());
  }
  Eigen::VectorXd travel = parseVector("0,-0.3,0,1.9,0,-1.2,0");
  s.urdf = o.robot;
  if (!o.world.empty()) {
    try {
      const world::WorldDescription w = world::loadWorld(o.world);
      s.noise = w.noise;
      s.urdf = w.robot.urdf;
      travel = w.robot.travel_pose;
    } catch (const world::WorldError& e) {
      throw InputError(e.what());
    }
  }
  if (!o.travel_pose.empty()) travel = parseVector(o.travel_pose);
  s.model = std::make_unique<core::Model>(core::buildModelFromUrdfFile(s.urdf));
  if (travel.size() > s.model->nq)
    throw InputError("the travel pose has " + std::to_string(travel.size()) + " values, " + s.urdf +
                     " " + std::to_string(s.model->nq) + " joints");
  s.q_travel = Eigen::VectorXd::Zero(s.model->nq);
  s.q_travel.tail(travel.size()) = travel;
  nav::NavParams params;
  params.clearance = o.clearance;
  if (o.faithful) params.planner = nav::BasePlannerParams::faithful();
  params.planner.time_limit_s = o.time_limit;
  params.planner.refine_s = o.refine;
  params.tracker.carrot = o.carrot;
  s.nav = std::make_unique<nav::Navigator>(
      std::move(grid), nav::robotFootprint(*s.model, s.urdf, s.q_travel), params);
  return s;
}

void checkInside(const nav::Navigator& n, const Eigen::Vector3d& p, const char* option,
                 const std::string& map) {
  if (!n.grid().containsPoint(p.head<2>())) {
    const Eigen::Vector2d lo = n.grid().origin, hi = n.grid().maxCorner();
    char buffer[256];
    std::snprintf(buffer, sizeof buffer,
                  "%s: pose (%g, %g) lies outside the map %s ([%g, %g] x [%g, %g] m)", option,
                  p.x(), p.y(), map.c_str(), lo.x(), hi.x(), lo.y(), hi.y());
    throw InputError(buffer);
  }
}

int runPlanOrRun(const NavOptions& o, bool execute) {
  Setup s = makeSetup(o);
  const Eigen::Vector3d from = parsePose(o.from, "--from"), to = parsePose(o.to, "--to");
  checkInside(*s.nav, from, "--from", o.map);
  checkInside(*s.nav, to, "--to", o.map);
  nav::BasePlannerParams planner = s.nav->params().planner;
  planner.planner.seed = o.seed;
  std::unique_ptr<nav::OctoMapChecker> octo;
  nav::PoseValidity valid;
  if (o.octomap) {
    octo = std::make_unique<nav::OctoMapChecker>(*s.model, s.urdf, s.nav->grid(), s.q_travel);
    valid = [&octo](const Eigen::Vector3d& p) { return octo->isValid(p); };
  }
  nlohmann::json result;
  std::string reason;
  if (!s.nav->checker().isValid(from)) reason = "the start pose is blocked for the base and arm";
  if (reason.empty() && !s.nav->checker().isValid(to))
    reason = "the goal pose is blocked for the base and arm";
  nav::BasePlan plan;
  if (reason.empty())
    plan = nav::planBasePath(s.nav->checker(), from, to, planner, valid, !o.svg.empty());
  const bool solved = reason.empty() && plan.status == plan::PlannerStatus::Solved;
  if (reason.empty() && !solved) reason = "no path within " + std::to_string(o.time_limit) + " s";
  nav::ValidationResult check;
  if (solved) check = nav::validatePath(s.nav->grid(), s.nav->footprint().polygon, plan.path);
  result = {{"solved", solved && check.valid},
            {"plan_ms", plan.plan_ms},
            {"plan_cpu_ms", plan.plan_cpu_ms},
            {"path_length_m", solved ? plan.path_length_m : 0.0},
            {"waypoints", plan.path.size()},
            {"raw_waypoints", plan.raw_path.size()},
            {"iterations", plan.statistics.iterations},
            {"nodes", plan.statistics.nodes},
            {"validator_poses", check.poses_checked},
            {"path_valid", solved && check.valid},
            {"checker", o.octomap ? "octomap" : "grid"},
            {"planner", o.faithful ? "faithful" : "improved"}};
  if (!reason.empty()) result["reason"] = reason;
  nlohmann::json path = nlohmann::json::array();
  for (const auto& p : plan.path) path.push_back({p.x(), p.y(), p.z()});
  result["path"] = path;
  control::TrackResult track;
  if (execute) {
    if (solved && check.valid) {
      control::SimulatedBase base(s.noise, s.nav->params().wheels, from);
      const auto waypoints =
          control::densifyPath(plan.path, s.nav->params().densify_m, s.nav->params().densify_rad);
      track = control::trackPath(waypoints, base, s.nav->params().tracker, {},
                                 s.nav->params().time_limit_s + 3.0 * plan.path_length_m);
      const nav::ValidationResult tc =
          nav::validatePath(s.nav->grid(), s.nav->footprint().polygon, track.trajectory);
      result["arrived"] = track.arrived;
      result["trajectory_valid"] = tc.valid;
    }
    result["duration_s"] = track.duration_s;
    result["final_error_m"] = track.final_error_m;
    result["final_error_rad"] = track.final_error_rad;
    result["max_tracking_error_m"] = track.max_tracking_error_m;
    result["max_wheel_rim_speed"] = track.max_wheel_rim_speed;
    result.erase("path");
  }
  if (!o.svg.empty()) {
    nav::NavPicture pic;
    pic.grid = &s.nav->grid();
    pic.footprint = &s.nav->footprint();
    pic.plan = &plan;
    if (execute) pic.trajectory = &track.trajectory;
    pic.start = from;
    pic.goal = to;
    try {
      nav::writeNavSvg(pic, o.svg);
    } catch (const std::runtime_error& e) {
      throw InputError(e.what());
    }
  }
  const bool ok = result["solved"].get<bool>() && (!execute || track.arrived);
  if (o.json) {
    printJson(result);
  } else if (ok) {
    std::printf("solved in %.1f ms, %.2f m, %zu waypoints", plan.plan_ms, plan.path_length_m,
                plan.path.size());
    if (execute)
      std::printf("; tracked in %.1f s, final error %.4f m / %.4f rad, max tracking error %.3f m",
                  track.duration_s, track.final_error_m, track.final_error_rad,
                  track.max_tracking_error_m);
    std::printf("\n");
  } else {
    std::printf("not solved: %s\n", reason.empty() ? "the goal was not reached" : reason.c_str());
  }
  return ok ? 0 : 1;
}

int runBench(const NavOptions& o) {
  if (o.pairs <= 0) throw InputError("--pairs must be positive");
  Setup s = makeSetup(o);
  nav::NavBenchParams params;
  params.pairs = o.pairs;
  params.seed = o.seed;
  params.noise = s.noise;
  params.progress = [](double f) {
    std::fprintf(stderr, "\rnav bench: %3.0f %%", 100 * f);
    if (f >= 1) std::fprintf(stderr, "\n");
  };
  const nav::NavBenchResult r = nav::runNavBench(*s.nav, params);
  const nlohmann::json result = {{"pairs", r.pairs},
                                 {"solved_rate", r.solved_rate},
                                 {"arrived_rate", r.arrived_rate},
                                 {"plan_ms_p50", r.plan_ms_p50},
                                 {"plan_ms_p99", r.plan_ms_p99},
                                 {"plan_ms_max", r.plan_ms_max},
                                 {"plan_cpu_ms_p50", r.plan_cpu_ms_p50},
                                 {"plan_cpu_ms_p99", r.plan_cpu_ms_p99},
                                 {"final_error_m_max", r.final_error_m_max},
                                 {"final_error_m_p50", r.final_error_m_p50},
                                 {"final_error_rad_max", r.final_error_rad_max},
                                 {"max_tracking_error_m", r.max_tracking_error_m},
                                 {"path_length_m_mean", r.path_length_m_mean},
                                 {"duration_s_mean", r.duration_s_mean},
                                 {"collisions", r.collisions},
                                 {"path_collisions", r.path_collisions},
                                 {"trajectory_collisions", r.trajectory_collisions},
                                 {"poses_validated", r.poses_validated},
                                 {"planner", o.faithful ? "faithful" : "improved"},
                                 {"tracker", o.carrot ? "carrot" : "faithful"}};
  if (o.json)
    printJson(result);
  else
    std::cout << result.dump(2) << "\n";
  return 0;
}

int runApproach(const NavOptions& o) {
  std::shared_ptr<const world::WorldDescription> w;
  try {
    w = std::make_shared<const world::WorldDescription>(world::loadWorld(o.world));
  } catch (const world::WorldError& e) {
    throw InputError(e.what());
  }
  if (!w->findFurniture(o.target) && !w->findPerson(o.target))
    throw InputError(o.world + ": unknown target '" + o.target + "' (furniture or person)");
  for (const std::string* name : {&o.object, &o.holding})
    if (!name->empty() && !w->findObject(*name))
      throw InputError(o.world + ": unknown object '" + *name + "'");
  world::WorldState state(w);
  if (!o.holding.empty()) state.attach(o.holding);
  nav::NavParams params;
  params.clearance = o.clearance;
  params.tracker.carrot = o.carrot;
  const nav::Navigator navigator = nav::Navigator::fromWorld(state, o.resolution, params);
  std::fprintf(stderr, "loading %s\n", o.irm.c_str());
  reach::InverseReachabilityMap irm;
  try {
    irm = reach::loadInverseReachabilityMap(o.irm);
  } catch (const std::exception& e) {
    throw InputError(e.what());
  }
  nav::StancePlanner stances(irm);
  stances.setWorld(state);
  nav::ApproachReport rep;
  const world::SkillResult r =
      nav::approach(state, o.target, navigator, stances, {}, o.object, &rep);
  const Eigen::Vector3d& t = rep.tcp_goal.translation;
  nlohmann::json result = {
      {"status", std::string(world::toString(r.status))},
      {"succeeded", r.ok()},
      {"purpose", nav::toString(rep.purpose)},
      {"tcp_goal", {t.x(), t.y(), t.z()}},
      {"stance", {rep.stance.x(), rep.stance.y(), rep.stance.z()}},
      {"base_pose", {state.base_pose.x(), state.base_pose.y(), state.base_pose.z()}},
      {"tcp_poses_tried", rep.candidates_tried},
      {"stances_found", rep.stances_found},
      {"plan_ms", r.plan_ms},
      {"duration_s", r.duration_s},
      {"final_error_m", rep.move.track.final_error_m},
      {"final_error_rad", rep.move.track.final_error_rad}};
  if (!r.ok()) result["reason"] = r.reason;
  if (o.json)
    printJson(result);
  else
    std::cout << world::toString(r.status) << (r.ok() ? "" : ": " + r.reason) << "\n";
  return r.ok() ? 0 : 1;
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
