#pragma once
// JSON views of the planner's typed results: what `mobimo pddl plan|ground|validate|bench --json`
// print, available to every front end (CLI, server, bindings) from one place.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mobimo/assist/grounding.hpp"
#include "mobimo/assist/pddl.hpp"
#include "mobimo/assist/pddl_bench.hpp"
#include "mobimo/assist/plan_validator.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {

/// {solved, status, plan, cost, length, optimal, first_plan_ms, plans, phase, expanded,
/// search_ms, ground_ms, atoms, actions, landmarks, objects, reductions, search}.
nlohmann::json toJson(const PlanResult& result, SearchAlgorithm search);

/// One line for a terminal: "solved: 13 steps, cost 19 (optimal), 216 expanded, ground ...".
std::string summaryLine(const PlanResult& result);

/// A plan announced while the search goes on: "plan: cost 19, 11 steps at 63 ms (wastar-5)".
std::string improvementLine(const PlanImprovement& plan);

/// {valid, failed_step (1-based or null), reason, cost, steps, steps_applied}.
nlohmann::json toJson(const ValidationResult& result, std::size_t steps);

/// Grounded size of a task: {atoms, actions, actions_by_schema, layers, goal_relaxed_reachable,
/// join_steps, axioms, mutex_pairs, mutex_pruned_actions, mutex_ms, ground_ms}.
nlohmann::json groundSummary(const Domain& domain, const GroundTask& task);

/// One problem of a benchmark run: {domain, problem, parsed, solved, valid, length, cost, time_s,
/// optimal, plans, first_length, first_cost, first_time_s, first_valid, parse_ms, ground_ms,
/// atoms, actions[, error]}.
nlohmann::json toJson(const BenchProblemResult& result);

/// A benchmark run: {problems, parsed, solved, valid, time_s_median, first_time_s_median,
/// time_limit_s, time_limit_clock, search, per_problem}.
nlohmann::json toJson(const BenchResult& result, const BenchOptions& options);

/// Progress line of one benchmark problem ("blocks/probBLOCKS-4-0: valid plan, 6 steps, ...").
std::string progressLine(const BenchProblemResult& result);

/// Totals line of a benchmark run ("50 problems: 50 parsed, 46 solved, ...").
std::string summaryLine(const BenchResult& result);

/// Writes `plan` one step per line; throws std::invalid_argument when the file cannot be written.
void writePlanFile(const std::filesystem::path& file, const std::vector<std::string>& plan);

/// Writes DIR/DOMAIN__PROBLEM.plan (the returned plan) and .first.plan of a solved problem (for
/// checking with VAL); nothing for unsolved ones.
void writeBenchPlans(const std::filesystem::path& dir, const BenchProblemResult& result);

}  // namespace mobimo::assist
