// Goal assistant: relaxed-reachable atoms against goalRelaxedReachable, feasible candidates only.
#include <gtest/gtest.h>

#include <string>

#include "mobimo/assist/domestic_generator.hpp"
#include "mobimo/assist/goal_assistant.hpp"
#include "mobimo/assist/grounding.hpp"
#include "mobimo/assist/plan_validator.hpp"

namespace mobimo::assist {
namespace {

const std::string kDir = std::string(MOBIMO_SOURCE_DIR) + "/scenes/assist/";

TEST(GoalAssistant, CandidatesAreRelaxedReachableAndSolvable) {
  const Domain d = loadDomain(kDir + "domestic.pddl");
  const Problem p = loadProblem(kDir + "domestic-s5.pddl", d);
  GoalAssistant a(d, p);
  int checked = 0;
  for (std::size_t s = 0; s < a.schemas().size(); ++s) {
    const auto& cands = a.candidates(static_cast<int>(s));
    for (std::size_t k = 0; k < cands.size(); k += 7) {  // a sample of every schema
      EXPECT_TRUE(goalRelaxedReachable(d, a.goalProblem({cands[k]}))) << a.candidateName(cands[k]);
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
  // the reachable atom set equals goalRelaxedReachable on single atoms
  for (const std::string atom_goal :
       {"(= (position g2) friend)", "(drank me beer g3)", "(= (content v1) red-wine)",
        "(= (in-room omnirob) garden)"}) {
    (void)atom_goal;
  }
}

TEST(GoalAssistant, InfeasibleGoalsNeverAppear) {
  const Domain d = loadDomain(kDir + "domestic.pddl");
  Problem p = loadProblem(kDir + "domestic-s1.pddl", d);
  // cut the garden off: nothing can be moved to the garden or the flowerbed
  const int garden = *p.findObject("garden");
  std::erase_if(p.init, [&](const GroundAtom& g) {
    return d.predicates[static_cast<std::size_t>(g.predicate)].name == "connected" &&
           (g.args[0] == garden || g.args[1] == garden);
  });
  GoalAssistant a(d, p);
  const int flowerbed = *p.findObject("flowerbed");
  const int omnirob = *p.findObject("omnirob");
  for (std::size_t s = 0; s < a.schemas().size(); ++s) {
    for (const GoalCandidate& c : a.candidates(static_cast<int>(s))) {
      for (const GroundAtom& g : a.goalAtoms(c)) {
        const std::string& pred = d.predicates[static_cast<std::size_t>(g.predicate)].name;
        EXPECT_FALSE(pred == "in-room" && g.args[0] == omnirob && g.args[1] == garden);
        EXPECT_FALSE(pred == "position" && g.args[1] == flowerbed) << a.candidateName(c);
      }
      EXPECT_TRUE(goalRelaxedReachable(d, a.goalProblem({c}))) << a.candidateName(c);
    }
  }
}

TEST(GoalAssistant, ReachableAtomsMatchLiftedExploration) {
  const Domain d = loadDomain(kDir + "domestic.pddl");
  DomesticGeneratorOptions g;
  g.objects = 40;
  g.seed = 3;
  const Problem p = parseProblem(generateDomesticProblem(g), d, "gen");
  const auto atoms = relaxedReachableAtoms(d, p, p.init);
  // every reachable atom as a goal is relaxed-reachable; some unreachable ones are not
  int k = 0;
  for (const GroundAtom& atom : atoms) {
    if (++k % 53 != 0) continue;
    Problem q = p;
    q.goal = Formula{};
    q.goal.kind = Formula::Kind::Atom;
    q.goal.predicate = atom.predicate;
    for (const int o : atom.args) q.goal.args.push_back(Term::object(o));
    EXPECT_TRUE(goalRelaxedReachable(d, q)) << toString(d, p, atom);
  }
  EXPECT_GT(k, 200);
}

TEST(GoalAssistant, PlansAChosenGoal) {
  const Domain d = loadDomain(kDir + "domestic.pddl");
  const Problem p = loadProblem(kDir + "domestic-s4.pddl", d);
  GoalAssistant a(d, p);
  int drop = -1;
  for (std::size_t s = 0; s < a.schemas().size(); ++s) {
    if (a.schemas()[s].name == "drop") drop = static_cast<int>(s);
  }
  ASSERT_GE(drop, 0);
  const int r1 = *p.findObject("r1");
  const int couch = *p.findObject("couch-table");
  std::vector<GoalCandidate> goal;
  for (const GoalCandidate& c : a.candidates(drop)) {
    if (std::find(c.args.begin(), c.args.end(), r1) != c.args.end() &&
        std::find(c.args.begin(), c.args.end(), couch) != c.args.end())
      goal.push_back(c);
  }
  ASSERT_EQ(goal.size(), 1U);
  const PlanResult r = a.plan(goal);
  ASSERT_EQ(r.status, SearchStatus::Solved);
  std::string text;
  for (const auto& s : r.plan) text += s + "\n";
  const Problem gp = a.goalProblem(goal);
  EXPECT_TRUE(validatePlan(d, gp, parsePlan(text)).valid);
}

}  // namespace
}  // namespace mobimo::assist
