#pragma once
// The planner benchmark: our tree planners (bi2rrtstar, birrtstar, informed_rrtstar, rrtstar,
// rrt_connect, rrt) and the OMPL peers (ompl:RRTConnect, ompl:RRTstar, ompl:InformedRRTstar,
// ompl:BITstar) on one scene, `runs` fresh runs each with seed = base seed + run index, every
// returned path re-checked by validatePath. Writes OMPL's benchmark log format (readable by
// ompl_benchmark_statistics.py and Planner Arena), with the progress property "best cost REAL".
//
//   nlohmann::json r = plan::runPlanBenchmark(scene, {"bi2rrtstar", "ompl:RRTstar"}, 10, 5.0,
//                                             1, "results.log");
//   // {scene, runs, time_s, seed, planners: [{name, success_rate, first_solution_s_median,
//   //  cost_at_budget_median, invalid_paths, ...}, ...]}
#include <mobimo/scene/scene.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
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

/// Run the benchmark. Success = exact solution that passes validatePath; medians
/// (first_solution_s_median, cost_at_budget_median) are over successful runs (null if none);
/// invalid_paths counts returned paths validatePath rejects (must stay 0). `log_path` empty:
/// no log file. Throws std::invalid_argument on unknown names, runs < 1 or time_s <= 0, and
/// ProblemError when the scene cannot be set up. OMPL's RNG seed is process-global: do not run
/// two benchmarks concurrently in one process.
nlohmann::json runPlanBenchmark(const scene::Scene& scene, const std::vector<std::string>& planners,
                                int runs, double time_s, std::uint64_t seed,
                                const std::string& log_path,
                                const BenchmarkProgress& progress = {});

}  // namespace mobimo::plan
