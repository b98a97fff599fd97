#pragma once
// SE(2) base planning with our BI²RRT* (src/plan, seed Chapter 5) on a grid map, then
// shortcutting (seed Section 6.4.1: bidirectional search until a first solution, the rest of the
// budget for informed refinement).
//
//   nav::GridChecker checker(grid, footprint, 0.06);
//   nav::BasePlan plan = nav::planBasePath(checker, start, goal, {});
//   if (plan.status == plan::PlannerStatus::Solved) ... plan.path
#include <mobimo/nav/base_checker.hpp>
#include <mobimo/plan/bi2rrtstar.hpp>

#include <functional>

namespace mobimo::nav {

struct BasePlannerParams {
  plan::Bi2RrtStarParams planner = defaultPlanner();
  /// Refinement after the first solution [s] (0: stop at the first solution).
  double refine_s = 0.0;
  double time_limit_s = 1.0;      ///< give up without a solution after this [s]
  double edge_resolution = 0.05;  ///< C-space distance between edge checks (m and rad mixed)
  bool shortcut = true;           ///< greedy shortcutting of the solution (ours)
  /// The seed's own planner settings (step 0.4, no long first step, no shortcut).
  static BasePlannerParams faithful();
  static plan::Bi2RrtStarParams defaultPlanner();
};

struct BasePlan {
  plan::PlannerStatus status = plan::PlannerStatus::Timeout;
  std::vector<Eigen::Vector3d> path;      ///< (x, y, theta) poses, shortcut
  std::vector<Eigen::Vector3d> raw_path;  ///< the planner's path before shortcutting
  double plan_ms = 0.0;                   ///< wall time incl. shortcutting
  double plan_cpu_ms =
      0.0;  ///< CPU time of the planning thread (what load on the machine adds not)
  double path_length_m = 0.0;  ///< x-y length of `path`
  plan::PlannerStatistics statistics;
  /// Tree edges for pictures (start tree, goal tree) when `keep_trees`.
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> start_tree, goal_tree;
};

using PoseValidity = std::function<bool(const Eigen::Vector3d&)>;

/// Plan on the map of `checker` (bounds: the map; theta wraps). `valid` overrides the checker's
/// validity (e.g. an OctoMapChecker); empty: checker.isValid.
BasePlan planBasePath(const GridChecker& checker, const Eigen::Vector3d& start,
                      const Eigen::Vector3d& goal, const BasePlannerParams& params,
                      const PoseValidity& valid = {}, bool keep_trees = false);

/// Greedy shortcutting: from each kept waypoint, jump to the farthest later point of the path
/// whose straight edge is valid (checked every `resolution`). Keeps start and goal.
std::vector<Eigen::Vector3d> shortcutPath(const std::vector<Eigen::Vector3d>& path,
                                          const PoseValidity& valid, double resolution);

/// x-y length of a path [m].
double pathLength(const std::vector<Eigen::Vector3d>& path);

}  // namespace mobimo::nav
