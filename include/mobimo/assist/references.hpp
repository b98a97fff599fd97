#pragma once
// Referring expressions to objects of a PDDL state (seed Section 6.2.2, after Göbelbecker).
//
// A reference is a formula with one free variable x that is a conjunction of facts:
// - individual: the object's name (domain constants such as `kitchen`, `red`, `omnirob`),
// - typename: `cup(x)` ("the cup" when it is the only one, "a cup" otherwise),
// - relational: `cup(x) ∧ color(x, red) ∧ position(x, shelf-left)` ("the cup with color red on
//   shelf-left").
// ReferenceIndex gives every object its shortest unambiguous description in the current state
// (typename if unique, else the fewest relational facts found greedily, else the name) and keeps
// them up to date under state changes: applyChange() invalidates only the references whose result
// can differ (the referent's own facts changed, or another object of its type gained or lost a
// fact of the form the referent's candidate facts have, or the type gained or lost a member);
// they are rebuilt lazily on the next query and equal a rebuild from scratch.
#include <cstdint>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "mobimo/assist/pddl.hpp"

namespace mobimo::assist {

/// Hash of a ground atom (predicate and arguments).
struct GroundAtomHash {
  std::size_t operator()(const GroundAtom& a) const noexcept;
};

/// A set of true ground atoms with per-object and per-predicate indexes.
class WorldState {
 public:
  WorldState() = default;
  explicit WorldState(const std::vector<GroundAtom>& atoms, std::size_t num_objects = 0);

  bool holds(const GroundAtom& atom) const { return set_.count(atom) != 0; }
  /// Adds (true when new) / removes (true when it was there) one atom.
  bool add(const GroundAtom& atom);
  bool remove(const GroundAtom& atom);
  /// All true atoms (unordered).
  std::vector<GroundAtom> atoms() const { return {set_.begin(), set_.end()}; }
  std::size_t size() const { return set_.size(); }
  /// True atoms that mention object `o` (any argument position), sorted.
  std::vector<GroundAtom> atomsOf(int o) const;

 private:
  std::unordered_set<GroundAtom, GroundAtomHash> set_;
  std::unordered_map<int, std::vector<GroundAtom>> by_object_;  ///< may hold removed atoms
};

/// One fact of a relational reference; `args[k] == Reference::kSelf` is the free variable.
struct ReferenceFact {
  int predicate = -1;
  std::vector<int> args;
  bool operator==(const ReferenceFact&) const = default;
};

/// A referring expression with one free variable.
struct Reference {
  static constexpr int kSelf = -1;
  enum class Kind : std::uint8_t { Individual, Typename, Relational };
  Kind kind = Kind::Individual;
  int object = -1;  ///< individual: the object named
  int type = 0;     ///< typename / relational: the referent's type (index into Domain::types)
  std::vector<ReferenceFact> facts;  ///< relational: conjunction (besides the type)

  /// Objects other than the referent mentioned by the facts.
  std::vector<int> mentioned() const;
  bool operator==(const Reference&) const = default;
};

/// Short unambiguous references for the objects of a problem in a state (lazy, cached).
class ReferenceIndex {
 public:
  /// `domain` and `problem` must outlive the index; the state starts as problem.init.
  ReferenceIndex(const Domain& domain, const Problem& problem);

  const WorldState& state() const { return state_; }
  /// The shortest unambiguous reference found for `o` (rebuilt when invalidated).
  const Reference& reference(int o);
  /// Objects `ref` denotes in the current state (sorted).
  std::vector<int> denotation(const Reference& ref) const;
  /// True when `o` satisfies `ref` in the current state.
  bool satisfies(int o, const Reference& ref) const;
  /// Text such as "cup01", "the flowerbed", "the cup with color red on dining-table".
  std::string describe(const Reference& ref);
  std::string describe(int o) { return describe(reference(o)); }

  /// Apply a state change; returns the number of cached references invalidated (see the file
  /// comment: only those whose rebuild could give a different reference).
  int applyChange(const std::vector<GroundAtom>& added, const std::vector<GroundAtom>& removed);
  /// Drop every cached reference (the seed's rebuild-all policy); returns how many were cached.
  int invalidateAll();
  /// Object `o` (an index of the problem, possibly appended after construction) joins or leaves
  /// the world: updates the type lists and invalidates references of its types; returns how many.
  int setPresent(int o, bool present);
  /// Number of references built so far (for tests of incremental rebuilding).
  int builds() const { return builds_; }
  bool cached(int o) const { return cache_.count(o) != 0; }

 private:
  Reference build(int o) const;
  int mainType(int o) const;

  const Domain& domain_;
  const Problem& problem_;
  WorldState state_;
  std::vector<std::vector<int>> by_type_;
  std::unordered_map<int, Reference> cache_;
  int builds_ = 0;
};

}  // namespace mobimo::assist
