// The validator accepts the planner's plans and rejects corrupted ones with the failing step.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mobimo/assist/pddl.hpp"
#include "mobimo/assist/plan_validator.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {
namespace {

const std::string kScenes = std::string(MOBIMO_SOURCE_DIR) + "/scenes/assist/";

class Validator : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = loadDomain(kScenes + "domestic.pddl");
    problem_ = loadProblem(kScenes + "domestic-s4.pddl", domain_);
    const PlanResult r = planProblem(domain_, problem_);
    ASSERT_EQ(r.status, SearchStatus::Solved);
    std::string text;
    for (const auto& s : r.plan) text += s + "\n";
    plan_ = parsePlan(text);
    ASSERT_GE(plan_.size(), 4u);
  }
  Domain domain_;
  Problem problem_;
  std::vector<PlanStep> plan_;
};

TEST_F(Validator, AcceptsThePlannersPlan) {
  const ValidationResult v = validatePlan(domain_, problem_, plan_);
  EXPECT_TRUE(v.valid) << v.reason;
  EXPECT_EQ(v.steps_applied, static_cast<int>(plan_.size()));
  EXPECT_FALSE(v.failed_step);
  EXPECT_GT(v.cost, 0.0);
}

TEST_F(Validator, RejectsEveryDroppedStep) {
  for (std::size_t k = 0; k < plan_.size(); ++k) {
    auto corrupted = plan_;
    corrupted.erase(corrupted.begin() + static_cast<std::ptrdiff_t>(k));
    const ValidationResult v = validatePlan(domain_, problem_, corrupted);
    EXPECT_FALSE(v.valid) << "dropped step " << k;
    EXPECT_FALSE(v.reason.empty());
  }
}

TEST_F(Validator, RejectsSwappedSteps) {
  int rejected = 0;
  for (std::size_t k = 0; k + 1 < plan_.size(); ++k) {
    if (plan_[k].action == plan_[k + 1].action && plan_[k].args == plan_[k + 1].args) continue;
    auto corrupted = plan_;
    std::swap(corrupted[k], corrupted[k + 1]);
    const ValidationResult v = validatePlan(domain_, problem_, corrupted);
    if (!v.valid) {
      ++rejected;
      ASSERT_TRUE(v.failed_step);
      EXPECT_LE(*v.failed_step, static_cast<int>(k + 1));
    }
  }
  // a plan found by search has no pair of independent adjacent steps here
  EXPECT_EQ(rejected, static_cast<int>(plan_.size()) - 1);
}

TEST_F(Validator, RejectsAWrongArgument) {
  // pick the red rose r1 -> pick the white rose r2 (which is on the flowerbed, not in the vase)
  auto corrupted = plan_;
  bool replaced = false;
  for (auto& step : corrupted) {
    for (auto& a : step.args) {
      if (a == "r1") {
        a = "r2";
        replaced = true;
      }
    }
    if (replaced) break;
  }
  ASSERT_TRUE(replaced);
  const ValidationResult v = validatePlan(domain_, problem_, corrupted);
  EXPECT_FALSE(v.valid);
  ASSERT_TRUE(v.failed_step);
  EXPECT_NE(v.reason.find("precondition"), std::string::npos) << v.reason;
  EXPECT_NE(v.reason.find("r2"), std::string::npos) << v.reason;
}

TEST_F(Validator, ReportsGoalFailure) {
  auto partial = plan_;
  partial.pop_back();
  const ValidationResult v = validatePlan(domain_, problem_, partial);
  EXPECT_FALSE(v.valid);
  EXPECT_FALSE(v.failed_step);
  EXPECT_NE(v.reason.find("goal"), std::string::npos) << v.reason;
}

TEST_F(Validator, RejectsUnknownActionsObjectsAndTypes) {
  auto a = plan_;
  a[0].action = "teleport";
  EXPECT_NE(validatePlan(domain_, problem_, a).reason.find("unknown action 'teleport'"),
            std::string::npos);
  auto b = plan_;
  b[0].args.push_back("omnirob");
  EXPECT_NE(validatePlan(domain_, problem_, b).reason.find("expects"), std::string::npos);
  auto c = plan_;
  c[0].args[0] = "nobody";
  EXPECT_NE(validatePlan(domain_, problem_, c).reason.find("unknown object 'nobody'"),
            std::string::npos);
  auto e = plan_;
  e[0].args[0] = "kitchen";  // a room where a robot is expected
  EXPECT_NE(validatePlan(domain_, problem_, e).reason.find("wrong type"), std::string::npos);
}

TEST(PlanParser, ParsesCommentsAndReportsPositions) {
  const auto steps =
      parsePlan("; cost = 3\n(move omnirob kitchen garden)\n\n(Approach omnirob me) ; c\n");
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[1].action, "approach");
  EXPECT_EQ(steps[1].line, 4);
  EXPECT_EQ(steps[0].args, (std::vector<std::string>{"omnirob", "kitchen", "garden"}));
  try {
    parsePlan("(move a b)\n(move a", "plan.txt");
    FAIL();
  } catch (const PddlError& e) {
    EXPECT_EQ(std::string(e.what()), "plan.txt:2:1: unbalanced '(': missing ')'");
  }
  try {
    parsePlan("move a b", "plan.txt");
    FAIL();
  } catch (const PddlError& e) {
    EXPECT_EQ(std::string(e.what()), "plan.txt:1:1: unexpected 'm', expected '(action args)'");
  }
}

}  // namespace
}  // namespace mobimo::assist

namespace mobimo::assist {
namespace {

TEST(ValidatorMessages, ReasonPrintsFunctionTermsAsWritten) {
  const Domain d = loadDomain(kScenes + "domestic.pddl");
  const Problem p = loadProblem(kScenes + "domestic-s4.pddl", d);
  // pick needs the vase where the robot is: (= (position v2) (at omnirob))
  const std::vector<PlanStep> plan = parsePlan("(pick omnirob r1 v2)");
  const ValidationResult v = validatePlan(d, p, plan);
  EXPECT_FALSE(v.valid);
  EXPECT_EQ(v.reason, "step 1 (line 1): precondition (= (position v2) (at omnirob)) is false");
}

}  // namespace
}  // namespace mobimo::assist
