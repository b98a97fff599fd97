#pragma once
// Fact landmarks of a ground task and the landmark-count heuristic (LAMA's second heuristic).
//
// A landmark is an atom every plan makes true at some point. They are found by label propagation
// over the delete relaxation from the initial state (Zhu & Givan 2003; Keyder, Richter & Helmert
// 2010, h^m landmarks with m = 1): LM(p) = {p} ∪ ⋂ over the operators o adding p of
// ⋃_{q ∈ pre(o)} LM(q), atoms of the initial state have LM(p) = {p}; the landmarks are the union
// of LM(g) over the goals g, and q ∈ LM(p) orders q before p (a natural ordering).
//
// Two more kinds of orders (Richter, Helmert & Westphal 2008, after Hoffmann, Porteous & Sebastia
// 2004): q ->gn p (greedy necessary) when q is a precondition of every action adding p, so q
// holds right before p first becomes true; q ->r p (reasonable) when achieving q is impossible
// while p holds ("q interferes with p": q and p are mutex, every achiever of q adds an atom
// mutex with p, or every achiever of q deletes p), for goal landmarks p and for the parents of
// the landmarks p is greedy necessary for. Mutexes come from the grounding's h^2 table.
//
// The heuristic has two progressions, selectable:
// - LandmarkProgression::Accepted (the first version; LAMA 2008's acceptance): a landmark is
//   accepted when it is true and all its natural parents were accepted on the parent state; the
//   value counts the landmarks not accepted plus the accepted goals that are false again.
// - LandmarkProgression::PastFuture (the default; Fast Downward's landmark progression, Büchner
//   et al. 2023): a landmark is past once it was true on the path; it is future when it is not
//   past, or it is false and needed again (a goal, or greedy necessary for a landmark not past),
//   or a reasonable parent is not past (it has to be achieved again after that parent), or it
//   was future and did not become true in this transition. The value sums the future
//   landmarks; a future landmark that is required (not past, a goal or greedy necessary again)
//   and false and has no achiever makes the state a dead end (infinite value).
// Both are path dependent: the search keeps a status bit vector per state (statusWords()).
#include <cstdint>
#include <string>
#include <vector>

#include "mobimo/assist/grounding.hpp"

namespace mobimo::assist {

/// The landmarks of a task. Immutable after findLandmarks().
struct LandmarkGraph {
  std::vector<int> atoms;                 ///< landmark atoms
  std::vector<std::vector<int>> parents;  ///< per landmark: landmarks naturally ordered before it
  /// per landmark: the landmarks greedy-necessarily ordered before it (a subset of `parents`)
  std::vector<std::vector<int>> gn_parents;
  std::vector<std::vector<int>> gn_children;  ///< inverse of gn_parents
  /// per landmark: landmarks reasonably ordered before it (empty without reasonable orders)
  std::vector<std::vector<int>> reasonable_parents;
  int reasonable_orders = 0;                ///< number of reasonable orders
  std::vector<char> is_goal;                ///< per landmark
  std::vector<double> min_cost;             ///< per landmark: cheapest action adding it (0 if none)
  std::vector<int> of_atom;                 ///< per atom: landmark index or -1
  std::vector<std::vector<int>> achievers;  ///< per landmark: actions adding it
  std::vector<char> achievable;             ///< per landmark: an action or a rule adds it
  bool goal_unreachable = false;            ///< a goal is not relaxed-reachable from init

  int size() const { return static_cast<int>(atoms.size()); }
  /// Words of an accepted-set bit vector.
  std::size_t words() const { return (atoms.size() + 63) / 64; }
};

/// Options of findLandmarks().
struct LandmarkOptions {
  /// Add reasonable orders (needs the task's h^2 mutexes; none when they were not computed).
  bool reasonable_orders = true;
};

/// Landmarks of `task` from its initial state (derived atoms evaluated by the task's rules).
LandmarkGraph findLandmarks(const GroundTask& task, const LandmarkOptions& options = {});

/// How the landmark-count heuristic tracks landmarks along a path (see the file comment).
enum class LandmarkProgression { Accepted, PastFuture };
/// "accepted" or "past-future".
const char* toString(LandmarkProgression progression);
/// Inverse of toString(LandmarkProgression); throws std::invalid_argument naming the choices.
LandmarkProgression parseLandmarkProgression(const std::string& name);

/// Landmark-count heuristic over a LandmarkGraph. Holds references: both must outlive it.
class LandmarkCountHeuristic {
 public:
  LandmarkCountHeuristic(const GroundTask& task, const LandmarkGraph& graph,
                         LandmarkProgression progression = LandmarkProgression::PastFuture);

  LandmarkProgression progression() const { return progression_; }
  /// Words of a state's status vector (Accepted: the accepted set; PastFuture: past, then future).
  std::size_t statusWords() const { return status_words_; }
  /// Status of the initial state.
  void initial(const std::uint64_t* state, std::uint64_t* status) const;
  /// Status of a successor `state` of `parent_state` (reached by one action).
  void progress(const std::uint64_t* parent_status, const std::uint64_t* parent_state,
                const std::uint64_t* state, std::uint64_t* status) const;
  /// Accepted: landmarks not accepted plus accepted goals false in `state`. PastFuture: the
  /// future landmarks, or RelaxationHeuristic::kInfinity for a dead end. With `unit` each counts
  /// 1, else its cheapest achiever's cost plus one (LAMA's "plusone" for zero-cost actions).
  double value(const std::uint64_t* state, const std::uint64_t* status, bool unit) const;
  /// Applicable actions that achieve a landmark still needed (Accepted: not accepted, parents
  /// accepted; PastFuture: future) and false in `state`.
  void preferred(const std::uint64_t* state, const std::uint64_t* status,
                 const std::vector<int>& applicable, std::vector<int>& out);

 private:
  bool needed(const std::uint64_t* state, const std::uint64_t* status, std::size_t lm) const;

  const GroundTask& task_;
  const LandmarkGraph& graph_;
  LandmarkProgression progression_;
  std::size_t words_;           // of one landmark bit vector
  std::size_t status_words_;    // of a state's status
  std::vector<char> achieves_;  // per action: adds some landmark
};

}  // namespace mobimo::assist
