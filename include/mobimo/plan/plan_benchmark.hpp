#pragma once
// The planner benchmark: our tree planners (bi2rrtstar, its faithful and no-shortcut variants,
// birrtstar, informed_rrtstar, rrtstar, rrt_connect, rrt) and the OMPL peers (ompl:RRTConnect,
// ompl:RRTstar, ompl:InformedRRTstar, ompl:BITstar) on one scene, `runs` fresh runs each with
// seed = base seed + run index, every returned path re-checked by validatePath (5x finer than the
// planners' edge checks, with the scene's base bounds). Writes OMPL's
// benchmark log format (readable by ompl_benchmark_statistics.py and Planner Arena), with the
// progress property "best cost REAL", and an HTML report (the seed's Figs. 5.5 and 5.6).
//
//   nlohmann::json r = plan::runPlanBenchmark(scene, {"bi2rrtstar", "ompl:RRTstar"}, 10, 5.0,
//                                             1, "results.log");
//   // {scene, runs, time_s, seed, planners: [{name, success_rate, first_solution_s_median,
//   //  cost_at_budget_median, invalid_paths, ...}, ...]}
//
// Sharded (MPI): every process calls runPlanBenchmarkRecords with its shard, one process merges
// all records with summarizePlanBenchmark; the run set (and every seed) is the single-process one.
#include <mobimo/plan/robot_problem.hpp>
#include <mobimo/scene/scene.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

namespace mobimo::plan {

/// The planner names the benchmark knows, ours first.
const std::vector<std::string>& benchmarkPlannerNames();
/// Split "a,b,c" (or "all") into names; throws std::invalid_argument naming an unknown one.
std::vector<std::string> parsePlannerList(const std::string& list);

/// One line of progress per finished run (for a terminal).
using BenchmarkProgress = std::function<void(const std::string& line)>;

struct PlanBenchmarkOptions {
  std::vector<std::string> planners;
  int runs = 10;
  double time_s = 5.0;  ///< wall-time budget per run [s]
  std::uint64_t seed = 1;
  /// > 0: our planners stop after this many iterations instead of `time_s` (deterministic
  /// results, for tests); the OMPL peers keep the time budget.
  long iterations = 0;
  int shard_index = 0;  ///< this process plans the runs i with i % shard_count == shard_index
  int shard_count = 1;
  /// The collision checker of the planners whose name has no "@fcl" / "@spheres" suffix.
  CollisionCheckerKind checker = CollisionCheckerKind::Fcl;
  BenchmarkProgress progress;
  /// Called with every finished run's record (e.g. to append it to a file at once).
  std::function<void(const nlohmann::json& record)> on_record;
};

/// Plan this shard's runs (run-major: run i of every planner, then run i + shard_count).
/// Returns the records: [{planner, run, seed, shard, status, solved, valid, invalid_reason,
/// valid_at_planner_resolution, first_solution_s, cost, tree_cost, time_s, iterations, nodes,
/// waypoints, max_violation,
/// history: [[t, cost]...], deviation: {coordinates: [...], s: [...], mean: [...], values:
/// [[...]...]}}, ...]. Throws std::invalid_argument on bad options, ProblemError when the scene
/// cannot be set up. OMPL's RNG seed is process-global: one benchmark per process at a time.
nlohmann::json runPlanBenchmarkRecords(const scene::Scene& scene,
                                       const PlanBenchmarkOptions& options);

struct PlanBenchmarkOutputs {
  std::string log_path;     ///< OMPL benchmark log; empty: none
  std::string report_path;  ///< HTML report; empty: none
  std::time_t started = 0;  ///< for the log header (0: now)
  double total_s = 0;       ///< wall time spent collecting the data
};

/// Merge records (any order, any shards; missing runs allowed: each planner reports
/// `runs_done`) into the summary JSON and write the outputs. Success = an exact solution that
/// passes validatePath at 1/5 of the planners' edge resolution with the scene's base bounds;
/// medians over the successful runs (null if none); invalid_paths counts returned paths it
/// rejects (e.g. a collision between two of the planner's edge samples),
/// invalid_at_planner_resolution those it rejects at the planners' own resolution (a planner
/// returning a path it should not have: must stay 0).
nlohmann::json summarizePlanBenchmark(const scene::Scene& scene,
                                      const PlanBenchmarkOptions& options,
                                      const nlohmann::json& records,
                                      const PlanBenchmarkOutputs& outputs = {});

/// Single process: runPlanBenchmarkRecords + summarizePlanBenchmark.
nlohmann::json runPlanBenchmark(const scene::Scene& scene, const std::vector<std::string>& planners,
                                int runs, double time_s, std::uint64_t seed,
                                const std::string& log_path,
                                const BenchmarkProgress& progress = {});

/// The HTML report (inline SVG, no script) of a summary and its records: per planner success
/// vs desired cost, time to reach a cost, success vs time (seed Fig. 5.5) and the deviation of
/// the constrained task coordinates along the path (Fig. 5.6).
std::string planBenchmarkReportHtml(const nlohmann::json& summary, const nlohmann::json& records);

}  // namespace mobimo::plan
