#pragma once
// The goal menu (seed Section 6.2.3): a state machine driven only by five commands (the five
// decoded mental tasks). The root lists the action schemas with a feasible goal; after one is
// chosen, each goal parameter with more than one possible object is refined by the feature
// (typename, a relation to another object, or the objects themselves) whose partition of the
// remaining candidate goals has the largest information gain, among features with at most
// `max_entries` blocks. Entries "other" (candidates without the feature), "any" (accept every
// remaining object for this parameter) and "back" complete each refinement level. An entry
// carries a check mark when selecting it fully specifies the goal. Only feasible candidates (see
// goal_assistant.hpp) ever appear, so every entry leads to a relaxed-reachable goal.
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "mobimo/assist/goal_assistant.hpp"

namespace mobimo::assist {

enum class MenuCommand { Up, Down, Select, Back, Rest };

/// "up", "down", "select", "back", "rest" (also "w", "s", "enter"); nullopt otherwise.
std::optional<MenuCommand> parseMenuCommand(std::string_view word);

struct MenuEntry {
  enum class Kind { Schema, Refinement, Other, Any, Back };
  Kind kind = Kind::Refinement;
  std::string label;
  bool fully_specified = false;  ///< check mark: selecting it completes the goal
  int schema = -1;               ///< Schema entries
  std::vector<int> subset;       ///< candidate indices kept by selecting it (Schema: all)
};

struct MenuOptions {
  int max_entries = 8;  ///< preferred maximum of refinement entries (besides other/any/back)
};

/// The menu. Holds a pointer to the assistant, which must outlive it; copyable (for searches).
class GoalMenu {
 public:
  explicit GoalMenu(GoalAssistant& assistant, const MenuOptions& options = {});

  /// Apply one command; returns false when it had no effect (rest, back at the root, ...).
  bool command(MenuCommand c);
  const std::vector<MenuEntry>& entries() const { return levels_.back().entries; }
  int cursor() const { return levels_.back().cursor; }
  /// True once a goal (or goal set) is fully specified.
  bool finished() const { return levels_.back().finished; }
  /// The candidate goals of the current level (the result once finished()).
  std::vector<GoalCandidate> result() const;
  /// Labels of the choices made so far.
  std::vector<std::string> path() const;
  /// The partial goal, e.g. "drop omnirob (the rose with color red) ?f".
  std::string goalText() const;
  /// The finished goal as a PDDL goal formula over the assistant's problem, e.g.
  /// "(= (position g2) couch-table)": each candidate's goal atoms in a conjunction (object
  /// fluents as `(= (f args) value)`), several candidates ("any") as a disjunction of those.
  /// Empty until finished(). What `POST /goal` of the executor takes.
  std::string goalPddl() const;
  /// JSON view for a GUI: {entries:[{label, kind, mark, candidates}], cursor, path, goal,
  /// fully_specified, parameter, result, goal_pddl}.
  nlohmann::json view() const;
  /// Back to the root menu (e.g. after a state change), rebuilt from the assistant.
  void reset();
  /// Text rendering for terminals (one entry per line, cursor marked with '>').
  std::string render() const;

  /// The shortest command sequence (up, down, select, back; `back` only when the goal is not
  /// below the current level) from the current state to a finished menu whose result is
  /// non-empty and contains only candidates `acceptable` accepts, following this menu's
  /// refinement order; empty when none exists or the menu is already there. For the seed's path
  /// optimality (steps taken / minimal steps).
  std::vector<MenuCommand> shortestCommands(
      const std::function<bool(const GoalCandidate&)>& acceptable) const;

  /// After GoalAssistant::applyChange/applyObjectChange: rebuilds the root entries of the schemas
  /// the change affected (the others are kept) and returns to the root when the schema being
  /// refined changed; returns the number of root entries rebuilt.
  int refresh(const ChangeReport& report);
  /// Milliseconds spent building the current level's entries.
  double lastBuildMs() const { return last_build_ms_; }

 private:
  struct Level {
    int schema = -1;             ///< -1 at the root
    std::vector<int> remaining;  ///< candidate indices
    std::vector<char> any;       ///< per goal parameter
    int param = -1;              ///< parameter being refined (position in schema parameters)
    bool finished = false;
    std::string label;
    std::vector<MenuEntry> entries;
    int cursor = 0;
  };
  void buildRoot();
  void push(Level level);  // chooses the parameter, builds entries
  void buildRefinement(Level& level);
  MenuEntry schemaEntry(int schema) const;
  bool completes(const Level& level, const std::vector<int>& subset) const;
  int nextParam(const Level& level, const std::vector<int>& subset) const;
  // minimal commands from the top level (its cursor) down to an acceptable finished level
  std::optional<std::vector<MenuCommand>> descend(const std::vector<std::vector<char>>& ok,
                                                  int budget) const;

  GoalAssistant* assistant_;
  MenuOptions options_;
  std::vector<Level> levels_;
  double last_build_ms_ = 0.0;
};

}  // namespace mobimo::assist
