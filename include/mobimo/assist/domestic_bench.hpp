#pragma once
// Benchmarks of the assistant on the domestic domain (scenes/assist/domestic.pddl):
//
// - benchDomestic: the goal menu and planning on generated problems of growing size (process CPU
//   times, medians over repeated runs) — `mobimo assist bench`.
// - benchDomesticOptimality: issue 15's planning goals in one run — the study tasks S1-S5 and
//   generated problems planned by the executor's search within a budget (default 1 s), each cost
//   compared with A* + LM-cut on the full problem (the independent optimum), and the time to the
//   first plan at 1000 objects — `mobimo pddl bench-domestic`.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mobimo/assist/pddl.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {

struct DomesticBenchOptions {
  std::vector<int> objects = {50, 200, 1000};
  std::uint64_t seed = 1;
  std::string goal = "s5";  ///< study task s1..s5 (parseDomesticGoal)
  SearchAlgorithm search = SearchAlgorithm::Gbfs;
  double time_limit_s = 10.0;  ///< planning budget per run
  int repeat = 5;              ///< menu runs per size (planning: min(repeat, 3))
};

/// One problem size. Times are process CPU ms (medians) unless named *_wall_ms.
struct DomesticBenchSize {
  int objects = 0;
  double root_ms = 0.0;        ///< relaxed exploration + goal candidates + root menu
  double refine_ms_max = 0.0;  ///< the slowest select while refining every action
  double plan_ms = 0.0;        ///< parse + plan the study goal
  double root_wall_ms = 0.0;
  double refine_wall_ms_max = 0.0;
  double plan_wall_ms = 0.0;
  double first_plan_ms = 0.0;       ///< parse to the first plan
  double first_plan_wall_ms = 0.0;  ///< -1: no plan
  bool optimal = false;
  double explore_ms = 0.0;
  std::int64_t explore_join_steps = 0;
  int reachable_atoms = 0;
  int goal_candidates = 0;
  int refinements = 0;
  double ground_ms = 0.0;
  double search_ms = 0.0;
  int atoms = 0;
  int actions = 0;
  int planned_objects = 0;
  std::int64_t expanded = 0;
  bool solved = false;
  std::size_t plan_length = 0;
  double cost = 0.0;
};

struct DomesticBenchResult {
  DomesticBenchOptions options;
  std::vector<DomesticBenchSize> sizes;
  bool all_solved = true;
};

/// Runs the benchmark on problems generated for `domain` (the domestic domain).
DomesticBenchResult benchDomestic(const Domain& domain, const DomesticBenchOptions& options);

/// {goal, seed, search, repeat, time, sizes:[{objects, root_ms, refine_ms_max, plan_ms, ...}]}.
nlohmann::json toJson(const DomesticBenchResult& result);

/// "objects 50: root_ms ..., refine_ms_max ..., plan_ms ... (CPU, median of 5; ...)".
std::string summaryLine(const DomesticBenchSize& size, int repeat);

struct DomesticOptimalityOptions {
  /// Problem files planned as they are (the study tasks S1-S5).
  std::vector<std::filesystem::path> problems;
  /// Generated problems: every size x goal x seed (sizes counted without the domain constants).
  std::vector<int> objects = {50, 100, 200};
  std::vector<std::string> goals = {"s1", "s2", "s3", "s4", "s5"};
  std::vector<std::uint64_t> seeds = {1};
  /// Sizes at which only the first plan is timed (goal: <= 100 ms at 1000 objects).
  std::vector<int> first_plan_objects = {1000};
  SearchAlgorithm search = SearchAlgorithm::Portfolio;
  double time_limit_s = 1.0;  ///< the executor's budget per problem
  /// Budgets count process CPU time (a shared machine's load does not change the figures).
  bool cpu_time = true;
  double reference_time_limit_s = 60.0;  ///< A* + LM-cut on the full problem
};

/// One planned problem beside its reference.
struct DomesticOptimalityCase {
  std::string name;  ///< file stem, or "gen-<objects>-<goal>-seed<seed>"
  int objects = 0;   ///< of the problem (constants included)
  bool solved = false;
  double cost = 0.0;
  std::size_t length = 0;
  bool optimal = false;  ///< proved by the search itself
  double plan_ms = 0.0;  ///< wall time of planProblem
  double plan_cpu_ms = 0.0;
  double first_plan_ms = -1.0;  ///< wall, from the start of planProblem (-1: none)
  double first_plan_cpu_ms = -1.0;
  bool valid = false;             ///< the plan passed the validator
  bool reference_solved = false;  ///< A* + LM-cut finished within its limit
  double reference_cost = 0.0;
  double reference_ms = 0.0;
  bool cost_equal = false;       ///< cost == reference_cost (both solved)
  bool first_plan_only = false;  ///< a first_plan_objects case (no reference)
};

struct DomesticOptimalityResult {
  DomesticOptimalityOptions options;
  std::vector<DomesticOptimalityCase> cases;
  int compared = 0;                    ///< cases with a finished reference
  int cost_equal = 0;                  ///< of them, with the reference's cost
  double plan_ms_max = 0.0;            ///< over the compared cases (wall)
  double plan_cpu_ms_max = 0.0;        ///< over the compared cases
  double first_plan_ms_max = 0.0;      ///< over the first_plan_objects cases (wall)
  double first_plan_cpu_ms_max = 0.0;  ///< over the first_plan_objects cases
};

/// Plans every case with `options.search` and compares it with A* + LM-cut. `progress`
/// (optional) is called after each case.
DomesticOptimalityResult benchDomesticOptimality(
    const Domain& domain, const DomesticOptimalityOptions& options,
    const std::function<void(const DomesticOptimalityCase&)>& progress = {});

/// {search, time_limit_s, compared, cost_equal, plan_ms_max, plan_cpu_ms_max, first_plan_ms_max,
/// first_plan_cpu_ms_max, cases:[{name, objects, cost, reference_cost, cost_equal, ...}]}.
nlohmann::json toJson(const DomesticOptimalityResult& result);

/// "S2 (51 objects): cost 19 = A* + LM-cut 19, 312 ms (first plan 40 ms)".
std::string summaryLine(const DomesticOptimalityCase& c);

}  // namespace mobimo::assist
