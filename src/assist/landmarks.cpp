// Fact landmarks by label propagation and the landmark-count heuristic (see landmarks.hpp).
#include "mobimo/assist/landmarks.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <iterator>
#include <limits>

#include "mobimo/assist/relaxation.hpp"

namespace mobimo::assist {

namespace {

// A unary relaxed operator: positive preconditions and the atoms it adds.
struct UnaryOp {
  std::vector<int> pre;
  std::vector<int> add;
};

std::vector<int> sortedUnion(const std::vector<int>& a, const std::vector<int>& b) {
  std::vector<int> out;
  out.reserve(a.size() + b.size());
  std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

std::vector<int> sortedIntersection(const std::vector<int>& a, const std::vector<int>& b) {
  std::vector<int> out;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

bool test(const std::uint64_t* s, int p) {
  return testBit(s, p);
}

}  // namespace

LandmarkGraph findLandmarks(const GroundTask& task) {
  LandmarkGraph g;
  const auto na = static_cast<std::size_t>(task.numAtoms());
  std::vector<UnaryOp> ops;
  for (const GroundAction& a : task.actions) {
    for (const GroundEffect& e : a.effects) {
      if (e.add.empty()) continue;
      UnaryOp op;
      op.pre = a.pre_pos;
      op.pre.insert(op.pre.end(), e.condition_pos.begin(), e.condition_pos.end());
      std::sort(op.pre.begin(), op.pre.end());
      op.pre.erase(std::unique(op.pre.begin(), op.pre.end()), op.pre.end());
      op.add = e.add;
      ops.push_back(std::move(op));
    }
  }
  for (const GroundAxiom& ax : task.axioms) ops.push_back({ax.body_pos, {ax.head}});
  std::vector<std::vector<int>> pre_of(na);
  for (std::size_t o = 0; o < ops.size(); ++o) {
    for (const int p : ops[o].pre)
      pre_of[static_cast<std::size_t>(p)].push_back(static_cast<int>(o));
  }
  // initial state with its derived atoms
  std::vector<std::uint64_t> init((na + 63) / 64 + 1, 0);
  for (const int p : task.init)
    init[static_cast<unsigned>(p) >> 6U] |= 1ULL << (static_cast<unsigned>(p) & 63U);
  AxiomEvaluator axioms(task);
  axioms.evaluate(init.data());

  std::vector<char> reached(na, 0);
  std::vector<char> fixed(na, 0);  // true initially: LM = {p} for good
  std::vector<std::vector<int>> lm(na);
  std::vector<int> unsatisfied(ops.size());
  std::deque<int> queue;  // operators to (re)process
  std::vector<char> queued(ops.size(), 0);
  for (std::size_t o = 0; o < ops.size(); ++o) {
    unsatisfied[o] = static_cast<int>(ops[o].pre.size());
    if (unsatisfied[o] == 0) {
      queue.push_back(static_cast<int>(o));
      queued[o] = 1;
    }
  }
  auto reach = [&](int p) {
    for (const int o : pre_of[static_cast<std::size_t>(p)]) {
      const auto ou = static_cast<std::size_t>(o);
      if (!reached[static_cast<std::size_t>(p)]) --unsatisfied[ou];
      if (unsatisfied[ou] == 0 && queued[ou] == 0) {
        queue.push_back(o);
        queued[ou] = 1;
      }
    }
  };
  for (std::size_t p = 0; p < na; ++p) {
    if (!test(init.data(), static_cast<int>(p))) continue;
    lm[p] = {static_cast<int>(p)};
    fixed[p] = 1;
    reach(static_cast<int>(p));
    reached[p] = 1;
  }
  while (!queue.empty()) {
    const auto o = static_cast<std::size_t>(queue.front());
    queue.pop_front();
    queued[o] = 0;
    std::vector<int> label;
    for (const int q : ops[o].pre) label = sortedUnion(label, lm[static_cast<std::size_t>(q)]);
    for (const int p : ops[o].add) {
      const auto pu = static_cast<std::size_t>(p);
      if (fixed[pu] != 0) continue;
      std::vector<int> mine = label;
      const auto at = std::lower_bound(mine.begin(), mine.end(), p);
      if (at == mine.end() || *at != p) mine.insert(at, p);
      if (reached[pu] == 0) {
        lm[pu] = std::move(mine);
        reach(p);
        reached[pu] = 1;
        continue;
      }
      std::vector<int> meet = sortedIntersection(lm[pu], mine);
      if (meet.size() == lm[pu].size()) continue;
      lm[pu] = std::move(meet);
      // a smaller label: the operators using p see a smaller union
      for (const int user : pre_of[pu]) {
        const auto uu = static_cast<std::size_t>(user);
        if (unsatisfied[uu] == 0 && queued[uu] == 0) {
          queue.push_back(user);
          queued[uu] = 1;
        }
      }
    }
  }
  std::vector<int> all;
  for (const int goal : task.goal_pos) {
    if (reached[static_cast<std::size_t>(goal)] == 0) {
      g.goal_unreachable = true;
      continue;
    }
    all = sortedUnion(all, lm[static_cast<std::size_t>(goal)]);
  }
  g.atoms = all;
  g.of_atom.assign(na, -1);
  for (std::size_t i = 0; i < all.size(); ++i)
    g.of_atom[static_cast<std::size_t>(all[i])] = static_cast<int>(i);
  g.parents.resize(all.size());
  g.is_goal.assign(all.size(), 0);
  g.min_cost.assign(all.size(), 0.0);
  g.achievers.resize(all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    for (const int q : lm[static_cast<std::size_t>(all[i])]) {
      const int j = g.of_atom[static_cast<std::size_t>(q)];
      if (q != all[i] && j >= 0) g.parents[i].push_back(j);
    }
  }
  for (const int goal : task.goal_pos) {
    const int j = g.of_atom[static_cast<std::size_t>(goal)];
    if (j >= 0) g.is_goal[static_cast<std::size_t>(j)] = 1;
  }
  std::vector<double> cheapest(all.size(), std::numeric_limits<double>::infinity());
  for (std::size_t ai = 0; ai < task.actions.size(); ++ai) {
    const GroundAction& a = task.actions[ai];
    for (const GroundEffect& e : a.effects) {
      for (const int p : e.add) {
        const int j = g.of_atom[static_cast<std::size_t>(p)];
        if (j < 0) continue;
        auto& list = g.achievers[static_cast<std::size_t>(j)];
        if (list.empty() || list.back() != static_cast<int>(ai))
          list.push_back(static_cast<int>(ai));
        cheapest[static_cast<std::size_t>(j)] =
            std::min(cheapest[static_cast<std::size_t>(j)], a.cost);
      }
    }
  }
  for (std::size_t i = 0; i < all.size(); ++i) {
    g.min_cost[i] = std::isfinite(cheapest[i]) ? cheapest[i] : 0.0;
  }
  return g;
}

LandmarkCountHeuristic::LandmarkCountHeuristic(const GroundTask& task, const LandmarkGraph& graph)
    : task_(task), graph_(graph), achieves_(task.actions.size(), 0) {
  for (const auto& list : graph.achievers) {
    for (const int a : list) achieves_[static_cast<std::size_t>(a)] = 1;
  }
}

void LandmarkCountHeuristic::initial(const std::uint64_t* state, std::uint64_t* accepted) const {
  std::fill(accepted, accepted + graph_.words(), 0ULL);
  for (int i = 0; i < graph_.size(); ++i) {
    const auto iu = static_cast<std::size_t>(i);
    if (graph_.parents[iu].empty() && test(state, graph_.atoms[iu])) {
      accepted[iu >> 6U] |= 1ULL << (iu & 63U);
    }
  }
}

void LandmarkCountHeuristic::progress(const std::uint64_t* parent_accepted,
                                      const std::uint64_t* state, std::uint64_t* accepted) const {
  std::copy(parent_accepted, parent_accepted + graph_.words(), accepted);
  for (int i = 0; i < graph_.size(); ++i) {
    const auto iu = static_cast<std::size_t>(i);
    if (((parent_accepted[iu >> 6U] >> (iu & 63U)) & 1U) != 0) continue;
    if (!test(state, graph_.atoms[iu])) continue;
    bool ready = true;
    for (const int j : graph_.parents[iu]) {
      const auto ju = static_cast<std::size_t>(j);
      if (((parent_accepted[ju >> 6U] >> (ju & 63U)) & 1U) == 0) {
        ready = false;
        break;
      }
    }
    if (ready) accepted[iu >> 6U] |= 1ULL << (iu & 63U);
  }
}

double LandmarkCountHeuristic::value(const std::uint64_t* state, const std::uint64_t* accepted,
                                     bool unit) const {
  double h = 0.0;
  for (int i = 0; i < graph_.size(); ++i) {
    const auto iu = static_cast<std::size_t>(i);
    const bool is_accepted = ((accepted[iu >> 6U] >> (iu & 63U)) & 1U) != 0;
    const bool needed = !is_accepted || (graph_.is_goal[iu] != 0 && !test(state, graph_.atoms[iu]));
    if (needed) h += unit ? 1.0 : graph_.min_cost[iu] + 1.0;
  }
  return h;
}

void LandmarkCountHeuristic::preferred(const std::uint64_t* state, const std::uint64_t* accepted,
                                       const std::vector<int>& applicable, std::vector<int>& out) {
  out.clear();
  for (const int a : applicable) {
    if (achieves_[static_cast<std::size_t>(a)] == 0) continue;
    const GroundAction& ga = task_.actions[static_cast<std::size_t>(a)];
    bool useful = false;
    for (const GroundEffect& e : ga.effects) {
      for (const int p : e.add) {
        const int j = graph_.of_atom[static_cast<std::size_t>(p)];
        if (j < 0 || test(state, p)) continue;
        const auto ju = static_cast<std::size_t>(j);
        const bool is_accepted = ((accepted[ju >> 6U] >> (ju & 63U)) & 1U) != 0;
        if (is_accepted && graph_.is_goal[ju] == 0) continue;
        bool ready = true;
        for (const int k : graph_.parents[ju]) {
          const auto ku = static_cast<std::size_t>(k);
          if (((accepted[ku >> 6U] >> (ku & 63U)) & 1U) == 0) {
            ready = false;
            break;
          }
        }
        useful = useful || ready;
      }
    }
    if (useful) out.push_back(a);
  }
}

}  // namespace mobimo::assist
