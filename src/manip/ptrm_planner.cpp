// PTRM queries: straight line, then A* (eager or lazy edge checks), edges by IK stepping.
#include "lazy_search.hpp"
#include "position_index.hpp"

#include <mobimo/manip/ptrm_planner.hpp>
#include <mobimo/plan/bi2rrtstar.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>

namespace mobimo::manip {

const char* toString(LineFailure failure) {
  switch (failure) {
    case LineFailure::None:
      return "none";
    case LineFailure::Unreachable:
      return "unreachable";
    case LineFailure::JointJump:
      return "joint_jump";
    case LineFailure::Collision:
      return "collision";
  }
  return "unknown";
}

const char* toString(PtrmStatus status) {
  switch (status) {
    case PtrmStatus::Solved:
      return "solved";
    case PtrmStatus::StartInvalid:
      return "start_invalid";
    case PtrmStatus::NoPath:
      return "no_path";
  }
  return "unknown";
}

LineFailure stepLine(ArmChecker& checker, LineStepper& stepper, Eigen::VectorXd& q,
                     const core::Transform& to, const LineStepParams& params,
                     std::vector<Eigen::VectorXd>* out, const Eigen::VectorXd* to_config) {
  const core::Chain& chain = checker.chain();
  const core::Transform from = core::chainForwardKinematics(chain, stepper.data, q);
  const Eigen::Vector3d delta = to.translation - from.translation;
  const Eigen::Quaterniond qa(from.rotation), qb(to.rotation);
  const double angle = qa.angularDistance(qb);
  int steps = std::max({1, static_cast<int>(std::ceil(delta.norm() / params.linear_step)),
                        static_cast<int>(std::ceil(angle / params.angular_step))});
  const Eigen::VectorXd q0 = q;
  if (to_config)  // joint seeds at most half the jump limit apart
    steps = std::max(steps, static_cast<int>(std::ceil((*to_config - q0).cwiseAbs().maxCoeff() /
                                                       (0.5 * params.max_joint_step))));
  core::ExactIkParams ik;
  ik.max_restarts = 0;
  ik.max_iterations = params.ik_iterations;
  ik.position_tolerance = params.position_tolerance;
  ik.orientation_tolerance = params.orientation_tolerance;
  Eigen::VectorXd candidate = q;
  for (int k = 1; k <= steps; ++k) {
    const double s = static_cast<double>(k) / steps;
    const core::Transform target{qa.slerp(s, qb).toRotationMatrix(), from.translation + s * delta};
    if (to_config)
      candidate = q0 + s * (*to_config - q0);
    else
      candidate = q;
    if (!core::solveExact(chain, stepper.data, stepper.ik, core::IkTask::pose(target), candidate,
                          ik)
             .converged())
      return LineFailure::Unreachable;
    if ((candidate - q).cwiseAbs().maxCoeff() > params.max_joint_step)
      return LineFailure::JointJump;
    if (!checker.segmentValid(q, candidate, params.joint_resolution)) return LineFailure::Collision;
    q = candidate;
    if (out) out->push_back(q);
  }
  return LineFailure::None;
}

// ---- search state ---------------------------------------------------------------------------

struct PtrmPlanner::Search {
  explicit Search(const PtrmMap& m) : map(m), index(m.positions) {
    const std::size_t n = m.size() + 2;  // + start, goal
    g.resize(n);
    parent.resize(n);
    closed.resize(n);
    node_q.assign(n * static_cast<std::size_t>(m.dof()), 0.0);
    edge_invalid.assign(m.targets.size(), 0);
    goal_link.assign(m.size(), -1.0);
    goal_link_invalid.assign(m.size(), 0);
    node_status.assign(m.size(), 0);
  }
  const PtrmMap& map;
  detail::PositionIndex index;
  int start() const { return static_cast<int>(map.size()); }
  int goal() const { return static_cast<int>(map.size()) + 1; }

  // per query / goal
  Eigen::Vector3d start_position, goal_position;
  core::Transform goal_pose;
  std::vector<std::pair<int, double>> start_links;  ///< node, cost
  std::vector<std::uint8_t> start_link_invalid;
  std::vector<double> goal_link;  ///< cost to the goal, < 0: no link
  std::vector<int> goal_linked;   ///< nodes with a goal link (to reset)
  std::vector<std::uint8_t> goal_link_invalid, edge_invalid;
  std::vector<std::size_t> invalid_edges;  ///< CSR entries set in edge_invalid (to reset)
  /// Per query: 0 unknown, 1 the node's configuration is valid here, 2 it is not (skipped).
  std::vector<std::uint8_t> node_status;
  std::vector<int> checked_nodes;  ///< nodes with a status (to reset)
  void resetNodes() {
    for (const int v : checked_nodes) node_status[static_cast<std::size_t>(v)] = 0;
    checked_nodes.clear();
  }
  /// Is node v's configuration valid in the checker's world (cached for the query)?
  bool nodeValid(int v, ArmChecker& checker) {
    auto& status = node_status[static_cast<std::size_t>(v)];
    if (status == 0) {
      status = checker.isValid(map.configuration(static_cast<std::size_t>(v))) ? 1 : 2;
      checked_nodes.push_back(v);
    }
    return status == 1;
  }
  // A*
  std::vector<double> g;
  std::vector<int> parent;
  std::vector<std::uint8_t> closed;
  std::vector<double> node_q;  ///< Eager: configuration each node was reached with
  using Entry = std::pair<double, int>;
  std::vector<Entry> heap;

  Eigen::Vector3d position(int v) const {
    if (v == start()) return start_position;
    if (v == goal()) return goal_position;
    return map.positions[static_cast<std::size_t>(v)];
  }
  core::Transform pose(int v) const {
    return v == goal() ? goal_pose : map.pose(static_cast<std::size_t>(v));
  }
  double heuristic(int v) const { return (position(v) - goal_position).norm(); }

  std::size_t csrEntry(int u, int v) const {
    const auto begin = map.targets.begin() + map.offsets[static_cast<std::size_t>(u)];
    const auto end = map.targets.begin() + map.offsets[static_cast<std::size_t>(u) + 1];
    return static_cast<std::size_t>(std::lower_bound(begin, end, static_cast<std::uint32_t>(v)) -
                                    map.targets.begin());
  }
  void invalidate(int u, int v) {
    if (u == start()) {
      for (std::size_t i = 0; i < start_links.size(); ++i)
        if (start_links[i].first == v) start_link_invalid[i] = 1;
    } else if (v == goal()) {
      goal_link_invalid[static_cast<std::size_t>(u)] = 1;
    } else {
      for (const auto& [a, b] : {std::pair{u, v}, std::pair{v, u}}) {
        const std::size_t e = csrEntry(a, b);
        edge_invalid[e] = 1;
        invalid_edges.push_back(e);
      }
    }
  }
  /// Forget the goal's links; `keep_edges`: node and start edge verdicts stay (they do not
  /// depend on the path when the arm arrives at nodes in their configurations).
  void resetGoal(bool keep_edges = false) {
    for (const int v : goal_linked) {
      goal_link[static_cast<std::size_t>(v)] = -1.0;
      goal_link_invalid[static_cast<std::size_t>(v)] = 0;
    }
    goal_linked.clear();
    if (keep_edges) return;
    for (const std::size_t e : invalid_edges) edge_invalid[e] = 0;
    invalid_edges.clear();
    std::fill(start_link_invalid.begin(), start_link_invalid.end(), 0);
  }
  /// The configuration to arrive in at graph node v (nullptr: the goal, or not used).
  const Eigen::VectorXd* arrival(int v, bool use, Eigen::VectorXd& buffer) const {
    if (!use || v >= static_cast<int>(map.size())) return nullptr;
    buffer = map.configuration(static_cast<std::size_t>(v));
    return &buffer;
  }
  /// The k nearest nodes of p within radius that pass `usable`, nearest first.
  template <class Usable>
  void nearestUsable(const Eigen::Vector3d& p, int k, double radius, Usable&& usable,
                     std::vector<std::pair<int, double>>& out) const {
    out.clear();
    const std::size_t pool = static_cast<std::size_t>(8 * k);
    std::vector<std::uint32_t> ids(pool);
    std::vector<double> d2(pool);
    const std::size_t found = index.nearest(p, pool, ids.data(), d2.data());
    for (std::size_t i = 0; i < found && static_cast<int>(out.size()) < k; ++i)
      if (d2[i] <= radius * radius && usable(static_cast<int>(ids[i])))
        out.emplace_back(static_cast<int>(ids[i]), std::sqrt(d2[i]));
  }
  template <class Usable>
  void linkGoal(const core::Transform& pose, int k, double radius, Usable&& usable) {
    goal_pose = pose;
    goal_position = pose.translation;
    std::vector<std::pair<int, double>> links;
    nearestUsable(goal_position, k, radius, usable, links);
    for (const auto& [v, d] : links) {
      goal_link[static_cast<std::size_t>(v)] = d;
      goal_linked.push_back(v);
    }
  }
  template <class Usable>
  void linkStart(const Eigen::Vector3d& p, int k, double radius, Usable&& usable) {
    start_position = p;
    nearestUsable(p, k, radius, usable, start_links);
    start_link_invalid.assign(start_links.size(), 0);
  }

  /// Visit the usable out-edges of u: f(v, cost).
  template <class F>
  void forEachEdge(int u, F&& f) const {
    if (u == start()) {
      for (std::size_t i = 0; i < start_links.size(); ++i)
        if (!start_link_invalid[i] &&
            node_status[static_cast<std::size_t>(start_links[i].first)] != 2)
          f(start_links[i].first, start_links[i].second);
      return;
    }
    const auto uu = static_cast<std::size_t>(u);
    const Eigen::Vector3d& pu = map.positions[uu];
    for (std::uint32_t e = map.offsets[uu]; e < map.offsets[uu + 1]; ++e) {
      if (edge_invalid[e]) continue;
      const std::uint32_t v = map.targets[e];
      if (node_status[v] == 2) continue;
      f(static_cast<int>(v), (map.positions[v] - pu).norm());
    }
    if (goal_link[uu] >= 0 && !goal_link_invalid[uu]) f(goal(), goal_link[uu]);
  }

  void beginAstar(int from) {
    std::fill(g.begin(), g.end(), std::numeric_limits<double>::infinity());
    std::fill(parent.begin(), parent.end(), -1);
    std::fill(closed.begin(), closed.end(), 0);
    heap.clear();
    g[static_cast<std::size_t>(from)] = 0;
    push(from);
  }
  void push(int v) {
    heap.emplace_back(g[static_cast<std::size_t>(v)] + heuristic(v), v);
    std::push_heap(heap.begin(), heap.end(), std::greater<>());
  }
  int pop() {
    while (!heap.empty()) {
      std::pop_heap(heap.begin(), heap.end(), std::greater<>());
      const int v = heap.back().second;
      heap.pop_back();
      if (!closed[static_cast<std::size_t>(v)]) {
        closed[static_cast<std::size_t>(v)] = 1;
        return v;
      }
    }
    return -1;
  }
  std::vector<int> trace(int to) const {
    std::vector<int> path;
    for (int v = to; v >= 0; v = parent[static_cast<std::size_t>(v)]) path.push_back(v);
    std::reverse(path.begin(), path.end());
    return path;
  }

  /// A* over unchecked edges from `from` to `to`.
  std::vector<int> astar(int from, int to) {
    goal_position = position(to);
    beginAstar(from);
    for (int u = pop(); u >= 0; u = pop()) {
      if (u == to) return trace(to);
      const double gu = g[static_cast<std::size_t>(u)];
      forEachEdge(u, [&](int v, double cost) {
        if (closed[static_cast<std::size_t>(v)] || gu + cost >= g[static_cast<std::size_t>(v)])
          return;
        g[static_cast<std::size_t>(v)] = gu + cost;
        parent[static_cast<std::size_t>(v)] = u;
        push(v);
      });
    }
    return {};
  }
};

PtrmPlanner::PtrmPlanner(const PtrmMap& map)
    : map_(map),
      search_(std::make_unique<Search>(map)),
      lazy_(std::make_unique<detail::LazyNodeSearch>(map, search_->index)) {}
PtrmPlanner::~PtrmPlanner() = default;

std::vector<int> PtrmPlanner::shortestPath(int from, int to) {
  const int n = static_cast<int>(map_.size());
  if (from < 0 || to < 0 || from >= n || to >= n)
    throw std::invalid_argument("PTRM: node index outside the map");
  search_->resetGoal();
  search_->start_links.clear();
  return search_->astar(from, to);
}

namespace {

double polylineLength(const std::vector<core::Transform>& waypoints) {
  double length = 0;
  for (std::size_t i = 1; i < waypoints.size(); ++i)
    length += (waypoints[i].translation - waypoints[i - 1].translation).norm();
  return length;
}

}  // namespace

PtrmPath PtrmPlanner::plan(ArmChecker& checker, const Eigen::VectorXd& q_start,
                           const std::vector<core::Transform>& goals,
                           const PtrmQueryOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  const double cpu_started = plan::threadCpuSeconds();
  Search& s = *search_;
  PtrmPath result;
  const auto finish = [&](PtrmPath& r) -> PtrmPath {
    r.plan_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started)
            .count();
    r.plan_cpu_ms = (plan::threadCpuSeconds() - cpu_started) * 1e3;
    return std::move(r);
  };
  if (q_start.size() != map_.dof())
    throw std::invalid_argument("PTRM: start configuration has " + std::to_string(q_start.size()) +
                                " values, the chain " + std::to_string(map_.dof()));
  if (!checker.isValid(q_start)) {
    result.status = PtrmStatus::StartInvalid;
    result.reason = "the start configuration is in collision or outside the joint limits";
    return finish(result);
  }
  if (goals.empty()) {
    result.reason = "no goal poses";
    return finish(result);
  }
  if (options.search == PtrmSearch::Lazy && options.node_configurations) {
    lazy_->plan(checker, q_start, goals, options, result);
    result.length_m = polylineLength(result.waypoints);
    return finish(result);
  }
  LineStepper stepper(checker.chain());
  const core::Transform start_pose =
      core::chainForwardKinematics(checker.chain(), stepper.data, q_start);
  std::vector<int> order(goals.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return (goals[static_cast<std::size_t>(a)].translation - start_pose.translation).norm() <
           (goals[static_cast<std::size_t>(b)].translation - start_pose.translation).norm();
  });
  const double radius =
      options.connect_radius > 0 ? options.connect_radius : 2.0 * map_.edge_radius;
  const int k = std::max(1, options.connect_k);
  // with node configurations, links go to nodes whose configuration is valid here (the arm
  // arrives at a node in its configuration); else to any node (their verdict is per path)
  s.resetNodes();
  const auto usable = [&](int v) {
    return !options.node_configurations || s.nodeValid(v, checker);
  };
  s.linkStart(start_pose.translation, k, radius, usable);
  std::vector<Eigen::VectorXd> configs;
  Eigen::VectorXd arrival_buffer(map_.dof());
  std::string last_failure = "no road-map path";
  bool first_goal = true;
  // one graph edge from q (updated). Out of a start whose tip is off the map's orientation
  // (e.g. the travel pose), with node configurations: the IK line, else a joint-space move onto
  // the road-map (the start configuration is not one of the map's)
  const bool start_off_map =
      core::rotationError(map_.orientation, start_pose.rotation).norm() > 1e-3;
  const auto edge = [&](int from, int to, Eigen::VectorXd& q,
                        std::vector<Eigen::VectorXd>* out) -> LineFailure {
    const Eigen::VectorXd* arrive = s.arrival(to, options.node_configurations, arrival_buffer);
    if (from == s.start() && arrive && start_off_map) {
      const Eigen::VectorXd q0 = q;
      const std::size_t kept = out ? out->size() : 0;
      if (stepLine(checker, stepper, q, s.pose(to), options.step, out, arrive) == LineFailure::None)
        return LineFailure::None;
      q = q0;
      if (out) out->resize(kept);
      return detail::moveInJointSpace(checker, q, *arrive, options.step, out);
    }
    return stepLine(checker, stepper, q, s.pose(to), options.step, out, arrive);
  };

  // Step along `path` (graph ids) from q_start; on success fill result. Returns the index of
  // the first failing edge (its tail) or -1. `from_edge` / `q_from` resume a checked prefix.
  const auto stepAlong = [&](const std::vector<int>& path, std::size_t from_edge, Eigen::VectorXd q,
                             std::vector<std::size_t>& config_marks) -> int {
    for (std::size_t e = from_edge; e + 1 < path.size(); ++e) {
      ++result.edges_checked;
      const LineFailure f = edge(path[e], path[e + 1], q, &configs);
      if (f != LineFailure::None) {
        last_failure = std::string("edge ") + toString(f);
        ++result.edge_failures[static_cast<std::size_t>(f)];
        return static_cast<int>(e);
      }
      config_marks.push_back(configs.size());
    }
    return -1;
  };

  for (const int gi : order) {
    const core::Transform& goal = goals[static_cast<std::size_t>(gi)];
    if (options.straight_line_first) {
      configs.assign(1, q_start);
      Eigen::VectorXd q = q_start;
      ++result.edges_checked;
      const LineFailure f = stepLine(checker, stepper, q, goal, options.step, &configs);
      if (f == LineFailure::None) {
        result.status = PtrmStatus::Solved;
        result.goal = gi;
        result.straight_line = true;
        result.waypoints = {start_pose, goal};
        result.configurations = std::move(configs);
        result.length_m = polylineLength(result.waypoints);
        return finish(result);
      }
    }
    // the start edges were reset with linkStart; node edges stay known across goals
    s.resetGoal(options.node_configurations && !first_goal);
    first_goal = false;
    s.linkGoal(goal, k, radius, usable);
    std::vector<int> path;
    bool solved = false;
    if (options.search == PtrmSearch::Lazy) {
      std::vector<int> checked;                   // graph ids whose incoming edges are checked
      std::vector<std::size_t> marks;             // configs.size() after each checked node
      std::vector<Eigen::VectorXd> node_configs;  // configuration at each checked node
      for (int run = 0; run < options.max_searches && !solved; ++run) {
        ++result.searches;
        path = s.astar(s.start(), s.goal());
        if (path.empty()) break;
        // reuse the checked prefix (same node sequence from the start: same configurations)
        std::size_t common = 0;
        while (common < checked.size() && common < path.size() && checked[common] == path[common])
          ++common;
        if (common == 0) {
          checked.assign(1, path[0]);
          marks.assign(1, 1);
          node_configs.assign(1, q_start);
          configs.assign(1, q_start);
          common = 1;
        } else {
          checked.resize(common);
          marks.resize(common);
          node_configs.resize(common);
          configs.resize(marks.back());
        }
        bool failed = false;
        if (options.node_configurations) {
          // with node configurations an invalid node blocks every edge into it: drop it
          for (std::size_t i = 1; i + 1 < path.size(); ++i)
            if (!s.nodeValid(path[i], checker)) failed = true;
          if (failed) {
            configs.resize(marks.back());
            continue;
          }
        }
        for (std::size_t e = common - 1; e + 1 < path.size(); ++e) {
          ++result.edges_checked;
          Eigen::VectorXd q = node_configs.back();
          const LineFailure f = edge(path[e], path[e + 1], q, &configs);
          if (f != LineFailure::None) {
            last_failure = std::string("edge ") + toString(f);
            ++result.edge_failures[static_cast<std::size_t>(f)];
            s.invalidate(path[e], path[e + 1]);
            configs.resize(marks.back());
            failed = true;
            break;
          }
          checked.push_back(path[e + 1]);
          marks.push_back(configs.size());
          node_configs.push_back(q);
        }
        solved = !failed;
      }
    } else {
      // Eager: A* that checks each edge it relaxes from the tail's configuration
      const int dof = map_.dof();
      const auto nodeQ = [&](int v) {
        return Eigen::Map<Eigen::VectorXd>(s.node_q.data() + static_cast<std::size_t>(v) * dof,
                                           dof);
      };
      nodeQ(s.start()) = q_start;
      s.goal_position = goal.translation;
      s.beginAstar(s.start());
      ++result.searches;
      const int budget = options.max_searches * 100;
      int checks = 0;
      for (int u = s.pop(); u >= 0 && checks < budget; u = s.pop()) {
        if (u == s.goal()) {
          path = s.trace(u);
          solved = true;
          break;
        }
        const double gu = s.g[static_cast<std::size_t>(u)];
        const Eigen::VectorXd qu = nodeQ(u);
        s.forEachEdge(u, [&](int v, double cost) {
          if (s.closed[static_cast<std::size_t>(v)] ||
              gu + cost >= s.g[static_cast<std::size_t>(v)])
            return;
          ++checks;
          ++result.edges_checked;
          Eigen::VectorXd q = qu;
          const LineFailure f = edge(u, v, q, nullptr);
          if (f != LineFailure::None) {
            last_failure = std::string("edge ") + toString(f);
            ++result.edge_failures[static_cast<std::size_t>(f)];
            return;
          }
          s.g[static_cast<std::size_t>(v)] = gu + cost;
          s.parent[static_cast<std::size_t>(v)] = u;
          nodeQ(v) = q;
          s.push(v);
        });
      }
      if (solved) {
        // the configurations along the found path: the same steps again from the start
        configs.assign(1, q_start);
        std::vector<std::size_t> marks;
        solved = stepAlong(path, 0, q_start, marks) < 0;
      }
    }
    if (!solved) continue;
    result.status = PtrmStatus::Solved;
    result.goal = gi;
    result.waypoints.push_back(start_pose);
    for (std::size_t i = 1; i + 1 < path.size(); ++i) {
      result.nodes.push_back(path[i]);
      result.waypoints.push_back(map_.pose(static_cast<std::size_t>(path[i])));
    }
    result.waypoints.push_back(goal);
    result.configurations = std::move(configs);
    result.length_m = polylineLength(result.waypoints);
    return finish(result);
  }
  result.status = PtrmStatus::NoPath;
  result.reason = "no goal pose reachable (" + last_failure + ")";
  return finish(result);
}

}  // namespace mobimo::manip
