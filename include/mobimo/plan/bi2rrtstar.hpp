#pragma once
// BI²RRT* (seed Chapter 5, Algorithms 7-9) and the RRT family derived from it by feature flags:
// RRT, RRT*, Informed RRT*, Bi-RRT*, RRT-Connect, BI²RRT* -- all anytime.
//
//   plan::Bi2RrtStar planner(plan::Bi2RrtStarParams::variant(plan::RrtVariant::Bi2RrtStar));
//   planner.setup(problem);
//   auto status = planner.solve(plan::timeLimit(5.0));   // resumable
//   if (status == plan::PlannerStatus::Solved) path = planner.path();
//   planner.clear();
//
// Cost: prismatic plus revolute path length. Nearest neighbours: linear scan (faithful) or a k-d
// tree (nanoflann) with the k_RRT* rule (improved).
// Improved BI²RRT* also shortcuts its best path within the budget (Bi2RrtStarParams::shortcut);
// the faithful variant (Bi2RrtStarParams::variant(v, false)) is the seed's Alg. 7-9 unchanged.
#include <mobimo/plan/planning_problem.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace mobimo::plan {

/// Returns true when the planner must stop; checked once per iteration.
using TerminationCondition = std::function<bool()>;
/// Stop after `seconds` of wall time counted from this call.
TerminationCondition timeLimit(double seconds);
/// CPU time consumed by the calling thread [s] (CLOCK_THREAD_CPUTIME_ID).
double threadCpuSeconds();

enum class PlannerStatus {
  Solved,        ///< a path exists (exact: it joins start and goal)
  Timeout,       ///< no path when the termination condition fired
  InvalidStart,  ///< the start root is not valid
  InvalidGoal,   ///< the goal root is not valid
};
const char* toString(PlannerStatus status);

enum class RrtVariant { Rrt, RrtStar, InformedRrtStar, BiRrtStar, RrtConnect, Bi2RrtStar };
/// "rrt", "rrtstar", "informed_rrtstar", "birrtstar", "rrt_connect", "bi2rrtstar".
const char* toString(RrtVariant variant);
std::optional<RrtVariant> rrtVariantFromString(const std::string& name);

/// Feature flags and numbers; defaults are the seed author's planner (ALGORITHMS.md 4, facts).
struct Bi2RrtStarParams {
  bool bidirectional = true;  ///< two trees, greedy connect, tree swap (Alg. 7 lines 20-32)
  bool informed = true;       ///< two informed ellipsoids after the first solution (Alg. 8)
  bool optimize = true;       ///< best-parent search + rewiring with recursive cost update
  /// Optimize from the first iteration (classical RRT*); false: only once a solution exists,
  /// plus best-parent search when the nearest-neighbour extension fails (Alg. 7 line 10).
  bool optimize_before_solution = false;
  /// Improved mode (uniform ball sampling, theta wrap, k-d tree with k_RRT*, best parent
  /// ordered by cost + distance). Faithful: the reference code's choices.
  bool improved = true;
  double step = 0.4;              ///< extension step [rad or m] (reference: 0.4)
  double near_radius = 1.5;       ///< faithful: near-node radius (reference: 1.5)
  int max_near = 20;              ///< faithful: at most this many near nodes (reference: 20)
  double goal_bias = 0.05;        ///< unidirectional: probability of sampling the goal
  int max_extension_steps = 200;  ///< cap on steps of one extendTree call
  /// Improved, unconstrained problems: extension / connect step until the first solution
  /// (RRT-Connect style long greedy steps find a path with fewer nodes and checks); `step`
  /// afterwards, for the optimization. 0: always `step`. Constrained problems keep `step`
  /// (the retraction of a long step drifts off the straight edge).
  double first_solution_step = 0;
  /// Check edges in bisection order (midpoints recursively) instead of from the start: same
  /// points, same result, but a colliding edge is usually rejected after a few checks.
  bool bisection_edge_check = false;
  /// Check edges with the problem's `edge_valid` when it has one (robot problems: collision pairs
  /// that cannot touch anywhere on the edge, by a swept bound, are skipped on halves of the edge
  /// recursively; collision-free halves need no further checks). Same verdicts, same trees.
  bool motion_culling = false;
  /// Before the first solution, retry a failed nearest-node extension from the near nodes
  /// (Alg. 7 line 10, the best-parent search). False: RRT-Connect style, sample again.
  bool best_parent_before_solution = true;
  /// Improved BI²RRT*: keep a shortcut copy of the best tree path (random straight-line
  /// shortcuts between points on it, every edge re-checked) and let its cost bound the informed
  /// ellipsoids. The tree's own best path stays available as `PlannerStatistics::tree_cost`.
  bool shortcut = false;
  int shortcut_attempts = 4;  ///< random shortcut attempts per `shortcut_period` iterations
  int shortcut_period = 4;    ///< iterations between rounds of shortcut attempts
  std::uint64_t seed = 1;

  static Bi2RrtStarParams variant(RrtVariant v, bool improved = true);
};

/// Anytime statistics of one planner run (since setup or clear).
struct PlannerStatistics {
  long iterations = 0;
  std::size_t nodes = 0;         ///< in both trees
  double first_solution_s = -1;  ///< -1 before the first solution
  /// CPU time of the solving thread until the first solution [s] (-1 before): unlike the wall
  /// time it does not count the time other processes held the core.
  double first_solution_cpu_s = -1;
  long first_solution_iteration = -1;
  double best_cost = 0;  ///< +inf before the first solution (shortcut path if cheaper)
  double tree_cost = 0;  ///< cost of the best path in the trees alone (+inf before)
  long shortcuts = 0;    ///< accepted shortcuts
  /// states checked: calls of the problem's is_valid, plus the states edge_valid evaluated
  /// (roots excluded)
  long validity_checks = 0;
  long first_solution_checks = -1;  ///< validity_checks at the first solution (-1 before)
  double solve_time_s = 0;          ///< accumulated over solve() calls
  /// (time [s], cost) each time the best cost improved.
  std::vector<std::pair<double, double>> cost_history;
};

class Bi2RrtStar {
 public:
  explicit Bi2RrtStar(Bi2RrtStarParams params = {});
  ~Bi2RrtStar();
  Bi2RrtStar(Bi2RrtStar&&) noexcept;
  Bi2RrtStar& operator=(Bi2RrtStar&&) noexcept;

  /// Take the problem (copied) and plant the trees. Throws std::invalid_argument on dimension
  /// mismatches or a missing validity check.
  void setup(const PlanningProblem& problem);
  /// Grow the trees until `stop` fires; resumes where the last call ended.
  PlannerStatus solve(const TerminationCondition& stop);
  /// Forget the trees and statistics (setup must be called again).
  void clear();

  bool hasSolution() const;
  /// Best path from start to goal (waypoints dim n); empty without a solution.
  std::vector<Eigen::VectorXd> path() const;
  const PlannerStatistics& statistics() const;
  const Bi2RrtStarParams& params() const { return params_; }
  /// Edges (parent state, child state) of tree 0 (rooted at the start) or 1 (at the goal; empty
  /// for unidirectional variants), for pictures. Empty before setup.
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> treeEdges(int tree) const;

 private:
  struct Impl;
  Bi2RrtStarParams params_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mobimo::plan
