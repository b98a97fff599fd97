// The executor on the robot's real skills (nav + manip) in the lab world: the knowledge base
// equals the world at the end (checked against the geometry, not only the derived facts), an
// interruption brakes the base within 100 ms simulated, a failed grasp is retried, then replanned.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <numbers>

#include "executor_test_support.hpp"
#include "mobimo/assist/experiment.hpp"
#include "mobimo/assist/plan_validator.hpp"
#include "mobimo/assist/robot_skills.hpp"
#include "mobimo/assist/task_search.hpp"
#include "mobimo/manip/ptrm_io.hpp"
#include "mobimo/world/world.hpp"

namespace mobimo::assist {
namespace {

using kb_test::ScratchDir;

const std::filesystem::path kWorld = std::filesystem::path(MOBIMO_SOURCE_DIR) / "worlds/lab.yaml";

// One road-map (5000 upright nodes, as docs/manipulation.md) for all tests (about 5 s of CPU
// to build on 2 cores, once).
class RobotSkillsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    description_ = std::make_shared<const world::WorldDescription>(world::loadWorld(kWorld));
    manip::ManipParams params;
    params.map_nodes = kNodes;
    // built once per machine and shared by the test processes (ctest runs each test in its
    // own): written to a private file, then renamed into place, so no process reads half a file
    const std::filesystem::path cache =
        std::filesystem::temp_directory_path() / "mobimo-test-ptrm-lab-5000";
    const bool cached = std::filesystem::is_regular_file(cache / "upright.h5");
    setup_ =
        std::make_shared<manip::ManipSetup>(description_, cached ? cache.string() : "", params);
    const manip::PtrmMap& map = setup_->map("upright");
    if (!cached) {
      std::filesystem::create_directories(cache);
      const std::filesystem::path mine = cache / ("upright." + std::to_string(::getpid()) + ".h5");
      manip::savePtrm(map, mine.string());
      std::filesystem::rename(mine, cache / "upright.h5");
    }
    domain_ = std::make_unique<Domain>(loadDomain(executor_test::kScenes / "domestic.pddl"));
  }
  static void TearDownTestSuite() {
    setup_.reset();
    description_.reset();
    domain_.reset();
  }
  static RobotSkillsOptions noFaults() {
    RobotSkillsOptions o;
    o.failure_rates.clear();
    return o;
  }
  static constexpr int kNodes = 5000;
  static std::shared_ptr<const world::WorldDescription> description_;
  static std::shared_ptr<manip::ManipSetup> setup_;
  static std::unique_ptr<Domain> domain_;
};
std::shared_ptr<const world::WorldDescription> RobotSkillsTest::description_;
std::shared_ptr<manip::ManipSetup> RobotSkillsTest::setup_;
std::unique_ptr<Domain> RobotSkillsTest::domain_;

// Is `p` standing on a support surface of `f` (inside its rectangle, resting on it)?
bool standsOn(const world::Furniture& f, const world::Object& o, const Eigen::Vector3d& p) {
  const Eigen::Vector2d d = p.head<2>() - f.pose.head<2>();
  const double c = std::cos(f.pose.z()), s = std::sin(f.pose.z());
  const Eigen::Vector2d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  std::vector<world::SupportSurface> surfaces = f.surfaces;
  if (surfaces.empty())
    surfaces.push_back({"top", Eigen::Vector2d::Zero(), f.size.head<2>(), f.size.z()});
  for (const world::SupportSurface& sf : surfaces) {
    const Eigen::Vector2d rel = local - sf.center;
    if (std::abs(rel.x()) <= sf.size.x() / 2 && std::abs(rel.y()) <= sf.size.y() / 2 &&
        std::abs(p.z() - o.height / 2 - sf.height) < 0.01)
      return true;
  }
  return false;
}

TEST_F(RobotSkillsTest, ShortFetchAndCarryRunsEndWithTheKbEqualToTheWorld) {
  ScratchDir dir("robot-experiment");
  ExperimentOptions o;
  o.task = ExperimentTask::kFetchAndCarry;
  o.skills = ExperimentSkills::kRobot;
  o.runs = 2;
  o.seed = 3;
  o.domain_file = executor_test::kScenes / "domestic.pddl";
  o.world_file = kWorld;
  o.manip_setup = setup_;
  o.work_dir = dir.path();
  o.moved_object_rate = 0.0;
  o.robot.failure_rates.clear();
  const ExperimentResult r = runExperiment(o);
  EXPECT_EQ(r.unconfirmed_actions, 0);
  EXPECT_EQ(r.kb_world_mismatches, 0);
  for (const ExperimentRun& run : r.run_details) {
    std::string timeline;
    for (const ExecutorEvent& e : run.timeline) timeline += toJson(e).dump() + "\n";
    EXPECT_TRUE(run.task_success) << run.goal << ": " << run.report.message << "\n" << timeline;
    // real motion: the base drove (a trace of control steps) and time passed
    EXPECT_GT(run.report.end_s - run.report.start_s, 10.0);
  }
  EXPECT_EQ(r.ptrm_nodes, kNodes);
}

TEST_F(RobotSkillsTest, AGraspAndDropMovesTheCupOntoTheTableAndTheKbFollows) {
  ScratchDir dir("robot-carry");
  RobotSkills robot(*domain_, setup_, world::WorldState(description_), noFaults());
  KnowledgeBaseOptions kb_options;
  kb_options.synchronous_full = false;
  KnowledgeBase kb(*domain_, dir.path() / "kb.sqlite", kb_options);
  kb.importProblem(parseProblem(robot.problemText("lab"), *domain_));
  executor_test::ScriptedUser user;
  Executor executor(kb, robot, user);
  executor.setObserver(&robot);
  const ExecutionReport report = executor.run("(= (position c1) table)");
  ASSERT_EQ(report.status, ExecutionStatus::kSucceeded) << report.message;
  EXPECT_EQ(report.mismatches, 0);
  // independent of the fact derivation: the geometry says where the cup is
  const world::Object& cup = *description_->findObject("c1");
  EXPECT_EQ(robot.state().object("c1").on, "table");
  EXPECT_TRUE(
      standsOn(*description_->findFurniture("table"), cup, robot.state().object("c1").position));
  EXPECT_FALSE(robot.state().attached().has_value());
  EXPECT_EQ(executor_test::kbFacts(kb), executor_test::worldFacts(robot));
  // the other objects did not move
  for (const char* other : {"b1", "g1", "c2"}) {
    const world::Object& ob = *description_->findObject(other);
    EXPECT_LT((robot.state().object(other).position - ob.position).norm(), 1e-9) << other;
  }
}

TEST_F(RobotSkillsTest, AnInterruptionBrakesTheBaseWithin100MsSimulated) {
  RobotSkills robot(*domain_, setup_, world::WorldState(description_), noFaults());
  double requested_at = -1.0;
  std::vector<std::pair<double, Eigen::Vector3d>> poses;
  world::SkillHooks hooks;
  hooks.pose = [&](const Eigen::Vector3d& p, double t) { poses.emplace_back(t, p); };
  hooks.stop_requested = [&] {
    // stop once the base drove for a second
    if (requested_at < 0.0 && !poses.empty() && poses.back().first > 1.0)
      requested_at = poses.back().first;
    return requested_at >= 0.0;
  };
  const Eigen::Vector3d start = robot.state().base_pose;
  const world::SkillResult r =
      robot.execute(PlanAction{"approach", {"omnirob", "shelf-right"}}, hooks);
  ASSERT_EQ(r.status, world::SkillStatus::kInterrupted) << r.reason;
  ASSERT_GE(requested_at, 0.0);
  EXPECT_LE(robot.now() - requested_at, 0.1);
  EXPECT_GE(robot.lastStopLatency(), 0.0);
  EXPECT_LE(robot.lastStopLatency(), 0.1);
  // it had moved, stands where the last control step left it, and is at nothing any more
  EXPECT_GT((robot.state().base_pose - start).head<2>().norm(), 0.05);
  EXPECT_LT((robot.state().base_pose - poses.back().second).head<2>().norm(), 0.01);
  EXPECT_TRUE(robot.state().at.empty());
  bool at_fact = false;
  for (const KbFact& f : robot.robotFacts()) at_fact = at_fact || f.predicate == "at";
  EXPECT_FALSE(at_fact);
}

TEST_F(RobotSkillsTest, AFailedGraspIsRetriedThenReplannedAndTheKbStaysTrue) {
  ScratchDir dir("robot-grasp-fails");
  RobotSkillsOptions options = noFaults();
  options.failure_rates["grasp"] = 1.0;  // every grasp: an injected fault during the arm motion
  RobotSkills robot(*domain_, setup_, world::WorldState(description_), options);
  KnowledgeBaseOptions kb_options;
  kb_options.synchronous_full = false;
  KnowledgeBase kb(*domain_, dir.path() / "kb.sqlite", kb_options);
  kb.importProblem(parseProblem(robot.problemText("lab"), *domain_));
  executor_test::ScriptedUser user;
  ExecutorOptions eo;
  eo.max_failures = 3;
  Executor executor(kb, robot, user, eo);
  executor.setObserver(&robot);
  std::vector<std::string> events;
  executor.setEventSink([&](const ExecutorEvent& e) {
    if (e.kind == ExecutorEvent::Kind::kActionFailed) events.push_back("failed " + e.action->name);
    if (e.kind == ExecutorEvent::Kind::kReplanned) events.push_back("replanned");
  });
  const ExecutionReport report = executor.run("(= (position c1) table)");
  EXPECT_EQ(report.status, ExecutionStatus::kGaveUp);
  EXPECT_EQ(report.retries, 1);
  EXPECT_EQ(report.replans, 1);
  const std::vector<std::string> expected{"failed grasp", "failed grasp", "replanned",
                                          "failed grasp"};
  EXPECT_EQ(events, expected);
  EXPECT_NE(report.message.find("could not be grasped"), std::string::npos) << report.message;
  // every fault was on the real arm: it moved, the cup stayed on its shelf, the KB says so
  int faults = 0;
  for (const RobotActionRecord& a : robot.records()) faults += a.fault_injected ? 1 : 0;
  EXPECT_EQ(faults, 3);
  EXPECT_EQ(robot.state().object("c1").on, "shelf-left");
  EXPECT_EQ(executor_test::kbFacts(kb), executor_test::worldFacts(robot));
}

const char* kDrinking =
    "(and (drank me water c1) (= (position c1) table) (= (position b1) shelf-left))";

// action name -> steps of an optimal plan (A* with LM-cut)
std::map<std::string, int> optimalPlanSteps(const Domain& domain, const Problem& problem) {
  PlannerOptions o;
  o.algorithm = SearchAlgorithm::AStar;
  const PlanResult r = planProblem(domain, problem, o);
  EXPECT_EQ(r.status, SearchStatus::Solved);
  std::map<std::string, int> steps;
  for (const std::string& step : r.plan) ++steps[parsePlanAction(step).name];
  return steps;
}

TEST_F(RobotSkillsTest, PouringAtTheTableOnlyGivesTheSeedsSixteenScheduledSteps) {
  const RobotSkills robot(*domain_, setup_, world::WorldState(description_), noFaults());
  const std::string lab = robot.problemText("lab", kDrinking);
  // the domain as written pours into the cup where it stands, on its shelf board
  const std::map<std::string, int> anywhere =
      optimalPlanSteps(*domain_, parseProblem(lab, *domain_));
  EXPECT_EQ(anywhere.at("pour"), 1);
  EXPECT_LT(anywhere.at("approach"), 8);
  // pouring at the table only: the plan the seed scheduled per run (Table 6.3: 80 approaches,
  // 30 grasps, 30 drops, 10 pours, 10 drinks in 10 runs)
  const Domain table = restrictPourTo(*domain_, "table");
  const std::map<std::string, int> at_table = optimalPlanSteps(table, parseProblem(lab, table));
  const std::map<std::string, int> seed{
      {"approach", 8}, {"grasp", 3}, {"drop", 3}, {"pour", 1}, {"drink", 1}};
  EXPECT_EQ(at_table, seed);
  // and a pour at the shelf is no longer a valid step there
  const std::vector<PlanStep> at_shelf{{"approach", {"omnirob", "shelf-left"}, 1},
                                       {"grasp", {"omnirob", "b1", "shelf-left"}, 2},
                                       {"pour", {"omnirob", "b1", "c1"}, 3}};
  EXPECT_TRUE(validatePlan(*domain_, parseProblem(lab, *domain_), at_shelf).failed_step ==
              std::nullopt);
  const ValidationResult refused = validatePlan(table, parseProblem(lab, table), at_shelf);
  ASSERT_TRUE(refused.failed_step.has_value());
  EXPECT_EQ(*refused.failed_step, 2);
  EXPECT_THROW(restrictPourTo(*domain_, "sofa"), std::invalid_argument);
}

TEST_F(RobotSkillsTest, ADrinkingTaskPoursToTheTargetLevelAtTheTable) {
  ScratchDir dir("robot-drinking");
  const Domain domain = restrictPourTo(*domain_, "table");
  RobotSkills robot(domain, setup_, world::WorldState(description_), noFaults());
  KnowledgeBaseOptions kb_options;
  kb_options.synchronous_full = false;
  KnowledgeBase kb(domain, dir.path() / "kb.sqlite", kb_options);
  kb.importProblem(parseProblem(robot.problemText("lab"), domain));
  executor_test::ScriptedUser user;
  Executor executor(kb, robot, user);
  executor.setObserver(&robot);
  const ExecutionReport report = executor.run(kDrinking);
  ASSERT_EQ(report.status, ExecutionStatus::kSucceeded) << report.message;
  EXPECT_EQ(executor_test::kbFacts(kb), executor_test::worldFacts(robot));
  // one pour, at the table, to 80 mm within the level camera's error; the liquid is conserved
  ASSERT_EQ(robot.pours().size(), 1u);
  EXPECT_NEAR(robot.pours()[0].level_mm, 80.0, 12.0);
  const world::Object& bottle = *description_->findObject("b1");
  const world::Object& cup = *description_->findObject("c1");
  const auto volume = [](const world::Object& o) {
    const auto& c = std::get<collision::Cylinder>(o.geometry);
    return std::numbers::pi * c.radius * c.radius * c.length;
  };
  const double poured = robot.pours()[0].level_mm / 1000.0 / cup.height * volume(cup);
  EXPECT_NEAR(robot.state().object("b1").fill * volume(bottle), 0.9 * volume(bottle) - poured,
              1e-9);
  // the user drank it: the cup is empty again, back on the table
  EXPECT_EQ(robot.state().object("c1").fill, 0.0);
  EXPECT_EQ(robot.state().object("c1").on, "table");
}

TEST_F(RobotSkillsTest, BadActionsAreRefusedWithAReason) {
  RobotSkills robot(*domain_, setup_, world::WorldState(description_), noFaults());
  const world::SkillResult r = robot.execute(PlanAction{"arrange", {"omnirob", "r1", "v1"}}, {});
  EXPECT_EQ(r.status, world::SkillStatus::kBadInput);
  EXPECT_NE(r.reason.find("no robot skill"), std::string::npos);
  EXPECT_THROW(robot.execute(PlanAction{"approach", {"omnirob", "sofa"}}, {}),
               std::invalid_argument);
  // a grasp where the robot is not: refused before anything moves
  const world::SkillResult g =
      robot.execute(PlanAction{"grasp", {"omnirob", "c1", "shelf-left"}}, {});
  EXPECT_EQ(g.status, world::SkillStatus::kUnreachable);
  EXPECT_EQ(robot.state().base_pose, description_->robot.pose);
}

}  // namespace
}  // namespace mobimo::assist
