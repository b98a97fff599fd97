#pragma once
// Heuristic search on ground tasks and the PDDL planning pipeline.
//
// - A* with LM-cut (default) or h_max, both admissible: optimal with respect to action costs.
// - Greedy best-first search with h_FF and preferred operators (two open lists, alternated,
//   as in Fast Downward's "eager greedy with preferred operators"): fast, not optimal.
// States are packed bit vectors stored in one flat pool and deduplicated with an open-addressing
// hash set; expansions allocate only when the pool or the open lists grow.
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "mobimo/assist/grounding.hpp"
#include "mobimo/assist/landmarks.hpp"
#include "mobimo/assist/pddl.hpp"

namespace mobimo::assist {

/// AStar: A* with an admissible heuristic (optimal). Gbfs: eager greedy best-first search with
/// h_FF and preferred operators (the previous default). LazyGbfs: the first phase of Anytime only.
/// Anytime: LAMA's iterated search (Richter & Westphal 2010) — lazy greedy best-first search
/// with deferred evaluation, alternating h_FF and landmark-count open lists, each with a
/// preferred-operator list; then lazy weighted A* restarts (w = 5, 3, 2, 1) bounded by the best
/// cost so far; then A* with LM-cut bounded by it, which proves the last plan optimal when it
/// finishes within the time limit.
/// Portfolio (the default of `pddl plan`): the lazy GBFS's first plan at once, then A* with
/// LM-cut bounded by that plan's cost in the rest of the budget (no weighted A* in between: on
/// small tasks the bounded A* is the faster way to the optimum, and the first plan's cost prunes
/// it). On an object-importance reduction the bounded A* runs on the reduced problem (an optimum
/// of the reduced problem, not claimed optimal for the full one).
enum class SearchAlgorithm { AStar, Gbfs, LazyGbfs, Anytime, Portfolio };

/// Name of a search in the CLI ("astar", "gbfs", "lazy-gbfs", "anytime", "portfolio").
const char* toString(SearchAlgorithm algorithm);
/// Inverse of toString(SearchAlgorithm); throws std::invalid_argument naming the choices.
SearchAlgorithm parseSearchAlgorithm(const std::string& name);
/// What each search does, one sentence each (the CLI's help of --search).
const char* searchAlgorithmHelp();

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
  /// A*: prune states with g + h >= bound (an admissible h keeps every cheaper plan); Unsolvable
  /// then means "no plan cheaper than bound".
  double bound = std::numeric_limits<double>::infinity();
  const std::atomic<bool>* stop = nullptr;  ///< stops at the next expansion (status Limit)
  bool cpu_time = false;  ///< time_limit_s counts the process's CPU time, not wall-clock time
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

/// Search `task` from its initial state (AStar or Gbfs; the others go through searchAnytime).
SearchResult search(const GroundTask& task, const SearchOptions& options = {});

/// A plan found by the anytime search.
struct AnytimePlan {
  std::vector<int> plan;  ///< ground action ids, without the artificial goal actions
  double cost = 0.0;
  double ms = 0.0;       ///< since the search started
  std::string phase;     ///< "lazy-gbfs", "wastar-5", ..., "astar-lmcut"
  bool optimal = false;  ///< proved optimal (by the bounded A* with LM-cut)
};

/// Options of searchAnytime. The executor passes its budget, a callback and a stop flag.
struct AnytimeOptions {
  double time_limit_s = 10.0;  ///< wall-clock budget of all phases together
  bool cpu_time = false;       ///< count the process's CPU time instead (as Fast Downward does)
  std::vector<double> weights = {5.0, 3.0, 2.0, 1.0};  ///< weighted A* restarts after the GBFS
  bool first_plan_only = false;  ///< stop after the lazy GBFS (SearchAlgorithm::LazyGbfs)
  bool prove_optimal = true;     ///< finish with A* + LM-cut bounded by the best cost
  std::int64_t max_expansions = 50'000'000;                ///< per phase
  double bound = std::numeric_limits<double>::infinity();  ///< only plans cheaper than this
  /// Set from another thread to stop at the next expansion; the best plan so far is returned.
  const std::atomic<bool>* stop = nullptr;
  /// Called (on the searching thread) for each plan cheaper than the previous one.
  std::function<void(const AnytimePlan&)> on_plan;
  /// Landmark-count heuristic of the lazy phases: Fast Downward's past/future progression with
  /// dead-end detection (the default) or the first version's acceptance (landmarks.hpp).
  LandmarkProgression landmark_progression = LandmarkProgression::PastFuture;
  bool reasonable_orders = true;  ///< reasonable landmark orders (from the h^2 mutexes)
  /// Preferred operators from the landmarks too (the first version); LAMA's lama-first takes
  /// only h_FF's helpful actions.
  bool landmark_preferred_operators = false;
};

/// Result of searchAnytime: the best plan found.
struct AnytimeResult {
  SearchStatus status = SearchStatus::Unsolvable;  ///< Solved when some plan was found
  std::vector<int> plan;
  double cost = 0.0;
  bool optimal = false;         ///< proved optimal (A* + LM-cut finished, or a phase proved it)
  double first_plan_ms = -1.0;  ///< time to the first plan (-1: none)
  int plans = 0;                ///< improving plans found
  std::string phase;            ///< phase that found the returned plan
  std::int64_t expanded = 0;
  std::int64_t evaluated = 0;
  double search_ms = 0.0;
  int landmarks = 0;  ///< fact landmarks found
};

/// LAMA-style anytime search on `task` (see SearchAlgorithm::Anytime).
AnytimeResult searchAnytime(const GroundTask& task, const AnytimeOptions& options = {});

/// A plan reported while the anytime pipeline goes on (PlannerOptions::on_plan).
struct PlanImprovement {
  std::vector<std::string> plan;  ///< "(action arg ...)" per step
  double cost = 0.0;
  double ms = 0.0;       ///< since planProblem started (grounding included)
  std::string phase;     ///< search phase that found it
  bool optimal = false;  ///< proved optimal
};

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
  /// Reductions only for problems with at least this many objects (constants included): each
  /// reduction costs a grounding and a bounded search, which pays off only when the full task is
  /// expensive to ground (the domestic domain: 7 228 actions in 61 ms at 81 objects, 185 490
  /// actions in 1.3 s at 231).
  int reduction_min_objects = 150;
  /// Expansion limit of each search on a reduced problem (then the next, larger one is tried).
  std::int64_t reduced_max_expansions = 20'000;
  std::int64_t max_expansions = 5'000'000;
  double time_limit_s = 60.0;  ///< of the whole pipeline; Anytime uses all of it unless proved
  /// time_limit_s counts the process's CPU time instead of wall-clock time (Fast Downward's
  /// limits are CPU time: on a loaded machine this is the like-for-like budget).
  bool cpu_time = false;
  /// Anytime: weighted A* restarts after the first plan.
  std::vector<double> weights = {5.0, 3.0, 2.0, 1.0};
  /// Anytime: finish with A* + LM-cut bounded by the best cost (proves optimality).
  bool prove_optimal = true;
  /// LazyGbfs / Anytime / Portfolio: the landmark heuristic's variant (AnytimeOptions).
  /// Landmark-count heuristic of the lazy phases: Fast Downward's past/future progression with
  /// dead-end detection (the default) or the first version's acceptance (landmarks.hpp).
  LandmarkProgression landmark_progression = LandmarkProgression::PastFuture;
  bool reasonable_orders = true;  ///< reasonable landmark orders (from the h^2 mutexes)
  /// Preferred operators from the landmarks too (the first version); LAMA's lama-first takes
  /// only h_FF's helpful actions.
  bool landmark_preferred_operators = false;
  /// LazyGbfs / Anytime: stop at the next expansion when set (from another thread).
  const std::atomic<bool>* stop = nullptr;
  /// LazyGbfs / Anytime: called for every cheaper plan, each validated on the full problem.
  std::function<void(const PlanImprovement&)> on_plan;
};

/// Result of planning a PDDL problem.
struct PlanResult {
  SearchStatus status = SearchStatus::Unsolvable;
  std::vector<std::string> plan;  ///< "(action arg ...)" per step
  double cost = 0.0;
  std::int64_t expanded = 0;
  double ground_ms = 0.0;
  double search_ms = 0.0;
  int atoms = 0;         ///< of the last task searched
  int actions = 0;       ///< of the last task searched (real actions)
  int groundings = 0;    ///< groundings performed (reductions, goal-layer and full groundings)
  int reductions = 0;    ///< reduced problems tried
  int objects = 0;       ///< objects of the problem the returned plan was found on
  bool optimal = false;  ///< proved optimal (A* always; Anytime when its proof finished)
  double first_plan_ms = -1.0;  ///< since planProblem started, grounding included (-1: none)
  int plans = 0;                ///< plans found (Anytime: each cheaper than the one before)
  std::string phase;            ///< search phase of the returned plan
  int landmarks = 0;            ///< fact landmarks of the last task searched (Anytime)
};

/// Plan `problem` of `domain`.
PlanResult planProblem(const Domain& domain, const Problem& problem,
                       const PlannerOptions& options = {});

}  // namespace mobimo::assist
