// Grounding: the ground task behaves exactly like the lifted semantics (random walks), reachability
// pruning keeps it small, and the goal-layer grounding is a restriction of the full one.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <string>

#include "lifted_search.hpp"
#include "mobimo/assist/domestic_generator.hpp"
#include "mobimo/assist/grounding.hpp"
#include "mobimo/assist/pddl.hpp"
#include "mobimo/assist/plan_validator.hpp"
#include "mobimo/assist/problem_reduction.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {
namespace {

const std::string kScenes = std::string(MOBIMO_SOURCE_DIR) + "/scenes/assist/";

// ground state as a set of bits
struct GroundState {
  std::vector<char> bits;
};

bool holdsGround(const GroundState& s, const GroundAction& a) {
  return std::all_of(a.pre_pos.begin(), a.pre_pos.end(),
                     [&](int p) { return s.bits[static_cast<std::size_t>(p)] != 0; }) &&
         std::none_of(a.pre_neg.begin(), a.pre_neg.end(),
                      [&](int p) { return s.bits[static_cast<std::size_t>(p)] != 0; });
}

GroundState applyGround(const GroundState& s, const GroundAction& a) {
  GroundState n = s;
  std::vector<const GroundEffect*> firing;
  for (const auto& e : a.effects) {
    const bool fires =
        std::all_of(e.condition_pos.begin(), e.condition_pos.end(),
                    [&](int p) { return s.bits[static_cast<std::size_t>(p)] != 0; }) &&
        std::none_of(e.condition_neg.begin(), e.condition_neg.end(),
                     [&](int p) { return s.bits[static_cast<std::size_t>(p)] != 0; });
    if (fires) firing.push_back(&e);
  }
  for (const auto* e : firing)
    for (const int p : e->del) n.bits[static_cast<std::size_t>(p)] = 0;
  for (const auto* e : firing)
    for (const int p : e->add) n.bits[static_cast<std::size_t>(p)] = 1;
  return n;
}

// Random walks: at every state the applicable ground actions are exactly the applicable lifted
// actions, and the states agree on every (non-static, non-auxiliary) atom.
void compareWalks(const Domain& d, const Problem& p, int walks, int length, std::uint64_t seed) {
  const GroundTask task = ground(d, p);
  const LiftedModel model(d, p);
  std::mt19937_64 rng(seed);
  const auto np = static_cast<int>(d.predicates.size());
  for (int w = 0; w < walks; ++w) {
    LiftedModel::State lifted = model.initialState();
    GroundState g{std::vector<char>(static_cast<std::size_t>(task.numAtoms()), 0)};
    for (const int a : task.init) g.bits[static_cast<std::size_t>(a)] = 1;
    for (int step = 0; step < length; ++step) {
      std::set<std::string> ground_names;
      std::vector<int> ground_ids;
      for (std::size_t ai = 0; ai < task.actions.size(); ++ai) {
        const auto& a = task.actions[ai];
        if (a.schema >= 0 && holdsGround(g, a)) {
          ground_names.insert(a.name);
          ground_ids.push_back(static_cast<int>(ai));
        }
      }
      std::set<std::string> lifted_names;
      std::set<std::string> lifted_noops;  // may be missing from the grounding (no effect at all)
      testing::forEachGroundAction(model, [&](int a, const std::vector<int>& args) {
        if (!model.isApplicable(lifted, a, args)) return;
        std::string n = "(" + d.actions[static_cast<std::size_t>(a)].name;
        for (const int o : args) n += " " + p.objects[static_cast<std::size_t>(o)].name;
        n += ")";
        lifted_names.insert(n);
        if (model.apply(lifted, a, args) == lifted) lifted_noops.insert(n);
      });
      for (const auto& n : ground_names) {
        ASSERT_EQ(lifted_names.count(n), 1u) << n << " walk " << w << " step " << step;
      }
      for (const auto& n : lifted_names) {
        if (lifted_noops.count(n) != 0) continue;
        ASSERT_EQ(ground_names.count(n), 1u) << n << " walk " << w << " step " << step;
      }
      // the atoms agree
      for (int atom = 0; atom < task.numAtoms(); ++atom) {
        const GroundAtom& ga = task.atoms[static_cast<std::size_t>(atom)];
        if (ga.predicate < 0 || ga.predicate >= np) continue;
        ASSERT_EQ(g.bits[static_cast<std::size_t>(atom)] != 0, lifted.count(ga) != 0)
            << task.atomName(atom) << " walk " << w << " step " << step;
      }
      if (ground_ids.empty()) break;
      const auto& chosen =
          task.actions[static_cast<std::size_t>(ground_ids[rng() % ground_ids.size()])];
      g = applyGround(g, chosen);
      lifted = model.apply(lifted, chosen.schema, chosen.args);
    }
  }
}

TEST(Grounding, MatchesLiftedSemanticsOnTheStudyScene) {
  const Domain d = loadDomain(kScenes + "domestic.pddl");
  const Problem p = loadProblem(kScenes + "domestic-s5.pddl", d);
  compareWalks(d, p, 6, 25, 7);
}

TEST(Grounding, MatchesLiftedSemanticsOnAGeneratedProblem) {
  const Domain d = loadDomain(kScenes + "domestic.pddl");
  DomesticGeneratorOptions g;
  g.objects = 24;
  g.seed = 3;
  const Problem p = parseProblem(generateDomesticProblem(g), d);
  compareWalks(d, p, 4, 20, 11);
}

TEST(Grounding, ReachabilityPrunesUnreachableActions) {
  // a chain of 30 places plus 10 places that cannot be reached: typed grounding gives 40 x 40
  // moves, reachability only the chain's 2 x 29 roads
  std::string problem = "(define (problem chain) (:domain roads) (:objects";
  for (int i = 0; i < 40; ++i) problem += " l" + std::to_string(i);
  problem += " - place) (:init (at l0)";
  for (int i = 0; i + 1 < 30; ++i) {
    problem += " (road l" + std::to_string(i) + " l" + std::to_string(i + 1) + ")";
    problem += " (road l" + std::to_string(i + 1) + " l" + std::to_string(i) + ")";
  }
  for (int i = 30; i + 1 < 40; ++i) {
    problem += " (road l" + std::to_string(i) + " l" + std::to_string(i + 1) + ")";
  }
  problem += ") (:goal (visited l29)))";
  const Domain d = parseDomain(R"((define (domain roads) (:requirements :typing)
    (:types place) (:predicates (at ?p - place) (road ?a ?b - place) (visited ?p - place))
    (:action move :parameters (?a ?b - place) :precondition (and (at ?a) (road ?a ?b))
      :effect (and (not (at ?a)) (at ?b) (visited ?b)))))");
  const Problem p = parseProblem(problem, d);
  const GroundTask task = ground(d, p);
  EXPECT_EQ(task.stats.action_instances, 58);
  EXPECT_EQ(task.numRealActions(), 58);
  // atoms: at and visited of the 30 reachable places (static roads are compiled away)
  EXPECT_EQ(task.numAtoms(), 30 + 30);
  const PlanResult r = planProblem(d, p);
  ASSERT_EQ(r.status, SearchStatus::Solved);
  EXPECT_EQ(r.plan.size(), 29u);

  // the domestic scene: never more instances than typed argument tuples
  const Domain domestic = loadDomain(kScenes + "domestic.pddl");
  const Problem s1 = loadProblem(kScenes + "domestic-s1.pddl", domestic);
  const LiftedModel model(domestic, s1);
  long naive = 0;
  testing::forEachGroundAction(model, [&](int, const std::vector<int>&) { ++naive; });
  const GroundTask t1 = ground(domestic, s1);
  EXPECT_LT(t1.stats.action_instances, naive);
  EXPECT_TRUE(t1.stats.complete);
}

TEST(Grounding, GoalLayerGroundingIsARestriction) {
  const Domain d = loadDomain(kScenes + "domestic.pddl");
  const Problem p = loadProblem(kScenes + "domestic-s3.pddl", d);
  const GroundTask full = ground(d, p);
  GroundingOptions o;
  o.stop_at_goal_layer = true;
  const GroundTask partial = ground(d, p, o);
  EXPECT_TRUE(partial.stats.goal_relaxed_reachable);
  EXPECT_FALSE(partial.stats.complete);
  EXPECT_LT(partial.stats.layers, full.stats.layers);
  EXPECT_LT(partial.numRealActions(), full.numRealActions());
  std::set<std::string> names;
  for (const auto& a : full.actions) names.insert(a.name);
  for (const auto& a : partial.actions) {
    if (a.schema < 0) continue;
    EXPECT_EQ(names.count(a.name), 1u) << a.name;
  }
}

TEST(Grounding, StaysSmallAt200Objects) {
  // the planner grounds the object-importance reduction; bound its size at 200 objects
  const Domain d = loadDomain(kScenes + "domestic.pddl");
  DomesticGeneratorOptions g;
  g.objects = 200;
  g.seed = 1;
  const Problem p = parseProblem(generateDomesticProblem(g), d);
  const Problem sub = restrictProblem(d, p, importantObjects(d, p, 1, 2));
  EXPECT_LT(sub.objects.size(), 80u);
  GroundingOptions o;
  o.stop_at_goal_layer = true;
  const GroundTask task = ground(d, sub, o);
  EXPECT_TRUE(task.stats.goal_relaxed_reachable);
  EXPECT_LT(task.numAtoms(), 1500);
  EXPECT_LT(task.numRealActions(), 10000);
  // while the full reachable grounding relates every pair of vessels (pour): much larger
  const GroundTask full_at_layer = ground(d, p, o);
  EXPECT_GT(full_at_layer.numRealActions(), 5 * task.numRealActions());
}

}  // namespace
}  // namespace mobimo::assist
