// mobimo.nav: base navigation on a grid map (seed Section 6.4.1) as `mobimo nav` runs it: the
// session (map, footprint of base and arm in travel pose, noise), a query planned with BI²RRT*
// in SE(2), shortcut, validated and optionally tracked, the random-pairs benchmark, the approach
// skill, and the independent footprint validator.
#include "bindings.hpp"

#include <mobimo/nav/nav_session.hpp>

namespace mobimo::python {

namespace {

namespace nv = mobimo::nav;

// The session with the map file it came from (errors about poses outside the map name it).
struct Session {
  explicit Session(const nv::NavSessionOptions& options)
      : map_file(options.map), session(nv::NavSession::fromFiles(options)) {}
  std::string map_file;
  nv::NavSession session;
};

std::unique_ptr<Session> makeSession(const std::string& map, const std::string& world,
                                     const std::string& robot,
                                     const std::optional<Eigen::VectorXd>& travel_pose,
                                     double clearance, double time_limit_s, double refine_s,
                                     bool faithful, bool carrot) {
  nv::NavSessionOptions o;
  o.map = map;
  o.world = world;
  o.robot = robot;
  o.travel_pose = travel_pose;
  o.clearance = clearance;
  o.time_limit_s = time_limit_s;
  o.refine_s = refine_s;
  o.faithful = faithful;
  o.carrot = carrot;
  py::gil_scoped_release release;
  return std::make_unique<Session>(o);
}

nv::NavQuery query(const Session& s, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                   std::uint64_t seed, bool octomap, bool execute) {
  nv::checkInsideMap(s.session, from, "from", s.map_file);
  nv::checkInsideMap(s.session, to, "to", s.map_file);
  nv::NavQueryOptions q;
  q.from = from;
  q.to = to;
  q.seed = seed;
  q.octomap = octomap;
  q.execute = execute;
  py::gil_scoped_release release;
  return nv::runNavQuery(s.session, q);
}

nv::NavBenchResult bench(const Session& s, int pairs, std::uint64_t seed) {
  if (pairs <= 0) throw std::invalid_argument("pairs must be positive");
  nv::NavBenchParams params;
  params.pairs = pairs;
  params.seed = seed;
  params.noise = s.session.noise;
  py::gil_scoped_release release;
  return nv::runNavBench(*s.session.navigator, params);
}

Eigen::MatrixX2d pointsToArray(const std::vector<Eigen::Vector2d>& points) {
  Eigen::MatrixX2d out(static_cast<Eigen::Index>(points.size()), 2);
  for (std::size_t i = 0; i < points.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = points[i].transpose();
  return out;
}

std::vector<Eigen::Vector2d> pointsFrom(const Eigen::Ref<const Eigen::MatrixXd>& points) {
  if (points.cols() != 2) throw std::invalid_argument("polygon: expected an (n, 2) array of x, y");
  std::vector<Eigen::Vector2d> out;
  for (Eigen::Index i = 0; i < points.rows(); ++i) out.emplace_back(points.row(i).transpose());
  return out;
}

}  // namespace

void bindNav(py::module_& m) {
  m.doc() =
      "Base navigation on a grid map (seed Section 6.4.1, docs/navigation.md), as `mobimo nav "
      "plan|run|bench|approach`: BI²RRT* in SE(2) for base and arm in travel pose, shortcut, "
      "checked by an independent footprint validator, tracked on the simulated base. Poses "
      "(x, y, theta) [m, m, rad] in the map frame. Planning releases the GIL.";

  py::class_<nv::ValidationResult>(m, "ValidationResult")
      .def_readonly("valid", &nv::ValidationResult::valid)
      .def_readonly("poses_checked", &nv::ValidationResult::poses_checked)
      .def_readonly("first_collision", &nv::ValidationResult::first_collision,
                    "Pose of the first collision, or None.")
      .def_readonly("segment", &nv::ValidationResult::segment)
      .def_readonly("cell", &nv::ValidationResult::cell, "A blocked cell (ix, iy) it overlaps.");
  m.def(
      "validate_path",
      [](const world::OccupancyGrid& grid, const Eigen::Ref<const Eigen::MatrixXd>& polygon,
         const Eigen::Ref<const Eigen::MatrixXd>& path, double step_m, double step_rad) {
        const auto points = pointsFrom(polygon);
        const auto poses = posesFromArray(path, "path");
        py::gil_scoped_release release;
        return nv::validatePath(grid, points, poses, step_m, step_rad);
      },
      py::arg("grid"), py::arg("polygon"), py::arg("path"), py::arg("step_m") = 0.01,
      py::arg("step_rad") = 0.01,
      "Sweep the footprint polygon (base frame, (n, 2)) along the path every step against "
      "every blocked cell (exact polygon-cell clipping).");
  m.def(
      "footprint_collision",
      [](const world::OccupancyGrid& grid, const Eigen::Ref<const Eigen::MatrixXd>& polygon,
         const Eigen::Vector3d& pose) {
        return nv::footprintCollision(grid, pointsFrom(polygon), pose);
      },
      py::arg("grid"), py::arg("polygon"), py::arg("pose"),
      "A blocked (or outside) cell (ix, iy) the footprint at pose overlaps, or None.");

  py::class_<nv::NavQuery>(m, "Query", "One planned (and maybe tracked) query.")
      .def_readonly("solved", &nv::NavQuery::solved,
                    "Planned and accepted by the independent validator.")
      .def_readonly("reason", &nv::NavQuery::reason, "Why not (empty when solved).")
      .def_property_readonly("ok", &nv::NavQuery::ok, "Solved and, if executed, arrived.")
      .def_readonly("executed", &nv::NavQuery::executed)
      .def_property_readonly(
          "path", [](const nv::NavQuery& q) { return posesToArray(q.plan.path); },
          "(n, 3) shortcut path.")
      .def_property_readonly(
          "raw_path", [](const nv::NavQuery& q) { return posesToArray(q.plan.raw_path); },
          "(n, 3) the planner's path before shortcutting.")
      .def_property_readonly("plan_ms", [](const nv::NavQuery& q) { return q.plan.plan_ms; })
      .def_property_readonly("plan_cpu_ms",
                             [](const nv::NavQuery& q) { return q.plan.plan_cpu_ms; })
      .def_property_readonly("path_length_m",
                             [](const nv::NavQuery& q) { return q.plan.path_length_m; })
      .def_property_readonly(
          "statistics", [](const nv::NavQuery& q) { return q.plan.statistics; },
          "The planner's statistics (mobimo.plan.PlannerStatistics).")
      .def_readonly("path_check", &nv::NavQuery::path_check)
      .def_readonly("trajectory_check", &nv::NavQuery::trajectory_check)
      .def_readonly("track", &nv::NavQuery::track, "The tracking run (when executed).");

  py::class_<nv::NavBenchResult>(m, "BenchResult")
      .def_readonly("pairs", &nv::NavBenchResult::pairs)
      .def_readonly("solved_rate", &nv::NavBenchResult::solved_rate)
      .def_readonly("arrived_rate", &nv::NavBenchResult::arrived_rate)
      .def_readonly("plan_ms_p50", &nv::NavBenchResult::plan_ms_p50)
      .def_readonly("plan_ms_p99", &nv::NavBenchResult::plan_ms_p99)
      .def_readonly("plan_ms_max", &nv::NavBenchResult::plan_ms_max)
      .def_readonly("plan_cpu_ms_p50", &nv::NavBenchResult::plan_cpu_ms_p50)
      .def_readonly("plan_cpu_ms_p99", &nv::NavBenchResult::plan_cpu_ms_p99)
      .def_readonly("final_error_m_max", &nv::NavBenchResult::final_error_m_max)
      .def_readonly("final_error_rad_max", &nv::NavBenchResult::final_error_rad_max)
      .def_readonly("final_error_m_p50", &nv::NavBenchResult::final_error_m_p50)
      .def_readonly("max_tracking_error_m", &nv::NavBenchResult::max_tracking_error_m)
      .def_readonly("path_length_m_mean", &nv::NavBenchResult::path_length_m_mean)
      .def_readonly("duration_s_mean", &nv::NavBenchResult::duration_s_mean)
      .def_readonly("collisions", &nv::NavBenchResult::collisions)
      .def_readonly("path_collisions", &nv::NavBenchResult::path_collisions)
      .def_readonly("trajectory_collisions", &nv::NavBenchResult::trajectory_collisions)
      .def_readonly("poses_validated", &nv::NavBenchResult::poses_validated)
      .def_property_readonly(
          "starts",
          [](const nv::NavBenchResult& r) {
            std::vector<Eigen::Vector3d> poses;
            for (const auto& p : r.pair_results) poses.push_back(p.start);
            return posesToArray(poses);
          },
          "(pairs, 3) start poses.")
      .def_property_readonly(
          "goals",
          [](const nv::NavBenchResult& r) {
            std::vector<Eigen::Vector3d> poses;
            for (const auto& p : r.pair_results) poses.push_back(p.goal);
            return posesToArray(poses);
          },
          "(pairs, 3) goal poses.")
      .def_property_readonly(
          "pair_plan_ms",
          [](const nv::NavBenchResult& r) {
            Eigen::VectorXd out(static_cast<Eigen::Index>(r.pair_results.size()));
            for (std::size_t i = 0; i < r.pair_results.size(); ++i)
              out[static_cast<Eigen::Index>(i)] = r.pair_results[i].plan_ms;
            return out;
          },
          "Planning wall time of every pair [ms].");

  py::class_<Session>(m, "Session",
                      "Map, robot footprint in travel pose and execution noise, as `mobimo nav` "
                      "loads them (--map, --world, --robot, --travel-pose, ...).")
      .def(py::init(&makeSession), py::arg("map"), py::arg("world") = "",
           py::arg("robot") = "models/omnirob.urdf", py::arg("travel_pose") = std::nullopt,
           py::arg("clearance") = 0.04, py::arg("time_limit_s") = 1.0, py::arg("refine_s") = 0.0,
           py::arg("faithful") = false, py::arg("carrot") = false,
           "map: map_server YAML; world: world file for robot, travel pose and noise.")
      .def_property_readonly(
          "grid",
          [](const Session& s) -> const world::OccupancyGrid& {
            return s.session.navigator->grid();
          },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "footprint",
          [](const Session& s) { return pointsToArray(s.session.navigator->footprint().polygon); },
          "(n, 2) convex footprint polygon of base and arm in travel pose (base frame) [m].")
      .def_property_readonly("travel_pose", [](const Session& s) { return s.session.q_travel; })
      .def_property_readonly("urdf", [](const Session& s) { return s.session.urdf; })
      .def_property_readonly("noise", [](const Session& s) { return s.session.noise; })
      .def_property_readonly(
          "clearance", [](const Session& s) { return s.session.navigator->params().clearance; })
      .def(
          "plan",
          [](const Session& s, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
             std::uint64_t seed, bool octomap) { return query(s, from, to, seed, octomap, false); },
          py::arg("start"), py::arg("goal"), py::arg("seed") = 1, py::arg("octomap") = false,
          "Plan a base path, as `mobimo nav plan` (ValueError when a pose is outside the map).")
      .def(
          "run",
          [](const Session& s, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
             std::uint64_t seed, bool octomap) { return query(s, from, to, seed, octomap, true); },
          py::arg("start"), py::arg("goal"), py::arg("seed") = 1, py::arg("octomap") = false,
          "Plan, then track on the simulated base, as `mobimo nav run`.")
      .def("bench", &bench, py::arg("pairs") = 20, py::arg("seed") = 1,
           "Random free start/goal pairs planned, validated and tracked (`mobimo nav bench`).")
      .def(
          "to_json",
          [](const Session& s, const nv::NavQuery& q) {
            return toPython(nv::toJson(q, s.session));
          },
          py::arg("query"), "The object `mobimo nav plan|run --json` prints.")
      .def(
          "bench_to_json",
          [](const Session& s, const nv::NavBenchResult& r) {
            return toPython(nv::toJson(r, s.session));
          },
          py::arg("result"), "The object `mobimo nav bench --json` prints (without per_pair).");

  py::class_<nv::NavApproachRun>(m, "ApproachRun")
      .def_property_readonly(
          "status",
          [](const nv::NavApproachRun& r) { return std::string(world::toString(r.result.status)); })
      .def_property_readonly("ok", [](const nv::NavApproachRun& r) { return r.result.ok(); })
      .def_property_readonly("reason", [](const nv::NavApproachRun& r) { return r.result.reason; })
      .def_property_readonly("stance", [](const nv::NavApproachRun& r) { return r.report.stance; })
      .def_property_readonly(
          "arm", [](const nv::NavApproachRun& r) { return r.report.arm; },
          "Whole-body configuration of the chosen IRM entry (dim nq).")
      .def_property_readonly(
          "tcp_goal", [](const nv::NavApproachRun& r) { return toMatrix(r.report.tcp_goal); })
      .def_property_readonly(
          "purpose",
          [](const nv::NavApproachRun& r) { return std::string(nv::toString(r.report.purpose)); })
      .def(
          "to_json", [](const nv::NavApproachRun& r) { return toPython(nv::toJson(r)); },
          "The object `mobimo nav approach --json` prints.");
  m.def(
      "approach",
      [](const std::string& world_file, const std::string& irm, const std::string& target,
         const std::string& object, const std::string& holding, double resolution, double clearance,
         bool carrot) {
        nv::NavApproachOptions o{world_file, irm,       target, object, holding,
                                 resolution, clearance, carrot, {}};
        py::gil_scoped_release release;
        return nv::runNavApproach(o);
      },
      py::arg("world"), py::arg("irm"), py::arg("target"), py::arg("object") = "",
      py::arg("holding") = "", py::arg("resolution") = 0.05, py::arg("clearance") = 0.04,
      py::arg("carrot") = false,
      "The approach skill (`mobimo nav approach`): a base pose from the inverse reachability "
      "map for the grasp (object), drop (holding) or hand-over pose, then move there.");
}

}  // namespace mobimo::python
