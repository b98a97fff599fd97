#pragma once
// The plan executor of the service assistant (seed Fig. 6.1, Sections 6.3 and 6.5): a goal
// becomes a plan on the knowledge base's current state; each action is confirmed by the user, run
// by the skills (action_skills.hpp), and its effects are written to the knowledge base through its
// API only after the skill reported success; the new state is checked against the world.
//
// - Planning is anytime: a first plan from GBFS at once, then A* with LM-cut within the budget
//   (the optimal plan when it finishes in time); the LAMA-style anytime search is selectable
//   (ExecutorPlanner).
// - Interruption at any time: interrupt() brakes now and holds; resume() replans from the
//   knowledge base's state and goes on; pause() holds before the next action; cancel() brakes
//   and ends the task. After a braked action the robot's own facts (ActionSkills::robotFacts)
//   are written, so the knowledge base stays true to the world.
// - Monitoring: a change of the knowledge base by someone else (notifyChange) that invalidates
//   the rest of the plan interrupts the running action and replans, as in the seed (Section 6.5:
//   "unexpected ones interrupt the current motion trajectory execution").
// - A failed action is retried once, then replanned; after `max_failures` failures of the same
//   action the user is told why, with referring expressions ("the cup with color red on
//   couch-table could not be grasped: ...").
// Every state change is an ExecutorEvent for the event sink (the knowledge base server sends
// them over its WebSocket).
#include <Eigen/Core>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "mobimo/assist/action_skills.hpp"
#include "mobimo/assist/knowledge_base.hpp"

namespace mobimo::assist {

/// The user's side: confirms each action before it runs, and hears why a task failed.
class ExecutorUser {
 public:
  virtual ~ExecutorUser() = default;
  /// Asked before each action with its description in words; blocks until the user answers.
  /// true: run it; false: the task ends (ExecutionStatus::kRefused).
  virtual bool confirm(const PlanAction& action, const std::string& description) = 0;
  /// Told, in words, why the task ended without reaching the goal.
  virtual void tell(const std::string& /*message*/) {}
};

/// How the executor plans.
enum class ExecutorPlanner {
  kAnytime,  ///< LAMA-style anytime search (lazy GBFS, weighted A* restarts, A* + LM-cut proof)
  kGbfsThenAStar,  ///< eager GBFS for the first plan, then A* with LM-cut in the rest of the budget
  kAStar,          ///< A* with LM-cut only (the seed: Fast Downward's A*, Section 6.5)
  /// `pddl plan`'s default: lazy GBFS's first plan, then A* with LM-cut bounded by its cost
  kPortfolio,
};

struct ExecutorOptions {
  /// GBFS then A* by default: on S2, S4, S5 the anytime pipeline (as merged on 2026-12-22) did not
  /// reach the optimal cost within 30 s, while A* with LM-cut alone proves it in 2-8 s.
  ExecutorPlanner planner = ExecutorPlanner::kGbfsThenAStar;
  /// Planning budget per (re)plan [s] (the anytime search stops early when it proved a plan
  /// optimal).
  double plan_time_s = 3.0;
  /// false: execute the first plan without trying to improve it.
  bool improve_plans = true;
  /// Failures of one action (its retry and later replans included) before the task gives up.
  int max_failures = 4;
  /// Replans of one task before it gives up.
  int max_replans = 30;
  /// Compare the knowledge base with the world after every action (needs an observer).
  bool verify_world = true;
  /// A progress event every this fraction of an action.
  double progress_step = 0.05;
};

enum class ExecutionStatus {
  kSucceeded,   ///< the goal holds in the knowledge base (and in the world)
  kGaveUp,      ///< an action failed max_failures times, or too many replans
  kUnsolvable,  ///< no plan from the knowledge base's state
  kRefused,     ///< the user did not confirm an action
  kCancelled,   ///< cancel()
};
const char* toString(ExecutionStatus status);

/// One state change of the executor, in the order they happen.
struct ExecutorEvent {
  enum class Kind {
    kPlanned,                 ///< plan, cost, optimal, plan_ms, first_plan_ms
    kReplanned,               ///< same, reason says why; latency_ms from the trigger
    kWaitingForConfirmation,  ///< action, reason = its description
    kConfirmed,
    kRefused,
    kActionStarted,
    kProgress,  ///< progress in [0, 1]
    kActionSucceeded,
    kActionFailed,  ///< reason; status
    kInterrupted,   ///< reason; latency_ms = simulated time from the request to standstill
    kPaused,
    kResumed,
    kMismatch,  ///< the knowledge base and the world disagree (reason lists the facts)
    kPose,      ///< pose (x, y, theta)
    kFinished,  ///< reason = ExecutionStatus, message to the user
  };
  Kind kind = Kind::kPlanned;
  double sim_time_s = 0.0;
  int step = -1;  ///< index into the current plan
  std::optional<PlanAction> action;
  double progress = 0.0;
  std::string reason;
  std::string status;  ///< kActionFailed: world::SkillStatus; kFinished: ExecutionStatus
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();
  std::vector<PlanAction> plan;
  double cost = 0.0;
  bool optimal = false;
  double plan_ms = 0.0;
  double first_plan_ms = 0.0;
  double latency_ms = 0.0;
};
const char* toString(ExecutorEvent::Kind kind);
/// {type, t_sim, step, action, progress, reason, status, pose, plan, cost, optimal, ...}: only
/// the members that kind uses.
nlohmann::json toJson(const ExecutorEvent& event);

/// One executed action.
struct ActionRecord {
  PlanAction action;
  double start_s = 0.0;  ///< simulated
  double end_s = 0.0;
  world::SkillStatus status = world::SkillStatus::kFailed;
  std::string reason;
  bool confirmed = false;
};

/// A plan with how it was found.
struct PlannedSteps {
  std::vector<PlanAction> steps;
  double cost = 0.0;
  bool optimal = false;  ///< proved optimal (A* with LM-cut finished)
  double first_plan_ms = 0.0;
  double plan_ms = 0.0;  ///< wall time of the whole anytime search
  bool solved = false;
};

/// The whole of one task.
struct ExecutionReport {
  ExecutionStatus status = ExecutionStatus::kUnsolvable;
  std::string message;  ///< what the user was told (empty on success)
  std::string goal;
  PlannedSteps first_plan;  ///< "scheduled" actions in the seed's tables
  std::vector<ActionRecord> actions;
  double executed_cost = 0.0;  ///< cost of the actions that succeeded
  int replans = 0;
  int retries = 0;
  int interruptions = 0;
  int mismatches = 0;           ///< checks after which knowledge base and world disagreed
  int unconfirmed_actions = 0;  ///< actions run without a confirmation (must stay 0)
  double start_s = 0.0;         ///< simulated
  double end_s = 0.0;
  std::vector<double> replan_latency_ms;  ///< wall: change reached the executor -> replan began
  std::vector<double> stop_latency_s;     ///< simulated: stop request -> standstill
};

/// {status, message, goal, first_plan, first_plan_cost, first_plan_optimal, actions: [{action,
/// start_s, end_s, status, reason}], executed_cost, replans, retries, ..., time_s}
nlohmann::json toJson(const ExecutionReport& report);

class Executor {
 public:
  /// `kb`, `skills` and `user` must outlive the executor.
  Executor(KnowledgeBase& kb, ActionSkills& skills, ExecutorUser& user,
           ExecutorOptions options = {});
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  /// Ground truth to verify against after each action (nullptr: no check).
  void setObserver(const WorldObserver* observer) { observer_ = observer; }
  /// Receives every event on the executing thread (keep it short).
  void setEventSink(std::function<void(const ExecutorEvent&)> sink) { sink_ = std::move(sink); }

  /// Executes the task for the PDDL goal formula `goal` (e.g. "(= (in-room omnirob) garden)")
  /// on the calling thread until it ends. Throws PddlError for a goal that does not parse.
  ExecutionReport run(const std::string& goal);

  /// Plans `goal` on the knowledge base's current state (anytime, within the options' budget).
  PlannedSteps plan(const std::string& goal) const;

  // Controls; thread-safe, effective at the next control step.
  void interrupt();  ///< brake now and hold until resume() (or cancel())
  void pause();      ///< hold before the next action
  void resume();
  void cancel();  ///< brake now and end the task
  bool paused() const;

  /// A knowledge-base change (from its change listener, any thread). Changes written by this
  /// executor are recognised and ignored; others mark the plan for a validity check.
  void notifyChange(const KbChange& change);

 private:
  bool remainingPlanValid(const std::vector<PlanAction>& plan, std::size_t from) const;
  double applyEffects(const PlanAction& action);  ///< returns the action's cost
  void writeRobotFacts();
  void writePatches(const std::map<std::string, KbPatch>& patches);
  int verify(double sim_time_s);
  std::string explainFailure(const PlanAction& action, const std::string& reason) const;
  void emit(ExecutorEvent event) const;
  bool waitWhilePaused();  ///< false when cancelled meanwhile

  KnowledgeBase& kb_;
  ActionSkills& skills_;
  ExecutorUser& user_;
  ExecutorOptions options_;
  const WorldObserver* observer_ = nullptr;
  std::function<void(const ExecutorEvent&)> sink_;
  std::string goal_;  ///< of the task being run
  std::string robot_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool interrupt_requested_ = false;
  bool pause_requested_ = false;
  bool cancel_requested_ = false;
  double interrupt_requested_at_s_ = 0.0;  ///< simulated
  bool changes_pending_ = false;
  std::chrono::steady_clock::time_point first_change_wall_{};
  double first_change_sim_s_ = 0.0;
  std::thread::id writer_;            ///< the thread while it writes effects
  std::atomic<double> sim_now_{0.0};  ///< simulated time of the last control step
};

}  // namespace mobimo::assist
