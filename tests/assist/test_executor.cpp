// The executor: plan, confirm, run, write back; interruption, pause, cancel; monitoring; retry
// then replan; confirmations never skipped; the knowledge base equals the world after every run.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <iostream>
#include <mutex>
#include <thread>

#include "executor_test_support.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {
namespace {

using executor_test::kbFacts;
using executor_test::Lab;
using executor_test::RecordingSkills;
using executor_test::ScriptedUser;
using executor_test::worldFacts;
using kb_test::ScratchDir;
using K = ExecutorEvent::Kind;

std::vector<std::string> texts(const std::vector<PlanAction>& actions) {
  std::vector<std::string> out;
  for (const PlanAction& a : actions) out.push_back(a.text());
  return out;
}

// the optimal cost of `goal` from the knowledge base's state by A* with LM-cut
double optimalCost(const KnowledgeBase& kb, const std::string& goal) {
  PlannerOptions o;
  o.algorithm = SearchAlgorithm::AStar;
  const PlanResult r = planProblem(kb.domain(), kb.toProblem("check", goal), o);
  EXPECT_EQ(r.status, SearchStatus::Solved);
  return r.cost;
}

TEST(PlanActionTest, ParsesAndPrints) {
  const PlanAction a = parsePlanAction("  (GRASP omnirob c1  shelf-left) ");
  EXPECT_EQ(a.name, "grasp");
  EXPECT_EQ(a.args, (std::vector<std::string>{"omnirob", "c1", "shelf-left"}));
  EXPECT_EQ(a.text(), "(grasp omnirob c1 shelf-left)");
  EXPECT_THROW(parsePlanAction("grasp omnirob"), std::invalid_argument);
  EXPECT_THROW(parsePlanAction("(grasp (omnirob))"), std::invalid_argument);
  EXPECT_THROW(parsePlanAction("()"), std::invalid_argument);
}

TEST(ExecutorTest, FetchAndCarryReachesTheGoalWithOptimalCostAndTheKbEqualsTheWorld) {
  ScratchDir dir("executor");
  Lab lab(dir.path());
  ScriptedUser user;
  RecordingSkills skills(*lab.household);
  Executor executor(*lab.kb, skills, user);
  executor.setObserver(lab.household.get());
  const std::string goal = "(= (position c1) lab-table)";
  const double optimal = optimalCost(*lab.kb, goal);
  const ExecutionReport r = executor.run(goal);
  EXPECT_EQ(r.status, ExecutionStatus::kSucceeded) << r.message;
  EXPECT_EQ(
      texts(skills.calls),
      (std::vector<std::string>{"(approach omnirob shelf-left)", "(grasp omnirob c1 shelf-left)",
                                "(approach omnirob lab-table)", "(drop omnirob c1 lab-table)"}));
  EXPECT_EQ(texts(user.asked), texts(skills.calls));  // each call asked first, in order
  EXPECT_DOUBLE_EQ(r.executed_cost, optimal);
  EXPECT_TRUE(r.first_plan.optimal);
  EXPECT_EQ(r.mismatches, 0);
  EXPECT_EQ(kbFacts(*lab.kb), worldFacts(*lab.household));
  // the world, read by itself, has the cup on the table
  EXPECT_EQ(worldFacts(*lab.household).count(KbFact{"position", {"c1", "lab-table"}}), 1u);
}

TEST(ExecutorTest, ARefusedConfirmationRunsNothingMore) {
  ScratchDir dir("executor");
  Lab lab(dir.path());
  ScriptedUser user(/*refuse_at=*/1);
  RecordingSkills skills(*lab.household);
  Executor executor(*lab.kb, skills, user);
  executor.setObserver(lab.household.get());
  const ExecutionReport r = executor.run("(= (position c1) lab-table)");
  EXPECT_EQ(r.status, ExecutionStatus::kRefused);
  ASSERT_EQ(user.asked.size(), 2u);
  ASSERT_EQ(skills.calls.size(), 1u);  // only the confirmed first action ran
  EXPECT_EQ(skills.calls[0], user.asked[0]);
  EXPECT_EQ(kbFacts(*lab.kb), worldFacts(*lab.household));
  EXPECT_EQ(user.told.size(), 1u);
}

TEST(ExecutorTest, AFailedActionIsRetriedOnceThenReplannedThenTheUserIsTold) {
  ScratchDir dir("executor");
  HouseholdOptions options = executor_test::exactHousehold();
  options.actions["grasp"].failure_rate = 1.0;  // every grasp misses
  Lab lab(dir.path(), "lab.pddl", "lab.layout.json", options);
  ScriptedUser user;
  RecordingSkills skills(*lab.household);
  ExecutorOptions eo;
  eo.max_failures = 4;
  Executor executor(*lab.kb, skills, user, eo);
  executor.setObserver(lab.household.get());
  std::vector<K> kinds;
  executor.setEventSink([&](const ExecutorEvent& e) {
    if (e.kind == K::kActionFailed || e.kind == K::kReplanned || e.kind == K::kActionStarted)
      kinds.push_back(e.kind);
  });
  const ExecutionReport r = executor.run("(= (position c1) lab-table)");
  EXPECT_EQ(r.status, ExecutionStatus::kGaveUp);
  // approach, grasp x (fail, retry fail), replan, grasp (fail, retry fail) -> told
  EXPECT_EQ(kinds,
            (std::vector<K>{K::kActionStarted, K::kActionStarted, K::kActionFailed,
                            K::kActionStarted, K::kActionFailed, K::kReplanned, K::kActionStarted,
                            K::kActionFailed, K::kActionStarted, K::kActionFailed}));
  EXPECT_EQ(r.retries, 2);
  EXPECT_EQ(r.replans, 1);
  int grasps = 0;
  for (const PlanAction& a : skills.calls) grasps += a.name == "grasp" ? 1 : 0;
  EXPECT_EQ(grasps, 4);
  // told in words built from the referring expressions: c1 is the only red thing
  ASSERT_EQ(user.told.size(), 1u);
  EXPECT_NE(user.told[0].find("the cup"), std::string::npos) << user.told[0];
  EXPECT_NE(user.told[0].find("could not be grasped"), std::string::npos) << user.told[0];
  EXPECT_EQ(user.told[0].find("c1"), std::string::npos)
      << "a name instead of a reference: " << user.told[0];
  EXPECT_EQ(kbFacts(*lab.kb), worldFacts(*lab.household));
}

TEST(ExecutorTest, ASingleFailureIsRetriedAndTheTaskSucceeds) {
  ScratchDir dir("executor");
  Lab lab(dir.path());
  ScriptedUser user;
  RecordingSkills skills(*lab.household);
  Executor executor(*lab.kb, skills, user);
  executor.setObserver(lab.household.get());
  executor.setEventSink([&](const ExecutorEvent& e) {
    if (e.kind == K::kActionStarted && e.action->name == "grasp" && skills.calls.size() == 1)
      skills.fail_next = 1;
  });
  const ExecutionReport r = executor.run("(= (position c1) lab-table)");
  EXPECT_EQ(r.status, ExecutionStatus::kSucceeded);
  EXPECT_EQ(r.retries, 1);
  EXPECT_EQ(r.replans, 0);
  EXPECT_EQ(skills.calls.size(), 5u);
  EXPECT_EQ(texts(user.asked), texts(skills.calls));
  EXPECT_EQ(kbFacts(*lab.kb), worldFacts(*lab.household));
}

// Runs the executor on a thread; the sink hands the first event matching `when` to the test.
struct Background {
  Background(Executor& executor, const std::string& goal) {
    thread = std::thread([&executor, goal, this] {
      const ExecutionReport r = executor.run(goal);
      std::lock_guard lock(mutex);
      report = r;
      done = true;
      changed.notify_all();
    });
  }
  ~Background() {
    if (thread.joinable()) thread.join();
  }
  bool waitFor(const std::function<bool()>& condition) {
    std::unique_lock lock(mutex);
    return changed.wait_for(lock, std::chrono::seconds(20), condition);
  }
  std::mutex mutex;
  std::condition_variable changed;
  std::thread thread;
  std::optional<ExecutionReport> report;
  bool done = false;
  std::vector<ExecutorEvent> events;
};

// Seen from the executor's event sink: has it reported `paused` yet? `wait` blocks until it has
// (at most 20 s) on the test's thread.
class PausedSignal {
 public:
  void notice(const ExecutorEvent& e) {
    if (e.kind != K::kPaused) return;
    const std::lock_guard lock(mutex_);
    paused_ = true;
    changed_.notify_all();
  }
  bool seen() {
    const std::lock_guard lock(mutex_);
    return paused_;
  }
  bool wait() {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, std::chrono::seconds(20), [this] { return paused_; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  bool paused_ = false;
};

TEST(ExecutorTest, InterruptBrakesWithinAHundredMillisecondsKeepsTheKbTrueAndResumeFinishes) {
  ScratchDir dir("executor");
  Lab lab(dir.path());
  ScriptedUser user;
  RecordingSkills skills(*lab.household);
  Executor executor(*lab.kb, skills, user);
  executor.setObserver(lab.household.get());
  bool asked = false;
  PausedSignal paused;
  std::optional<double> speed_when_asked;
  executor.setEventSink([&](const ExecutorEvent& e) {
    // interrupt the second approach half way, while the base drives at cruise speed
    if (e.kind == K::kProgress && !asked && e.action->name == "approach" &&
        skills.calls.size() == 3 && e.progress >= 0.5) {
      asked = true;
      speed_when_asked = lab.household->baseSpeed();
      executor.interrupt();
    }
    paused.notice(e);
  });
  Background run(executor, "(= (position c1) lab-table)");
  ASSERT_TRUE(paused.wait());
  // stopped, braked within 100 ms (simulated), and the knowledge base says where the robot is
  ASSERT_TRUE(speed_when_asked);
  EXPECT_GT(*speed_when_asked, 0.2);
  EXPECT_EQ(lab.household->baseSpeed(), 0.0);
  EXPECT_GT(lab.household->lastStopLatency(), 0.0);
  EXPECT_LE(lab.household->lastStopLatency(), 0.1);
  EXPECT_EQ(kbFacts(*lab.kb), worldFacts(*lab.household));
  EXPECT_TRUE(lab.kb->query({"", "at", "", ""}).empty());  // between places: at nothing
  const auto calls_while_paused = skills.calls.size();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(skills.calls.size(), calls_while_paused);  // holds until resumed
  executor.resume();
  ASSERT_TRUE(run.waitFor([&] { return run.done; }));
  EXPECT_EQ(run.report->status, ExecutionStatus::kSucceeded);
  EXPECT_EQ(run.report->interruptions, 1);
  ASSERT_EQ(run.report->stop_latency_s.size(), 1u);
  EXPECT_LE(run.report->stop_latency_s[0], 0.1);
  EXPECT_EQ(texts(user.asked), texts(skills.calls));
  EXPECT_EQ(kbFacts(*lab.kb), worldFacts(*lab.household));
}

TEST(ExecutorTest, CancelBrakesAndEndsTheTask) {
  ScratchDir dir("executor");
  Lab lab(dir.path());
  ScriptedUser user;
  RecordingSkills skills(*lab.household);
  Executor executor(*lab.kb, skills, user);
  executor.setObserver(lab.household.get());
  executor.setEventSink([&](const ExecutorEvent& e) {
    if (e.kind == K::kProgress && e.progress >= 0.5 && skills.calls.size() == 1) executor.cancel();
  });
  const ExecutionReport r = executor.run("(= (position c1) lab-table)");
  EXPECT_EQ(r.status, ExecutionStatus::kCancelled);
  EXPECT_EQ(skills.calls.size(), 1u);
  EXPECT_EQ(lab.household->baseSpeed(), 0.0);
  EXPECT_LE(lab.household->lastStopLatency(), 0.1);
  EXPECT_EQ(kbFacts(*lab.kb), worldFacts(*lab.household));
}

TEST(ExecutorTest, PauseFinishesTheRunningActionThenHolds) {
  ScratchDir dir("executor");
  Lab lab(dir.path());
  ScriptedUser user;
  RecordingSkills skills(*lab.household);
  Executor executor(*lab.kb, skills, user);
  executor.setObserver(lab.household.get());
  PausedSignal paused;
  executor.setEventSink([&](const ExecutorEvent& e) {
    if (e.kind == K::kProgress && e.progress >= 0.5 && skills.calls.size() == 2 &&
        !executor.paused() && !paused.seen())
      executor.pause();
    paused.notice(e);
  });
  Background run(executor, "(= (position c1) lab-table)");
  ASSERT_TRUE(paused.wait());
  // the grasp completed: the cup is in the gripper in the world and in the knowledge base
  EXPECT_EQ(skills.calls.size(), 2u);
  EXPECT_EQ(worldFacts(*lab.household).count(KbFact{"position", {"c1", "omnirob"}}), 1u);
  EXPECT_EQ(kbFacts(*lab.kb), worldFacts(*lab.household));
  executor.resume();
  ASSERT_TRUE(run.waitFor([&] { return run.done; }));
  EXPECT_EQ(run.report->status, ExecutionStatus::kSucceeded);
  EXPECT_EQ(run.report->interruptions, 0);
  EXPECT_EQ(kbFacts(*lab.kb), worldFacts(*lab.household));
}

// The lab of the monitoring tests: the executor hears every knowledge-base change, and someone
// else can move an object (in the world, and perception tells the knowledge base).
struct MonitoredLab {
  explicit MonitoredLab(const std::string& problem = "lab.pddl",
                        const std::string& layout = "lab.layout.json")
      : dir("executor"),
        lab(dir.path(), problem, layout),
        skills(*lab.household),
        executor(*lab.kb, skills, user) {
    executor.setObserver(lab.household.get());
    lab.kb->setChangeListener([this](const KbChange& c) { executor.notifyChange(c); });
  }
  ~MonitoredLab() { lab.kb->setChangeListener(nullptr); }
  MonitoredLab(const MonitoredLab&) = delete;
  MonitoredLab& operator=(const MonitoredLab&) = delete;
  void moveBySomeoneElse(const std::string& object, const std::string& holder) {
    lab.household->moveObject(object, holder);
    KbPatch p;
    p.add.push_back(KbFact{"position", {object, holder}});
    lab.kb->patch(object, p);
  }
  ScratchDir dir;
  Lab lab;
  ScriptedUser user;
  RecordingSkills skills;
  Executor executor;
};

TEST(ExecutorTest, AnObjectMovedBySomeoneElseInterruptsTheMotionAndReplans) {
  MonitoredLab m;
  auto& [dir, lab, user, skills, executor] = m;
  // while the robot drives to shelf-left for c1, someone puts c1 on shelf-right
  bool moved = false;
  lab.household->setStepCallback([&](double t) {
    if (!moved && t > 8.0 && skills.calls.size() == 1) {
      moved = true;
      m.moveBySomeoneElse("c1", "shelf-right");
    }
  });
  std::vector<ExecutorEvent> events;
  executor.setEventSink([&](const ExecutorEvent& e) {
    if (e.kind == K::kInterrupted || e.kind == K::kReplanned) events.push_back(e);
  });
  const ExecutionReport r = executor.run("(= (position c1) lab-table)");
  ASSERT_TRUE(moved);
  EXPECT_EQ(r.status, ExecutionStatus::kSucceeded) << r.message;
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, K::kInterrupted);
  EXPECT_EQ(events[0].action->text(), "(approach omnirob shelf-left)");
  EXPECT_LE(events[0].latency_ms, 100.0);  // simulated: change -> standstill
  EXPECT_EQ(events[1].kind, K::kReplanned);
  ASSERT_FALSE(events[1].plan.empty());
  EXPECT_EQ(events[1].plan[0].text(), "(approach omnirob shelf-right)");
  EXPECT_EQ(r.replan_latency_ms.size(), 1u);
  EXPECT_EQ(
      texts(skills.calls),
      (std::vector<std::string>{"(approach omnirob shelf-left)", "(approach omnirob shelf-right)",
                                "(grasp omnirob c1 shelf-right)", "(approach omnirob lab-table)",
                                "(drop omnirob c1 lab-table)"}));
  EXPECT_EQ(kbFacts(*lab.kb), worldFacts(*lab.household));
}

TEST(ExecutorTest, AChangeThatKeepsThePlanValidChangesNothing) {
  MonitoredLab m;
  auto& [dir, lab, user, skills, executor] = m;
  bool moved = false;
  lab.household->setStepCallback([&](double t) {
    if (!moved && t > 8.0) {
      moved = true;
      m.moveBySomeoneElse("c2", "shelf-right");  // not needed by the plan
    }
  });
  const ExecutionReport r = executor.run("(= (position c1) lab-table)");
  ASSERT_TRUE(moved);
  EXPECT_EQ(r.status, ExecutionStatus::kSucceeded);
  EXPECT_EQ(r.replans, 0);
  EXPECT_EQ(r.interruptions, 0);
  EXPECT_EQ(skills.calls.size(), 4u);
  EXPECT_EQ(kbFacts(*lab.kb), worldFacts(*lab.household));
}

TEST(ExecutorTest, AClosedDoorMakesTheRobotTakeAnotherWay) {
  MonitoredLab m("domestic-s1.pddl", "domestic.layout.json");
  auto& [dir, lab, user, skills, executor] = m;
  bool closed = false;
  lab.household->setStepCallback([&](double t) {
    if (!closed && t > 1.0) {  // while the move plans its path
      closed = true;
      lab.household->setDoor("kitchen", "garden", false);
      for (const auto& [from, to] :
           {std::pair<std::string, std::string>{"kitchen", "garden"}, {"garden", "kitchen"}}) {
        KbPatch p;
        p.remove.push_back(KbFact{"connected", {from, to}});
        lab.kb->patch(from, p);
      }
    }
  });
  const std::string goal = "(= (in-room omnirob) garden)";
  const ExecutionReport r = executor.run(goal);
  lab.kb->setChangeListener(nullptr);
  EXPECT_EQ(r.status, ExecutionStatus::kSucceeded) << r.message;
  EXPECT_EQ(r.first_plan.cost, 3.0);
  EXPECT_EQ(r.replans, 1);
  EXPECT_EQ(texts(skills.calls), (std::vector<std::string>{"(move omnirob kitchen garden)",
                                                           "(move omnirob kitchen living-room)",
                                                           "(move omnirob living-room garden)"}));
  EXPECT_EQ(kbFacts(*lab.kb), worldFacts(*lab.household));
}

// Executed plans on the study tasks S1-S5 have the optimal costs (docs/assist.md: A* with LM-cut
// 3, 19, 10, 13, 19), with the knowledge base equal to the world at the end.
TEST(ExecutorTest, StudyTasksAreExecutedAtOptimalCost) {
  const std::vector<std::pair<std::string, double>> tasks = {{"domestic-s1.pddl", 3},
                                                             {"domestic-s3.pddl", 10},
                                                             {"domestic-s4.pddl", 13},
                                                             {"domestic-s2.pddl", 19},
                                                             {"domestic-s5.pddl", 19}};
  for (const auto& [file, optimal] : tasks) {
    ScratchDir dir("executor-" + file);
    Lab lab(dir.path(), file, "domestic.layout.json");
    ScriptedUser user;
    ExecutorOptions eo;
    eo.plan_time_s = 30.0;  // room for A* with LM-cut on S2 and S5 on a loaded machine
    Executor executor(*lab.kb, *lab.household, user, eo);
    executor.setObserver(lab.household.get());
    const auto start = std::chrono::steady_clock::now();
    const ExecutionReport r = executor.run(readGoalText(executor_test::kScenes / file));
    std::cerr << file << ": " << r.actions.size() << " actions, cost " << r.executed_cost
              << ", first plan " << r.first_plan.first_plan_ms << " ms, anytime "
              << r.first_plan.plan_ms << " ms, run "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()
              << " s\n";
    EXPECT_EQ(r.status, ExecutionStatus::kSucceeded) << file << ": " << r.message;
    EXPECT_TRUE(r.first_plan.optimal) << file;
    EXPECT_DOUBLE_EQ(r.executed_cost, optimal) << file;
    EXPECT_EQ(r.mismatches, 0) << file;
    EXPECT_EQ(kbFacts(*lab.kb), worldFacts(*lab.household)) << file;
  }
}

}  // namespace
}  // namespace mobimo::assist
