// Fact landmarks by label propagation and the landmark-count heuristic (see landmarks.hpp).
#include "mobimo/assist/landmarks.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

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

// Per landmark: atoms every achiever adds besides it (its unconditional adds and those of the
// effect adding the landmark), and atoms every achiever deletes. Empty without achievers.
struct AchieverEffects {
  std::vector<int> adds;
  std::vector<int> dels;
};

AchieverEffects sharedAchieverEffects(const GroundTask& task, const std::vector<int>& achievers,
                                      int atom) {
  AchieverEffects shared;
  bool first = true;
  std::vector<int> adds;
  std::vector<int> dels;
  for (const int a : achievers) {
    const GroundAction& ga = task.actions[static_cast<std::size_t>(a)];
    adds.clear();
    dels.clear();
    for (const GroundEffect& e : ga.effects) {
      const bool unconditional = e.condition_pos.empty() && e.condition_neg.empty();
      const bool adds_atom = std::find(e.add.begin(), e.add.end(), atom) != e.add.end();
      if (!unconditional && !adds_atom) continue;
      adds.insert(adds.end(), e.add.begin(), e.add.end());
      dels.insert(dels.end(), e.del.begin(), e.del.end());
    }
    std::sort(adds.begin(), adds.end());
    adds.erase(std::unique(adds.begin(), adds.end()), adds.end());
    std::sort(dels.begin(), dels.end());
    dels.erase(std::unique(dels.begin(), dels.end()), dels.end());
    if (first) {
      shared.adds = adds;
      shared.dels = dels;
      first = false;
    } else {
      shared.adds = sortedIntersection(shared.adds, adds);
      shared.dels = sortedIntersection(shared.dels, dels);
    }
    if (shared.adds.empty() && shared.dels.empty()) break;
  }
  return shared;
}

// Achieving `a` is impossible while `b` holds (Hoffmann, Porteous & Sebastia 2004): a and b are
// mutex, every achiever of a also adds an atom mutex with b, or every achiever of a deletes b.
bool interferes(const GroundTask& task, int a, int b, const AchieverEffects& achieving_a) {
  if (task.mutex(a, b)) return true;
  for (const int e : achieving_a.adds) {
    if (e != a && e != b && task.mutex(e, b)) return true;
  }
  return std::binary_search(achieving_a.dels.begin(), achieving_a.dels.end(), b);
}

void collectNaturalAncestors(const LandmarkGraph& g, int lm, std::vector<char>& mark,
                             std::vector<int>& out) {
  for (const int p : g.parents[static_cast<std::size_t>(lm)]) {
    if (mark[static_cast<std::size_t>(p)] != 0) continue;
    mark[static_cast<std::size_t>(p)] = 1;
    out.push_back(p);
    collectNaturalAncestors(g, p, mark, out);
  }
}

// Approximate reasonable orders (Hoffmann et al. 2004, as in LAMA): every landmark that
// interferes with a goal landmark is ordered before it; for any other landmark L, the natural
// parents (and their ancestors) of the landmarks L is greedy necessary for are ordered before L
// when they interfere with it. An existing natural order is not weakened.
void addReasonableOrders(const GroundTask& task, LandmarkGraph& g) {
  const auto n = static_cast<std::size_t>(g.size());
  std::vector<AchieverEffects> effects(n);
  for (std::size_t i = 0; i < n; ++i)
    effects[i] = sharedAchieverEffects(task, g.achievers[i], g.atoms[i]);
  std::vector<char> mark(n, 0);
  std::vector<int> candidates;
  for (std::size_t l = 0; l < n; ++l) {
    candidates.clear();
    std::fill(mark.begin(), mark.end(), 0);
    if (g.is_goal[l] != 0) {
      for (std::size_t o = 0; o < n; ++o) candidates.push_back(static_cast<int>(o));
    } else {
      for (const int child : g.gn_children[l]) {
        for (const int parent : g.parents[static_cast<std::size_t>(child)]) {
          if (static_cast<std::size_t>(parent) == l ||
              mark[static_cast<std::size_t>(parent)] != 0) {
            continue;
          }
          mark[static_cast<std::size_t>(parent)] = 1;
          candidates.push_back(parent);
          collectNaturalAncestors(g, parent, mark, candidates);
        }
      }
    }
    const auto& natural = g.parents[l];
    for (const int o : candidates) {
      const auto ou = static_cast<std::size_t>(o);
      if (ou == l || g.achievers[ou].empty()) continue;
      if (std::find(natural.begin(), natural.end(), o) != natural.end()) continue;
      if (!interferes(task, g.atoms[ou], g.atoms[l], effects[ou])) continue;
      g.reasonable_parents[l].push_back(o);
      ++g.reasonable_orders;
    }
  }
}

}  // namespace

LandmarkGraph findLandmarks(const GroundTask& task, const LandmarkOptions& options) {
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
  g.achievable.assign(all.size(), 0);
  for (std::size_t i = 0; i < all.size(); ++i) g.achievable[i] = g.achievers[i].empty() ? 0 : 1;
  for (const int head : task.derived_atoms) {
    const int j = g.of_atom[static_cast<std::size_t>(head)];
    if (j >= 0) g.achievable[static_cast<std::size_t>(j)] = 1;  // set by the rules
  }

  // Greedy-necessary orders: the preconditions shared by every relaxed-reachable operator that
  // adds p hold right before p first becomes true (p false initially).
  g.gn_parents.resize(all.size());
  g.gn_children.resize(all.size());
  {
    std::vector<std::vector<int>> shared(all.size());
    std::vector<char> seen(all.size(), 0);
    for (std::size_t o = 0; o < ops.size(); ++o) {
      if (unsatisfied[o] != 0) continue;  // never applicable in the relaxation
      for (const int p : ops[o].add) {
        const int j = g.of_atom[static_cast<std::size_t>(p)];
        if (j < 0) continue;
        const auto ju = static_cast<std::size_t>(j);
        if (seen[ju] == 0) {
          shared[ju] = ops[o].pre;
          seen[ju] = 1;
        } else {
          shared[ju] = sortedIntersection(shared[ju], ops[o].pre);
        }
      }
    }
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (test(init.data(), all[i])) continue;
      for (const int q : shared[i]) {
        const int j = g.of_atom[static_cast<std::size_t>(q)];
        if (j < 0 || q == all[i]) continue;
        g.gn_parents[i].push_back(j);
        g.gn_children[static_cast<std::size_t>(j)].push_back(static_cast<int>(i));
      }
    }
  }
  g.reasonable_parents.resize(all.size());
  if (options.reasonable_orders) addReasonableOrders(task, g);
  return g;
}

const char* toString(LandmarkProgression progression) {
  return progression == LandmarkProgression::Accepted ? "accepted" : "past-future";
}

LandmarkProgression parseLandmarkProgression(const std::string& name) {
  if (name == "accepted") return LandmarkProgression::Accepted;
  if (name == "past-future") return LandmarkProgression::PastFuture;
  throw std::invalid_argument("unknown landmark progression '" + name +
                              "' (choose past-future or accepted)");
}

LandmarkCountHeuristic::LandmarkCountHeuristic(const GroundTask& task, const LandmarkGraph& graph,
                                               LandmarkProgression progression)
    : task_(task),
      graph_(graph),
      progression_(progression),
      words_(std::max<std::size_t>(1, graph.words())),
      status_words_(progression == LandmarkProgression::PastFuture ? 2 * words_ : words_),
      achieves_(task.actions.size(), 0) {
  for (const auto& list : graph.achievers) {
    for (const int a : list) achieves_[static_cast<std::size_t>(a)] = 1;
  }
}

namespace {

bool bit(const std::uint64_t* v, std::size_t i) {
  return ((v[i >> 6U] >> (i & 63U)) & 1U) != 0;
}

void setBit(std::uint64_t* v, std::size_t i) {
  v[i >> 6U] |= 1ULL << (i & 63U);
}

}  // namespace

void LandmarkCountHeuristic::initial(const std::uint64_t* state, std::uint64_t* status) const {
  std::fill(status, status + status_words_, 0ULL);
  const auto n = static_cast<std::size_t>(graph_.size());
  if (progression_ == LandmarkProgression::Accepted) {
    for (std::size_t i = 0; i < n; ++i) {
      if (graph_.parents[i].empty() && test(state, graph_.atoms[i])) setBit(status, i);
    }
    return;
  }
  std::uint64_t* past = status;
  std::uint64_t* future = status + words_;
  const auto false_initially = [&](int parent) {
    return !test(state, graph_.atoms[static_cast<std::size_t>(parent)]);
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!test(state, graph_.atoms[i])) {
      setBit(future, i);
      continue;
    }
    setBit(past, i);
    // true initially but ordered after a landmark that is not: it has to be achieved again
    if (std::any_of(graph_.parents[i].begin(), graph_.parents[i].end(), false_initially) ||
        std::any_of(graph_.reasonable_parents[i].begin(), graph_.reasonable_parents[i].end(),
                    false_initially)) {
      setBit(future, i);
    }
  }
}

void LandmarkCountHeuristic::progress(const std::uint64_t* parent_status,
                                      const std::uint64_t* parent_state, const std::uint64_t* state,
                                      std::uint64_t* status) const {
  const auto n = static_cast<std::size_t>(graph_.size());
  std::copy(parent_status, parent_status + words_, status);
  if (progression_ == LandmarkProgression::Accepted) {
    for (std::size_t i = 0; i < n; ++i) {
      if (bit(parent_status, i) || !test(state, graph_.atoms[i])) continue;
      const bool ready =
          std::all_of(graph_.parents[i].begin(), graph_.parents[i].end(),
                      [&](int j) { return bit(parent_status, static_cast<std::size_t>(j)); });
      if (ready) setBit(status, i);
    }
    return;
  }
  const std::uint64_t* parent_future = parent_status + words_;
  std::uint64_t* past = status;
  std::uint64_t* future = status + words_;
  std::fill(future, future + words_, 0ULL);
  for (std::size_t i = 0; i < n; ++i) {
    const bool now = test(state, graph_.atoms[i]);
    if (now) setBit(past, i);
    // future stays future unless this transition made it true
    if (bit(parent_future, i) && (!now || test(parent_state, graph_.atoms[i]))) setBit(future, i);
    if (graph_.is_goal[i] != 0 && !now) setBit(future, i);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (bit(future, i) || graph_.gn_children[i].empty() || test(state, graph_.atoms[i])) continue;
    // needed again: greedy necessary for a landmark not reached yet
    for (const int c : graph_.gn_children[i]) {
      if (!bit(past, static_cast<std::size_t>(c))) {
        setBit(future, i);
        break;
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (const int r : graph_.reasonable_parents[i]) {
      if (!bit(past, static_cast<std::size_t>(r))) {
        setBit(future, i);
        break;
      }
    }
  }
}

bool LandmarkCountHeuristic::needed(const std::uint64_t* state, const std::uint64_t* status,
                                    std::size_t lm) const {
  if (progression_ == LandmarkProgression::Accepted) {
    const bool accepted = bit(status, lm);
    return !accepted || (graph_.is_goal[lm] != 0 && !test(state, graph_.atoms[lm]));
  }
  return bit(status + words_, lm);
}

double LandmarkCountHeuristic::value(const std::uint64_t* state, const std::uint64_t* status,
                                     bool unit) const {
  double h = 0.0;
  const auto n = static_cast<std::size_t>(graph_.size());
  const bool past_future = progression_ == LandmarkProgression::PastFuture;
  for (std::size_t i = 0; i < n; ++i) {
    if (!needed(state, status, i)) continue;
    h += unit ? 1.0 : graph_.min_cost[i] + 1.0;
    if (!past_future || graph_.achievable[i] != 0 || test(state, graph_.atoms[i])) continue;
    // a required landmark (not reached, a goal, or greedy necessary again; reasonable orders
    // are not required) that no action can make true again: no plan from here
    const bool reached = bit(status, i);
    bool required = !reached || graph_.is_goal[i] != 0;
    for (std::size_t k = 0; !required && k < graph_.gn_children[i].size(); ++k)
      required = !bit(status, static_cast<std::size_t>(graph_.gn_children[i][k]));
    if (required) return RelaxationHeuristic::kInfinity;
  }
  return h;
}

void LandmarkCountHeuristic::preferred(const std::uint64_t* state, const std::uint64_t* status,
                                       const std::vector<int>& applicable, std::vector<int>& out) {
  out.clear();
  const bool past_future = progression_ == LandmarkProgression::PastFuture;
  for (const int a : applicable) {
    if (achieves_[static_cast<std::size_t>(a)] == 0) continue;
    const GroundAction& ga = task_.actions[static_cast<std::size_t>(a)];
    bool useful = false;
    for (const GroundEffect& e : ga.effects) {
      for (const int p : e.add) {
        const int j = graph_.of_atom[static_cast<std::size_t>(p)];
        if (j < 0 || test(state, p)) continue;
        const auto ju = static_cast<std::size_t>(j);
        if (!needed(state, status, ju)) continue;
        if (past_future) {
          useful = true;
          continue;
        }
        // Accepted: only landmarks whose parents are accepted
        useful =
            useful || std::all_of(graph_.parents[ju].begin(), graph_.parents[ju].end(),
                                  [&](int k) { return bit(status, static_cast<std::size_t>(k)); });
      }
    }
    if (useful) out.push_back(a);
  }
}

}  // namespace mobimo::assist
