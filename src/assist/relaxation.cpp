// Delete-relaxation heuristics (see relaxation.hpp).
#include "mobimo/assist/relaxation.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace mobimo::assist {

RelaxationHeuristic::RelaxationHeuristic(const GroundTask& task) : task_(task) {
  const std::size_t na = static_cast<std::size_t>(task.numAtoms());
  std::vector<std::vector<int>> pre_of(na);
  op_pre_begin_.push_back(0);
  op_add_begin_.push_back(0);
  for (std::size_t ai = 0; ai < task.actions.size(); ++ai) {
    const GroundAction& a = task.actions[ai];
    for (const GroundEffect& e : a.effects) {
      if (e.add.empty()) continue;
      const int op = static_cast<int>(op_action_.size());
      op_action_.push_back(static_cast<int>(ai));
      op_cost_.push_back(a.cost);
      std::vector<int> pre = a.pre_pos;
      pre.insert(pre.end(), e.condition_pos.begin(), e.condition_pos.end());
      std::sort(pre.begin(), pre.end());
      pre.erase(std::unique(pre.begin(), pre.end()), pre.end());
      for (const int p : pre) pre_of[static_cast<std::size_t>(p)].push_back(op);
      if (pre.empty()) no_pre_ops_.push_back(op);
      op_pre_.insert(op_pre_.end(), pre.begin(), pre.end());
      op_pre_begin_.push_back(static_cast<int>(op_pre_.size()));
      op_add_.insert(op_add_.end(), e.add.begin(), e.add.end());
      op_add_begin_.push_back(static_cast<int>(op_add_.size()));
    }
  }
  // derived-predicate rules: zero-cost operators (their negative bodies relaxed away like
  // negative preconditions); their ids follow the actions'
  for (std::size_t xi = 0; xi < task.axioms.size(); ++xi) {
    const GroundAxiom& ax = task.axioms[xi];
    const int op = static_cast<int>(op_action_.size());
    op_action_.push_back(static_cast<int>(task.actions.size() + xi));
    op_cost_.push_back(0.0);
    for (const int p : ax.body_pos) pre_of[static_cast<std::size_t>(p)].push_back(op);
    if (ax.body_pos.empty()) no_pre_ops_.push_back(op);
    op_pre_.insert(op_pre_.end(), ax.body_pos.begin(), ax.body_pos.end());
    op_pre_begin_.push_back(static_cast<int>(op_pre_.size()));
    op_add_.push_back(ax.head);
    op_add_begin_.push_back(static_cast<int>(op_add_.size()));
  }
  pre_of_begin_.push_back(0);
  for (const auto& list : pre_of) {
    pre_of_.insert(pre_of_.end(), list.begin(), list.end());
    pre_of_begin_.push_back(static_cast<int>(pre_of_.size()));
  }
  add_of_begin_.push_back(0);
  {
    std::vector<std::vector<int>> add_of(na);
    for (std::size_t op = 0; op < op_action_.size(); ++op) {
      for (int k = op_add_begin_[op]; k < op_add_begin_[op + 1]; ++k) {
        add_of[static_cast<std::size_t>(op_add_[static_cast<std::size_t>(k)])].push_back(
            static_cast<int>(op));
      }
    }
    for (const auto& list : add_of) {
      add_of_.insert(add_of_.end(), list.begin(), list.end());
      add_of_begin_.push_back(static_cast<int>(add_of_.size()));
    }
  }
  {
    const std::size_t units = task.actions.size() + task.axioms.size();
    std::vector<std::vector<int>> ops_of(units);
    for (std::size_t op = 0; op < op_action_.size(); ++op) {
      ops_of[static_cast<std::size_t>(op_action_[op])].push_back(static_cast<int>(op));
    }
    ops_of_begin_.push_back(0);
    for (const auto& list : ops_of) {
      ops_of_.insert(ops_of_.end(), list.begin(), list.end());
      ops_of_begin_.push_back(static_cast<int>(ops_of_.size()));
    }
  }
  op_supporter_.assign(op_action_.size(), -1);
  integral_task_costs_ = std::all_of(op_cost_.begin(), op_cost_.end(), [](double c) {
    return c >= 0 && c == std::floor(c) && c < 1e6;
  });
  const std::size_t units = task.actions.size() + task.axioms.size();
  action_cost_.assign(units, 0.0);
  zone_.assign(na, 0);
  reached_.assign(na, 0);
  cost_.assign(na, kInfinity);
  supporter_.assign(na, -1);
  unsatisfied_.assign(op_action_.size(), 0);
  op_acc_.assign(op_action_.size(), 0.0);
  action_marked_.assign(units, 0);
  atom_marked_.assign(na, 0);
}

double RelaxationHeuristic::explore(StateWords state, bool additive, bool full,
                                    const double* action_costs) {
  const std::size_t na = cost_.size();
  const std::size_t nops = op_action_.size();
  // raw pointers into the buffers: the loops below store through double and int pointers,
  // which otherwise makes the compiler reload every vector's data pointer after each store
  double* const cost = cost_.data();
  int* const supporter = supporter_.data();
  int* const unsatisfied = unsatisfied_.data();
  double* const op_acc = op_acc_.data();
  int* const op_supporter = op_supporter_.data();
  char* const atom_marked = atom_marked_.data();
  const int* const pre_begin = op_pre_begin_.data();
  const int* const pre_of_begin = pre_of_begin_.data();
  const int* const pre_of = pre_of_.data();
  const int* const add_begin = op_add_begin_.data();
  const int* const add = op_add_.data();
  const int* const op_action = op_action_.data();
  const double* const op_cost = op_cost_.data();
  std::fill(cost, cost + na, kInfinity);
  std::fill(supporter, supporter + na, -1);
  for (std::size_t op = 0; op < nops; ++op) unsatisfied[op] = pre_begin[op + 1] - pre_begin[op];
  std::fill(op_acc, op_acc + nops, 0.0);
  heap_.clear();
  // integer costs (unit or integral task costs; not LM-cut's reduced costs): FIFO buckets
  // instead of the binary heap (Dial's algorithm)
  bool buckets = false;
  if (action_costs == nullptr) {
    buckets = integral_task_costs_;
  } else if (action_costs != action_cost_.data()) {
    if (action_costs != checked_costs_) {
      checked_costs_ = action_costs;
      checked_integral_ = true;
      for (std::size_t a = 0; a < action_cost_.size(); ++a) {
        const double c = action_costs[a];
        checked_integral_ = checked_integral_ && c >= 0 && c == std::floor(c) && c < 1e6;
      }
    }
    buckets = checked_integral_;
  }
  for (auto& b : buckets_) b.clear();
  std::size_t bucket_min = 0;
  std::size_t bucket_count = 0;
  const auto greater = std::greater<>{};
  auto push = [&](double c, int atom) {
    if (buckets && c < kMaxBucket) {
      const auto k = static_cast<std::size_t>(c);
      if (k >= buckets_.size()) buckets_.resize(k + 1);
      buckets_[k].push_back(atom);
      bucket_min = std::min(bucket_min, k);
      ++bucket_count;
      return;
    }
    heap_.emplace_back(c, atom);
    std::push_heap(heap_.begin(), heap_.end(), greater);
  };
  // smallest (cost, atom): buckets hold every cost below kMaxBucket, the heap the rest
  auto pop = [&]() -> std::pair<double, int> {
    if (bucket_count > 0) {
      while (buckets_[bucket_min].empty()) ++bucket_min;
      const int atom = buckets_[bucket_min].back();
      buckets_[bucket_min].pop_back();
      --bucket_count;
      return {static_cast<double>(bucket_min), atom};
    }
    std::pop_heap(heap_.begin(), heap_.end(), greater);
    const auto top = heap_.back();
    heap_.pop_back();
    return top;
  };
  for (std::size_t p = 0; p < na; ++p) {
    if (testBit(state, static_cast<int>(p))) {
      cost[p] = 0.0;
      push(0.0, static_cast<int>(p));
    }
  }
  auto fire = [&](std::size_t op) {
    const double c = op_acc[op] + (action_costs != nullptr
                                       ? action_costs[static_cast<std::size_t>(op_action[op])]
                                       : op_cost[op]);
    for (int k = add_begin[op]; k < add_begin[op + 1]; ++k) {
      const auto q = static_cast<std::size_t>(add[k]);
      if (c < cost[q]) {
        cost[q] = c;
        supporter[q] = static_cast<int>(op);
        push(c, static_cast<int>(q));
      }
    }
  };
  for (const int op : no_pre_ops_) fire(static_cast<std::size_t>(op));
  // goals still to be reached (stop early once all are popped)
  std::size_t goals_left = task_.goal_pos.size();
  for (const int g : task_.goal_pos) atom_marked[static_cast<std::size_t>(g)] = 1;
  while ((bucket_count > 0 || !heap_.empty()) && (full || goals_left > 0)) {
    const auto [c, p] = pop();
    const auto pu = static_cast<std::size_t>(p);
    if (c > cost[pu]) continue;
    if (atom_marked[pu] != 0) {
      atom_marked[pu] = 0;
      --goals_left;
    }
    for (int k = pre_of_begin[pu]; k < pre_of_begin[pu + 1]; ++k) {
      const auto op = static_cast<std::size_t>(pre_of[k]);
      op_acc[op] = additive ? op_acc[op] + c : std::max(op_acc[op], c);
      if (--unsatisfied[op] == 0) {
        op_supporter[op] = p;  // popped last: the precondition with the largest cost
        fire(op);
      }
    }
  }
  for (const int g : task_.goal_pos) atom_marked[static_cast<std::size_t>(g)] = 0;
  double h = 0.0;
  for (const int g : task_.goal_pos) {
    const double c = cost[static_cast<std::size_t>(g)];
    if (c == kInfinity) return kInfinity;
    h = additive ? h + c : std::max(h, c);
  }
  return h;
}

double RelaxationHeuristic::hMax(StateWords state) {
  return explore(state, false, false, nullptr);
}

double RelaxationHeuristic::hAdd(StateWords state) {
  return explore(state, true, false, nullptr);
}

void RelaxationHeuristic::lowerCosts(const std::vector<int>& reduced) {
  heap_.clear();
  const auto greater = std::greater<>{};
  auto fire = [&](std::size_t op) {
    const double c = op_acc_[op] + lmCutOpCost(op);
    for (int k = op_add_begin_[op]; k < op_add_begin_[op + 1]; ++k) {
      const auto q = static_cast<std::size_t>(op_add_[static_cast<std::size_t>(k)]);
      if (c < cost_[q]) {
        cost_[q] = c;
        supporter_[q] = static_cast<int>(op);
        heap_.emplace_back(c, static_cast<int>(q));
        std::push_heap(heap_.begin(), heap_.end(), greater);
      }
    }
  };
  for (const int a : reduced) {
    const auto au = static_cast<std::size_t>(a);
    for (int k = ops_of_begin_[au]; k < ops_of_begin_[au + 1]; ++k) {
      const auto op = static_cast<std::size_t>(ops_of_[static_cast<std::size_t>(k)]);
      if (opReached(op)) fire(op);
    }
  }
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), greater);
    const auto [c, p] = heap_.back();
    heap_.pop_back();
    const auto pu = static_cast<std::size_t>(p);
    if (c > cost_[pu]) continue;
    // only operators supported by p can get cheaper: the others' costliest precondition stays
    for (int k = pre_of_begin_[pu]; k < pre_of_begin_[pu + 1]; ++k) {
      const auto op = static_cast<std::size_t>(pre_of_[static_cast<std::size_t>(k)]);
      if (op_supporter_[op] != p || !opReached(op)) continue;
      // the costliest precondition, ties to the highest atom (the one a fresh exploration pops
      // last: its heap orders by cost, then atom)
      int best = p;
      for (int j = op_pre_begin_[op]; j < op_pre_begin_[op + 1]; ++j) {
        const int q = op_pre_[static_cast<std::size_t>(j)];
        const double cq = cost_[static_cast<std::size_t>(q)];
        const double cb = cost_[static_cast<std::size_t>(best)];
        if (cq > cb || (cq == cb && q > best)) best = q;
      }
      op_supporter_[op] = best;
      op_acc_[op] = cost_[static_cast<std::size_t>(best)];
      fire(op);
    }
  }
}

double RelaxationHeuristic::hLmCut(StateWords state) {
  const std::size_t units = task_.actions.size() + task_.axioms.size();
  for (std::size_t a = 0; a < task_.actions.size(); ++a) action_cost_[a] = task_.actions[a].cost;
  for (std::size_t a = task_.actions.size(); a < units; ++a) action_cost_[a] = 0.0;
  double h = 0.0;
  // the first exploration in full, then after each cut only the costs the cut lowered are
  // propagated (lowerCosts). The first uses the binary heap, which orders ties by atom, so that
  // the supporters lowerCosts picks (ties to the highest atom) are those a fresh exploration
  // would pick: the cuts, and the values, are those of recomputing h_max after every cut.
  std::fill(op_supporter_.begin(), op_supporter_.end(), -1);
  if (explore(state, false, true, action_cost_.data()) == kInfinity) return kInfinity;
  while (true) {
    double hmax = 0.0;
    for (const int g : task_.goal_pos) hmax = std::max(hmax, cost_[static_cast<std::size_t>(g)]);
    if (hmax == 0.0) return h;
    // goal zone: atoms from which a goal is reached through zero-cost justification edges
    std::fill(zone_.begin(), zone_.end(), 0);
    stack_.clear();
    // several goals: each goal's max-supporting chain; treat all goal atoms with maximal cost as
    // the zone roots of an artificial zero-cost goal operator (its supporter is the costliest goal)
    int goal_root = -1;
    for (const int g : task_.goal_pos) {
      if (goal_root < 0 ||
          cost_[static_cast<std::size_t>(g)] > cost_[static_cast<std::size_t>(goal_root)]) {
        goal_root = g;
      }
    }
    zone_[static_cast<std::size_t>(goal_root)] = 1;
    stack_.push_back(goal_root);
    while (!stack_.empty()) {
      const auto q = static_cast<std::size_t>(stack_.back());
      stack_.pop_back();
      for (int k = add_of_begin_[q]; k < add_of_begin_[q + 1]; ++k) {
        const auto op = static_cast<std::size_t>(add_of_[static_cast<std::size_t>(k)]);
        const int sup = op_supporter_[op];
        if (!opReached(op)) continue;
        if (action_cost_[static_cast<std::size_t>(op_action_[op])] != 0.0) continue;
        if (sup < 0 || zone_[static_cast<std::size_t>(sup)] != 0) continue;
        zone_[static_cast<std::size_t>(sup)] = 1;
        stack_.push_back(sup);
      }
    }
    // forward from the state without entering the zone; operators crossing into it form the cut
    std::fill(reached_.begin(), reached_.end(), 0);
    stack_.clear();
    const std::size_t na = cost_.size();
    for (std::size_t p = 0; p < na; ++p) {
      if (testBit(state, static_cast<int>(p)) && zone_[p] == 0) {
        reached_[p] = 1;
        stack_.push_back(static_cast<int>(p));
      }
    }
    cut_.clear();
    auto visitOp = [&](std::size_t op) {
      for (int k = op_add_begin_[op]; k < op_add_begin_[op + 1]; ++k) {
        const auto q = static_cast<std::size_t>(op_add_[static_cast<std::size_t>(k)]);
        if (zone_[q] != 0) {
          cut_.push_back(static_cast<int>(op));
        } else if (reached_[q] == 0) {
          reached_[q] = 1;
          stack_.push_back(static_cast<int>(q));
        }
      }
    };
    for (const int op : no_pre_ops_) visitOp(static_cast<std::size_t>(op));
    while (!stack_.empty()) {
      const auto p = static_cast<std::size_t>(stack_.back());
      stack_.pop_back();
      for (int k = pre_of_begin_[p]; k < pre_of_begin_[p + 1]; ++k) {
        const auto op = static_cast<std::size_t>(pre_of_[static_cast<std::size_t>(k)]);
        if (op_supporter_[op] == static_cast<int>(p) && opReached(op)) visitOp(op);
      }
    }
    if (cut_.empty()) return h;  // cannot happen for a finite h_max > 0; be safe
    double m = kInfinity;
    for (const int op : cut_) {
      m = std::min(
          m, action_cost_[static_cast<std::size_t>(op_action_[static_cast<std::size_t>(op)])]);
    }
    if (m <= 0.0)
      return h;  // a zero-cost cut (e.g. a rule without preconditions): stop, admissible
    h += m;
    // reduce each action of the landmark once (its operators share the cost)
    reduced_.clear();
    for (const int op : cut_) {
      const auto a = static_cast<std::size_t>(op_action_[static_cast<std::size_t>(op)]);
      if (action_marked_[a] != 0) continue;
      action_marked_[a] = 1;
      action_cost_[a] -= m;
      reduced_.push_back(static_cast<int>(a));
    }
    for (const int a : reduced_) action_marked_[static_cast<std::size_t>(a)] = 0;
    lowerCosts(reduced_);
  }
}

double RelaxationHeuristic::hFf(StateWords state, std::vector<int>* preferred,
                                const double* action_costs) {
  if (preferred != nullptr) preferred->clear();
  if (explore(state, true, false, action_costs) == kInfinity) return kInfinity;
  double h = 0.0;
  stack_.clear();
  marked_actions_.clear();
  for (const int g : task_.goal_pos) stack_.push_back(g);
  touched_.clear();
  while (!stack_.empty()) {
    const auto p = static_cast<std::size_t>(stack_.back());
    stack_.pop_back();
    if (atom_marked_[p] != 0) continue;
    atom_marked_[p] = 1;
    touched_.push_back(static_cast<int>(p));
    const int op = supporter_[p];
    if (op < 0) continue;  // true in the state
    const auto opu = static_cast<std::size_t>(op);
    const auto a = static_cast<std::size_t>(op_action_[opu]);
    if (action_marked_[a] == 0) {
      action_marked_[a] = 1;
      marked_actions_.push_back(static_cast<int>(a));
      if (a < task_.actions.size()) {  // rules cost nothing
        h += action_costs != nullptr ? action_costs[a] : task_.actions[a].cost;
      }
    }
    for (int k = op_pre_begin_[opu]; k < op_pre_begin_[opu + 1]; ++k) {
      stack_.push_back(op_pre_[static_cast<std::size_t>(k)]);
    }
  }
  for (const int p : touched_) atom_marked_[static_cast<std::size_t>(p)] = 0;
  for (const int a : marked_actions_) {
    action_marked_[static_cast<std::size_t>(a)] = 0;
    if (preferred == nullptr || static_cast<std::size_t>(a) >= task_.actions.size()) continue;
    const GroundAction& ga = task_.actions[static_cast<std::size_t>(a)];
    const bool applicable = std::all_of(ga.pre_pos.begin(), ga.pre_pos.end(),
                                        [&](int q) { return testBit(state, q); }) &&
                            std::none_of(ga.pre_neg.begin(), ga.pre_neg.end(),
                                         [&](int q) { return testBit(state, q); });
    if (applicable) preferred->push_back(a);
  }
  return h;
}

bool goalRelaxedReachable(const GroundTask& task) {
  if (task.goal_impossible) return false;
  std::vector<std::uint64_t> words((static_cast<std::size_t>(task.numAtoms()) + 63) / 64, 0);
  for (const int p : task.init)
    words[static_cast<std::size_t>(p) >> 6U] |= 1ULL << (static_cast<unsigned>(p) & 63U);
  RelaxationHeuristic h(task);
  return h.hMax(words.data()) != RelaxationHeuristic::kInfinity;
}

}  // namespace mobimo::assist
