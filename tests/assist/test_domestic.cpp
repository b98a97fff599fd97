// The domestic domain, the seed's study tasks S1-S5 and the random problem generator.
#include <gtest/gtest.h>

#include <string>

#include "mobimo/assist/domestic_generator.hpp"
#include "mobimo/assist/pddl.hpp"
#include "mobimo/assist/plan_validator.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {
namespace {

const std::string kScenes = std::string(MOBIMO_SOURCE_DIR) + "/scenes/assist/";

std::string planText(const PlanResult& r) {
  std::string text;
  for (const auto& s : r.plan) text += s + "\n";
  return text;
}

TEST(Domestic, DomainUsesObjectFluentsAndSeveralParents) {
  const Domain d = loadDomain(kScenes + "domestic.pddl");
  for (const char* f : {"position", "in-room", "at", "content", "color", "shape"}) {
    ASSERT_TRUE(d.findPredicate(f)) << f;
    EXPECT_TRUE(d.predicates[static_cast<std::size_t>(*d.findPredicate(f))].is_fluent) << f;
  }
  for (const char* a :
       {"arrange", "pick", "grasp", "drop", "give", "pour", "drink", "move", "approach"}) {
    EXPECT_TRUE(d.findAction(a)) << a;
  }
  EXPECT_TRUE(d.isSubtype(*d.findType("cup"), *d.findType("colored")));
  EXPECT_TRUE(d.isSubtype(*d.findType("cup"), *d.findType("drinkware")));
  EXPECT_TRUE(d.isSubtype(*d.findType("vase"), *d.findType("holder")));
}

// Optimal costs of the study tasks (A*, checked by hand: S1 one move; S3 via the red tulip).
TEST(Domestic, StudyTasksAreSolvable) {
  const Domain d = loadDomain(kScenes + "domestic.pddl");
  for (int k = 1; k <= 5; ++k) {
    const std::string file = kScenes + "domestic-s" + std::to_string(k) + ".pddl";
    const Problem p = loadProblem(file, d);
    const PlanResult r = planProblem(d, p);
    ASSERT_EQ(r.status, SearchStatus::Solved) << file;
    const ValidationResult v = validatePlan(d, p, parsePlan(planText(r)));
    EXPECT_TRUE(v.valid) << file << ": " << v.reason;
    // the goal does not hold initially (the tasks are not trivial)
    EXPECT_FALSE(LiftedModel(d, p).goalHolds(LiftedModel(d, p).initialState())) << file;
  }
}

TEST(Domestic, OptimalCostsOfTheShortStudyTasks) {
  const Domain d = loadDomain(kScenes + "domestic.pddl");
  PlannerOptions astar;
  astar.algorithm = SearchAlgorithm::AStar;
  // S1: move kitchen->garden (3). S3: move to garden, approach, grasp red tulip, move to the
  // living room, approach couch table, arrange in the red vase (3+1+1+3+1+1). S4: two moves to
  // the pantry, approach, pick the red rose, move back, approach, drop (3+3+1+1+3+1+1).
  const double expected[] = {3.0, 0.0, 10.0, 13.0};
  for (int k : {1, 3, 4}) {
    const Problem p = loadProblem(kScenes + "domestic-s" + std::to_string(k) + ".pddl", d);
    const PlanResult r = planProblem(d, p, astar);
    ASSERT_EQ(r.status, SearchStatus::Solved) << k;
    EXPECT_DOUBLE_EQ(r.cost, expected[k - 1]) << k;
    const PlanResult greedy = planProblem(d, p);
    EXPECT_LE(r.cost, greedy.cost) << k;
  }
}

TEST(Domestic, GeneratorIsDeterministicAndParses) {
  const Domain d = loadDomain(kScenes + "domestic.pddl");
  DomesticGeneratorOptions o;
  o.objects = 60;
  o.seed = 42;
  const std::string a = generateDomesticProblem(o);
  EXPECT_EQ(a, generateDomesticProblem(o));
  o.seed = 43;
  EXPECT_NE(a, generateDomesticProblem(o));
  const Problem p = parseProblem(a, d);
  EXPECT_EQ(p.objects.size(), d.constants.size() + 60u);
  EXPECT_THROW(generateDomesticProblem({10, 1, DomesticGoal::S1}), std::invalid_argument);
  EXPECT_THROW(parseDomesticGoal("s9"), std::invalid_argument);
}

TEST(Domestic, GeneratedProblemsAreSolvableForEveryGoal) {
  const Domain d = loadDomain(kScenes + "domestic.pddl");
  for (const auto goal :
       {DomesticGoal::S1, DomesticGoal::S2, DomesticGoal::S3, DomesticGoal::S4, DomesticGoal::S5}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const Problem p = parseProblem(generateDomesticProblem({50, seed, goal}), d);
      const PlanResult r = planProblem(d, p);
      ASSERT_EQ(r.status, SearchStatus::Solved) << static_cast<int>(goal) << " " << seed;
      EXPECT_TRUE(validatePlan(d, p, parsePlan(planText(r))).valid);
    }
  }
}

TEST(Domestic, LargeProblemIsPlannedOnAReducedProblem) {
  const Domain d = loadDomain(kScenes + "domestic.pddl");
  const Problem p = parseProblem(generateDomesticProblem({1000, 1, DomesticGoal::S5}), d);
  const PlanResult r = planProblem(d, p);
  ASSERT_EQ(r.status, SearchStatus::Solved);
  EXPECT_LT(r.objects, 200);  // planned on a reduction
  EXPECT_GE(r.reductions, 1);
  // validated against the full problem
  EXPECT_TRUE(validatePlan(d, p, parsePlan(planText(r))).valid);
}

}  // namespace
}  // namespace mobimo::assist
