#pragma once
// Goals as actions (seed Section 6.2.2-6.2.3): the user chooses an action schema ("put the cup on
// the shelf"), then refines its parameters; the goal is the action's effect.
//
// A goal schema is an action whose goal parameters are the variables occurring in its add/assign
// effects (action parameters and universally quantified effect variables, e.g. the drink of
// `pour`), and whose goal is the conjunction of those effect atoms; parameters that occur in no
// effect (the source room of `move`, the furniture of `grasp`) do not change the goal and are left
// to the planner. A goal candidate is a binding of the goal parameters whose goal atoms are all
// reachable under delete relaxation from the current state and not all true already.
//
// Relaxed reachability is computed once per state as a set of atoms (relaxedReachableAtoms: a
// Datalog fixpoint over the positive parts of the action preconditions, each rule decomposed into
// binary joins with early projection, after Helmert 2009), so testing a candidate is a few hash
// look-ups; a conjunction of relaxed-reachable atoms is relaxed-reachable.
#include <memory>
#include <string>
#include <unordered_set>
#include <vector>

#include "mobimo/assist/pddl.hpp"
#include "mobimo/assist/references.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {

/// Atoms reachable from `state` under delete relaxation (including `state`). Ignores negative
/// preconditions other than inequalities, and disjunctive/universal conditions
/// (over-approximation, like goalRelaxedReachable).
std::vector<GroundAtom> relaxedReachableAtoms(const Domain& domain, const Problem& problem,
                                              const std::vector<GroundAtom>& state);

/// An action seen as a goal.
struct GoalSchema {
  int action = -1;              ///< index into Domain::actions
  std::vector<int> parameters;  ///< goal parameters: variable indices in the action's scope
  std::vector<int> effects;     ///< add/assign effects forming the goal (indices)
  std::string name;             ///< the action's name
};

/// One candidate goal: a schema and objects for its goal parameters.
struct GoalCandidate {
  int schema = -1;        ///< index into GoalAssistant::schemas()
  std::vector<int> args;  ///< objects, dim schemas()[schema].parameters.size()
  bool operator==(const GoalCandidate&) const = default;
};

/// Timing of the last state update.
struct AssistantStats {
  double explore_ms = 0.0;     ///< relaxed-reachable atom set
  double candidates_ms = 0.0;  ///< candidate enumeration
  int reachable_atoms = 0;
  int candidates = 0;
};

/// Candidate goals of a state, references, and goal problems for the planner.
/// Holds references: `domain` and `problem` must outlive it.
class GoalAssistant {
 public:
  GoalAssistant(const Domain& domain, const Problem& problem);

  const Domain& domain() const { return domain_; }
  const Problem& problem() const { return problem_; }
  const std::vector<GoalSchema>& schemas() const { return schemas_; }
  /// Feasible candidates of a schema in the current state.
  const std::vector<GoalCandidate>& candidates(int schema) const {
    return candidates_[static_cast<std::size_t>(schema)];
  }
  ReferenceIndex& references() { return references_; }
  const WorldState& state() const { return references_.state(); }
  const AssistantStats& stats() const { return stats_; }
  bool relaxedReachable(const GroundAtom& atom) const { return reachable_.count(atom) != 0; }

  /// Apply a state change (references mentioning changed objects are invalidated) and recompute
  /// the relaxed-reachable atoms and the candidates.
  void applyChange(const std::vector<GroundAtom>& added, const std::vector<GroundAtom>& removed);

  /// Goal atoms of a candidate.
  std::vector<GroundAtom> goalAtoms(const GoalCandidate& c) const;
  /// Text such as "(drop omnirob r1 couch-table)" with the goal parameters only.
  std::string candidateName(const GoalCandidate& c) const;
  /// `problem` with the current state as initial state and the goal "some candidate's goal atoms
  /// all hold" (a conjunction for one candidate, a disjunction of conjunctions for several).
  Problem goalProblem(const std::vector<GoalCandidate>& goals) const;
  /// Plan a goal set with planProblem on goalProblem(goals).
  PlanResult plan(const std::vector<GoalCandidate>& goals,
                  const PlannerOptions& options = {}) const;

 private:
  void update();

  const Domain& domain_;
  const Problem& problem_;
  std::vector<GoalSchema> schemas_;
  std::vector<std::vector<GoalCandidate>> candidates_;
  ReferenceIndex references_;
  std::unordered_set<GroundAtom, GroundAtomHash> reachable_;
  AssistantStats stats_;
};

}  // namespace mobimo::assist
