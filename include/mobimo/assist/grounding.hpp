#pragma once
// Grounding: from a lifted domain and problem to a propositional task, instantiating only what is
// reachable under delete relaxation.
//
// Every action schema becomes a Datalog-like rule whose body is the positive part of its (relaxed)
// precondition, every conditional/universal effect a rule over the reached action instance and its
// condition; a semi-naive fixpoint over the reached atoms, layer by layer, instantiates exactly
// the actions whose relaxed preconditions become reachable (Helmert 2009, "Concise finite-domain
// representations for PDDL planning tasks", section 6, without the rule decomposition). Negative
// conditions, disjunctions and universal conditions are ignored for reachability
// (over-approximation) and evaluated exactly when the reachable actions are instantiated; their
// preconditions are then compiled into conjunctions of literals (one ground action per disjunct).
// Atoms that can never become true are simplified away, static predicates are evaluated against the
// initial state.
//
// Derived predicates: every `:derived` rule is grounded like an action whose precondition is the
// rule's body and whose effect adds the head (zero cost); the resulting instances become
// GroundAxioms, evaluated in every state by AxiomEvaluator.
//
// With `stop_at_goal_layer` the fixpoint stops as soon as the goal is relaxed-reachable (plus
// `extra_layers`); the result is a restriction of the full task (every plan of it is a plan of the
// full task), which keeps grounding small when the goal is near the initial state.
#include <cstdint>
#include <string>
#include <vector>

#include "mobimo/assist/pddl.hpp"

namespace mobimo::assist {

/// A conditional effect of a ground action: when all `condition_pos` are true and all
/// `condition_neg` false (in the state before the action), delete `del` and add `add`.
struct GroundEffect {
  std::vector<int> condition_pos;
  std::vector<int> condition_neg;
  std::vector<int> add;
  std::vector<int> del;
};

/// A ground action: applicable when all `pre_pos` are true and all `pre_neg` are false.
struct GroundAction {
  int schema = -1;        ///< index into Domain::actions; -1 for the artificial goal actions
  std::vector<int> args;  ///< objects, dim schema parameters
  std::string name;       ///< "(schema arg ...)"
  double cost = 1.0;
  std::vector<int> pre_pos;
  std::vector<int> pre_neg;
  std::vector<GroundEffect> effects;  ///< the unconditional one (if any) first
};

/// A ground derived-predicate rule: `head` holds when all `body_pos` are true and all `body_neg`
/// false. One rule per disjunct of the lifted body; `stratum` orders the evaluation.
struct GroundAxiom {
  int head = -1;
  std::vector<int> body_pos;
  std::vector<int> body_neg;
  int stratum = 1;
};

/// Options of ground().
struct GroundingOptions {
  bool stop_at_goal_layer = false;  ///< stop the fixpoint once the goal is relaxed-reachable
  int extra_layers = 0;     ///< layers to add after the goal layer (with stop_at_goal_layer)
  bool instantiate = true;  ///< false: only explore (stats filled, no atoms or actions)
  /// Invariant pruning: drop actions whose preconditions contain a pair of atoms that is never
  /// true together (h^2 mutexes, Haslum & Geffner 2000); tasks without derived predicates and
  /// with at most `mutex_max_atoms` atoms.
  bool mutex_pruning = true;
  int mutex_max_atoms = 6000;
};

/// Sizes and timing of a grounding.
struct GroundingStats {
  int layers = 0;  ///< relaxed layers explored
  bool goal_relaxed_reachable = false;
  bool complete = true;          ///< false when stopped at the goal layer before the fixpoint
  std::int64_t join_steps = 0;   ///< candidate atoms tried during instantiation
  int action_instances = 0;      ///< reachable (schema, arguments) pairs
  int mutex_pairs = -1;          ///< unreachable atom pairs found (-1: mutexes not computed)
  int mutex_pruned_actions = 0;  ///< actions dropped for mutex preconditions
  double mutex_ms = 0.0;
  double ms = 0.0;  ///< total grounding time (mutexes included)
};

/// A propositional planning task. Atom ids index `atoms`; states are sets of atom ids.
/// When the goal is a disjunction (e.g. an existential goal) it is compiled into an artificial
/// atom reached by zero-cost goal actions (schema -1), which plans must not print.
/// Atoms whose predicate index is domain->predicates.size() + f are auxiliary "object fluent f has
/// a value" atoms: `(exists (?v) (= (f args) ?v))` compiles to one literal instead of one disjunct
/// per value.
struct GroundTask {
  const Domain* domain = nullptr;    ///< not owned: must outlive the task
  const Problem* problem = nullptr;  ///< not owned: must outlive the task
  std::vector<GroundAtom> atoms;     ///< predicate -1 marks the artificial goal atom
  std::vector<GroundAction> actions;
  std::vector<GroundAxiom> axioms;  ///< sorted by stratum; empty without `:derived`
  std::vector<int> derived_atoms;   ///< heads of the axioms (sorted): never set by actions
  std::vector<int> init;            ///< atoms true initially (sorted; derived atoms not included)
  std::vector<int> goal_pos;        ///< atoms that must be true in a goal state
  std::vector<int> goal_neg;        ///< atoms that must be false in a goal state
  bool goal_impossible = false;     ///< the goal simplified to false (unreachable atoms)
  bool unit_cost = true;            ///< all real actions cost 1
  /// h^2 mutexes (when computed, see GroundingOptions::mutex_pruning): row p holds bit q when the
  /// reachable atoms p and q are never true together. Empty when not computed. The landmark
  /// graph's reasonable orders use it.
  std::vector<std::uint64_t> mutex_rows;
  GroundingStats stats;

  int numAtoms() const { return static_cast<int>(atoms.size()); }
  int numActions() const { return static_cast<int>(actions.size()); }
  /// Number of actions excluding the artificial goal actions.
  int numRealActions() const;
  std::string atomName(int atom) const;
  /// Atoms p and q are never true together in a reachable state (false when not computed).
  bool mutex(int p, int q) const;
};

/// Evaluates the derived atoms of a packed state (bit i = atom i): clears them and computes the
/// stratified least fixpoint of `task.axioms`, stratum by stratum, each by counting unsatisfied
/// positive body atoms (linear in the size of the rules). Holds a reference: `task` must outlive
/// it; allocates nothing after construction.
class AxiomEvaluator {
 public:
  explicit AxiomEvaluator(const GroundTask& task);
  bool empty() const { return task_.axioms.empty(); }
  void evaluate(std::uint64_t* state);

 private:
  const GroundTask& task_;
  std::vector<int> stratum_begin_;             // axioms of stratum k: [begin[k], begin[k+1])
  std::vector<int> trigger_begin_, triggers_;  // atom -> axioms of its own stratum using it
  std::vector<int> atom_stratum_;              // 0 for basic atoms
  std::vector<int> unsatisfied_;               // -1: blocked in this state
  std::vector<int> queue_;
};

/// True when the goal of `problem` is reachable under delete relaxation (lifted exploration that
/// stops at the goal layer; no instantiation, cheap on large problems).
bool goalRelaxedReachable(const Domain& domain, const Problem& problem);

/// Ground `problem` of `domain`. Throws std::invalid_argument when a formula is too large to
/// compile (more than 100000 disjuncts).
GroundTask ground(const Domain& domain, const Problem& problem,
                  const GroundingOptions& options = {});

}  // namespace mobimo::assist
