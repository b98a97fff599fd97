// The improved PTRM query: lazy A* with memoised, path-independent edge verdicts, all goals at
// once, ends-first check order, a failure budget and the goal-IK fallback (lazy_search.hpp).
#include "lazy_search.hpp"

#include <mobimo/manip/ompl_arm_peer.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace mobimo::manip::detail {

LineFailure moveInJointSpace(ArmChecker& checker, Eigen::VectorXd& q, const Eigen::VectorXd& arrive,
                             const LineStepParams& params, std::vector<Eigen::VectorXd>* out) {
  const Eigen::VectorXd q0 = q;
  const int n_steps = std::max(1, static_cast<int>(std::ceil((arrive - q0).cwiseAbs().maxCoeff() /
                                                             (0.5 * params.max_joint_step))));
  for (int i = 1; i <= n_steps; ++i) {
    const Eigen::VectorXd next = q0 + (static_cast<double>(i) / n_steps) * (arrive - q0);
    if (!checker.segmentValid(q, next, params.joint_resolution)) return LineFailure::Collision;
    q = next;
    if (out) out->push_back(q);
  }
  return LineFailure::None;
}

}  // namespace mobimo::manip::detail

namespace mobimo::manip {

LineFailure connectKeepingOrientation(ArmChecker& checker, LineStepper& stepper, Eigen::VectorXd& q,
                                      const Eigen::VectorXd& to, const Eigen::Matrix3d& orientation,
                                      const LineStepParams& params,
                                      std::vector<Eigen::VectorXd>* out) {
  core::ExactIkParams ik;
  ik.max_restarts = 0;
  ik.max_iterations = params.ik_iterations;
  ik.position_tolerance = params.position_tolerance;
  ik.orientation_tolerance = params.orientation_tolerance;
  const core::IkTask task =
      core::IkTask::masked({orientation, Eigen::Vector3d::Zero()}, core::kTaskOrientation);
  const double step = 0.5 * params.max_joint_step;
  Eigen::VectorXd next = q;
  // every step shortens the distance to `to` (max norm): at most this many steps
  const int max_steps = 4 * static_cast<int>(std::ceil((to - q).cwiseAbs().maxCoeff() / step)) + 4;
  for (int k = 0; k < max_steps; ++k) {
    const double remaining = (to - q).cwiseAbs().maxCoeff();
    if (remaining <= step) {  // `to` keeps the orientation itself
      if (!checker.segmentValid(q, to, params.joint_resolution)) return LineFailure::Collision;
      q = to;
      if (out) out->push_back(q);
      return LineFailure::None;
    }
    next = q + (step / remaining) * (to - q);
    if (!core::solveExact(checker.chain(), stepper.data, stepper.ik, task, next, ik).converged())
      return LineFailure::Unreachable;
    if ((next - q).cwiseAbs().maxCoeff() > params.max_joint_step ||
        (to - next).norm() >= (to - q).norm() - 0.1 * step)
      return LineFailure::JointJump;  // the projection undoes the step: no progress here
    if (!checker.segmentValid(q, next, params.joint_resolution)) return LineFailure::Collision;
    q = next;
    if (out) out->push_back(q);
  }
  return LineFailure::JointJump;
}

}  // namespace mobimo::manip

namespace mobimo::manip::detail {

LazyNodeSearch::LazyNodeSearch(const PtrmMap& map, const PositionIndex& index)
    : map_(map), index_(index), n_(static_cast<int>(map.size())) {
  node_status_.assign(map.size(), kUnknown);
  edge_state_.assign(map.targets.size(), kUnknown);
  edge_steps_.resize(map.targets.size());
  node_goal_links_.resize(map.size());
  const std::size_t vertices = map.size() + 2;  // + start, virtual goal
  g_.resize(vertices);
  parent_.resize(vertices);
  parent_edge_.resize(vertices);
  closed_.resize(vertices);
}

bool LazyNodeSearch::nodeValid(int v) {
  auto& status = node_status_[static_cast<std::size_t>(v)];
  if (status == kUnknown) {
    status = checker_->isValid(map_.configuration(static_cast<std::size_t>(v))) ? kValid : kInvalid;
    checked_nodes_.push_back(v);
  }
  return status == kValid;
}

void LazyNodeSearch::resetQuery() {
  for (const int v : checked_nodes_) node_status_[static_cast<std::size_t>(v)] = kUnknown;
  checked_nodes_.clear();
  for (const std::uint32_t e : touched_edges_) {
    edge_state_[e] = kUnknown;
    edge_steps_[e].clear();
  }
  touched_edges_.clear();
  start_links_.clear();
  for (const int v : linked_nodes_) node_goal_links_[static_cast<std::size_t>(v)].clear();
  linked_nodes_.clear();
  goal_links_.clear();
}

void LazyNodeSearch::nearestValid(const Eigen::Vector3d& p, int k, double radius,
                                  std::vector<std::pair<int, double>>& out) {
  out.clear();
  const std::size_t pool = static_cast<std::size_t>(8 * k);
  std::vector<std::uint32_t> ids(pool);
  std::vector<double> d2(pool);
  const std::size_t found = index_.nearest(p, pool, ids.data(), d2.data());
  for (std::size_t i = 0; i < found && static_cast<int>(out.size()) < k; ++i)
    if (d2[i] <= radius * radius && nodeValid(static_cast<int>(ids[i])))
      out.emplace_back(static_cast<int>(ids[i]), std::sqrt(d2[i]));
}

void LazyNodeSearch::linkGoals(double radius, int k) {
  for (const int v : linked_nodes_) node_goal_links_[static_cast<std::size_t>(v)].clear();
  linked_nodes_.clear();
  goal_links_.clear();
  std::vector<std::pair<int, double>> near;
  for (std::size_t j = 0; j < goals_.size(); ++j) {
    nearestValid(goals_[j].pose.translation, k, radius, near);
    for (const auto& [v, d] : near) {
      Link link;
      link.node = v;
      link.goal = static_cast<int>(j);
      link.cost = d;
      auto& links = node_goal_links_[static_cast<std::size_t>(v)];
      if (links.empty()) linked_nodes_.push_back(v);
      links.push_back(static_cast<int>(goal_links_.size()));
      goal_links_.push_back(std::move(link));
    }
  }
}

double LazyNodeSearch::heuristic(int v) const {
  if (v == n_ + 1) return 0.0;
  const Eigen::Vector3d& p =
      v == n_ ? start_position_ : map_.positions[static_cast<std::size_t>(v)];
  double h = std::numeric_limits<double>::infinity();
  for (const GoalEntry& goal : goals_) h = std::min(h, (goal.pose.translation - p).norm());
  return h;
}

std::uint32_t LazyNodeSearch::csrEntry(int u, int v) const {
  const auto begin = map_.targets.begin() + map_.offsets[static_cast<std::size_t>(u)];
  const auto end = map_.targets.begin() + map_.offsets[static_cast<std::size_t>(u) + 1];
  return static_cast<std::uint32_t>(std::lower_bound(begin, end, static_cast<std::uint32_t>(v)) -
                                    map_.targets.begin());
}

int LazyNodeSearch::tailOf(const EdgeRef& edge) const {
  if (edge.kind == 0) return n_;
  if (edge.kind == 2) return goal_links_[edge.index].node;
  // CSR entry e belongs to the node u with offsets[u] <= e < offsets[u + 1]
  const auto it = std::upper_bound(map_.offsets.begin(), map_.offsets.end(), edge.index);
  return static_cast<int>(it - map_.offsets.begin()) - 1;
}

int LazyNodeSearch::headOf(const EdgeRef& edge) const {
  if (edge.kind == 0) return start_links_[edge.index].node;
  if (edge.kind == 2) return -1;
  return static_cast<int>(map_.targets[edge.index]);
}

bool LazyNodeSearch::astar(std::vector<EdgeRef>& path) {
  std::fill(g_.begin(), g_.end(), std::numeric_limits<double>::infinity());
  std::fill(parent_.begin(), parent_.end(), -1);
  std::fill(closed_.begin(), closed_.end(), 0);
  heap_.clear();
  const int start = n_, goal = n_ + 1;
  const auto relax = [&](int u, int v, double cost, EdgeRef how) {
    const auto vv = static_cast<std::size_t>(v);
    if (closed_[vv] || g_[static_cast<std::size_t>(u)] + cost >= g_[vv]) return;
    g_[vv] = g_[static_cast<std::size_t>(u)] + cost;
    parent_[vv] = u;
    parent_edge_[vv] = how;
    heap_.emplace_back(g_[vv] + heuristic(v), v);
    std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
  };
  g_[static_cast<std::size_t>(start)] = 0.0;
  heap_.emplace_back(heuristic(start), start);
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
    const int u = heap_.back().second;
    heap_.pop_back();
    const auto uu = static_cast<std::size_t>(u);
    if (closed_[uu]) continue;
    closed_[uu] = 1;
    if (u == goal) break;
    if (u == start) {
      for (std::size_t i = 0; i < start_links_.size(); ++i)
        if (start_links_[i].state != kInvalid)
          relax(u, start_links_[i].node, start_links_[i].cost, {0, static_cast<std::uint32_t>(i)});
      continue;
    }
    const Eigen::Vector3d& pu = map_.positions[uu];
    for (std::uint32_t e = map_.offsets[uu]; e < map_.offsets[uu + 1]; ++e) {
      const std::uint32_t v = map_.targets[e];
      if (edge_state_[e] == kInvalid || node_status_[v] == kInvalid) continue;
      relax(u, static_cast<int>(v), (map_.positions[v] - pu).norm(), {1, e});
    }
    for (const int i : node_goal_links_[uu]) {
      const Link& link = goal_links_[static_cast<std::size_t>(i)];
      if (link.state != kInvalid) relax(u, goal, link.cost, {2, static_cast<std::uint32_t>(i)});
    }
  }
  path.clear();
  if (!closed_[static_cast<std::size_t>(goal)]) return false;
  for (int v = goal; v != start; v = parent_[static_cast<std::size_t>(v)])
    path.push_back(parent_edge_[static_cast<std::size_t>(v)]);
  std::reverse(path.begin(), path.end());
  return true;
}

bool LazyNodeSearch::check(const EdgeRef& edge, PtrmPath& result) {
  std::uint8_t* state = nullptr;
  std::vector<Eigen::VectorXd>* steps = nullptr;
  Eigen::VectorXd q;
  core::Transform to;
  Eigen::VectorXd arrive;
  if (edge.kind == 0) {
    Link& link = start_links_[edge.index];
    state = &link.state;
    steps = &link.steps;
    q = q_start_;
    to = map_.pose(static_cast<std::size_t>(link.node));
    arrive = map_.configuration(static_cast<std::size_t>(link.node));
  } else if (edge.kind == 1) {
    state = &edge_state_[edge.index];
    steps = &edge_steps_[edge.index];
    const int v = headOf(edge);
    q = map_.configuration(static_cast<std::size_t>(tailOf(edge)));
    to = map_.pose(static_cast<std::size_t>(v));
    arrive = map_.configuration(static_cast<std::size_t>(v));
  } else {
    Link& link = goal_links_[edge.index];
    state = &link.state;
    steps = &link.steps;
    q = map_.configuration(static_cast<std::size_t>(link.node));
    const GoalEntry& goal = goals_[static_cast<std::size_t>(link.goal)];
    to = goal.pose;
    arrive = goal.config;
  }
  if (*state != kUnknown) return *state == kValid;
  ++result.edges_checked;
  steps->clear();
  const Eigen::VectorXd q0 = q;
  LineFailure f = stepLine(*checker_, *stepper_, q, to, options_->step, steps,
                           arrive.size() > 0 ? &arrive : nullptr);
  if (f != LineFailure::None && edge.kind == 2 && arrive.size() > 0) {
    q = q0;  // fallback goal links: the constrained connect into the goal configuration
    steps->clear();
    f = connectKeepingOrientation(*checker_, *stepper_, q, arrive, map_.orientation, options_->step,
                                  steps);
  }
  if (f != LineFailure::None && edge.kind == 0 && start_off_map_) {
    q = q0;  // a start off the map's orientation may move onto the map in joint space
    steps->clear();
    f = moveInJointSpace(*checker_, q, arrive, options_->step, steps);
  }
  if (edge.kind == 1) touched_edges_.push_back(edge.index);
  if (f == LineFailure::None) {
    *state = kValid;
    return true;
  }
  ++result.edge_failures[static_cast<std::size_t>(f)];
  last_failure_ = f;
  *state = kInvalid;
  steps->clear();
  if (edge.kind == 1) {  // as the faithful search: a failing edge is dropped both ways
    const std::uint32_t back = csrEntry(headOf(edge), tailOf(edge));
    if (edge_state_[back] == kUnknown) {
      edge_state_[back] = kInvalid;
      touched_edges_.push_back(back);
    }
  }
  return false;
}

bool LazyNodeSearch::lazyRounds(int max_failures, int max_rounds, PtrmPath& result,
                                std::vector<EdgeRef>& path) {
  int failures = 0;
  std::vector<std::size_t> order;
  std::vector<std::pair<std::size_t, std::size_t>> intervals;
  for (int round = 0; round < max_rounds; ++round) {
    ++result.searches;
    if (!astar(path)) return false;
    // the path's nodes first: an invalid configuration blocks every edge into it
    bool nodes_ok = true;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) nodes_ok &= nodeValid(headOf(path[i]));
    if (!nodes_ok) continue;
    // unknown edges, the goal link and the start link first (they end in poses the map does
    // not know), then the interior in bisection order
    order.clear();
    const std::size_t m = path.size();
    order.push_back(m - 1);
    if (m > 1) order.push_back(0);
    intervals.assign(1, {1, m - 1});  // half-open [1, m - 1)
    for (std::size_t head = 0; head < intervals.size(); ++head) {
      const auto [lo, hi] = intervals[head];
      if (lo >= hi) continue;
      const std::size_t mid = lo + (hi - lo) / 2;
      order.push_back(mid);
      intervals.emplace_back(lo, mid);
      intervals.emplace_back(mid + 1, hi);
    }
    bool valid = true;
    for (const std::size_t i : order)
      if (!check(path[i], result)) {
        valid = false;
        break;
      }
    if (valid) return true;
    if (++failures >= max_failures) return false;
  }
  return false;
}

void LazyNodeSearch::plan(ArmChecker& checker, const Eigen::VectorXd& q_start,
                          const std::vector<core::Transform>& goals,
                          const PtrmQueryOptions& options, PtrmPath& result) {
  checker_ = &checker;
  options_ = &options;
  LineStepper stepper(checker.chain());
  stepper_ = &stepper;
  q_start_ = q_start;
  resetQuery();
  last_failure_ = LineFailure::None;
  const core::Transform start_pose =
      core::chainForwardKinematics(checker.chain(), stepper.data, q_start);
  start_position_ = start_pose.translation;
  start_off_map_ = core::rotationError(map_.orientation, start_pose.rotation).norm() > 1e-3;
  std::vector<int> order(goals.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return (goals[static_cast<std::size_t>(a)].translation - start_position_).norm() <
           (goals[static_cast<std::size_t>(b)].translation - start_position_).norm();
  });
  const auto solvedStraight = [&](int goal, std::vector<Eigen::VectorXd>&& configs) {
    result.status = PtrmStatus::Solved;
    result.goal = goal;
    result.straight_line = true;
    result.waypoints = {start_pose, goals[static_cast<std::size_t>(goal)]};
    result.configurations = std::move(configs);
  };
  // the straight line first (seed), to each goal nearest first
  std::vector<Eigen::VectorXd> configs;
  if (options.straight_line_first)  // to the nearest goal: the search tries all others at once
    for (const int gi : {order.front()}) {
      configs.assign(1, q_start);
      Eigen::VectorXd q = q_start;
      ++result.edges_checked;
      const LineFailure f = stepLine(checker, stepper, q, goals[static_cast<std::size_t>(gi)],
                                     options.step, &configs);
      if (f == LineFailure::None) return solvedStraight(gi, std::move(configs));
      ++result.edge_failures[static_cast<std::size_t>(f)];
      last_failure_ = f;
    }
  const double radius =
      options.connect_radius > 0 ? options.connect_radius : 2.0 * map_.edge_radius;
  const int k = std::max(1, options.connect_k);
  std::vector<std::pair<int, double>> near;
  nearestValid(start_position_, k, radius, near);
  for (const auto& [v, d] : near) {
    Link link;
    link.node = v;
    link.cost = d;
    start_links_.push_back(std::move(link));
  }
  goals_.clear();
  for (const int gi : order) goals_.push_back({goals[static_cast<std::size_t>(gi)], {}, gi});
  linkGoals(radius, k);
  std::vector<EdgeRef> path;
  bool solved = lazyRounds(options.max_failed_edges, options.max_searches, result, path);
  if (!solved && options.goal_ik_fallback) {
    // goal configurations by exact IK with restarts (another branch or elbow position), goal
    // by goal nearest first, each tried at once by the straight line into it and by the
    // constrained connect; the search after that links the goals into all of them
    std::vector<GoalEntry> entries;
    for (const int gi : order) {
      const core::Transform& pose = goals[static_cast<std::size_t>(gi)];
      const auto solutions = goalConfigurations(
          checker, {pose}, q_start, options.fallback_solutions, options.fallback_restarts,
          options.fallback_seed + static_cast<std::uint64_t>(gi));
      result.fallback = result.fallback || !solutions.empty();
      for (const Eigen::VectorXd& q_goal : solutions) {
        for (const bool line : {true, false}) {
          configs.assign(1, q_start);
          Eigen::VectorXd q = q_start;
          ++result.edges_checked;
          const LineFailure f =
              line ? stepLine(checker, stepper, q, pose, options.step, &configs, &q_goal)
                   : connectKeepingOrientation(checker, stepper, q, q_goal, map_.orientation,
                                               options.step, &configs);
          if (f == LineFailure::None) {
            solvedStraight(gi, std::move(configs));
            result.straight_line = line;
            return;
          }
          ++result.edge_failures[static_cast<std::size_t>(f)];
        }
        entries.push_back({pose, q_goal, gi});
      }
    }
    if (!entries.empty()) {
      goals_ = std::move(entries);
      linkGoals(radius, k);
      solved = lazyRounds(options.max_failed_edges, options.max_searches, result, path);
    }
  }
  if (!solved) {
    result.status = PtrmStatus::NoPath;
    result.reason =
        std::string("no goal pose reachable (") +
        (last_failure_ == LineFailure::None ? std::string("no road-map path")
                                            : std::string("edge ") + toString(last_failure_)) +
        ")";
    return;
  }
  result.status = PtrmStatus::Solved;
  result.configurations.assign(1, q_start);
  result.waypoints.assign(1, start_pose);
  for (const EdgeRef& edge : path) {
    const std::vector<Eigen::VectorXd>& steps = edge.kind == 0   ? start_links_[edge.index].steps
                                                : edge.kind == 1 ? edge_steps_[edge.index]
                                                                 : goal_links_[edge.index].steps;
    result.configurations.insert(result.configurations.end(), steps.begin(), steps.end());
    const int head = headOf(edge);
    if (head >= 0) {
      result.nodes.push_back(head);
      result.waypoints.push_back(map_.pose(static_cast<std::size_t>(head)));
    } else {
      const GoalEntry& goal = goals_[static_cast<std::size_t>(goal_links_[edge.index].goal)];
      result.goal = goal.goal_index;
      result.waypoints.push_back(goal.pose);
    }
  }
}

}  // namespace mobimo::manip::detail
