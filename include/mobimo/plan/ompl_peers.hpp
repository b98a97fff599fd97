#pragma once
// OMPL 1.5 peers of the tree planners on the same scene, collision world and edge resolution:
// RRTConnect, RRTstar, InformedRRTstar and BITstar on a RealVector(n) space bounded by the
// context's configuration space, validity = RobotPlanningContext::isValid, cost = our path
// length (prismatic + revolute, an ompl::base::OptimizationObjective whose motionCost equals
// ConfigurationSpace::edgeCost without wrapping: OMPL's RealVector does not wrap base_theta).
// On constrained scenes RRTConnect and RRTstar plan on an ompl::base::ProjectedStateSpace with a
// dead-zone task constraint (zero inside the bounds, analytic Jacobian from the retraction code);
// InformedRRTstar and BITstar keep the plain space with the task bounds in the validity check.
//
//   plan::RobotPlanningContext context(scene);
//   plan::OmplPeerOptions options;
//   options.time_s = 5;
//   options.seed = 3;  // ompl::RNG::setSeed: global to the process in OMPL
//   plan::OmplPeerResult r = plan::solveWithOmpl(context, plan::OmplPlanner::RrtStar, options);
//
// OMPL is a private dependency: this header does not include it.
#include <mobimo/plan/bi2rrtstar.hpp>
#include <mobimo/plan/robot_problem.hpp>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace mobimo::plan {

enum class OmplPlanner { RrtConnect, RrtStar, InformedRrtStar, BitStar };
/// "RRTConnect", "RRTstar", "InformedRRTstar", "BITstar" (OMPL's class names).
const char* toString(OmplPlanner planner);
/// Accepts the OMPL class name with or without the "ompl:" prefix.
std::optional<OmplPlanner> omplPlannerFromString(const std::string& name);

struct OmplPeerOptions {
  double time_s = 5.0;     ///< wall-time budget [s]
  std::uint32_t seed = 1;  ///< ompl::RNG::setSeed before the run (process-global in OMPL)
  double range = 0.0;      ///< RRT* / RRTConnect extension range [rad or m]; 0: OMPL's default
  /// Use ProjectedStateSpace on constrained scenes (RRTConnect, RRTstar only). False: plain
  /// space with the task bounds in the validity check (what InformedRRTstar / BITstar always do).
  bool projected = true;
  /// > 0: after the run, also simplify the solution with og::PathSimplifier for this long
  /// (outside the budget; plain space only) and report it next to the raw solution.
  double simplify_s = 0.0;
  /// Plain space only: check motions with RobotPlanningContext::edgeValid, our motion-culled
  /// edge check (the verdicts of OMPL's DiscreteMotionValidator at the same resolution, fewer
  /// states checked), instead of DiscreteMotionValidator. For comparisons that separate the
  /// planner from the edge check (benchmark name suffix "_culled").
  bool motion_culling = false;
};

struct OmplPeerResult {
  PlannerStatus status = PlannerStatus::Timeout;  ///< Solved only for an exact solution
  bool projected = false;                         ///< planned on the ProjectedStateSpace
  /// Exact solution (dim n waypoints), every motion OMPL checked made explicit: edges are
  /// subdivided so that straight-line interpolation (also the short way round a wrapping joint)
  /// is the motion OMPL validated; on the projected space the geodesic states are included.
  std::vector<Eigen::VectorXd> path;
  double cost = 0;  ///< our pathCost of `path`; +inf without a solution
  /// With OmplPeerOptions::simplify_s: og::PathSimplifier::simplify of the solution (same
  /// subdivision as `path`), its cost and the wall time it took; empty / +inf otherwise.
  std::vector<Eigen::VectorXd> simplified_path;
  double simplified_cost = std::numeric_limits<double>::infinity();
  double simplify_time_s = 0;
  double first_solution_s = -1;      ///< -1 without a solution
  double first_solution_cpu_s = -1;  ///< thread CPU time until then [s]; -1 without a solution
  double solve_time_s = 0;           ///< wall time of the solve call
  std::size_t nodes = 0;             ///< vertices of the planner data after the run
  double range = 0;                  ///< range the planner used (0 for BITstar)
  /// (time since the start of solve [s], cost) at each improvement reported by the planner
  /// (RRTConnect: its one solution).
  std::vector<std::pair<double, double>> cost_history;
};

/// Run one fresh OMPL planner on the context's problem (start, goal, bounds, validity, edge
/// resolution of context.problem()). Not thread safe (OMPL's seeding is global).
OmplPeerResult solveWithOmpl(RobotPlanningContext& context, OmplPlanner planner,
                             const OmplPeerOptions& options = {});

/// Cost of `path` (waypoints dim space.dim()) summed by the OMPL objective the peers use
/// (ompl::geometric::PathGeometric::cost); equals pathCost on a non-wrapping space.
double omplObjectivePathCost(const ConfigurationSpace& space,
                             const std::vector<Eigen::VectorXd>& path);

/// "1.5.2": the OMPL version linked.
std::string omplVersion();

}  // namespace mobimo::plan
