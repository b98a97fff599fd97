// The experiments of Tables 6.2 and 6.3 in the simulated household: the knowledge base equals
// the world after every run, no action runs unconfirmed, the counts add up, runs repeat.
#include <gtest/gtest.h>

#include "executor_test_support.hpp"
#include "mobimo/assist/experiment.hpp"

namespace mobimo::assist {
namespace {

using kb_test::ScratchDir;
using nlohmann::json;

ExperimentOptions lab(ExperimentTask task, const std::filesystem::path& dir, int runs) {
  ExperimentOptions o;
  o.task = task;
  o.runs = runs;
  o.domain_file = executor_test::kScenes / "domestic.pddl";
  o.problem_file = executor_test::kScenes / "lab.pddl";
  o.layout_file = executor_test::kScenes / "lab.layout.json";
  o.work_dir = dir;
  o.keep_timeline = false;
  return o;
}

const ActionTypeStats& row(const ExperimentResult& r, const std::string& type) {
  for (const ActionTypeStats& s : r.actions)
    if (s.type == type) return s;
  throw std::runtime_error("no row " + type);
}

TEST(ExperimentTest, FetchAndCarryWithoutFaultsRunsExactlyTheFourStepPlans) {
  ScratchDir dir("experiment");
  ExperimentOptions o = lab(ExperimentTask::kFetchAndCarry, dir.path(), 8);
  for (auto& [name, model] : o.household.actions) model.failure_rate = 0.0;
  o.moved_object_rate = 0.0;
  o.closed_door_rate = 0.0;
  const ExperimentResult r = runExperiment(o);
  EXPECT_EQ(r.task_success, 1.0);
  EXPECT_EQ(r.kb_world_mismatches, 0);
  EXPECT_EQ(r.unconfirmed_actions, 0);
  EXPECT_EQ(r.replans, 0);
  // approach, grasp, approach, drop per run (the robot starts at no furniture)
  EXPECT_EQ(row(r, "approach").scheduled, 16);
  EXPECT_EQ(row(r, "approach").executed, 16);
  EXPECT_EQ(row(r, "grasp").executed, 8);
  EXPECT_EQ(row(r, "drop").executed, 8);
  EXPECT_EQ(row(r, "total").success_rate, 1.0);
  EXPECT_EQ(r.first_plans_optimal, 8);
}

TEST(ExperimentTest, TheReportHasTheTablesATimelinePerRunAndTheBasePathOverTheMap) {
  ScratchDir dir("experiment");
  ExperimentOptions o = lab(ExperimentTask::kFetchAndCarry, dir.path(), 2);
  o.keep_timeline = true;
  const ExperimentResult r = runExperiment(o);
  const std::string html = experimentReportHtml(r);
  const auto count = [&](const std::string& what) {
    int n = 0;
    for (auto at = html.find(what); at != std::string::npos; at = html.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("<details>"), 2);                            // one section per run
  EXPECT_EQ(count("<polyline"), 2);                            // its base path
  EXPECT_EQ(count(">action_started<"), count(">confirmed<"));  // its timeline
  EXPECT_GE(count(">action_started<"), 8);
  // the map under the paths: the layout's approach poses (lab-table, two shelves, me) and door
  EXPECT_EQ(2 * static_cast<int>(r.map_points.size()), count("<circle"));  // under each path
  EXPECT_GE(r.map_points.size(), 5u);
  EXPECT_NE(html.find(">lab-table</text>"), std::string::npos);
  EXPECT_NE(html.find("33.05"), std::string::npos);  // the seed's approach runtime beside ours
}

TEST(ExperimentTest, WithTheSeedsFaultsAndDisturbancesTheKbStaysTrueAndEveryActionIsConfirmed) {
  ScratchDir dir("experiment");
  for (const ExperimentTask task : {ExperimentTask::kFetchAndCarry, ExperimentTask::kDrinking}) {
    ExperimentOptions o = lab(task, dir.path(), 12);
    o.moved_object_rate = 0.5;
    o.closed_door_rate = 0.5;
    const ExperimentResult r = runExperiment(o);
    EXPECT_EQ(r.kb_world_mismatches, 0) << toString(task);
    EXPECT_EQ(r.unconfirmed_actions, 0) << toString(task);
    int confirmations = 0;
    int calls = 0;
    for (const ExperimentRun& run : r.run_details) {
      confirmations += run.confirmations;
      calls += static_cast<int>(run.report.actions.size());
      EXPECT_TRUE(run.kb_world_match) << toString(task) << " run " << run.index;
    }
    EXPECT_EQ(confirmations, calls) << toString(task);
    EXPECT_EQ(row(r, "total").executed, calls);
    // executed >= scheduled for the failing types: a failure costs a retry
    EXPECT_GE(row(r, "grasp").executed, row(r, "grasp").scheduled);
    EXPECT_GT(r.task_success, 0.8) << toString(task);
    if (task == ExperimentTask::kDrinking) {
      EXPECT_EQ(r.pours, row(r, "pour").executed);
      EXPECT_LT(std::abs(r.fill_error_mm_mean), 10.0);
    }
  }
}

TEST(ExperimentTest, EveryGraspFailingEndsEveryRunWithTheKbStillTrue) {
  ScratchDir dir("experiment");
  ExperimentOptions o = lab(ExperimentTask::kFetchAndCarry, dir.path(), 3);
  o.household.actions["grasp"].failure_rate = 1.0;
  const ExperimentResult r = runExperiment(o);
  EXPECT_EQ(r.task_success, 0.0);
  EXPECT_EQ(r.kb_world_mismatches, 0);
  EXPECT_EQ(row(r, "grasp").success_rate, 0.0);
  for (const ExperimentRun& run : r.run_details) {
    EXPECT_EQ(run.report.status, ExecutionStatus::kGaveUp);
    EXPECT_NE(run.report.message.find("could not be grasped"), std::string::npos)
        << run.report.message;
  }
}

TEST(ExperimentTest, TheSameSeedGivesTheSameResult) {
  ScratchDir dir("experiment");
  ExperimentOptions o = lab(ExperimentTask::kDrinking, dir.path(), 3);
  json a = toJson(runExperiment(o));
  json b = toJson(runExperiment(o));
  // planning times are wall clock; everything else is simulated
  for (json* j : {&a, &b}) {
    j->erase("first_plan_ms_max");
    j->erase("max_replan_latency_ms");
  }
  EXPECT_EQ(a, b);
  o.seed = 2;
  json c = toJson(runExperiment(o));
  c.erase("first_plan_ms_max");
  c.erase("max_replan_latency_ms");
  EXPECT_NE(a, c);
}

}  // namespace
}  // namespace mobimo::assist
