#pragma once
// Delete relaxation on a ground task: h_max (admissible, Bonet & Geffner 2001), LM-cut
// (admissible, Helmert & Domshlak 2009), h_add and h_FF
// (Hoffmann & Nebel 2001, relaxed plan extracted from h_add best supporters), and relaxed goal
// reachability. One workspace per thread; evaluations allocate nothing after the first call.
#include <cstdint>
#include <limits>
#include <vector>

#include "mobimo/assist/grounding.hpp"

namespace mobimo::assist {

/// A state of a ground task: bit i set when atom i is true; dim (numAtoms + 63) / 64 words.
using StateWords = const std::uint64_t*;

inline bool testBit(StateWords s, int atom) {
  return ((s[static_cast<unsigned>(atom) >> 6U] >> (static_cast<unsigned>(atom) & 63U)) & 1U) != 0;
}

/// Relaxed exploration over the unary operators (one per action effect) of a task.
/// Holds a reference: `task` must outlive it.
class RelaxationHeuristic {
 public:
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();

  explicit RelaxationHeuristic(const GroundTask& task);

  /// h_max: max over goals of the max-cost of relaxed paths; kInfinity for relaxed dead ends.
  double hMax(StateWords state);
  /// LM-cut (Helmert & Domshlak 2009): admissible, dominates h_max. Operators of one action share
  /// its cost (conditional effects), which keeps the landmarks' cost partitioning admissible.
  double hLmCut(StateWords state);
  /// h_add: sum of the additive costs of the goals; kInfinity for relaxed dead ends.
  double hAdd(StateWords state);
  /// h_FF: cost of a relaxed plan; fills `preferred` (if given) with the relaxed plan's actions
  /// applicable in `state` (helpful actions). kInfinity for relaxed dead ends.
  /// `action_costs` (dim actions + axioms, optional) replaces the actions' costs, e.g. unit
  /// costs (LAMA's cost type "one") or cost + 1 ("plusone").
  double hFf(StateWords state, std::vector<int>* preferred = nullptr,
             const double* action_costs = nullptr);
  /// Relaxed costs of every atom from the last evaluation (dim task.numAtoms()).
  const std::vector<double>& atomCosts() const { return cost_; }

 private:
  // Dijkstra-like relaxed exploration; `full` explores everything (not only up to the goals);
  // `action_costs` (dim actions, optional) replaces the actions' costs
  double explore(StateWords state, bool additive, bool full, const double* action_costs);
  bool opReached(std::size_t op) const { return unsatisfied_[op] == 0; }
  // LM-cut: after the costs of `reduced` actions dropped, lower the h_max costs that depend on
  // them (Dijkstra from the reduced operators only, as Fast Downward's incremental exploration)
  void lowerCosts(const std::vector<int>& reduced);
  // LM-cut: operator cost with the current reduced action costs
  double lmCutOpCost(std::size_t op) const {
    return action_cost_[static_cast<std::size_t>(op_action_[op])];
  }

  const GroundTask& task_;
  // unary operators in flat storage
  std::vector<int> op_action_;
  std::vector<double> op_cost_;
  std::vector<int> op_pre_begin_, op_pre_;  // CSR
  std::vector<int> op_add_begin_, op_add_;  // CSR
  std::vector<int> pre_of_begin_, pre_of_;  // atom -> operators having it as precondition
  std::vector<int> no_pre_ops_;
  std::vector<int> add_of_begin_, add_of_;  // atom -> operators adding it
  std::vector<int> ops_of_begin_, ops_of_;  // action (or rule) -> its operators
  // workspace
  std::vector<double> cost_;
  std::vector<int> supporter_;
  std::vector<int> unsatisfied_;
  std::vector<double> op_acc_;
  std::vector<std::pair<double, int>> heap_;
  static constexpr double kMaxBucket = 1 << 16;
  std::vector<std::vector<int>> buckets_;  // Dial's buckets for integer costs
  bool integral_task_costs_ = false;
  const double* checked_costs_ = nullptr;  // last cost vector checked for integrality
  bool checked_integral_ = false;
  std::vector<char> action_marked_;
  std::vector<char> atom_marked_;
  std::vector<int> stack_;
  std::vector<int> marked_actions_;
  std::vector<int> touched_;
  std::vector<int> op_supporter_;
  std::vector<double> action_cost_;
  std::vector<char> zone_;
  std::vector<char> reached_;
  std::vector<int> cut_;
  std::vector<int> reduced_;  // LM-cut: actions whose cost the last cut lowered
};

/// True when the goal of `task` is reachable from its initial state under delete relaxation.
bool goalRelaxedReachable(const GroundTask& task);

}  // namespace mobimo::assist
