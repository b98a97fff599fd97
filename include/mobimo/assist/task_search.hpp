#pragma once
// Heuristic search on ground tasks and the PDDL planning pipeline.
//
// - A* with LM-cut (default) or h_max, both admissible: optimal with respect to action costs.
// - Greedy best-first search with h_FF and preferred operators (two open lists, alternated,
//   as in Fast Downward's "eager greedy with preferred operators"): fast, not optimal.
// States are packed bit vectors stored in one flat pool and deduplicated with an open-addressing
// hash set; expansions allocate only when the pool or the open lists grow.
#include <cstdint>
#include <string>
#include <vector>

#include "mobimo/assist/grounding.hpp"
#include "mobimo/assist/pddl.hpp"

namespace mobimo::assist {

enum class SearchAlgorithm { AStar, Gbfs };

/// Admissible heuristic of A*.
enum class AdmissibleHeuristic { LmCut, HMax };

/// Outcome of a search (expected failures are statuses, not exceptions).
enum class SearchStatus {
  Solved,      ///< plan found
  Unsolvable,  ///< the search space was exhausted (proved unsolvable for the task searched)
  Limit,       ///< expansion or time limit reached
};

const char* toString(SearchStatus status);

struct SearchOptions {
  SearchAlgorithm algorithm = SearchAlgorithm::Gbfs;
  AdmissibleHeuristic admissible = AdmissibleHeuristic::LmCut;  ///< A* only
  std::int64_t max_expansions = 5'000'000;
  double time_limit_s = 60.0;
};

struct SearchResult {
  SearchStatus status = SearchStatus::Unsolvable;
  std::vector<int> plan;  ///< ground action ids, without the artificial goal actions
  double cost = 0.0;
  std::int64_t expanded = 0;
  std::int64_t generated = 0;
  std::int64_t evaluated = 0;
  double initial_h = 0.0;
  double search_ms = 0.0;
};

/// Search `task` from its initial state.
SearchResult search(const GroundTask& task, const SearchOptions& options = {});

/// Options of the PDDL pipeline (ground, search, and for GBFS: ground incrementally).
struct PlannerOptions {
  SearchAlgorithm algorithm = SearchAlgorithm::Gbfs;
  AdmissibleHeuristic admissible = AdmissibleHeuristic::LmCut;  ///< A* only
  /// GBFS only: ground up to the goal layer first and search that restricted task; ground fully
  /// when it has no plan. A* always grounds fully (optimality).
  bool incremental_grounding = true;
  /// GBFS only: plan on object-importance reductions of the problem first (problem_reduction.hpp);
  /// a plan is returned only after it validated on the full problem.
  bool object_reduction = true;
  /// Expansion limit of each search on a reduced problem (then the next, larger one is tried).
  std::int64_t reduced_max_expansions = 20'000;
  std::int64_t max_expansions = 5'000'000;
  double time_limit_s = 60.0;
};

/// Result of planning a PDDL problem.
struct PlanResult {
  SearchStatus status = SearchStatus::Unsolvable;
  std::vector<std::string> plan;  ///< "(action arg ...)" per step
  double cost = 0.0;
  std::int64_t expanded = 0;
  double ground_ms = 0.0;
  double search_ms = 0.0;
  int atoms = 0;       ///< of the last task searched
  int actions = 0;     ///< of the last task searched (real actions)
  int groundings = 0;  ///< groundings performed (reductions, goal-layer and full groundings)
  int reductions = 0;  ///< reduced problems tried
  int objects = 0;     ///< objects of the problem the returned plan was found on
};

/// Plan `problem` of `domain`.
PlanResult planProblem(const Domain& domain, const Problem& problem,
                       const PlannerOptions& options = {});

}  // namespace mobimo::assist
