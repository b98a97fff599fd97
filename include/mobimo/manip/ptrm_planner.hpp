#pragma once
// PTRM queries (seed Section 6.4.2): start = the current end-effector pose, several goal poses
// tried nearest first; for each, a straight line first, then A* on the road-map with Euclidean
// cost and heuristic. Every edge is checked by stepping a Jacobian IK along the straight
// task-space line (Levenberg-Marquardt from the previous step's configuration), each step
// checked for joint limits, joint jumps and collision (ArmChecker, dense between steps).
//
// Edge configurations depend on the path that leads to an edge (a redundant arm drifts in its
// null space), so edge verdicts hold for one query only. Two searches:
//  - PtrmSearch::Eager (faithful reading of the seed): A* checks an edge when it relaxes it,
//    from the configuration the search reached its tail node with.
//  - PtrmSearch::Lazy (after Bohlin and Kavraki's Lazy PRM): A* on the unchecked graph, then
//    the path's edges are checked from the start; a failing edge is removed and A* runs again
//    (the checked prefix is reused). Same answers on free maps, far fewer checks.
//  - Lazy with node configurations (the default, improved): every edge arrives in its node's
//    stored configuration, so verdicts depend on the world only: all of them are memoised for
//    the query, all goals are searched at once, the goal and start links are checked first,
//    a budget of failed edges bounds the query, and a goal-IK fallback reaches goals that need
//    another IK branch than the map's (src/manip/lazy_search.hpp).
//
//   manip::PtrmPlanner planner(map);
//   manip::PtrmPath path = planner.plan(checker, q_start, goals_in_root);
#include <mobimo/core/ik.hpp>
#include <mobimo/manip/arm_checker.hpp>
#include <mobimo/manip/ptrm.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mobimo::manip {
namespace detail {
class LazyNodeSearch;
}

/// Stepping IK along a straight task-space line.
struct LineStepParams {
  double linear_step = 0.01;       ///< [m] between consecutive IK targets
  double angular_step = 0.05;      ///< [rad] between consecutive IK targets (slerp)
  double joint_resolution = 0.02;  ///< [rad] collision checks between consecutive IK solutions
  /// [rad] largest joint change between two IK steps; more is a branch switch or a
  /// singularity, where the joint motion would leave the line: the edge fails.
  double max_joint_step = 0.2;
  double position_tolerance = 1e-5;     ///< [m] of each IK step
  double orientation_tolerance = 1e-4;  ///< [rad] of each IK step
  int ik_iterations = 30;               ///< per step (no restarts: the motion must stay smooth)
};

enum class LineFailure { None, Unreachable, JointJump, Collision };
const char* toString(LineFailure failure);

/// Scratch of the line stepper (one per thread).
struct LineStepper {
  explicit LineStepper(const core::Chain& chain) : data(chain), ik(chain) {}
  core::ChainData data;
  core::IkWorkspace ik;
};

/// Move from q (dim chain.dof(), updated in place) to the tip pose `to` (chain root frame) along
/// the straight line from the tip pose at q (position linear, orientation by slerp). Each step
/// is solved from the previous step's solution or, with `to_config` (a configuration that
/// reaches `to`, e.g. a node's), from the joint-space interpolation towards it, so that the arm
/// arrives in that configuration (more steps when the joints have far to go). Appends every IK
/// solution after q to `out` (when not null). q is left at the last valid step.
LineFailure stepLine(ArmChecker& checker, LineStepper& stepper, Eigen::VectorXd& q,
                     const core::Transform& to, const LineStepParams& params,
                     std::vector<Eigen::VectorXd>* out, const Eigen::VectorXd* to_config = nullptr);

/// Constrained connect (as CBiRRT's constrained extend): joint-space steps from q (updated)
/// towards `to`, at most half the jump limit each, every step projected back onto the tip
/// orientation `orientation` (root frame) by orientation-only IK, each motion checked densely.
/// The tip keeps the orientation while its position follows the joints. Fails when a
/// projection does not converge, jumps, stops making progress or collides.
LineFailure connectKeepingOrientation(ArmChecker& checker, LineStepper& stepper, Eigen::VectorXd& q,
                                      const Eigen::VectorXd& to, const Eigen::Matrix3d& orientation,
                                      const LineStepParams& params,
                                      std::vector<Eigen::VectorXd>* out);

enum class PtrmSearch { Eager, Lazy };

struct PtrmQueryOptions {
  PtrmSearch search = PtrmSearch::Lazy;
  bool straight_line_first = true;  ///< seed: "initially attempt ... a straight line"
  int connect_k = 8;                ///< start and goal join their k nearest nodes ...
  double connect_radius = 0.0;      ///< ... within this radius [m]; 0: 2 x the edge radius
  /// Lazy: A* runs per goal (with node configurations: per phase, all goals at once);
  /// Eager: x 100 edge checks
  int max_searches = 60;
  /// Improvement (false = faithful): step every edge into a node towards the node's stored
  /// configuration (stepLine's to_config), so that the arm arrives at each node in the map's
  /// configuration: edge verdicts no longer depend on the path and are kept across goals, nodes
  /// whose configuration collides are skipped, start and goal link to valid nodes only. A start
  /// off the map's orientation (a travel pose) whose IK line to a node fails moves onto the map
  /// in joint space (checked like any edge; the tip orientation is free on that move).
  bool node_configurations = true;
  /// Improved search (Lazy with node configurations): failed edge checks after which the
  /// search over the map's configurations gives up (then the fallback, with as many again).
  int max_failed_edges = 8;
  /// Improved search: when the map's configurations reach no goal, solve each goal pose by
  /// exact IK with random restarts (other IK branches or elbow positions than the map's near
  /// it), try the straight line into each solution, then search again with every goal link
  /// stepped into one of them. The tip keeps the map orientation on every edge.
  bool goal_ik_fallback = true;
  int fallback_solutions = 3;       ///< distinct IK solutions per goal pose
  int fallback_restarts = 20;       ///< random restarts per goal pose (as the OMPL peer's goal IK)
  std::uint64_t fallback_seed = 1;  ///< restarts of goal i draw from fallback_seed + i
  LineStepParams step;
};

enum class PtrmStatus { Solved, StartInvalid, NoPath };
const char* toString(PtrmStatus status);

struct PtrmPath {
  PtrmStatus status = PtrmStatus::NoPath;
  int goal = -1;               ///< index of the goal reached
  bool straight_line = false;  ///< solved by the straight line
  bool fallback = false;       ///< the goal-IK fallback ran (PtrmQueryOptions::goal_ik_fallback)
  std::vector<int> nodes;      ///< map nodes on the path (empty for a straight line)
  /// Tip poses in the chain root frame: start, the nodes, the goal.
  std::vector<core::Transform> waypoints;
  /// Arm configurations (dim dof) at every IK step from the start (first) to the goal (last).
  std::vector<Eigen::VectorXd> configurations;
  double length_m = 0.0;     ///< Euclidean length of the waypoint polyline
  double plan_ms = 0.0;      ///< wall time
  double plan_cpu_ms = 0.0;  ///< CPU time of the planning thread (what machine load does not add)
  int searches = 0;          ///< A* runs
  int edges_checked = 0;     ///< edges stepped (straight lines included)
  /// failed edges by LineFailure (index 1 unreachable, 2 joint jump, 3 collision)
  std::array<int, 4> edge_failures{};
  std::string reason;  ///< why not solved
  bool solved() const { return status == PtrmStatus::Solved; }
};

class PtrmPlanner {
 public:
  /// Builds the k-d tree of the nodes; `map` must outlive the planner.
  explicit PtrmPlanner(const PtrmMap& map);
  ~PtrmPlanner();
  PtrmPlanner(const PtrmPlanner&) = delete;
  PtrmPlanner& operator=(const PtrmPlanner&) = delete;

  const PtrmMap& map() const { return map_; }

  /// Plan from q_start (dim dof) to the first reachable of `goals` (tip poses, chain root
  /// frame), nearest (Euclidean, from the start tip) first. `checker` holds the world.
  PtrmPath plan(ArmChecker& checker, const Eigen::VectorXd& q_start,
                const std::vector<core::Transform>& goals, const PtrmQueryOptions& options = {});

  /// A* with Euclidean cost and heuristic on the map alone (every edge assumed valid) between
  /// two nodes; the node sequence, empty without a path. For tests and pictures.
  std::vector<int> shortestPath(int from, int to);

 private:
  struct Search;
  const PtrmMap& map_;
  std::unique_ptr<Search> search_;
  std::unique_ptr<detail::LazyNodeSearch> lazy_;  ///< the improved search
};

}  // namespace mobimo::manip
