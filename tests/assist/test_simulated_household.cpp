// The simulated household: durations from distances (trapezoidal profile, analytic), braking
// within 100 ms, fault rates as configured, determinism for a seed, the world's own rules.
#include <gtest/gtest.h>

#include <cmath>

#include "executor_test_support.hpp"

namespace mobimo::assist {
namespace {

using executor_test::exactHousehold;
using executor_test::kScenes;

struct World {
  explicit World(HouseholdOptions options = exactHousehold()) {
    domain = loadDomain(kScenes / "domestic.pddl");
    problem = loadProblem(kScenes / "lab.pddl", domain);
    layout = loadHouseholdLayout(kScenes / "lab.layout.json");
    household = std::make_unique<SimulatedHousehold>(domain, problem, layout, std::move(options));
  }
  Domain domain;
  Problem problem;
  HouseholdLayout layout;
  std::unique_ptr<SimulatedHousehold> household;
};

TEST(SimulatedHouseholdTest, ApproachTakesPlanningPlusTheTrapezoidalProfileOfItsDistance) {
  World w;
  const HouseholdOptions o = exactHousehold();
  const Eigen::Vector2d from = w.layout.robot_start.head<2>();
  const Eigen::Vector2d to = w.layout.approach_poses.at("shelf-left").head<2>();
  const double d = (to - from).norm();
  ASSERT_GT(d, o.base_speed * o.base_speed / o.base_accel);  // reaches cruise speed
  // accelerate to v, cruise, decelerate: d / v + v / a
  const double expected =
      o.actions.at("approach").setup_s + d / o.base_speed + o.base_speed / o.base_accel;
  const world::SkillResult r =
      w.household->execute(parsePlanAction("(approach omnirob shelf-left)"), {});
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_NEAR(r.duration_s, expected, 3 * o.control_step_s);
  EXPECT_NEAR((w.household->basePose().head<2>() - to).norm(), 0.0, 1e-9);
  const auto facts = executor_test::worldFacts(*w.household);
  EXPECT_EQ(facts.count(KbFact{"at", {"omnirob", "shelf-left"}}), 1u);
}

TEST(SimulatedHouseholdTest, AStopRequestBrakesToStandstillWithinAHundredMilliseconds) {
  World w;
  int steps = 0;
  world::SkillHooks hooks;
  double speed_at_request = 0.0;
  hooks.stop_requested = [&] {
    if (++steps == 400) speed_at_request = w.household->baseSpeed();  // 8 s in: cruising
    return steps >= 400;
  };
  const world::SkillResult r =
      w.household->execute(parsePlanAction("(approach omnirob shelf-right)"), hooks);
  EXPECT_EQ(r.status, world::SkillStatus::kInterrupted);
  EXPECT_NEAR(speed_at_request, 0.3, 1e-9);
  EXPECT_EQ(w.household->baseSpeed(), 0.0);
  // v / brake_decel = 0.06 s plus one control step of detection
  EXPECT_GT(w.household->lastStopLatency(), 0.06 - 1e-9);
  EXPECT_LE(w.household->lastStopLatency(), 0.1);
  // it has left where it was and arrived nowhere
  const auto facts = executor_test::worldFacts(*w.household);
  for (const KbFact& f : facts) EXPECT_NE(f.predicate, "at");
}

TEST(SimulatedHouseholdTest, FaultsHappenAtTheConfiguredRateAndLeaveTheWorldAsItWas) {
  HouseholdOptions o = exactHousehold();
  o.actions["grasp"].failure_rate = 0.1;
  o.actions["grasp"].setup_s = 0.02;
  o.actions["grasp"].arm_path_m = 0.0;
  World w(o);
  ASSERT_TRUE(w.household->execute(parsePlanAction("(approach omnirob shelf-left)"), {}).ok());
  const auto before = executor_test::worldFacts(*w.household);
  const int n = 4000;
  int failures = 0;
  for (int i = 0; i < n; ++i) {
    const auto r = w.household->execute(parsePlanAction("(grasp omnirob c1 shelf-left)"), {});
    if (r.ok()) {
      ASSERT_TRUE(w.household->execute(parsePlanAction("(drop omnirob c1 shelf-left)"), {}).ok());
    } else {
      ++failures;
      EXPECT_EQ(r.status, world::SkillStatus::kFailed);
      EXPECT_EQ(executor_test::worldFacts(*w.household), before);
    }
  }
  // binomial(4000, 0.1): mean 400, sd 19
  EXPECT_NEAR(failures, 400, 4 * 19);
}

TEST(SimulatedHouseholdTest, TheSameSeedGivesTheSameRun) {
  HouseholdOptions o;  // jitter and the seed's failure rates
  const auto script = [&](std::uint64_t seed) {
    o.seed = seed;
    World w(o);
    std::vector<double> out;
    for (const char* a : {"(approach omnirob shelf-left)", "(grasp omnirob c1 shelf-left)",
                          "(grasp omnirob c1 shelf-left)", "(grasp omnirob c1 shelf-left)"}) {
      const auto r = w.household->execute(parsePlanAction(a), {});
      out.push_back(r.duration_s);
      out.push_back(r.ok() ? 1.0 : 0.0);
    }
    return out;
  };
  EXPECT_EQ(script(7), script(7));
  EXPECT_NE(script(7), script(8));
}

TEST(SimulatedHouseholdTest, TheWorldChecksWhatThePlanAssumed) {
  World w;
  // not approached: the grasp is refused and nothing changes
  const auto r = w.household->execute(parsePlanAction("(grasp omnirob c1 shelf-left)"), {});
  EXPECT_EQ(r.status, world::SkillStatus::kUnreachable);
  // moved by someone: the grasp finds it gone
  ASSERT_TRUE(w.household->execute(parsePlanAction("(approach omnirob shelf-left)"), {}).ok());
  w.household->moveObject("c1", "lab-table");
  EXPECT_EQ(w.household->execute(parsePlanAction("(grasp omnirob c1 shelf-left)"), {}).status,
            world::SkillStatus::kObjectLost);
  EXPECT_THROW(w.household->execute(parsePlanAction("(fly omnirob)"), {}), std::invalid_argument);
  EXPECT_THROW(w.household->execute(parsePlanAction("(grasp omnirob c1)"), {}),
               std::invalid_argument);
}

TEST(SimulatedHouseholdTest, LayoutErrorsNameTheFileAndMember) {
  EXPECT_THROW(parseHouseholdLayout("{\"robot_start\": [1, 2]}", "lab.json"),
               std::invalid_argument);
  try {
    parseHouseholdLayout("{\"rooms\": {}}", "lab.json");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lab.json: unknown member 'rooms'"), std::string::npos);
  }
  Domain domain = loadDomain(kScenes / "domestic.pddl");
  const Problem problem = loadProblem(kScenes / "lab.pddl", domain);
  HouseholdLayout empty;
  empty.name = "empty";
  EXPECT_THROW(SimulatedHousehold(domain, problem, empty), std::invalid_argument);
}

}  // namespace
}  // namespace mobimo::assist
