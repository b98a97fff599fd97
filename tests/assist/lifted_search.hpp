#pragma once
// Test oracle: uniform-cost search over the lifted state space (no grounding), by enumerating
// every typed argument tuple of every action in every state. Exponential; small problems only.
#include <functional>
#include <map>
#include <optional>
#include <queue>
#include <vector>

#include "mobimo/assist/plan_validator.hpp"

namespace mobimo::assist::testing {

/// Calls `f(action, args)` for every typed argument tuple of every action.
inline void forEachGroundAction(const LiftedModel& m,
                                const std::function<void(int, const std::vector<int>&)>& f) {
  const Domain& d = m.domain();
  for (std::size_t ai = 0; ai < d.actions.size(); ++ai) {
    const Action& a = d.actions[ai];
    std::vector<std::vector<int>> domains;
    for (int v = 0; v < a.num_parameters; ++v) {
      domains.push_back(m.candidates(a.variables[static_cast<std::size_t>(v)].types));
    }
    std::vector<int> args(static_cast<std::size_t>(a.num_parameters));
    const std::function<void(std::size_t)> rec = [&](std::size_t k) {
      if (k == args.size()) {
        f(static_cast<int>(ai), args);
        return;
      }
      for (const int o : domains[k]) {
        args[k] = o;
        rec(k + 1);
      }
    };
    rec(0);
  }
}

/// Optimal plan cost by uniform-cost search (Dijkstra; breadth-first for unit costs), or nullopt
/// when the goal is unreachable or more than `max_states` states were visited.
inline std::optional<double> optimalCost(const LiftedModel& m, std::size_t max_states = 200000) {
  using State = LiftedModel::State;
  std::map<State, double> best;
  using Entry = std::pair<double, State>;
  auto cmp = [](const Entry& a, const Entry& b) { return a.first > b.first; };
  std::priority_queue<Entry, std::vector<Entry>, decltype(cmp)> open(cmp);
  const State init = m.initialState();
  best[init] = 0.0;
  open.push({0.0, init});
  while (!open.empty()) {
    const auto [g, s] = open.top();
    open.pop();
    if (g > best[s]) continue;
    if (m.goalHolds(s)) return g;
    if (best.size() > max_states) return std::nullopt;
    forEachGroundAction(m, [&](int a, const std::vector<int>& args) {
      if (!m.isApplicable(s, a, args)) return;
      State t = m.apply(s, a, args);
      const double ng = g + m.cost(a, args);
      const auto it = best.find(t);
      if (it == best.end() || ng < it->second) {
        best[t] = ng;
        open.push({ng, std::move(t)});
      }
    });
  }
  return std::nullopt;
}

}  // namespace mobimo::assist::testing
