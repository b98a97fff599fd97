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
// Relaxed reachability is computed once per state as a set of atoms (RelaxedExploration: a
// Datalog fixpoint over the positive parts of the action preconditions, each rule decomposed into
// binary joins with early projection after Helmert 2009, evaluated semi-naively: every derived
// tuple is joined once with the tuples derived before it, through hash indexes on the join keys),
// so testing a candidate is a hash look-up; a conjunction of relaxed-reachable atoms is
// relaxed-reachable. Candidates are enumerated once per state into flat arrays.
#include <cstddef>
#include <iterator>
#include <memory>
#include <span>
#include <string>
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

class RelaxedExploration;  // defined in goal_assistant.cpp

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

/// The feasible candidates of one schema, sorted by arguments, stored flat: row k holds the
/// objects of candidate k for the schema's goal parameters (dim width()).
class CandidateSet {
 public:
  int schema() const { return schema_; }
  std::size_t width() const { return width_; }
  std::size_t size() const { return width_ == 0 ? rows_ : data_.size() / width_; }
  bool empty() const { return size() == 0; }
  /// Objects of candidate k, dim width().
  std::span<const int> args(std::size_t k) const { return {data_.data() + k * width_, width_}; }
  int arg(std::size_t k, std::size_t p) const { return data_[k * width_ + p]; }
  /// Candidate k as a value (allocates; not for inner loops).
  GoalCandidate operator[](std::size_t k) const {
    const auto a = args(k);
    return {schema_, {a.begin(), a.end()}};
  }

  class iterator {
   public:
    using iterator_category = std::input_iterator_tag;
    using value_type = GoalCandidate;
    using difference_type = std::ptrdiff_t;
    using pointer = void;
    using reference = GoalCandidate;
    iterator(const CandidateSet* set, std::size_t k) : set_(set), k_(k) {}
    GoalCandidate operator*() const { return (*set_)[k_]; }
    iterator& operator++() {
      ++k_;
      return *this;
    }
    bool operator==(const iterator& o) const { return k_ == o.k_; }

   private:
    const CandidateSet* set_;
    std::size_t k_;
  };
  iterator begin() const { return {this, 0}; }
  iterator end() const { return {this, size()}; }

 private:
  friend class GoalAssistant;
  int schema_ = -1;
  std::size_t width_ = 0;
  std::size_t rows_ = 0;  ///< width 0: 1 when the (argument-free) goal is feasible
  std::vector<int> data_;
};

/// One fact of a knowledge-base object, by names: `{"position", {"cup1", "shelf"}}`; object
/// fluents give the value last (`(= (position cup1) shelf)`).
struct ObjectFact {
  std::string predicate;
  std::vector<std::string> args;
};

/// A change of one object, as the knowledge base reports it (`{revision, op, object:{name, type,
/// facts...}}`): Add declares a new object of `type` (or revives a removed one), Remove deletes
/// the object and every fact mentioning it, Update only changes facts. Adding a value of an object
/// fluent replaces its previous value.
struct ObjectChange {
  enum class Op { Add, Update, Remove };
  Op op = Op::Update;
  std::string name;
  std::string type;  ///< Add: the object's type (a domain type name)
  std::vector<ObjectFact> added;
  std::vector<ObjectFact> removed;
};

/// What a change did.
struct ChangeReport {
  int object = -1;                   ///< index of the changed object (Problem::objects)
  int atoms_added = 0;               ///< facts that became true
  int atoms_removed = 0;             ///< facts that became false
  int references_invalidated = 0;    ///< cached references dropped (rebuilt lazily on use)
  std::vector<int> schemas_changed;  ///< schemas whose candidate set changed (sorted)
  double ms = 0.0;                   ///< exploration + candidates after the change [CPU ms]
};

/// Options of the assistant.
struct AssistantOptions {
  /// true: a change invalidates only the references it affects; false: every reference is
  /// rebuilt after a change (the seed's behaviour, Section 6.6).
  bool incremental_references = true;
};

/// Timing of the last state update (thread CPU time).
struct AssistantStats {
  double explore_ms = 0.0;     ///< relaxed-reachable atom set [CPU ms]
  double candidates_ms = 0.0;  ///< candidate enumeration [CPU ms]
  int reachable_atoms = 0;
  int candidates = 0;
  std::int64_t join_steps = 0;  ///< tuple pairs tried by the relaxed exploration
};

/// Candidate goals of a state, references, and goal problems for the planner.
/// Holds a reference to `domain`, which must outlive it; keeps its own copy of the problem (the
/// knowledge base may add objects).
class GoalAssistant {
 public:
  GoalAssistant(const Domain& domain, const Problem& problem, const AssistantOptions& options = {});
  ~GoalAssistant();
  GoalAssistant(const GoalAssistant&) = delete;
  GoalAssistant& operator=(const GoalAssistant&) = delete;

  const Domain& domain() const { return domain_; }
  /// The problem with every object known so far (removed ones stay, without facts).
  const Problem& problem() const { return problem_; }
  const std::vector<GoalSchema>& schemas() const { return schemas_; }
  /// Feasible candidates of a schema in the current state.
  const CandidateSet& candidates(int schema) const {
    return candidates_[static_cast<std::size_t>(schema)];
  }
  ReferenceIndex& references() { return references_; }
  const WorldState& state() const { return references_.state(); }
  const AssistantStats& stats() const { return stats_; }
  /// True when `atom` is reachable under delete relaxation from the current state.
  bool relaxedReachable(const GroundAtom& atom) const;
  /// False for objects removed by applyObjectChange.
  bool present(int o) const { return present_[static_cast<std::size_t>(o)] != 0; }

  /// Apply a state change (references mentioning changed objects are invalidated) and recompute
  /// the relaxed-reachable atoms and the candidates.
  ChangeReport applyChange(const std::vector<GroundAtom>& added,
                           const std::vector<GroundAtom>& removed);
  /// Apply a knowledge-base object change. Throws std::invalid_argument naming the object, type,
  /// predicate or argument that does not exist or does not fit.
  ChangeReport applyObjectChange(const ObjectChange& change);

  /// Goal atoms of a candidate.
  std::vector<GroundAtom> goalAtoms(const GoalCandidate& c) const;
  /// Text such as "(drop omnirob r1 couch-table)" with the goal parameters only.
  std::string candidateName(const GoalCandidate& c) const;
  /// `problem` with the current state as initial state and the goal "some candidate's goal atoms
  /// all hold" (a conjunction for one candidate, a disjunction of conjunctions for several).
  Problem goalProblem(const std::vector<GoalCandidate>& goals) const;
  /// The current state as a problem of the present objects only (removed objects dropped, object
  /// indices renumbered; the goal is left empty): what a fresh assistant would start from.
  Problem currentProblem() const;
  /// Plan a goal set with planProblem on goalProblem(goals).
  PlanResult plan(const std::vector<GoalCandidate>& goals,
                  const PlannerOptions& options = {}) const;

 private:
  void update();
  GroundAtom resolveFact(const ObjectFact& fact) const;

  const Domain& domain_;
  Problem problem_;
  AssistantOptions options_;
  std::vector<char> present_;  ///< per object
  std::vector<GoalSchema> schemas_;
  std::vector<CandidateSet> candidates_;
  ReferenceIndex references_;
  std::unique_ptr<RelaxedExploration> exploration_;
  AssistantStats stats_;
};

}  // namespace mobimo::assist
