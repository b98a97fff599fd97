#pragma once
// Private: the improved PTRM query (PtrmSearch::Lazy with node configurations). Every edge into
// a node arrives in the node's stored configuration, so an edge's verdict depends on the world
// only, not on the path that leads to it; the search memoises every verdict (valid ones with
// their IK steps) for the query, checks a candidate path's unknown edges most-likely-to-fail
// first (the goal and start links, then bisection order), searches all goal poses at once
// (A* to a virtual goal, heuristic: the nearest goal), and gives up after a budget of failed
// edges. Then the fallback: exact IK solutions of the goal poses with restarts (other IK
// branches and elbow positions than the map's), and the same search with every goal link
// stepped into one of them (the tip still follows the straight line at the map orientation).
#include "position_index.hpp"

#include <mobimo/manip/ptrm_planner.hpp>

#include <cstdint>
#include <vector>

namespace mobimo::manip::detail {

/// Joint-space move from q (updated) to `arrive`, joint steps at most half the jump limit,
/// each checked densely; appends the states to `out` (when not null). For a start off the
/// map's orientation (the travel pose) that the IK line cannot bring onto a node.
LineFailure moveInJointSpace(ArmChecker& checker, Eigen::VectorXd& q, const Eigen::VectorXd& arrive,
                             const LineStepParams& params, std::vector<Eigen::VectorXd>* out);

class LazyNodeSearch {
 public:
  LazyNodeSearch(const PtrmMap& map, const PositionIndex& index);
  /// The whole query: straight lines, lazy A*, fallback. `result` holds the counters on entry.
  void plan(ArmChecker& checker, const Eigen::VectorXd& q_start,
            const std::vector<core::Transform>& goals, const PtrmQueryOptions& options,
            PtrmPath& result);

 private:
  enum : std::uint8_t { kUnknown = 0, kValid = 1, kInvalid = 2 };
  /// A link of the start to a node, or of a node to a goal entry.
  struct Link {
    int node = -1, goal = -1;  ///< goal: index into goals_ (goal links)
    double cost = 0.0;
    std::uint8_t state = kUnknown;
    std::vector<Eigen::VectorXd> steps;  ///< IK steps when valid
  };
  /// A goal pose, with the configuration its links arrive in (fallback) or none.
  struct GoalEntry {
    core::Transform pose;
    Eigen::VectorXd config;  ///< empty: stepLine's own IK continuation
    int goal_index = 0;      ///< into the caller's goal list
  };
  /// How the search reached a vertex: kind 0 start link, 1 map edge (CSR entry), 2 goal link.
  struct EdgeRef {
    int kind = -1;
    std::uint32_t index = 0;
  };

  bool nodeValid(int v);
  void resetQuery();
  void linkGoals(double radius, int k);
  void nearestValid(const Eigen::Vector3d& p, int k, double radius,
                    std::vector<std::pair<int, double>>& out);
  double heuristic(int v) const;
  /// A* from the start to the virtual goal over edges not known invalid; the edges, in order.
  bool astar(std::vector<EdgeRef>& path);
  /// Check one edge (memoised); false when it fails.
  bool check(const EdgeRef& edge, PtrmPath& result);
  /// Lazy rounds until a path is valid, no path is left or `max_failures` edges failed.
  bool lazyRounds(int max_failures, int max_rounds, PtrmPath& result, std::vector<EdgeRef>& path);
  std::uint32_t csrEntry(int u, int v) const;
  int tailOf(const EdgeRef& edge) const;
  int headOf(const EdgeRef& edge) const;  ///< node, or -1 for the virtual goal

  const PtrmMap& map_;
  const PositionIndex& index_;
  const int n_;
  // the query
  ArmChecker* checker_ = nullptr;
  const PtrmQueryOptions* options_ = nullptr;
  LineStepper* stepper_ = nullptr;
  Eigen::VectorXd q_start_;
  Eigen::Vector3d start_position_ = Eigen::Vector3d::Zero();
  bool start_off_map_ = false;
  LineFailure last_failure_ = LineFailure::None;
  std::vector<GoalEntry> goals_;
  // memo (reset per query: the world may have changed between queries)
  std::vector<std::uint8_t> node_status_;  ///< kUnknown / kValid / kInvalid (configuration)
  std::vector<int> checked_nodes_;
  std::vector<std::uint8_t> edge_state_;  ///< by CSR entry
  std::vector<std::uint32_t> touched_edges_;
  std::vector<std::vector<Eigen::VectorXd>> edge_steps_;  ///< by CSR entry, valid edges
  std::vector<Link> start_links_, goal_links_;
  std::vector<std::vector<int>> node_goal_links_;  ///< node -> indices into goal_links_
  std::vector<int> linked_nodes_;
  // A* scratch (n nodes + the start + the virtual goal)
  std::vector<double> g_;
  std::vector<int> parent_;
  std::vector<EdgeRef> parent_edge_;
  std::vector<std::uint8_t> closed_;
  std::vector<std::pair<double, int>> heap_;
};

}  // namespace mobimo::manip::detail
