// mobimo.plan: a scene as a planning problem (RobotPlanningContext), BI²RRT* and its family, the
// independent path validator and the planner benchmark (ours beside OMPL's).
#include "bindings.hpp"

#include <mobimo/plan/bi2rrtstar.hpp>
#include <mobimo/plan/path_validator.hpp>
#include <mobimo/plan/plan_benchmark.hpp>
#include <mobimo/plan/robot_problem.hpp>

#include <cmath>
#include <numbers>

namespace mobimo::python {

namespace {

namespace pl = mobimo::plan;

pl::RobotProblemOptions problemOptions(bool improved, std::uint64_t seed, double edge_resolution,
                                       double constraint_tolerance) {
  pl::RobotProblemOptions o;
  o.improved = improved;
  o.seed = seed;
  o.edge_resolution = edge_resolution;
  o.constraint_tolerance = constraint_tolerance;
  return o;
}

// A planner with the problem it was set up on (the problem refers to its context).
struct Planner {
  Planner(const std::string& name, bool improved, std::uint64_t seed, std::optional<bool> shortcut)
      : planner([&] {
          const auto variant = pl::rrtVariantFromString(name);
          if (!variant)
            throw std::invalid_argument(
                "unknown planner '" + name +
                "' (bi2rrtstar, birrtstar, informed_rrtstar, rrtstar, rrt_connect, rrt)");
          pl::Bi2RrtStarParams p = pl::Bi2RrtStarParams::variant(*variant, improved);
          p.seed = seed;
          if (shortcut) p.shortcut = *shortcut;
          return p;
        }()) {}
  pl::Bi2RrtStar planner;
  bool ready = false;
};

void setup(Planner& p, pl::RobotPlanningContext& context) {
  p.planner.setup(context.problem());
  p.ready = true;
}

// Stops at the time limit or after `iterations` iterations, whichever comes first (both optional;
// an iteration budget alone gives the same tree on every machine).
pl::PlannerStatus solve(Planner& p, std::optional<double> time_s, std::optional<long> iterations) {
  if (!p.ready) throw std::logic_error("Planner.solve: call setup(context) first");
  if (!time_s && !iterations)
    throw std::invalid_argument("Planner.solve: give time (s) and/or iterations");
  if (time_s && !(*time_s > 0)) throw std::invalid_argument("time must be > 0");
  if (iterations && *iterations <= 0) throw std::invalid_argument("iterations must be > 0");
  const pl::TerminationCondition by_time = time_s ? pl::timeLimit(*time_s) : nullptr;
  long left = iterations.value_or(-1);
  return p.planner.solve([&] {
    if (iterations && left-- <= 0) return true;
    return by_time && by_time();
  });
}

// The path with wrapping joints unwrapped, so that straight-line interpolation between the rows
// is the planner's motion (as `mobimo plan --out` writes it): waypoints x nq.
Eigen::MatrixXd pathOf(const Planner& p, const pl::RobotPlanningContext* context) {
  const std::vector<Eigen::VectorXd> path = p.planner.path();
  if (path.empty()) return Eigen::MatrixXd(0, 0);
  Eigen::MatrixXd out(static_cast<Eigen::Index>(path.size()), path.front().size());
  for (std::size_t i = 0; i < path.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = path[i];
  if (context)
    for (Eigen::Index i = 1; i < out.rows(); ++i)
      for (Eigen::Index k = 0; k < out.cols(); ++k)
        if (context->space().wraps[static_cast<std::size_t>(k)])
          out(i, k) =
              out(i - 1, k) + std::remainder(out(i, k) - out(i - 1, k), 2 * std::numbers::pi);
  return out;
}

pl::PathValidation validate(pl::RobotPlanningContext& context, const Eigen::MatrixXd& path,
                            std::optional<double> resolution, bool base_bounds) {
  if (path.cols() != context.model().nq)
    throw std::invalid_argument("path has " + std::to_string(path.cols()) + " columns, expected " +
                                std::to_string(context.model().nq));
  std::vector<Eigen::VectorXd> waypoints;
  for (Eigen::Index i = 0; i < path.rows(); ++i) waypoints.emplace_back(path.row(i).transpose());
  pl::PathValidationOptions options;
  if (resolution) options.resolution = *resolution;
  if (base_bounds) options.base_bounds = pl::sceneBaseBounds(context.scene());
  return pl::validatePath(context.model(), context.world(), context.scene().ee_link,
                          context.constraint(), waypoints, options);
}

py::object benchmark(const scene::Scene& s, const std::vector<std::string>& planners, int runs,
                     double time_s, std::uint64_t seed, long iterations, const std::string& log) {
  pl::PlanBenchmarkOptions options;
  for (const std::string& name : planners)
    for (const std::string& one : pl::parsePlannerList(name)) options.planners.push_back(one);
  options.runs = runs;
  options.time_s = time_s;
  options.seed = seed;
  options.iterations = iterations;
  nlohmann::json summary;
  {
    py::gil_scoped_release release;
    const nlohmann::json records = pl::runPlanBenchmarkRecords(s, options);
    pl::PlanBenchmarkOutputs outputs;
    outputs.log_path = log;
    summary = pl::summarizePlanBenchmark(s, options, records, outputs);
  }
  return toPython(summary);
}

}  // namespace

void bindPlan(py::module_& m) {
  m.doc() =
      "Task-constrained motion planning (seed Chapter 5): BI²RRT* and its variants (rrt, "
      "rrtstar, informed_rrtstar, birrtstar, rrt_connect), the independent path validator "
      "and the benchmark beside OMPL's planners. Planning releases the GIL.";
  py::enum_<pl::PlannerStatus>(m, "PlannerStatus")
      .value("Solved", pl::PlannerStatus::Solved)
      .value("Timeout", pl::PlannerStatus::Timeout)
      .value("InvalidStart", pl::PlannerStatus::InvalidStart)
      .value("InvalidGoal", pl::PlannerStatus::InvalidGoal);

  py::class_<pl::RobotPlanningContext>(
      m, "PlanningContext",
      "A scene as a planning problem: joint space within the scene's base bounds, validity = "
      "limits + collisions + task bounds, retraction onto the constraint, roots by IK. One per "
      "thread.")
      .def(py::init([](const scene::Scene& s, bool improved, std::uint64_t seed,
                       double edge_resolution, double constraint_tolerance) {
             return std::make_unique<pl::RobotPlanningContext>(
                 s, problemOptions(improved, seed, edge_resolution, constraint_tolerance));
           }),
           py::arg("scene"), py::arg("improved") = true, py::arg("seed") = 1,
           py::arg("edge_resolution") = 0.025, py::arg("constraint_tolerance") = 0.0, ReleaseGil(),
           "ProblemError when a root has no IK solution or collides. improved=False: the "
           "seed's retraction and no angle wrap.")
      .def_property_readonly("start", &pl::RobotPlanningContext::start, "Start root (dim nq).")
      .def_property_readonly("goal", &pl::RobotPlanningContext::goal, "Goal root (dim nq).")
      .def_property_readonly(
          "variable_names",
          [](const pl::RobotPlanningContext& c) { return c.model().variable_names; })
      .def_property_readonly(
          "lower_limits", [](const pl::RobotPlanningContext& c) { return c.space().lower; },
          "Joint limits within the scene's bounds.")
      .def_property_readonly("upper_limits",
                             [](const pl::RobotPlanningContext& c) { return c.space().upper; })
      .def_property_readonly(
          "edge_resolution",
          [](pl::RobotPlanningContext& c) { return c.problem().edge_resolution; })
      .def(
          "ee_pose",
          [](pl::RobotPlanningContext& c, const Eigen::VectorXd& q) {
            checkSize(q, c.model().nq, "q");
            return toMatrix(c.eePose(q));
          },
          py::arg("q"), "World pose (4x4) of the scene's end-effector link at q.")
      .def(
          "is_valid",
          [](pl::RobotPlanningContext& c, const Eigen::VectorXd& q) {
            checkSize(q, c.model().nq, "q");
            return c.isValid(q);
          },
          py::arg("q"), "Limits, collisions and task bounds.")
      .def(
          "invalidity_reason",
          [](pl::RobotPlanningContext& c, const Eigen::VectorXd& q) {
            checkSize(q, c.model().nq, "q");
            return c.invalidityReason(q);
          },
          py::arg("q"), "Every cause found ('; '-separated), '' when valid.")
      .def(
          "violation",
          [](pl::RobotPlanningContext& c, const Eigen::VectorXd& q) {
            checkSize(q, c.model().nq, "q");
            return c.violation(q);
          },
          py::arg("q"), "Task-constraint violation [m or rad]; 0 without a constraint.");

  py::class_<pl::PlannerStatistics>(m, "PlannerStatistics")
      .def_readonly("iterations", &pl::PlannerStatistics::iterations)
      .def_readonly("nodes", &pl::PlannerStatistics::nodes)
      .def_readonly("first_solution_s", &pl::PlannerStatistics::first_solution_s)
      .def_readonly("first_solution_cpu_s", &pl::PlannerStatistics::first_solution_cpu_s)
      .def_readonly("first_solution_iteration", &pl::PlannerStatistics::first_solution_iteration)
      .def_readonly("best_cost", &pl::PlannerStatistics::best_cost)
      .def_readonly("tree_cost", &pl::PlannerStatistics::tree_cost)
      .def_readonly("shortcuts", &pl::PlannerStatistics::shortcuts)
      .def_readonly("validity_checks", &pl::PlannerStatistics::validity_checks)
      .def_readonly("solve_time_s", &pl::PlannerStatistics::solve_time_s)
      .def_readonly("cost_history", &pl::PlannerStatistics::cost_history);

  py::class_<Planner>(
      m, "Planner",
      "BI²RRT* (seed Algs. 7-9) or a variant. improved=False is the seed's planner unchanged; "
      "shortcut overrides the variant's default shortcutting of the best path.")
      .def(py::init<const std::string&, bool, std::uint64_t, std::optional<bool>>(),
           py::arg("name") = "bi2rrtstar", py::arg("improved") = true, py::arg("seed") = 1,
           py::arg("shortcut") = std::nullopt)
      .def("setup", &setup, py::arg("context"), py::keep_alive<1, 2>(),
           "Plant the trees on the context's problem (the context must stay alive).")
      .def("solve", &solve, py::arg("time") = std::nullopt, py::arg("iterations") = std::nullopt,
           ReleaseGil(),
           "Grow the trees for `time` seconds and/or `iterations` iterations; resumes where the "
           "last call ended. Anytime: returns Solved once a path exists.")
      .def_property_readonly("has_solution",
                             [](const Planner& p) { return p.planner.hasSolution(); })
      .def_property_readonly(
          "statistics", [](const Planner& p) { return p.planner.statistics(); },
          "A copy of the anytime statistics.")
      .def("path", &pathOf, py::arg("context") = nullptr,
           "Best path (waypoints x nq); with the context, wrapping joints unwrapped as "
           "`mobimo plan --out` writes them.")
      .def(
          "tree_edges", [](const Planner& p, int tree) { return p.planner.treeEdges(tree); },
          py::arg("tree"), "(parent, child) states of tree 0 (start) or 1 (goal).");

  py::class_<pl::PathValidation>(m, "PathValidation")
      .def_readonly("valid", &pl::PathValidation::valid)
      .def_readonly("reason", &pl::PathValidation::reason)
      .def_readonly("colliding_pair", &pl::PathValidation::colliding_pair)
      .def_readonly("first_invalid_segment", &pl::PathValidation::first_invalid_segment)
      .def_readonly("states_checked", &pl::PathValidation::states_checked)
      .def_readonly("max_constraint_violation", &pl::PathValidation::max_constraint_violation)
      .def_readonly("min_displacement", &pl::PathValidation::min_displacement)
      .def_readonly("max_displacement", &pl::PathValidation::max_displacement);
  m.def("validate_path", &validate, py::arg("context"), py::arg("path"),
        py::arg("resolution") = std::nullopt, py::arg("base_bounds") = true, ReleaseGil(),
        "Re-check limits, base bounds, collisions and task bounds along the path (waypoints x "
        "nq) at `resolution` (default 0.005, 5x finer than the planners' edges), with an own "
        "interpolation and FK.");
  m.def("planner_names", &pl::benchmarkPlannerNames, "Every planner the benchmark knows.");
  m.def("benchmark", &benchmark, py::arg("scene"), py::arg("planners"), py::arg("runs") = 10,
        py::arg("time") = 5.0, py::arg("seed") = 1, py::arg("iterations") = 0, py::arg("log") = "",
        "Our planners and OMPL's on the scene, `runs` runs each (seed + run); returns the "
        "summary `mobimo bench plan --json` prints. iterations > 0: ours stop after that many "
        "(deterministic). log: an OMPL benchmark log file.");
}

}  // namespace mobimo::python
