#pragma once
// Fact landmarks of a ground task and the landmark-count heuristic (LAMA's second heuristic).
//
// A landmark is an atom every plan makes true at some point. They are found by label propagation
// over the delete relaxation from the initial state (Zhu & Givan 2003; Keyder, Richter & Helmert
// 2010, h^m landmarks with m = 1): LM(p) = {p} ∪ ⋂ over the operators o adding p of
// ⋃_{q ∈ pre(o)} LM(q), atoms of the initial state have LM(p) = {p}; the landmarks are the union
// of LM(g) over the goals g, and q ∈ LM(p) orders q before p (a natural ordering).
//
// The heuristic (Richter, Helmert & Westphal 2008) counts, along the path to a state, the
// landmarks not yet accepted plus the accepted goal landmarks that are false again; a landmark is
// accepted when it is true and every landmark ordered before it was accepted on the parent. Its
// value is path dependent: the search keeps an accepted-set per state (LandmarkStatus words).
#include <cstdint>
#include <vector>

#include "mobimo/assist/grounding.hpp"

namespace mobimo::assist {

/// The landmarks of a task. Immutable after findLandmarks().
struct LandmarkGraph {
  std::vector<int> atoms;                   ///< landmark atoms
  std::vector<std::vector<int>> parents;    ///< per landmark: landmarks ordered before it
  std::vector<char> is_goal;                ///< per landmark
  std::vector<double> min_cost;             ///< per landmark: cheapest action adding it (0 if none)
  std::vector<int> of_atom;                 ///< per atom: landmark index or -1
  std::vector<std::vector<int>> achievers;  ///< per landmark: actions adding it
  bool goal_unreachable = false;            ///< a goal is not relaxed-reachable from init

  int size() const { return static_cast<int>(atoms.size()); }
  /// Words of an accepted-set bit vector.
  std::size_t words() const { return (atoms.size() + 63) / 64; }
};

/// Landmarks of `task` from its initial state (derived atoms evaluated by the task's rules).
LandmarkGraph findLandmarks(const GroundTask& task);

/// Landmark-count heuristic over a LandmarkGraph. Holds references: both must outlive it.
class LandmarkCountHeuristic {
 public:
  LandmarkCountHeuristic(const GroundTask& task, const LandmarkGraph& graph);

  /// Accepted set of the initial state (landmarks true in it with no parents).
  void initial(const std::uint64_t* state, std::uint64_t* accepted) const;
  /// Accepted set of a successor: the parent's plus the landmarks true in `state` whose parents
  /// are all accepted in `parent_accepted`.
  void progress(const std::uint64_t* parent_accepted, const std::uint64_t* state,
                std::uint64_t* accepted) const;
  /// Landmarks not accepted plus accepted goals false in `state`; with `unit` each counts 1, else
  /// its cheapest achiever's cost (plus one, LAMA's "plusone" for zero-cost actions).
  double value(const std::uint64_t* state, const std::uint64_t* accepted, bool unit) const;
  /// Applicable actions that achieve a landmark not yet accepted whose parents are accepted.
  void preferred(const std::uint64_t* state, const std::uint64_t* accepted,
                 const std::vector<int>& applicable, std::vector<int>& out);

 private:
  const GroundTask& task_;
  const LandmarkGraph& graph_;
  std::vector<char> achieves_;  // per action: adds some landmark
};

}  // namespace mobimo::assist
