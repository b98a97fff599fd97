#pragma once
// Lifted PDDL semantics (states as sets of ground atoms, no grounding) and a plan validator that
// replays a plan step by step, checking every precondition and finally the goal.
//
// This is deliberately independent of the grounder and the search: it evaluates the parsed
// formulas directly, so it can check plans produced by them (and by other planners).
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "mobimo/assist/pddl.hpp"

namespace mobimo::assist {

/// Evaluates formulas and applies actions on explicit states for one domain and problem.
/// Holds references: `domain` and `problem` must outlive it.
class LiftedModel {
 public:
  using State = std::set<GroundAtom>;

  LiftedModel(const Domain& domain, const Problem& problem);

  const Domain& domain() const { return domain_; }
  const Problem& problem() const { return problem_; }
  /// The initial state, derived predicates included.
  State initialState() const;
  /// Recomputes the derived atoms of `state` from its basic atoms (stratified fixpoint of
  /// Domain::axioms, evaluated naively from the definition).
  void derive(State& state) const;
  /// Objects matching any of `types` (a variable's domain).
  std::vector<int> candidates(const std::vector<int>& types) const;
  /// Truth of `formula` in `state`; `binding` (dim variables.size(), -1 = unbound) gives the values
  /// of free variables and is used as scratch for quantified ones.
  bool holds(const State& state, const Formula& formula, const std::vector<Variable>& variables,
             std::vector<int>& binding) const;
  /// True when `args` (dim action.num_parameters) type-check and the precondition holds.
  bool isApplicable(const State& state, int action, const std::vector<int>& args) const;
  /// Successor state (PDDL semantics: conditions read the old state, deletes before adds;
  /// derived atoms recomputed).
  State apply(const State& state, int action, const std::vector<int>& args) const;
  /// Cost of the ground action (1 when the domain has no action costs).
  double cost(int action, const std::vector<int>& args) const;
  bool goalHolds(const State& state) const;
  /// Text of the first top-level conjunct of `formula` that is false (for messages).
  std::string firstFalseConjunct(const State& state, const Formula& formula,
                                 const std::vector<Variable>& variables,
                                 std::vector<int>& binding) const;

 private:
  void collectEffects(const State& state, const Action& action, const Effect& effect,
                      std::size_t forall_index, std::vector<int>& binding,
                      std::vector<GroundAtom>& adds, std::vector<GroundAtom>& deletes,
                      std::vector<GroundAtom>& clears) const;

  const Domain& domain_;
  const Problem& problem_;
  std::vector<std::vector<int>> by_type_;
};

/// One step of a plan file: `(action arg ...)`.
struct PlanStep {
  std::string action;
  std::vector<std::string> args;
  int line = 0;  ///< line in the plan file (1-based)
};

/// Parse a plan: one `(action args)` per line; `;` comments and blank lines are ignored.
/// Throws PddlError on malformed text (unbalanced parentheses).
std::vector<PlanStep> parsePlan(std::string_view text, const std::string& file = "<plan>");

/// Outcome of replaying a plan.
struct ValidationResult {
  bool valid = false;
  std::optional<int> failed_step;  ///< 0-based index of the failing step (none: goal failed)
  std::string reason;  ///< why it failed, e.g. "precondition (holding omnirob c1) is false"
  double cost = 0.0;   ///< cost of the steps applied
  int steps_applied = 0;
};

/// Replay `plan` from the initial state of `problem`: every step must name a known action with
/// objects of the right types and satisfy its precondition; the goal must hold at the end.
ValidationResult validatePlan(const Domain& domain, const Problem& problem,
                              const std::vector<PlanStep>& plan);

}  // namespace mobimo::assist
