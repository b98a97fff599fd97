// The work behind `mobimo nav`: sessions from files, one query, the JSON results.
#include <mobimo/nav/nav_session.hpp>
#include <mobimo/nav/nav_svg.hpp>
#include <mobimo/reach/map_io.hpp>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace mobimo::nav {

NavSession NavSession::fromFiles(const NavSessionOptions& o) {
  NavSession s;
  world::OccupancyGrid grid = world::loadOccupancyGrid(o.map);
  Eigen::VectorXd travel(7);
  travel << 0, -0.3, 0, 1.9, 0, -1.2, 0;
  s.urdf = o.robot;
  if (!o.world.empty()) {
    const world::WorldDescription w = world::loadWorld(o.world);
    s.noise = w.noise;
    s.urdf = w.robot.urdf;
    travel = w.robot.travel_pose;
  }
  if (o.travel_pose) travel = *o.travel_pose;
  s.model = std::make_unique<core::Model>(core::buildModelFromUrdfFile(s.urdf));
  if (travel.size() > s.model->nq)
    throw std::invalid_argument("the travel pose has " + std::to_string(travel.size()) +
                                " values, " + s.urdf + " " + std::to_string(s.model->nq) +
                                " joints");
  s.q_travel = Eigen::VectorXd::Zero(s.model->nq);
  s.q_travel.tail(travel.size()) = travel;
  NavParams params;
  params.clearance = o.clearance;
  if (o.faithful) params.planner = BasePlannerParams::faithful();
  params.planner.time_limit_s = o.time_limit_s;
  params.planner.refine_s = o.refine_s;
  params.tracker.carrot = o.carrot;
  s.navigator = std::make_unique<Navigator>(std::move(grid),
                                            robotFootprint(*s.model, s.urdf, s.q_travel), params);
  s.faithful = o.faithful;
  s.carrot = o.carrot;
  return s;
}

void checkInsideMap(const NavSession& session, const Eigen::Vector3d& p, const char* option,
                    const std::string& map_file) {
  const world::OccupancyGrid& grid = session.navigator->grid();
  if (grid.containsPoint(p.head<2>())) return;
  const Eigen::Vector2d lo = grid.origin, hi = grid.maxCorner();
  char buffer[256];
  std::snprintf(buffer, sizeof buffer,
                "%s: pose (%g, %g) lies outside the map %s ([%g, %g] x [%g, %g] m)", option, p.x(),
                p.y(), map_file.c_str(), lo.x(), hi.x(), lo.y(), hi.y());
  throw std::invalid_argument(buffer);
}

NavQuery runNavQuery(const NavSession& session, const NavQueryOptions& o) {
  const Navigator& nav = *session.navigator;
  BasePlannerParams planner = nav.params().planner;
  planner.planner.seed = o.seed;
  std::unique_ptr<OctoMapChecker> octo;
  PoseValidity valid;
  if (o.octomap) {
    octo = std::make_unique<OctoMapChecker>(*session.model, session.urdf, nav.grid(),
                                            session.q_travel);
    valid = [&octo](const Eigen::Vector3d& p) { return octo->isValid(p); };
  }
  NavQuery q;
  q.octomap = o.octomap;
  q.executed = o.execute;
  if (!nav.checker().isValid(o.from)) q.reason = "the start pose is blocked for the base and arm";
  if (q.reason.empty() && !nav.checker().isValid(o.to))
    q.reason = "the goal pose is blocked for the base and arm";
  if (q.reason.empty())
    q.plan = planBasePath(nav.checker(), o.from, o.to, planner, valid, o.keep_trees);
  const bool planned = q.reason.empty() && q.plan.status == plan::PlannerStatus::Solved;
  if (q.reason.empty() && !planned)
    q.reason = "no path within " + std::to_string(planner.time_limit_s) + " s";
  if (planned) q.path_check = validatePath(nav.grid(), nav.footprint().polygon, q.plan.path);
  q.solved = planned && q.path_check.valid;
  if (o.execute && q.solved) {
    control::SimulatedBase base(session.noise, nav.params().wheels, o.from);
    const auto waypoints =
        control::densifyPath(q.plan.path, nav.params().densify_m, nav.params().densify_rad);
    q.track = control::trackPath(waypoints, base, nav.params().tracker, {},
                                 nav.params().time_limit_s + 3.0 * q.plan.path_length_m);
    q.trajectory_check = validatePath(nav.grid(), nav.footprint().polygon, q.track.trajectory);
  }
  return q;
}

void writeNavQuerySvg(const NavSession& session, const NavQuery& query,
                      const NavQueryOptions& options, const std::string& path) {
  NavPicture pic;
  pic.grid = &session.navigator->grid();
  pic.footprint = &session.navigator->footprint();
  pic.plan = &query.plan;
  if (query.executed) pic.trajectory = &query.track.trajectory;
  pic.start = options.from;
  pic.goal = options.to;
  try {
    writeNavSvg(pic, path);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
}

nlohmann::json toJson(const NavQuery& q, const NavSession& session) {
  const bool planned = q.plan.status == plan::PlannerStatus::Solved && q.reason.empty();
  nlohmann::json result = {{"solved", q.solved},
                           {"plan_ms", q.plan.plan_ms},
                           {"plan_cpu_ms", q.plan.plan_cpu_ms},
                           {"path_length_m", planned ? q.plan.path_length_m : 0.0},
                           {"waypoints", q.plan.path.size()},
                           {"raw_waypoints", q.plan.raw_path.size()},
                           {"iterations", q.plan.statistics.iterations},
                           {"nodes", q.plan.statistics.nodes},
                           {"validator_poses", q.path_check.poses_checked},
                           {"path_valid", q.solved},
                           {"checker", q.octomap ? "octomap" : "grid"},
                           {"planner", session.faithful ? "faithful" : "improved"}};
  if (!q.reason.empty()) result["reason"] = q.reason;
  if (!q.executed) {
    nlohmann::json path = nlohmann::json::array();
    for (const auto& p : q.plan.path) path.push_back({p.x(), p.y(), p.z()});
    result["path"] = path;
    return result;
  }
  if (q.solved) {
    result["arrived"] = q.track.arrived;
    result["trajectory_valid"] = q.trajectory_check.valid;
  }
  result["duration_s"] = q.track.duration_s;
  result["final_error_m"] = q.track.final_error_m;
  result["final_error_rad"] = q.track.final_error_rad;
  result["max_tracking_error_m"] = q.track.max_tracking_error_m;
  result["max_wheel_rim_speed"] = q.track.max_wheel_rim_speed;
  return result;
}

nlohmann::json toJson(const NavBenchResult& r, const NavSession& session) {
  return {{"pairs", r.pairs},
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
          {"planner", session.faithful ? "faithful" : "improved"},
          {"tracker", session.carrot ? "carrot" : "faithful"}};
}

NavApproachRun runNavApproach(const NavApproachOptions& o) {
  const auto w = std::make_shared<const world::WorldDescription>(world::loadWorld(o.world));
  if (!w->findFurniture(o.target) && !w->findPerson(o.target))
    throw std::invalid_argument(o.world + ": unknown target '" + o.target +
                                "' (furniture or person)");
  for (const std::string* name : {&o.object, &o.holding})
    if (!name->empty() && !w->findObject(*name))
      throw std::invalid_argument(o.world + ": unknown object '" + *name + "'");
  NavApproachRun run;
  run.state = std::make_unique<world::WorldState>(w);
  if (!o.holding.empty()) run.state->attach(o.holding);
  NavParams params;
  params.clearance = o.clearance;
  params.tracker.carrot = o.carrot;
  const Navigator navigator = Navigator::fromWorld(*run.state, o.resolution, params);
  if (o.log) o.log("loading " + o.irm);
  reach::InverseReachabilityMap irm;
  try {
    irm = reach::loadInverseReachabilityMap(o.irm);
  } catch (const std::exception& e) {
    throw std::invalid_argument(e.what());
  }
  StancePlanner stances(irm);
  stances.setWorld(*run.state);
  run.result = approach(*run.state, o.target, navigator, stances, {}, o.object, &run.report);
  return run;
}

nlohmann::json toJson(const NavApproachRun& run) {
  const Eigen::Vector3d& t = run.report.tcp_goal.translation;
  const Eigen::Vector3d& stance = run.report.stance;
  const Eigen::Vector3d& base = run.state->base_pose;
  nlohmann::json result = {{"status", std::string(world::toString(run.result.status))},
                           {"succeeded", run.result.ok()},
                           {"purpose", toString(run.report.purpose)},
                           {"tcp_goal", {t.x(), t.y(), t.z()}},
                           {"stance", {stance.x(), stance.y(), stance.z()}},
                           {"base_pose", {base.x(), base.y(), base.z()}},
                           {"tcp_poses_tried", run.report.candidates_tried},
                           {"stances_found", run.report.stances_found},
                           {"plan_ms", run.result.plan_ms},
                           {"duration_s", run.result.duration_s},
                           {"final_error_m", run.report.move.track.final_error_m},
                           {"final_error_rad", run.report.move.track.final_error_rad}};
  if (!run.result.ok()) result["reason"] = run.result.reason;
  return result;
}

}  // namespace mobimo::nav
