#pragma once
// Benchmark of the PDDL planner over a folder of competition problems, every plan checked by the
// lifted validator (plan_validator.hpp), which shares no code with the grounder and the search.
//
// Layout (as in the IPC sample of the shared data): one folder per domain holding `domain.pddl`
// and its problems, or `domain_<problem>.pddl` beside each `<problem>.pddl` when each problem has
// its own domain. Files named `domain*.pddl` are never problems.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {

/// A problem of a benchmark folder with the domain file that goes with it.
struct BenchProblemFiles {
  std::string domain;   ///< folder name, e.g. "blocks"
  std::string problem;  ///< problem file name without ".pddl"
  std::filesystem::path domain_file;
  std::filesystem::path problem_file;
};

/// The problems of `dir` (sorted by domain, then problem). Throws std::invalid_argument when `dir`
/// is not a folder or a problem has no domain file.
std::vector<BenchProblemFiles> findBenchProblems(const std::filesystem::path& dir);

/// Outcome on one problem. Times are wall-clock seconds from reading the files.
struct BenchProblemResult {
  std::string domain;
  std::string problem;
  bool parsed = false;
  std::string error;  ///< parse or grounding error (one line), empty when parsed
  bool solved = false;
  bool valid = false;        ///< the returned plan passed the validator
  bool first_valid = false;  ///< the first plan passed the validator
  bool optimal = false;      ///< proved optimal by the planner
  int length = 0;            ///< of the returned (best) plan
  double cost = 0.0;
  double time_s = 0.0;   ///< until the planner returned
  int first_length = 0;  ///< of the first plan
  double first_cost = 0.0;
  double first_time_s = -1.0;  ///< until the first plan (-1: none)
  double parse_ms = 0.0;
  double ground_ms = 0.0;
  int atoms = 0;
  int actions = 0;
  int plans = 0;
  std::vector<std::string> plan;        ///< returned plan
  std::vector<std::string> first_plan;  ///< first plan
};

/// Totals over the folder.
struct BenchResult {
  int problems = 0;
  int parsed = 0;
  int solved = 0;
  int valid = 0;
  double time_s_median = 0.0;        ///< over solved problems, returned plans
  double first_time_s_median = 0.0;  ///< over solved problems, first plans
  std::vector<BenchProblemResult> per_problem;
};

struct BenchOptions {
  PlannerOptions planner;  ///< its time_limit_s is the limit per problem
  /// Called after each problem (progress output, writing plans).
  std::function<void(const BenchProblemResult&)> on_problem;
  /// Only problems whose "domain/problem" contains this text (empty: all).
  std::string filter;
};

/// Plans every problem of `problems`, validates every plan.
BenchResult runBench(const std::vector<BenchProblemFiles>& problems, const BenchOptions& options);

}  // namespace mobimo::assist
