// BI²RRT* (seed Algorithms 7-9) and its feature-flag variants.
#include <mobimo/plan/bi2rrtstar.hpp>
#include <mobimo/plan/informed_sampling.hpp>

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include <time.h>

namespace mobimo::plan {

TerminationCondition timeLimit(double seconds) {
  const auto end = std::chrono::steady_clock::now() +
                   std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                       std::chrono::duration<double>(seconds));
  return [end] { return std::chrono::steady_clock::now() >= end; };
}

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

const char* toString(PlannerStatus status) {
  switch (status) {
    case PlannerStatus::Solved:
      return "solved";
    case PlannerStatus::Timeout:
      return "timeout";
    case PlannerStatus::InvalidStart:
      return "invalid_start";
    case PlannerStatus::InvalidGoal:
      return "invalid_goal";
  }
  return "?";
}

const char* toString(RrtVariant variant) {
  switch (variant) {
    case RrtVariant::Rrt:
      return "rrt";
    case RrtVariant::RrtStar:
      return "rrtstar";
    case RrtVariant::InformedRrtStar:
      return "informed_rrtstar";
    case RrtVariant::BiRrtStar:
      return "birrtstar";
    case RrtVariant::RrtConnect:
      return "rrt_connect";
    case RrtVariant::Bi2RrtStar:
      return "bi2rrtstar";
  }
  return "?";
}

std::optional<RrtVariant> rrtVariantFromString(const std::string& name) {
  for (RrtVariant v : {RrtVariant::Rrt, RrtVariant::RrtStar, RrtVariant::InformedRrtStar,
                       RrtVariant::BiRrtStar, RrtVariant::RrtConnect, RrtVariant::Bi2RrtStar})
    if (name == toString(v)) return v;
  return std::nullopt;
}

Bi2RrtStarParams Bi2RrtStarParams::variant(RrtVariant v, bool improved) {
  Bi2RrtStarParams p;
  p.improved = improved;
  switch (v) {
    case RrtVariant::Rrt:
      p.bidirectional = false, p.informed = false, p.optimize = false;
      break;
    case RrtVariant::RrtStar:
      p.bidirectional = false, p.informed = false, p.optimize = true;
      p.optimize_before_solution = true;
      break;
    case RrtVariant::InformedRrtStar:
      p.bidirectional = false, p.informed = true, p.optimize = true;
      p.optimize_before_solution = true;
      break;
    case RrtVariant::BiRrtStar:
      p.bidirectional = true, p.informed = false, p.optimize = true;
      break;
    case RrtVariant::RrtConnect:
      p.bidirectional = true, p.informed = false, p.optimize = false;
      break;
    case RrtVariant::Bi2RrtStar:
      p.bidirectional = true, p.informed = true, p.optimize = true;
      p.shortcut = improved;
      break;
  }
  if (improved) {
    p.bisection_edge_check = true;
    p.motion_culling = true;
    // tuned on scenes/plan/collision_free.yaml (docs/plan.md, first solution)
    if (p.bidirectional) p.first_solution_step = 2.0;
  }
  return p;
}

namespace {

enum class ExtState { Failed, Progress, Reached };

struct Node {
  Eigen::VectorXd q;
  int parent = -1;
  double cost_p = 0, cost_r = 0;  ///< cost-to-reach, prismatic and revolute parts
  double edge_p = 0, edge_r = 0;  ///< cost of the edge from the parent
  std::vector<int> children;
  double cost() const { return cost_p + cost_r; }
};

struct Cloud {
  const std::vector<Node>* nodes = nullptr;
  std::size_t kdtree_get_point_count() const { return nodes->size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const {
    return (*nodes)[i].q[static_cast<Eigen::Index>(d)];
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using KdIndex =
    nanoflann::KDTreeSingleIndexDynamicAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud,
                                               -1, std::size_t>;

struct Tree {
  std::vector<Node> nodes;
  Cloud cloud;
  std::unique_ptr<KdIndex> index;
};

struct Extension {
  ExtState state = ExtState::Failed;
  int parent = -1;
  std::vector<Eigen::VectorXd> segments;
};

/// A path being shortened and its prismatic / revolute length.
struct ShortPath {
  std::vector<Eigen::VectorXd> q;
  double p = 0, r = 0;
  double cost() const { return q.empty() ? std::numeric_limits<double>::infinity() : p + r; }
};

struct Connection {
  int n0 = -1, n1 = -1;  ///< node in the start tree, node in the goal tree
};

}  // namespace

struct Bi2RrtStar::Impl {
  Bi2RrtStarParams params;
  PlanningProblem problem;
  std::mt19937_64 rng;
  std::array<Tree, 2> trees;  // 0: start, 1: goal (never moved: the clouds point into them)
  int a = 0, b = 1;
  std::vector<Connection> connections;
  int best = -1;
  double best_cost = std::numeric_limits<double>::infinity();
  double best_p = 0, best_r = 0;
  PlannerStatistics stats;
  std::optional<PlannerStatus> invalid;
  std::optional<InformedEllipsoid> ellipse_p, ellipse_r;
  std::vector<int> p_dims, r_dims;
  std::vector<int> wrap_dims;
  Eigen::VectorXd goal_unwrapped;
  /// Shortcut copy of the best path (improved mode), its cost and its prismatic/revolute parts.
  std::vector<Eigen::VectorXd> short_path;
  double short_cost = std::numeric_limits<double>::infinity(), short_p = 0, short_r = 0;
  double reported_cost = std::numeric_limits<double>::infinity();
  double cpu_time_s = 0;          ///< thread CPU time accumulated over solve() calls
  ShortPath shortest, candidate;  ///< shortest path so far; newest tree path being shortened
  std::vector<std::pair<int, int>> bisection_queue;  ///< edgeValid's work list (reused)

  void init(const PlanningProblem& p) {
    problem = p;
    const int n = problem.space.dim();
    if (n <= 0 || problem.space.upper.size() != n || problem.start.size() != n ||
        problem.goal.size() != n || static_cast<int>(problem.space.prismatic.size()) != n ||
        static_cast<int>(problem.space.wraps.size()) != n)
      throw std::invalid_argument("Bi2RrtStar::setup: inconsistent problem dimensions");
    if (!problem.is_valid) throw std::invalid_argument("Bi2RrtStar::setup: no validity check");
    rng.seed(params.seed);
    for (int i = 0; i < n; ++i) {
      (problem.space.prismatic[static_cast<std::size_t>(i)] ? p_dims : r_dims).push_back(i);
      if (problem.space.wraps[static_cast<std::size_t>(i)]) wrap_dims.push_back(i);
    }
    if (!params.improved) {
      // faithful: no angle wrap
      std::fill(problem.space.wraps.begin(), problem.space.wraps.end(), false);
      wrap_dims.clear();
    }
    for (int t = 0; t < 2; ++t) {
      trees[static_cast<std::size_t>(t)].nodes.clear();
      trees[static_cast<std::size_t>(t)].cloud.nodes = &trees[static_cast<std::size_t>(t)].nodes;
      trees[static_cast<std::size_t>(t)].index.reset();
    }
    Eigen::VectorXd s = problem.start, g = problem.goal;
    problem.space.normalize(s);
    problem.space.normalize(g);
    if (!problem.space.inBounds(s) || !problem.is_valid(s))
      invalid = PlannerStatus::InvalidStart;
    else if (!problem.space.inBounds(g) || !problem.is_valid(g))
      invalid = PlannerStatus::InvalidGoal;
    addNode(0, s, -1);
    addNode(1, g, -1);
    goal_unwrapped = s + problem.space.difference(s, g);
    const auto part = [&](const std::vector<int>& dims, const Eigen::VectorXd& q) {
      Eigen::VectorXd v(static_cast<Eigen::Index>(dims.size()));
      for (std::size_t i = 0; i < dims.size(); ++i) v[static_cast<Eigen::Index>(i)] = q[dims[i]];
      return v;
    };
    if (!p_dims.empty()) ellipse_p.emplace(part(p_dims, s), part(p_dims, goal_unwrapped));
    if (!r_dims.empty()) ellipse_r.emplace(part(r_dims, s), part(r_dims, goal_unwrapped));
    best_cost = std::numeric_limits<double>::infinity();
    stats.best_cost = best_cost;
    stats.tree_cost = best_cost;
  }

  int addNode(int t, const Eigen::VectorXd& q, int parent) {
    Tree& tree = trees[static_cast<std::size_t>(t)];
    Node node;
    node.q = q;
    node.parent = parent;
    if (parent >= 0) {
      Node& par = tree.nodes[static_cast<std::size_t>(parent)];
      std::tie(node.edge_p, node.edge_r) = problem.space.edgeCost(par.q, q);
      node.cost_p = par.cost_p + node.edge_p;
      node.cost_r = par.cost_r + node.edge_r;
    }
    tree.nodes.push_back(std::move(node));
    const int id = static_cast<int>(tree.nodes.size()) - 1;
    if (parent >= 0) tree.nodes[static_cast<std::size_t>(parent)].children.push_back(id);
    if (params.improved) {
      if (!tree.index)
        tree.index = std::make_unique<KdIndex>(problem.space.dim(), tree.cloud,
                                               nanoflann::KDTreeSingleIndexAdaptorParams(16));
      else
        tree.index->addPoints(static_cast<std::size_t>(id), static_cast<std::size_t>(id));
    }
    ++stats.nodes;
    return id;
  }

  // ---- neighbours -------------------------------------------------------------------------

  /// k nearest (true distance, index), ascending; the k-d tree queries every wrap shift.
  std::vector<std::pair<double, int>> kNearest(int t, const Eigen::VectorXd& q, std::size_t k) {
    const Tree& tree = trees[static_cast<std::size_t>(t)];
    std::vector<std::pair<double, int>> out;
    k = std::min(k, tree.nodes.size());
    if (!params.improved || !tree.index) {
      out.reserve(tree.nodes.size());
      for (std::size_t i = 0; i < tree.nodes.size(); ++i)
        out.emplace_back(problem.space.distance(q, tree.nodes[i].q), static_cast<int>(i));
      std::partial_sort(out.begin(), out.begin() + static_cast<long>(k), out.end());
      out.resize(k);
      return out;
    }
    const std::size_t shifts = std::size_t{1} << std::min<std::size_t>(wrap_dims.size(), 3);
    std::vector<std::size_t> idx(k);
    std::vector<double> d2(k);
    Eigen::VectorXd query(q.size());
    for (std::size_t s = 0; s < shifts; ++s) {
      query = q;
      for (std::size_t w = 0; w < wrap_dims.size() && w < 3; ++w) {
        if (!(s & (std::size_t{1} << w))) continue;
        const int d = wrap_dims[w];
        const double range = problem.space.upper[d] - problem.space.lower[d];
        query[d] += q[d] > 0.5 * (problem.space.upper[d] + problem.space.lower[d]) ? -range : range;
      }
      nanoflann::KNNResultSet<double, std::size_t> result(k);
      result.init(idx.data(), d2.data());
      tree.index->findNeighbors(result, query.data(), nanoflann::SearchParams());
      for (std::size_t i = 0; i < result.size(); ++i) {
        const int id = static_cast<int>(idx[i]);
        if (std::none_of(out.begin(), out.end(), [&](const auto& p) { return p.second == id; }))
          out.emplace_back(problem.space.distance(q, tree.nodes[idx[i]].q), id);
      }
    }
    std::sort(out.begin(), out.end());
    if (out.size() > k) out.resize(k);
    return out;
  }

  int nearest(int t, const Eigen::VectorXd& q) { return kNearest(t, q, 1).front().second; }

  /// Near nodes of q in the order the best-parent search tries them.
  std::vector<int> nearNodes(int t, const Eigen::VectorXd& q) {
    const Tree& tree = trees[static_cast<std::size_t>(t)];
    std::vector<std::pair<double, int>> near;
    if (params.improved) {
      const double d = problem.space.dim();
      const double n = static_cast<double>(tree.nodes.size());
      const auto k = static_cast<std::size_t>(
          std::ceil(std::numbers::e * (1.0 + 1.0 / d) * std::log(n + 1.0)));
      near = kNearest(t, q, std::max<std::size_t>(k, 1));
      for (auto& [dist, id] : near) dist += tree.nodes[static_cast<std::size_t>(id)].cost();
    } else {
      near = kNearest(t, q, static_cast<std::size_t>(params.max_near));
      std::erase_if(near, [&](const auto& p) { return p.first > params.near_radius; });
      for (auto& [dist, id] : near) dist = tree.nodes[static_cast<std::size_t>(id)].cost();
    }
    std::sort(near.begin(), near.end());
    std::vector<int> ids;
    ids.reserve(near.size());
    for (const auto& p : near) ids.push_back(p.second);
    return ids;
  }

  // ---- local planning ---------------------------------------------------------------------

  /// The problem's validity check, counted.
  bool valid(const Eigen::VectorXd& q) {
    ++stats.validity_checks;
    return problem.is_valid(q);
  }

  /// Interior points s / steps, s = 1 .. steps - 1, of every edge are checked (the end points
  /// are the caller's); in bisection order when asked, else from the start. `refine` divides the
  /// resolution: shortcuts check their edges finer, because a straight shortcut past an obstacle
  /// can graze it between two samples at the tree's resolution (found by the validator at 5x
  /// finer, docs/plan.md).
  bool edgeValid(const Eigen::VectorXd& from, const Eigen::VectorXd& to, int refine = 1) {
    const double d = problem.space.distance(from, to);
    const int steps = static_cast<int>(std::ceil(d * refine / problem.edge_resolution));
    if (params.motion_culling && problem.edge_valid) {
      std::int64_t checks = 0;
      const bool ok = problem.edge_valid(from, to, steps, checks);
      stats.validity_checks += static_cast<long>(checks);
      return ok;
    }
    const auto valid_at = [&](int s) {
      return valid(problem.space.interpolate(from, to, static_cast<double>(s) / steps));
    };
    if (!params.bisection_edge_check) {
      for (int s = 1; s < steps; ++s)
        if (!valid_at(s)) return false;
      return true;
    }
    // breadth-first over the open intervals (lo, hi): each interior index exactly once
    bisection_queue.clear();
    bisection_queue.emplace_back(0, steps);
    for (std::size_t head = 0; head < bisection_queue.size(); ++head) {
      const auto [lo, hi] = bisection_queue[head];
      if (hi - lo < 2) continue;
      const int mid = lo + (hi - lo) / 2;
      if (!valid_at(mid)) return false;
      bisection_queue.emplace_back(lo, mid);
      bisection_queue.emplace_back(mid, hi);
    }
    return true;
  }

  /// Extension step now: the long first-solution step until a path exists (improved,
  /// unconstrained), the normal step afterwards.
  double currentStep() const {
    if (best < 0 && params.first_solution_step > 0 && !problem.constrained())
      return params.first_solution_step;
    return params.step;
  }

  /// Algorithm 9.
  Extension extend(int t, int from, const Eigen::VectorXd& target) {
    Extension ext;
    ext.parent = from;
    Eigen::VectorXd q_nn =
        trees[static_cast<std::size_t>(t)].nodes[static_cast<std::size_t>(from)].q;
    const double step_length = currentStep();
    for (int step = 0; step < params.max_extension_steps; ++step) {
      const double d = problem.space.distance(q_nn, target);
      if (d < 1e-12) {
        ext.state = ExtState::Reached;
        break;
      }
      const bool at_target = d <= step_length;
      Eigen::VectorXd q_new =
          at_target ? target : problem.space.interpolate(q_nn, target, step_length / d);
      if (problem.constrained() && (params.improved || !at_target)) {
        if (!problem.project(q_new)) break;
        problem.space.normalize(q_new);
      }
      // isConfigValid: limits, backprojection, divergence, collision and task bounds, edge
      if (!problem.space.inBounds(q_new)) break;
      if (problem.space.distance(q_new, q_nn) < 1e-9) break;
      const double d_new = problem.space.distance(q_new, target);
      if (d_new >= d) break;
      if (!valid(q_new) || !edgeValid(q_nn, q_new)) break;
      ext.segments.push_back(q_new);
      ext.state = ExtState::Progress;
      q_nn = q_new;
      if (d_new < 1e-9) {
        ext.state = ExtState::Reached;
        break;
      }
    }
    return ext;
  }

  int insert(int t, const Extension& ext) {
    int parent = ext.parent;
    for (const Eigen::VectorXd& q : ext.segments) parent = addNode(t, q, parent);
    return parent;
  }

  // ---- optimization -----------------------------------------------------------------------

  void propagate(Tree& tree, int id) {
    for (int c : tree.nodes[static_cast<std::size_t>(id)].children) {
      Node& child = tree.nodes[static_cast<std::size_t>(c)];
      const Node& par = tree.nodes[static_cast<std::size_t>(id)];
      child.cost_p = par.cost_p + child.edge_p;
      child.cost_r = par.cost_r + child.edge_r;
      propagate(tree, c);
    }
  }

  void rewire(int t, int last) {
    Tree& tree = trees[static_cast<std::size_t>(t)];
    const Eigen::VectorXd q_last = tree.nodes[static_cast<std::size_t>(last)].q;
    for (int n : nearNodes(t, q_last)) {
      if (n == last || n == tree.nodes[static_cast<std::size_t>(last)].parent || n == 0 ||
          tree.nodes[static_cast<std::size_t>(n)].parent < 0)
        continue;
      const auto [ep, er] =
          problem.space.edgeCost(q_last, tree.nodes[static_cast<std::size_t>(n)].q);
      const double via = tree.nodes[static_cast<std::size_t>(last)].cost() + ep + er;
      if (via >= tree.nodes[static_cast<std::size_t>(n)].cost() - 1e-12) continue;
      if (!edgeValid(q_last, tree.nodes[static_cast<std::size_t>(n)].q)) continue;
      Node& node = tree.nodes[static_cast<std::size_t>(n)];
      auto& siblings = tree.nodes[static_cast<std::size_t>(node.parent)].children;
      std::erase(siblings, n);
      node.parent = last;
      node.edge_p = ep;
      node.edge_r = er;
      node.cost_p = tree.nodes[static_cast<std::size_t>(last)].cost_p + ep;
      node.cost_r = tree.nodes[static_cast<std::size_t>(last)].cost_r + er;
      tree.nodes[static_cast<std::size_t>(last)].children.push_back(n);
      propagate(tree, n);  // recursive cost update
    }
  }

  void updateSolution(double now) {
    for (std::size_t i = 0; i < connections.size(); ++i) {
      const Node& n0 = trees[0].nodes[static_cast<std::size_t>(connections[i].n0)];
      const Node& n1 = trees[1].nodes[static_cast<std::size_t>(connections[i].n1)];
      const auto [ep, er] = problem.space.edgeCost(n0.q, n1.q);
      const double p = n0.cost_p + n1.cost_p + ep, r = n0.cost_r + n1.cost_r + er;
      if (p + r < best_cost - 1e-12) {
        if (best < 0) {
          stats.first_solution_s = now;
          stats.first_solution_iteration = stats.iterations;
          stats.first_solution_checks = stats.validity_checks;
        }
        best = static_cast<int>(i);
        best_cost = p + r;
        best_p = p;
        best_r = r;
      } else if (static_cast<int>(i) == best) {
        best_cost = p + r, best_p = p, best_r = r;
      }
    }
    stats.tree_cost = best_cost;
    if (params.shortcut && best >= 0 && best_cost < short_cost - 1e-12) adoptTreePath();
    report(now);
  }

  /// Record the best cost (tree or shortcut path) when it improved.
  void report(double now) {
    const double c = std::min(best_cost, short_cost);
    if (c < reported_cost - 1e-12) {
      reported_cost = c;
      stats.cost_history.emplace_back(now, c);
    }
    stats.best_cost = c;
  }

  /// Prismatic and revolute length of the bound the informed ellipsoids use.
  std::pair<double, double> informedBound() const {
    if (short_cost < best_cost) return {short_p, short_r};
    return {best_p, best_r};
  }

  // ---- shortcutting (improved) ------------------------------------------------------------
  /// Shortcut edges are checked at 1/10 of the edge resolution (twice as fine as the validator).
  static constexpr int kShortcutRefine = 10;

  std::vector<Eigen::VectorXd> treePath() const {
    std::vector<Eigen::VectorXd> out;
    if (best < 0) return out;
    const Connection& c = connections[static_cast<std::size_t>(best)];
    for (int n = c.n0; n >= 0; n = trees[0].nodes[static_cast<std::size_t>(n)].parent)
      out.push_back(trees[0].nodes[static_cast<std::size_t>(n)].q);
    std::reverse(out.begin(), out.end());
    for (int n = c.n1; n >= 0; n = trees[1].nodes[static_cast<std::size_t>(n)].parent) {
      const Eigen::VectorXd& q = trees[1].nodes[static_cast<std::size_t>(n)].q;
      if (problem.space.distance(out.back(), q) > 1e-12) out.push_back(q);
    }
    return out;
  }

  void assign(ShortPath& sp, std::vector<Eigen::VectorXd> path) const {
    sp.q = std::move(path);
    sp.p = sp.r = 0;
    for (std::size_t i = 1; i < sp.q.size(); ++i) {
      const auto [ep, er] = problem.space.edgeCost(sp.q[i - 1], sp.q[i]);
      sp.p += ep, sp.r += er;
    }
  }

  void publishShortPath() {
    short_path = shortest.q;
    short_cost = shortest.cost(), short_p = shortest.p, short_r = shortest.r;
  }

  /// A new best tree path: shorten a copy of it next to the current shortest path (it may lie
  /// in a better homotopy class than that one).
  void adoptTreePath() {
    assign(candidate, treePath());
    if (candidate.cost() < shortest.cost()) {
      shortest = candidate;
      publishShortPath();
    }
  }

  double edgeCostSum(const Eigen::VectorXd& x, const Eigen::VectorXd& y) const {
    const auto [p, r] = problem.space.edgeCost(x, y);
    return p + r;
  }

  std::vector<double> arcLengths(const std::vector<Eigen::VectorXd>& q) const {
    std::vector<double> arc(q.size(), 0.0);
    for (std::size_t i = 1; i < q.size(); ++i)
      arc[i] = arc[i - 1] + problem.space.distance(q[i - 1], q[i]);
    return arc;
  }

  /// One random shortcut: two points on the path (uniform in arc length), joined straight when
  /// that is cheaper and every new edge is valid. True when the path got shorter.
  bool tryShortcut(ShortPath& sp) {
    const std::vector<Eigen::VectorXd>& path = sp.q;
    const std::size_t m = path.size();
    if (m < 3) return false;
    const std::vector<double> arc = arcLengths(path);
    std::uniform_real_distribution<double> u(0.0, arc.back());
    double s1 = u(rng), s2 = u(rng);
    if (s1 > s2) std::swap(s1, s2);
    const auto locate = [&](double s) {
      const auto i = static_cast<std::size_t>(
          std::max<long>(0, std::upper_bound(arc.begin(), arc.end(), s) - arc.begin() - 1));
      return std::min(i, m - 2);
    };
    const std::size_t i = locate(s1), j = locate(s2);
    if (i == j) return false;
    const auto point = [&](std::size_t k, double s) {
      const double len = arc[k + 1] - arc[k];
      const double t = len > 0 ? std::clamp((s - arc[k]) / len, 0.0, 1.0) : 0.0;
      return problem.space.interpolate(path[k], path[k + 1], t);
    };
    const Eigen::VectorXd qa = point(i, s1), qb = point(j, s2);
    double old_cost = edgeCostSum(qa, path[i + 1]) + edgeCostSum(path[j], qb);
    for (std::size_t k = i + 1; k < j; ++k) old_cost += edgeCostSum(path[k], path[k + 1]);
    if (edgeCostSum(qa, qb) >= old_cost - 1e-9) return false;
    if (!valid(qa) || !valid(qb) || !edgeValid(qa, qb, kShortcutRefine) ||
        !edgeValid(path[i], qa, kShortcutRefine) || !edgeValid(qb, path[j + 1], kShortcutRefine))
      return false;
    std::vector<Eigen::VectorXd> out(path.begin(), path.begin() + static_cast<long>(i) + 1);
    if (problem.space.distance(out.back(), qa) > 1e-9) out.push_back(qa);
    if (problem.space.distance(qb, path[j + 1]) > 1e-9) out.push_back(qb);
    out.insert(out.end(), path.begin() + static_cast<long>(j) + 1, path.end());
    assign(sp, std::move(out));
    ++stats.shortcuts;
    return true;
  }

  /// Partial shortcut (one coordinate): between two waypoints, coordinate d moves linearly in
  /// arc length while the others keep their values; removes the detours of single joints.
  bool tryPartialShortcut(ShortPath& sp) {
    const std::size_t m = sp.q.size();
    if (m < 3) return false;
    std::uniform_int_distribution<std::size_t> pick(0, m - 1);
    std::size_t i = pick(rng), j = pick(rng);
    if (i > j) std::swap(i, j);
    if (j < i + 2) return false;
    std::uniform_int_distribution<int> dim(0, problem.space.dim() - 1);
    const int d = dim(rng);
    const std::vector<double> arc = arcLengths(sp.q);
    const double span = arc[j] - arc[i];
    if (span <= 0) return false;
    const double delta = problem.space.difference(sp.q[i], sp.q[j])[d];
    std::vector<Eigen::VectorXd> out = sp.q;
    for (std::size_t k = i + 1; k < j; ++k) {
      out[k][d] = sp.q[i][d] + delta * (arc[k] - arc[i]) / span;
      problem.space.normalize(out[k]);
    }
    double old_cost = 0, new_cost = 0;
    for (std::size_t k = i; k < j; ++k) {
      old_cost += edgeCostSum(sp.q[k], sp.q[k + 1]);
      new_cost += edgeCostSum(out[k], out[k + 1]);
    }
    if (new_cost >= old_cost - 1e-9) return false;
    for (std::size_t k = i + 1; k < j; ++k)
      if (!problem.space.inBounds(out[k]) || !valid(out[k])) return false;
    for (std::size_t k = i; k < j; ++k)
      if (!edgeValid(out[k], out[k + 1], kShortcutRefine)) return false;
    assign(sp, std::move(out));
    ++stats.shortcuts;
    return true;
  }

  void refineShortcut(double now) {
    if (shortest.q.empty()) return;
    std::uniform_int_distribution<int> coin(0, 1);
    for (int k = 0; k < params.shortcut_attempts; ++k) {
      // alternate between the shortest path and the newest tree path while it is worse
      ShortPath& sp = !candidate.q.empty() && k % 2 == 1 ? candidate : shortest;
      if (coin(rng) ? tryShortcut(sp) : tryPartialShortcut(sp)) {
        if (&sp == &candidate && candidate.cost() < shortest.cost()) shortest = candidate;
      }
    }
    if (shortest.cost() < short_cost - 1e-12) {
      publishShortPath();
      report(now);
    }
  }

  void addConnection(int t, int node_t, int node_other) {
    connections.push_back(t == 0 ? Connection{node_t, node_other} : Connection{node_other, node_t});
  }

  // ---- sampling (Algorithm 8) -------------------------------------------------------------

  Eigen::VectorXd uniformSample() {
    const int n = problem.space.dim();
    Eigen::VectorXd q(n);
    for (int i = 0; i < n; ++i) {
      std::uniform_real_distribution<double> u(problem.space.lower[i], problem.space.upper[i]);
      q[i] = u(rng);
    }
    return q;
  }

  Eigen::VectorXd sample() {
    if (!params.bidirectional) {
      std::uniform_real_distribution<double> u(0.0, 1.0);
      if (u(rng) < params.goal_bias) return trees[1].nodes[0].q;
    }
    if (best >= 0 && params.informed) {
      const bool uniform = params.improved;
      const auto [bound_p, bound_r] = informedBound();
      for (int attempt = 0; attempt < 200; ++attempt) {
        Eigen::VectorXd q(problem.space.dim());
        if (ellipse_p) {
          const Eigen::VectorXd s = ellipse_p->sample(bound_p, rng, uniform);
          for (std::size_t i = 0; i < p_dims.size(); ++i)
            q[p_dims[i]] = s[static_cast<Eigen::Index>(i)];
        }
        if (ellipse_r) {
          const Eigen::VectorXd s = ellipse_r->sample(bound_r, rng, uniform);
          for (std::size_t i = 0; i < r_dims.size(); ++i)
            q[r_dims[i]] = s[static_cast<Eigen::Index>(i)];
        }
        problem.space.normalize(q);
        if (problem.space.inBounds(q)) return q;
      }
    }
    return uniformSample();
  }

  // ---- Algorithm 7 ------------------------------------------------------------------------

  void iterate(const std::function<double()>& clock) {
    ++stats.iterations;
    if (params.shortcut && params.shortcut_period > 0 &&
        stats.iterations % params.shortcut_period == 0)
      refineShortcut(clock());
    const Eigen::VectorXd q_rand = sample();
    const bool solved = best >= 0;
    const bool optimize = params.optimize && (params.optimize_before_solution || solved);
    Extension chosen;
    std::vector<int> near;
    const bool skip_nn = params.improved && optimize;  // the near set contains the nearest node
    if (!skip_nn) chosen = extend(a, nearest(a, q_rand), q_rand);
    const bool best_parent_on_failure = solved || params.best_parent_before_solution;
    if (params.optimize &&
        (optimize || (chosen.state == ExtState::Failed && best_parent_on_failure))) {
      near = nearNodes(a, q_rand);
      for (int n : near) {  // bestParentSearch: cheapest near node that makes progress
        Extension e = extend(a, n, q_rand);
        if (e.state != ExtState::Failed) {
          chosen = std::move(e);
          break;
        }
      }
    }
    if (chosen.state == ExtState::Failed) {
      if (params.bidirectional) std::swap(a, b);
      return;
    }
    const int last = insert(a, chosen);
    if (optimize) rewire(a, last);
    const Eigen::VectorXd q_last =
        trees[static_cast<std::size_t>(a)].nodes[static_cast<std::size_t>(last)].q;
    if (params.bidirectional) {
      // connect (greedy): extend T_b towards T_a.last
      const Extension c = extend(b, nearest(b, q_last), q_last);
      if (c.state != ExtState::Failed || c.parent >= 0) {
        const int last_b = c.state == ExtState::Failed ? -1 : insert(b, c);
        if (c.state == ExtState::Reached) addConnection(a, last, last_b < 0 ? c.parent : last_b);
      }
    } else {
      const Eigen::VectorXd& goal = trees[1].nodes[0].q;
      if (problem.space.distance(q_last, goal) <= params.step && edgeValid(q_last, goal))
        addConnection(0, last, 0);
    }
    updateSolution(clock());
    if (params.bidirectional) std::swap(a, b);
  }
};

Bi2RrtStar::Bi2RrtStar(Bi2RrtStarParams params) : params_(params) {}
Bi2RrtStar::~Bi2RrtStar() = default;
Bi2RrtStar::Bi2RrtStar(Bi2RrtStar&&) noexcept = default;
Bi2RrtStar& Bi2RrtStar::operator=(Bi2RrtStar&&) noexcept = default;

void Bi2RrtStar::setup(const PlanningProblem& problem) {
  impl_ = std::make_unique<Impl>();
  impl_->params = params_;
  impl_->init(problem);
}

PlannerStatus Bi2RrtStar::solve(const TerminationCondition& stop) {
  if (!impl_) throw std::logic_error("Bi2RrtStar::solve: call setup() first");
  if (impl_->invalid) return *impl_->invalid;
  const auto t0 = std::chrono::steady_clock::now();
  const double base = impl_->stats.solve_time_s;
  const std::function<double()> clock = [&] {
    return base + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const double cpu0 = threadCpuSeconds(), cpu_base = impl_->cpu_time_s;
  while (!stop()) {
    impl_->iterate(clock);
    if (impl_->best >= 0 && impl_->stats.first_solution_cpu_s < 0)
      impl_->stats.first_solution_cpu_s = cpu_base + threadCpuSeconds() - cpu0;
  }
  impl_->cpu_time_s = cpu_base + threadCpuSeconds() - cpu0;
  impl_->stats.solve_time_s =
      base + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return impl_->best >= 0 ? PlannerStatus::Solved : PlannerStatus::Timeout;
}

void Bi2RrtStar::clear() {
  impl_.reset();
}

bool Bi2RrtStar::hasSolution() const {
  return impl_ && impl_->best >= 0;
}

std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> Bi2RrtStar::treeEdges(int tree) const {
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> edges;
  if (!impl_ || tree < 0 || tree > 1) return edges;
  const auto& nodes = impl_->trees[static_cast<std::size_t>(tree)].nodes;
  for (const Node& n : nodes)
    if (n.parent >= 0) edges.emplace_back(nodes[static_cast<std::size_t>(n.parent)].q, n.q);
  return edges;
}

std::vector<Eigen::VectorXd> Bi2RrtStar::path() const {
  if (!hasSolution()) return {};
  if (impl_->short_cost < impl_->best_cost) return impl_->short_path;
  return impl_->treePath();
}

const PlannerStatistics& Bi2RrtStar::statistics() const {
  static const PlannerStatistics empty{};
  return impl_ ? impl_->stats : empty;
}

}  // namespace mobimo::plan
