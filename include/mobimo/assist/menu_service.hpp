#pragma once
// The goal menu as a service (seed Section 6.3: the GUI shows only goals that are feasible in the
// knowledge base's current state): one GoalAssistant and one GoalMenu kept in sync with the
// knowledge base's change records and driven by the five menu commands. Thread-safe: every call
// takes one mutex, so HTTP handlers and the knowledge base's change listener may call it
// concurrently.
//
// Changes are applied in revision order: a change at or below the current revision is ignored
// (already contained), a change ahead of the next revision is held until the missing ones arrive
// (a listener and a catch-up replay may interleave). A change the assistant cannot apply marks the
// service stale until resync() rebuilds it from a fresh snapshot.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "mobimo/assist/goal_assistant.hpp"
#include "mobimo/assist/knowledge_base.hpp"
#include "mobimo/assist/menu.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {

struct MenuServiceOptions {
  MenuOptions menu;
  AssistantOptions assistant;
  /// Plan a fully specified goal (GBFS on GoalAssistant::goalProblem, outside the lock) and show
  /// the plan in view().
  bool plan_when_finished = true;
  PlannerOptions planner = [] {
    PlannerOptions o;
    o.time_limit_s = 10.0;
    return o;
  }();
};

/// What applying one knowledge-base change did.
struct MenuChangeResult {
  std::int64_t revision = 0;       ///< the service's revision afterwards
  bool applied = false;            ///< false: already contained, held back, or without facts
  int changes_applied = 0;         ///< this one plus held-back ones it unblocked
  int references_invalidated = 0;  ///< cached references dropped (summed over the changes)
  int root_entries_rebuilt = 0;    ///< GoalMenu::refresh
  std::vector<int> schemas_changed;
  double assistant_ms = 0.0;  ///< ChangeReport::ms summed [thread CPU ms]
  double ms = 0.0;            ///< the whole call, menu refresh included [wall ms]
};

/// A snapshot of a knowledge base: its state as a problem and the revision it reflects.
struct KbSnapshot {
  Problem problem;
  std::int64_t revision = 0;
};
/// Takes the snapshot atomically (one toPddl call, which records its revision).
KbSnapshot snapshotOf(const KnowledgeBase& kb);

/// The KB change as an assistant change: add/update/remove, facts in compiled form (fluent
/// value last); a remove carries the facts of other objects that named the object.
ObjectChange toObjectChange(const KbChange& change);

class MenuService {
 public:
  /// Builds the assistant and the menu on `problem` (the state at `revision`). `domain` must
  /// outlive the service. Throws std::invalid_argument when the problem does not fit the domain.
  MenuService(const Domain& domain, const Problem& problem, std::int64_t revision = 0,
              MenuServiceOptions options = {});
  ~MenuService();
  MenuService(const MenuService&) = delete;
  MenuService& operator=(const MenuService&) = delete;

  /// Applies "up", "down", "select", "back" or "rest" (parseMenuCommand) and returns the view
  /// with "applied" (false when the command had no effect). Throws std::invalid_argument for any
  /// other word.
  nlohmann::json command(std::string_view name);
  /// {entries, cursor, path, goal, fully_specified, candidates, parameter, result} of
  /// GoalMenu::view(), plus kb_revision, stale, last_change, and, once fully specified, plan
  /// ({status, steps, cost, length, search_ms, ground_ms}).
  nlohmann::json view();
  /// Feasible candidate goals by schema name, each list sorted: {"move": ["(move omnirob garden)",
  /// ...], ...} (schemas without candidates omitted).
  nlohmann::json candidates() const;

  /// Applies one change record (see the class comment for ordering). Throws std::invalid_argument
  /// (and marks the service stale) when the assistant rejects it.
  MenuChangeResult applyKbChange(const KbChange& change);
  /// The same for the JSON of a change record (`GET /changes`, WebSocket).
  MenuChangeResult applyKbChange(const nlohmann::json& change);
  /// Rebuilds from a snapshot; held-back changes after it are applied.
  void resync(const Problem& problem, std::int64_t revision);

  std::int64_t revision() const;
  bool stale() const;
  /// Wall time of the last applyKbChange call [ms] (for benchmarks).
  double lastChangeMs() const;

 private:
  struct State;
  MenuChangeResult applyInOrder(const KbChange& change);
  void applyOne(const KbChange& change, MenuChangeResult& result);
  nlohmann::json viewWithPlan(std::unique_lock<std::mutex>& lock);  // plans unlocked

  const Domain& domain_;
  MenuServiceOptions options_;
  mutable std::mutex mutex_;
  std::unique_ptr<State> state_;
};

}  // namespace mobimo::assist
