// The plan executor: plan, confirm, run, write back, verify, monitor, recover.
#include "mobimo/assist/executor.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include "mobimo/assist/plan_validator.hpp"
#include "mobimo/assist/references.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

std::vector<PlanStep> toSteps(const std::vector<PlanAction>& plan, std::size_t from) {
  std::vector<PlanStep> steps;
  for (std::size_t i = from; i < plan.size(); ++i) {
    steps.push_back({plan[i].name, plan[i].args, static_cast<int>(i + 1)});
  }
  return steps;
}

std::string factText(const KbFact& f) {
  std::string s = "(" + f.predicate;
  for (const std::string& a : f.args) s += " " + a;
  return s + ")";
}

// What the verb of an action says when it could not be done.
std::string failurePhrase(const std::string& action) {
  if (action == "grasp") return "could not be grasped";
  if (action == "drop") return "could not be put down";
  if (action == "give") return "could not be handed over";
  if (action == "arrange") return "could not be arranged in the vase";
  if (action == "pick") return "could not be picked out of the vase";
  if (action == "pour") return "could not be poured";
  if (action == "drink") return "could not be served to drink";
  if (action == "approach") return "could not be approached";
  return "could not be reached";
}

}  // namespace

const char* toString(ExecutionStatus status) {
  switch (status) {
    case ExecutionStatus::kSucceeded:
      return "succeeded";
    case ExecutionStatus::kGaveUp:
      return "gave_up";
    case ExecutionStatus::kUnsolvable:
      return "unsolvable";
    case ExecutionStatus::kRefused:
      return "refused";
    case ExecutionStatus::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

const char* toString(ExecutorEvent::Kind kind) {
  using K = ExecutorEvent::Kind;
  switch (kind) {
    case K::kPlanned:
      return "planned";
    case K::kReplanned:
      return "replanned";
    case K::kWaitingForConfirmation:
      return "waiting_for_confirmation";
    case K::kConfirmed:
      return "confirmed";
    case K::kRefused:
      return "refused";
    case K::kActionStarted:
      return "action_started";
    case K::kProgress:
      return "progress";
    case K::kActionSucceeded:
      return "action_succeeded";
    case K::kActionFailed:
      return "action_failed";
    case K::kInterrupted:
      return "interrupted";
    case K::kPaused:
      return "paused";
    case K::kResumed:
      return "resumed";
    case K::kMismatch:
      return "mismatch";
    case K::kPose:
      return "pose";
    case K::kFinished:
      return "finished";
  }
  return "unknown";
}

nlohmann::json toJson(const ExecutorEvent& e) {
  using K = ExecutorEvent::Kind;
  nlohmann::json j = {{"type", toString(e.kind)}, {"t_sim", e.sim_time_s}};
  if (e.kind == K::kPose) {
    j["pose"] = {e.pose.x(), e.pose.y(), e.pose.z()};
    return j;
  }
  if (e.step >= 0) j["step"] = e.step;
  if (e.action) j["action"] = e.action->text();
  if (e.kind == K::kProgress) j["progress"] = e.progress;
  if (!e.reason.empty()) j["reason"] = e.reason;
  if (!e.status.empty()) j["status"] = e.status;
  if (e.kind == K::kPlanned || e.kind == K::kReplanned) {
    nlohmann::json steps = nlohmann::json::array();
    for (const PlanAction& a : e.plan) steps.push_back(a.text());
    j["plan"] = steps;
    j["cost"] = e.cost;
    j["optimal"] = e.optimal;
    j["plan_ms"] = e.plan_ms;
    j["first_plan_ms"] = e.first_plan_ms;
  }
  if (e.kind == K::kReplanned || e.kind == K::kInterrupted) j["latency_ms"] = e.latency_ms;
  return j;
}

nlohmann::json toJson(const ExecutionReport& r) {
  nlohmann::json first = nlohmann::json::array();
  for (const PlanAction& a : r.first_plan.steps) first.push_back(a.text());
  nlohmann::json actions = nlohmann::json::array();
  for (const ActionRecord& a : r.actions) {
    actions.push_back({{"action", a.action.text()},
                       {"start_s", a.start_s},
                       {"end_s", a.end_s},
                       {"status", std::string(world::toString(a.status))},
                       {"reason", a.reason},
                       {"confirmed", a.confirmed}});
  }
  return {{"status", toString(r.status)},
          {"message", r.message},
          {"goal", r.goal},
          {"first_plan", first},
          {"first_plan_cost", r.first_plan.cost},
          {"first_plan_optimal", r.first_plan.optimal},
          {"first_plan_ms", r.first_plan.first_plan_ms},
          {"actions", actions},
          {"executed_cost", r.executed_cost},
          {"replans", r.replans},
          {"retries", r.retries},
          {"interruptions", r.interruptions},
          {"mismatches", r.mismatches},
          {"unconfirmed_actions", r.unconfirmed_actions},
          {"time_s", r.end_s - r.start_s},
          {"replan_latency_ms", r.replan_latency_ms},
          {"stop_latency_s", r.stop_latency_s}};
}

Executor::Executor(KnowledgeBase& kb, ActionSkills& skills, ExecutorUser& user,
                   ExecutorOptions options)
    : kb_(kb), skills_(skills), user_(user), options_(options) {
  if (options_.plan_time_s <= 0.0) throw std::invalid_argument("plan_time_s must be positive");
  if (options_.max_failures < 1) throw std::invalid_argument("max_failures must be at least 1");
}

Executor::~Executor() = default;

void Executor::emit(ExecutorEvent event) const {
  if (!sink_) return;
  if (event.kind != ExecutorEvent::Kind::kPose) event.sim_time_s = skills_.now();
  sink_(event);
}

void Executor::interrupt() {
  {
    std::lock_guard lock(mutex_);
    interrupt_requested_ = true;
    pause_requested_ = true;
    interrupt_requested_at_s_ = sim_now_.load();
  }
  wake_.notify_all();
}

void Executor::pause() {
  {
    std::lock_guard lock(mutex_);
    pause_requested_ = true;
  }
  wake_.notify_all();
}

void Executor::resume() {
  {
    std::lock_guard lock(mutex_);
    pause_requested_ = false;
    interrupt_requested_ = false;
  }
  wake_.notify_all();
}

void Executor::cancel() {
  {
    std::lock_guard lock(mutex_);
    cancel_requested_ = true;
    interrupt_requested_at_s_ = sim_now_.load();
  }
  wake_.notify_all();
}

bool Executor::paused() const {
  std::lock_guard lock(mutex_);
  return pause_requested_;
}

void Executor::notifyChange(const KbChange& change) {
  (void)change;
  std::lock_guard lock(mutex_);
  if (writer_ == std::this_thread::get_id()) return;  // our own write
  if (!changes_pending_) {
    changes_pending_ = true;
    first_change_wall_ = Clock::now();
    first_change_sim_s_ = sim_now_.load();
  }
}

PlannedSteps Executor::plan(const std::string& goal) const {
  const auto start = Clock::now();
  const Problem problem = kb_.toProblem("executor", goal);
  PlannedSteps out;
  const auto take = [&](const PlanResult& r) {
    out.solved = true;
    out.cost = r.cost;
    out.steps.clear();
    for (const std::string& s : r.plan) out.steps.push_back(parsePlanAction(s));
  };
  if (options_.planner == ExecutorPlanner::kAnytime ||
      options_.planner == ExecutorPlanner::kPortfolio) {
    PlannerOptions o;
    const SearchAlgorithm improving = options_.planner == ExecutorPlanner::kAnytime
                                          ? SearchAlgorithm::Anytime
                                          : SearchAlgorithm::Portfolio;
    o.algorithm = options_.improve_plans ? improving : SearchAlgorithm::LazyGbfs;
    o.time_limit_s = options_.plan_time_s;
    const PlanResult r = planProblem(kb_.domain(), problem, o);
    if (r.status == SearchStatus::Solved || !r.plan.empty()) {
      take(r);
      out.optimal = r.optimal || r.plan.empty();
    }
    out.first_plan_ms = r.first_plan_ms >= 0.0 ? r.first_plan_ms : msSince(start);
    out.plan_ms = msSince(start);
    return out;
  }
  if (options_.planner == ExecutorPlanner::kGbfsThenAStar) {
    PlannerOptions first;
    first.algorithm = SearchAlgorithm::Gbfs;
    first.time_limit_s = options_.plan_time_s;
    const PlanResult r = planProblem(kb_.domain(), problem, first);
    out.first_plan_ms = msSince(start);
    if (r.status == SearchStatus::Solved) {
      take(r);
      out.optimal = r.plan.empty();
    }
  }
  const double left_s = options_.plan_time_s - msSince(start) / 1000.0;
  const bool improve = options_.planner == ExecutorPlanner::kAStar ||
                       (out.solved && !out.optimal && options_.improve_plans);
  if (improve && left_s > 0.01) {
    PlannerOptions optimal;
    optimal.algorithm = SearchAlgorithm::AStar;
    optimal.admissible = AdmissibleHeuristic::LmCut;
    optimal.time_limit_s = left_s;
    const PlanResult a = planProblem(kb_.domain(), problem, optimal);
    if (a.status == SearchStatus::Solved && (!out.solved || a.cost <= out.cost)) {
      take(a);
      out.optimal = true;
      if (options_.planner == ExecutorPlanner::kAStar) out.first_plan_ms = msSince(start);
    }
  }
  out.plan_ms = msSince(start);
  return out;
}

bool Executor::remainingPlanValid(const std::vector<PlanAction>& plan, std::size_t from) const {
  const Problem problem = kb_.toProblem("executor", goal_);
  return validatePlan(kb_.domain(), problem, toSteps(plan, from)).valid;
}

// Applies the action's PDDL effects (lifted semantics on the knowledge base's state) as one
// patch per object whose facts change.
double Executor::applyEffects(const PlanAction& a) {
  const Domain& domain = kb_.domain();
  const Problem problem = kb_.toProblem("executor");
  const LiftedModel model(domain, problem);
  const auto action = domain.findAction(a.name);
  if (!action) throw std::invalid_argument("unknown action '" + a.name + "'");
  std::vector<int> args;
  for (const std::string& name : a.args) {
    const auto o = problem.findObject(name);
    if (!o) throw std::invalid_argument(a.text() + ": unknown object '" + name + "'");
    args.push_back(*o);
  }
  const LiftedModel::State before = model.initialState();
  const LiftedModel::State after = model.apply(before, *action, args);
  std::map<std::string, KbPatch> patches;
  const auto fact = [&](const GroundAtom& g) {
    KbFact f;
    f.predicate = domain.predicates[static_cast<std::size_t>(g.predicate)].name;
    for (const int o : g.args) f.args.push_back(problem.objects[static_cast<std::size_t>(o)].name);
    return f;
  };
  for (const GroundAtom& g : before) {
    if (after.count(g) == 0) {
      KbFact f = fact(g);
      patches[f.args.front()].remove.push_back(std::move(f));
    }
  }
  for (const GroundAtom& g : after) {
    if (before.count(g) == 0) {
      KbFact f = fact(g);
      patches[f.args.front()].add.push_back(std::move(f));
    }
  }
  writePatches(patches);
  return model.cost(*action, args);
}

// Makes the knowledge base's facts about the robot (and what it holds) those its skills report.
void Executor::writeRobotFacts() {
  const std::vector<KbFact> reported = skills_.robotFacts();
  const std::set<KbFact> want(reported.begin(), reported.end());
  std::set<KbFact> have;
  if (const auto robot = kb_.get(robot_)) have.insert(robot->facts.begin(), robot->facts.end());
  for (const KbObject& o : kb_.query({"", "position", robot_, ""})) {
    for (const KbFact& f : o.facts) {
      if (f.predicate == "position" && f.args.size() == 2 && f.args[1] == robot_) have.insert(f);
    }
  }
  std::map<std::string, KbPatch> patches;
  for (const KbFact& f : have) {
    if (want.count(f) == 0) patches[f.args.front()].remove.push_back(f);
  }
  for (const KbFact& f : want) {
    if (have.count(f) == 0) patches[f.args.front()].add.push_back(f);
  }
  if (!patches.empty()) writePatches(patches);
}

// The executor's own writes: marked by its thread, so that monitoring does not take them for
// someone else's.
void Executor::writePatches(const std::map<std::string, KbPatch>& patches) {
  {
    std::lock_guard lock(mutex_);
    writer_ = std::this_thread::get_id();
  }
  try {
    for (const auto& [subject, patch] : patches) kb_.patch(subject, patch);
  } catch (...) {
    std::lock_guard lock(mutex_);
    writer_ = {};
    throw;
  }
  std::lock_guard lock(mutex_);
  writer_ = {};
}

// Compares every fact of the knowledge base with the world's; returns the number of facts that
// differ (and reports them as an event).
int Executor::verify(double sim_time_s) {
  if (!observer_ || !options_.verify_world) return 0;
  (void)sim_time_s;
  std::set<KbFact> kb_facts;
  for (const KbObject& o : kb_.query({})) kb_facts.insert(o.facts.begin(), o.facts.end());
  const std::vector<KbFact> world = observer_->observedFacts();
  const std::set<KbFact> world_facts(world.begin(), world.end());
  std::vector<std::string> only_kb;
  std::vector<std::string> only_world;
  for (const KbFact& f : kb_facts)
    if (world_facts.count(f) == 0) only_kb.push_back(factText(f));
  for (const KbFact& f : world_facts)
    if (kb_facts.count(f) == 0) only_world.push_back(factText(f));
  const int differing = static_cast<int>(only_kb.size() + only_world.size());
  if (differing > 0) {
    ExecutorEvent e;
    e.kind = ExecutorEvent::Kind::kMismatch;
    std::ostringstream text;
    text << "knowledge base only:";
    for (const auto& f : only_kb) text << " " << f;
    text << "; world only:";
    for (const auto& f : only_world) text << " " << f;
    e.reason = text.str();
    emit(e);
  }
  return differing;
}

// "the cup with color red on couch-table could not be grasped: the grasp missed ..."
std::string Executor::explainFailure(const PlanAction& a, const std::string& reason) const {
  const Problem problem = kb_.toProblem("executor");
  ReferenceIndex references(kb_.domain(), problem);
  const auto describe = [&](std::size_t k) -> std::string {
    if (k >= a.args.size()) return "";
    const auto o = problem.findObject(a.args[k]);
    return o ? references.describe(*o) : a.args[k];
  };
  std::string what;
  if (a.name == "move" && a.args.size() == 3) {
    what = "the robot could not move from " + describe(1) + " to " + describe(2);
  } else if (a.args.size() >= 2) {
    what = describe(1) + " " + failurePhrase(a.name);
    if (a.name == "drop" && a.args.size() == 3) what += " on " + describe(2);
    if ((a.name == "give" || a.name == "drink") && a.args.size() == 3) {
      what += (a.name == "give" ? " to " : " for ") + describe(2);
    }
    if (a.name == "pour" && a.args.size() == 3) what += " into " + describe(2);
  } else {
    what = a.text() + " could not be done";
  }
  return what + (reason.empty() ? "" : ": " + reason);
}

bool Executor::waitWhilePaused() {
  std::unique_lock lock(mutex_);
  if (!pause_requested_ || cancel_requested_) return !cancel_requested_;
  lock.unlock();
  ExecutorEvent paused;
  paused.kind = ExecutorEvent::Kind::kPaused;
  emit(paused);
  lock.lock();
  wake_.wait(lock, [&] { return !pause_requested_ || cancel_requested_; });
  const bool cancelled = cancel_requested_;
  lock.unlock();
  if (!cancelled) {
    ExecutorEvent resumed;
    resumed.kind = ExecutorEvent::Kind::kResumed;
    emit(resumed);
  }
  return !cancelled;
}

ExecutionReport Executor::run(const std::string& goal) {
  using K = ExecutorEvent::Kind;
  goal_ = goal;
  {
    std::lock_guard lock(mutex_);
    interrupt_requested_ = pause_requested_ = cancel_requested_ = false;
    changes_pending_ = false;
  }
  const auto robots = kb_.query({"robot", "", "", ""});
  if (robots.size() != 1) {
    throw std::invalid_argument("the knowledge base needs exactly one robot, it has " +
                                std::to_string(robots.size()));
  }
  robot_ = robots.front().name;
  ExecutionReport report;
  report.goal = goal;
  report.start_s = skills_.now();
  sim_now_ = skills_.now();

  const auto finish = [&](ExecutionStatus status, std::string message) {
    report.status = status;
    report.message = std::move(message);
    report.end_s = skills_.now();
    if (!report.message.empty()) user_.tell(report.message);
    ExecutorEvent e;
    e.kind = K::kFinished;
    e.status = toString(status);
    e.reason = report.message;
    emit(e);
    return report;
  };

  // planning, with the event that announces it
  std::vector<PlanAction> plan;
  const auto makePlan = [&](bool first, const std::string& why, double latency_ms) {
    const PlannedSteps p = this->plan(goal);
    if (first) report.first_plan = p;
    ExecutorEvent e;
    e.kind = first ? K::kPlanned : K::kReplanned;
    e.plan = p.steps;
    e.cost = p.cost;
    e.optimal = p.optimal;
    e.plan_ms = p.plan_ms;
    e.first_plan_ms = p.first_plan_ms;
    e.reason = why;
    e.latency_ms = latency_ms;
    emit(e);
    plan = p.steps;
    return p.solved;
  };
  if (!makePlan(true, "", 0.0)) {
    return finish(ExecutionStatus::kUnsolvable,
                  "no plan reaches the goal " + goal + " from the current state");
  }
  // takes the pending-change flag; returns the wall latency since the first change [ms]
  const auto takeChanges = [&](bool* pending) {
    std::lock_guard lock(mutex_);
    *pending = changes_pending_;
    changes_pending_ = false;
    return *pending ? msSince(first_change_wall_) : 0.0;
  };
  const auto replan = [&](const std::string& why, double latency_ms) {
    if (latency_ms > 0.0) report.replan_latency_ms.push_back(latency_ms);
    ++report.replans;
    return makePlan(false, why, latency_ms);
  };

  std::map<std::string, int> failures;  // per ground action
  std::size_t i = 0;
  bool retried = false;  // the step at i was retried already
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      if (cancel_requested_) break;
    }
    if (report.replans > options_.max_replans) {
      return finish(ExecutionStatus::kGaveUp, "the task was replanned " +
                                                  std::to_string(report.replans) +
                                                  " times without reaching the goal");
    }
    if (paused()) {
      if (!waitWhilePaused()) break;
      if (!replan("resumed", 0.0)) {
        return finish(ExecutionStatus::kUnsolvable, "no plan reaches the goal after the pause");
      }
      i = 0;
      retried = false;
      continue;
    }
    bool pending = false;
    const double latency = takeChanges(&pending);
    if (pending && !remainingPlanValid(plan, i)) {
      if (!replan("the knowledge base changed", latency)) {
        return finish(ExecutionStatus::kUnsolvable, "no plan reaches the goal after the change");
      }
      i = 0;
      retried = false;
      continue;
    }
    if (i == plan.size()) {
      if (remainingPlanValid(plan, i)) {
        report.end_s = skills_.now();
        return finish(ExecutionStatus::kSucceeded, "");
      }
      if (!replan("the goal does not hold", 0.0)) {
        return finish(ExecutionStatus::kUnsolvable,
                      "the goal no longer holds and cannot be reached");
      }
      i = 0;
      continue;
    }
    const PlanAction action = plan[i];
    ExecutorEvent ask;
    ask.kind = K::kWaitingForConfirmation;
    ask.step = static_cast<int>(i);
    ask.action = action;
    ask.reason = action.text();
    emit(ask);
    if (!user_.confirm(action, action.text())) {
      {
        std::lock_guard lock(mutex_);
        if (cancel_requested_) break;  // the answer was the cancellation
      }
      ExecutorEvent refused = ask;
      refused.kind = K::kRefused;
      emit(refused);
      return finish(ExecutionStatus::kRefused,
                    "the user did not confirm " + action.text() + "; the task was stopped");
    }
    ExecutorEvent confirmed = ask;
    confirmed.kind = K::kConfirmed;
    emit(confirmed);
    {
      // controls that came while the user was asked
      std::lock_guard lock(mutex_);
      if (cancel_requested_ || pause_requested_) continue;
    }

    // run the skill
    ExecutorEvent started = ask;
    started.kind = K::kActionStarted;
    emit(started);
    bool invalidated = false;
    double invalidated_latency_ms = 0.0;
    double stop_requested_at = 0.0;
    double next_progress = options_.progress_step;
    world::SkillHooks hooks;
    hooks.progress = [&](double p) {
      if (p + 1e-9 < next_progress) return;
      next_progress =
          (std::floor(p / options_.progress_step + 1e-9) + 1.0) * options_.progress_step;
      ExecutorEvent e;
      e.kind = K::kProgress;
      e.step = static_cast<int>(i);
      e.action = action;
      e.progress = std::min(1.0, p);
      emit(e);
    };
    hooks.pose = [&](const Eigen::Vector3d& pose, double t) {
      sim_now_ = t;
      if (!sink_) return;
      ExecutorEvent e;
      e.kind = K::kPose;
      e.sim_time_s = t;
      e.pose = pose;
      sink_(e);
    };
    hooks.stop_requested = [&] {
      bool changed = false;
      {
        std::lock_guard lock(mutex_);
        if (cancel_requested_ || interrupt_requested_) {
          stop_requested_at = interrupt_requested_at_s_;
          return true;
        }
        changed = changes_pending_;
        if (changed) {
          changes_pending_ = false;
          invalidated_latency_ms = msSince(first_change_wall_);
          stop_requested_at = first_change_sim_s_;
        }
      }
      if (changed && !remainingPlanValid(plan, i)) {
        invalidated = true;
        return true;
      }
      return false;
    };
    ActionRecord record;
    record.action = action;
    record.confirmed = true;
    record.start_s = skills_.now();
    const world::SkillResult result = skills_.execute(action, hooks);
    record.end_s = skills_.now();
    record.status = result.status;
    record.reason = result.reason;
    report.actions.push_back(record);

    if (result.ok()) {
      report.executed_cost += applyEffects(action);
      ExecutorEvent done = started;
      done.kind = K::kActionSucceeded;
      emit(done);
      if (verify(skills_.now()) > 0) ++report.mismatches;
      ++i;
      retried = false;
      continue;
    }
    writeRobotFacts();  // a braked or failed action may have moved the robot
    if (result.status == world::SkillStatus::kInterrupted) {
      ++report.interruptions;
      const double stop_latency_s = std::max(0.0, skills_.now() - stop_requested_at);
      report.stop_latency_s.push_back(stop_latency_s);
      ExecutorEvent e = started;
      e.kind = K::kInterrupted;
      e.reason =
          invalidated ? "the knowledge base changed: the plan no longer holds" : result.reason;
      e.latency_ms = 1000.0 * stop_latency_s;
      emit(e);
      if (verify(skills_.now()) > 0) ++report.mismatches;
      if (invalidated) {
        if (!replan("the knowledge base changed during " + action.text(), invalidated_latency_ms)) {
          return finish(ExecutionStatus::kUnsolvable,
                        "no plan reaches the goal after the knowledge base changed");
        }
        i = 0;
        retried = false;
      }
      continue;  // cancel ends the loop, a user interrupt pauses at the top
    }
    ExecutorEvent failed = started;
    failed.kind = K::kActionFailed;
    failed.reason = result.reason;
    failed.status = std::string(world::toString(result.status));
    emit(failed);
    if (verify(skills_.now()) > 0) ++report.mismatches;
    const int count = ++failures[action.text()];
    if (count >= options_.max_failures) {
      return finish(ExecutionStatus::kGaveUp, explainFailure(action, result.reason));
    }
    if (!retried) {
      retried = true;  // once, the same action again
      ++report.retries;
      continue;
    }
    if (!replan(action.text() + " failed twice", 0.0)) {
      return finish(ExecutionStatus::kUnsolvable, explainFailure(action, result.reason));
    }
    i = 0;
    retried = false;
  }
  return finish(ExecutionStatus::kCancelled, "the task was cancelled");
}

}  // namespace mobimo::assist
