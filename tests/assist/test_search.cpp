// Ground search: A* optimal against an independent lifted uniform-cost search, GBFS plans valid,
// relaxed reachability of goals.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <limits>
#include <random>
#include <string>

#include "lifted_search.hpp"
#include "mobimo/assist/grounding.hpp"
#include "mobimo/assist/pddl.hpp"
#include "mobimo/assist/plan_validator.hpp"
#include "mobimo/assist/relaxation.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {
namespace {

// Gripper with a twist: conditional effects (carrying a painted ball paints the room),
// negative preconditions, a universal effect and unit costs.
const char* kGripper = R"((define (domain gripper)
  (:requirements :typing :negative-preconditions :conditional-effects :equality)
  (:types room ball gripper)
  (:predicates (at-robby ?r - room) (at ?b - ball ?r - room) (free ?g - gripper)
               (carry ?b - ball ?g - gripper) (wet ?b - ball) (dirty ?r - room))
  (:action move :parameters (?from ?to - room)
    :precondition (and (at-robby ?from) (not (= ?from ?to)))
    :effect (and (at-robby ?to) (not (at-robby ?from))
                 (forall (?b - ball ?g - gripper) (when (and (carry ?b ?g) (wet ?b)) (dirty ?to)))))
  (:action pick :parameters (?b - ball ?r - room ?g - gripper)
    :precondition (and (at ?b ?r) (at-robby ?r) (free ?g))
    :effect (and (carry ?b ?g) (not (at ?b ?r)) (not (free ?g))))
  (:action drop :parameters (?b - ball ?r - room ?g - gripper)
    :precondition (and (carry ?b ?g) (at-robby ?r) (not (dirty ?r)))
    :effect (and (at ?b ?r) (free ?g) (not (carry ?b ?g))))
  (:action clean :parameters (?r - room)
    :precondition (and (dirty ?r) (at-robby ?r))
    :effect (not (dirty ?r))))
)";

std::string gripperProblem(int rooms, int balls, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::string s = "(define (problem g) (:domain gripper) (:objects";
  for (int r = 0; r < rooms; ++r) s += " r" + std::to_string(r);
  s += " - room";
  for (int b = 0; b < balls; ++b) s += " b" + std::to_string(b);
  s += " - ball left right - gripper) (:init (at-robby r0) (free left) (free right)";
  for (int b = 0; b < balls; ++b) {
    s += " (at b" + std::to_string(b) + " r" +
         std::to_string(rng() % static_cast<unsigned>(rooms)) + ")";
    if (rng() % 2 == 0) s += " (wet b" + std::to_string(b) + ")";
  }
  s += ") (:goal (and";
  for (int b = 0; b < balls; ++b) {
    s += " (at b" + std::to_string(b) + " r" +
         std::to_string(rng() % static_cast<unsigned>(rooms)) + ")";
  }
  s += " (not (dirty r0)))))";
  return s;
}

// A tiny domestic-like domain with object fluents, existential goals and action costs.
const char* kMini = R"((define (domain mini)
  (:requirements :typing :object-fluents :action-costs :existential-preconditions :equality)
  (:types place item drink)
  (:constants water wine - drink)
  (:functions (pos ?i - item) - place (robot-at) - place (content ?i - item) - drink
              (total-cost) - number)
  (:predicates (holding ?i - item) (hand-free))
  (:action go :parameters (?to - place)
    :precondition (not (= (robot-at) ?to))
    :effect (and (assign (robot-at) ?to) (increase (total-cost) 2)))
  (:action take :parameters (?i - item ?p - place)
    :precondition (and (hand-free) (= (robot-at) ?p) (= (pos ?i) ?p))
    :effect (and (holding ?i) (not (hand-free)) (assign (pos ?i) undefined) (increase (total-cost) 1)))
  (:action put :parameters (?i - item ?p - place)
    :precondition (and (holding ?i) (= (robot-at) ?p))
    :effect (and (not (holding ?i)) (hand-free) (assign (pos ?i) ?p) (increase (total-cost) 1)))
  (:action pour :parameters (?from ?to - item)
    :precondition (and (holding ?from) (= (pos ?to) (robot-at)) (exists (?d - drink) (= (content ?from) ?d)))
    :effect (and (assign (content ?to) (content ?from)) (increase (total-cost) 1))))
)";

std::string miniProblem(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const char* places[] = {"p0", "p1", "p2"};
  const char* drinks[] = {"water", "wine"};
  std::string s =
      "(define (problem m) (:domain mini) (:objects p0 p1 p2 - place i0 i1 i2 - item)"
      " (:init (hand-free) (= (robot-at) p0)";
  for (int i = 0; i < 3; ++i) {
    s += " (= (pos i" + std::to_string(i) + ") " + places[rng() % 3] + ")";
    if (rng() % 2 == 0)
      s += std::string(" (= (content i") + std::to_string(i) + ") " + drinks[rng() % 2] + ")";
  }
  s += std::string(") (:goal (exists (?i - item) (and (= (content ?i) ") + drinks[rng() % 2] +
       ") (= (pos ?i) " + places[rng() % 3] + "))))(:metric minimize (total-cost)))";
  return s;
}

// Checks A* (LM-cut and h_max) against the lifted reference; adds the expansions to `expanded`
// (first: LM-cut, second: h_max).
void expectOptimal(const Domain& d, const Problem& p, const std::string& label,
                   std::pair<std::int64_t, std::int64_t>& expanded) {
  const LiftedModel model(d, p);
  const auto reference = testing::optimalCost(model);
  PlannerOptions options;
  options.algorithm = SearchAlgorithm::AStar;
  options.admissible = AdmissibleHeuristic::HMax;
  const PlanResult rmax = planProblem(d, p, options);
  options.admissible = AdmissibleHeuristic::LmCut;
  const PlanResult r = planProblem(d, p, options);
  if (!reference) {
    EXPECT_NE(r.status, SearchStatus::Solved) << label;
    EXPECT_NE(rmax.status, SearchStatus::Solved) << label;
    return;
  }
  ASSERT_EQ(rmax.status, SearchStatus::Solved) << label;
  EXPECT_DOUBLE_EQ(rmax.cost, *reference) << label;
  expanded.first += r.expanded;
  expanded.second += rmax.expanded;
  ASSERT_EQ(r.status, SearchStatus::Solved) << label;
  EXPECT_DOUBLE_EQ(r.cost, *reference) << label;
  std::string text;
  for (const auto& step : r.plan) text += step + "\n";
  const ValidationResult v = validatePlan(d, p, parsePlan(text));
  EXPECT_TRUE(v.valid) << label << ": " << v.reason;
  EXPECT_DOUBLE_EQ(v.cost, r.cost) << label;
}

TEST(Search, AStarIsOptimalOnRandomGripperProblems) {
  const Domain d = parseDomain(kGripper, "gripper.pddl");
  int solvable = 0;
  std::pair<std::int64_t, std::int64_t> expanded{0, 0};
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const int rooms = 2 + static_cast<int>(seed % 2);
    const int balls = 1 + static_cast<int>(seed % 3);
    const Problem p = parseProblem(gripperProblem(rooms, balls, seed), d);
    expectOptimal(d, p, "gripper seed " + std::to_string(seed), expanded);
    solvable += testing::optimalCost(LiftedModel(d, p)).has_value() ? 1 : 0;
  }
  EXPECT_GT(solvable, 6);                      // the comparison was not vacuous
  EXPECT_LT(expanded.first, expanded.second);  // LM-cut is better informed than h_max
}

TEST(Search, AStarIsOptimalWithObjectFluentsAndCosts) {
  const Domain d = parseDomain(kMini, "mini.pddl");
  int solvable = 0;
  std::pair<std::int64_t, std::int64_t> expanded{0, 0};
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const Problem p = parseProblem(miniProblem(seed), d);
    expectOptimal(d, p, "mini seed " + std::to_string(seed), expanded);
    solvable += testing::optimalCost(LiftedModel(d, p)).has_value() ? 1 : 0;
  }
  EXPECT_GE(solvable, 4);
}

TEST(Search, GbfsPlansAreValid) {
  const Domain d = parseDomain(kGripper, "gripper.pddl");
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Problem p = parseProblem(gripperProblem(3, 4, seed), d);
    const PlanResult r = planProblem(d, p);
    ASSERT_EQ(r.status, SearchStatus::Solved) << seed;
    std::string text;
    for (const auto& step : r.plan) text += step + "\n";
    EXPECT_TRUE(validatePlan(d, p, parsePlan(text)).valid) << seed;
  }
}

TEST(Search, UnsolvableIsAStatus) {
  const Domain d = parseDomain(kGripper, "gripper.pddl");
  // the ball is in no room: the goal is unreachable even under delete relaxation
  const Problem p = parseProblem(
      "(define (problem u) (:domain gripper) (:objects r0 r1 - room b0 - ball left - gripper)"
      " (:init (at-robby r0) (free left)) (:goal (at b0 r1)))",
      d);
  const GroundTask task = ground(d, p);
  EXPECT_FALSE(goalRelaxedReachable(task));
  EXPECT_FALSE(goalRelaxedReachable(d, p));
  EXPECT_EQ(planProblem(d, p).status, SearchStatus::Unsolvable);
  PlannerOptions astar;
  astar.algorithm = SearchAlgorithm::AStar;
  EXPECT_EQ(planProblem(d, p, astar).status, SearchStatus::Unsolvable);
  // relaxed reachable but not solvable: a ball cannot be in two rooms at once
  const Problem q = parseProblem(
      "(define (problem v) (:domain gripper) (:objects r0 r1 - room b0 - ball left - gripper)"
      " (:init (at-robby r0) (free left) (at b0 r0)) (:goal (and (at b0 r0) (at b0 r1))))",
      d);
  GroundingOptions no_mutexes;
  no_mutexes.mutex_pruning = false;
  EXPECT_TRUE(goalRelaxedReachable(ground(d, q, no_mutexes)));
  EXPECT_TRUE(goalRelaxedReachable(d, q));
  // h^2 sees it: the two goal atoms are never true together
  EXPECT_TRUE(ground(d, q).goal_impossible);
  EXPECT_GT(ground(d, q).stats.mutex_pairs, 0);
  EXPECT_EQ(planProblem(d, q, astar).status, SearchStatus::Unsolvable);
  EXPECT_EQ(planProblem(d, q).status, SearchStatus::Unsolvable);
}

// Derived predicates in two strata, recursion and negation: rooms reachable through open doors,
// a flag when some room is dark, and "all lit" as its negation (a second stratum).
const char* kDoors = R"((define (domain doors)
  (:requirements :adl :derived-predicates :action-costs)
  (:types room)
  (:predicates (door ?a ?b - room) (open ?a ?b - room) (at ?r - room) (lit ?r - room)
               (reachable ?r - room) (dark-somewhere) (all-lit))
  (:functions (total-cost) - number)
  (:derived (reachable ?r - room)
    (or (at ?r) (exists (?q - room) (and (reachable ?q) (open ?q ?r)))))
  (:derived (dark-somewhere) (exists (?r - room) (not (lit ?r))))
  (:derived (all-lit) (not (dark-somewhere)))
  (:action open :parameters (?a ?b - room)
    :precondition (and (reachable ?a) (door ?a ?b) (not (open ?a ?b)))
    :effect (and (open ?a ?b) (open ?b ?a) (increase (total-cost) 1)))
  (:action close :parameters (?a ?b - room)
    :precondition (and (open ?a ?b) (not (at ?a)) (not (at ?b)))
    :effect (and (not (open ?a ?b)) (not (open ?b ?a)) (increase (total-cost) 1)))
  (:action light :parameters (?r - room)
    :precondition (and (reachable ?r) (not (lit ?r)))
    :effect (and (lit ?r) (increase (total-cost) 2)))
  (:action go :parameters (?a ?b - room)
    :precondition (and (at ?a) (reachable ?b) (not (= ?a ?b)))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) 3))))
)";

std::string doorsProblem(int rooms, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::string s = "(define (problem d) (:domain doors) (:objects";
  for (int r = 0; r < rooms; ++r) s += " r" + std::to_string(r);
  s += " - room) (:init (at r0) (= (total-cost) 0)";
  for (int r = 1; r < rooms; ++r) {
    // a spanning chain plus random extra doors; some rooms start lit
    const int q = static_cast<int>(rng() % static_cast<unsigned>(r));
    s += " (door r" + std::to_string(q) + " r" + std::to_string(r) + ")";
    s += " (door r" + std::to_string(r) + " r" + std::to_string(q) + ")";
    if (rng() % 3 == 0) s += " (lit r" + std::to_string(r) + ")";
  }
  s += ") (:goal (and (all-lit) (at r" + std::to_string(rooms - 1) + ")";
  if (seed % 2 == 0) s += " (not (open r0 r1))";
  s += ")) (:metric minimize (total-cost)))";
  return s;
}

TEST(Search, DerivedPredicatesAStarIsOptimal) {
  const Domain d = parseDomain(kDoors, "doors.pddl");
  int solvable = 0;
  std::pair<std::int64_t, std::int64_t> expanded{0, 0};
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Problem p = parseProblem(doorsProblem(3 + static_cast<int>(seed % 2), seed), d);
    expectOptimal(d, p, "doors seed " + std::to_string(seed), expanded);
    solvable += testing::optimalCost(LiftedModel(d, p)).has_value() ? 1 : 0;
  }
  EXPECT_GE(solvable, 6);
}

TEST(Search, AnytimeFindsAndProvesTheOptimum) {
  // gripper (conditional effects) and doors (derived predicates, costs): the anytime search's
  // last plan has the lifted uniform-cost search's cost and is marked optimal; every reported
  // plan is valid and no worse than the one before
  const Domain gripper = parseDomain(kGripper, "gripper.pddl");
  const Domain doors = parseDomain(kDoors, "doors.pddl");
  int checked = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Domain& d = seed % 2 == 0 ? gripper : doors;
    const Problem p =
        parseProblem(seed % 2 == 0 ? gripperProblem(3, 2, seed) : doorsProblem(4, seed), d);
    const auto reference = testing::optimalCost(LiftedModel(d, p));
    if (!reference) continue;
    PlannerOptions options;
    options.algorithm = SearchAlgorithm::Anytime;
    options.object_reduction = false;  // optimality is only claimed on the full problem
    options.time_limit_s = 30.0;
    double last = std::numeric_limits<double>::infinity();
    options.on_plan = [&](const PlanImprovement& plan) {
      std::string text;
      for (const auto& step : plan.plan) text += step + "\n";
      const ValidationResult v = validatePlan(d, p, parsePlan(text));
      EXPECT_TRUE(v.valid) << seed << ": " << v.reason;
      EXPECT_DOUBLE_EQ(v.cost, plan.cost) << seed;
      EXPECT_LE(plan.cost, last) << seed;
      last = plan.cost;
    };
    const PlanResult r = planProblem(d, p, options);
    ASSERT_EQ(r.status, SearchStatus::Solved) << seed;
    EXPECT_TRUE(r.optimal) << seed;
    EXPECT_DOUBLE_EQ(r.cost, *reference) << seed;
    EXPECT_GE(r.first_plan_ms, 0.0);
    ++checked;
  }
  EXPECT_GE(checked, 4);
}

TEST(Search, AnytimeStopsOnTheFlag) {
  const Domain d = parseDomain(kGripper, "gripper.pddl");
  const Problem p = parseProblem(gripperProblem(4, 8, 3), d);
  std::atomic<bool> stop{false};
  PlannerOptions options;
  options.algorithm = SearchAlgorithm::Anytime;
  options.time_limit_s = 60.0;
  options.stop = &stop;
  int plans = 0;
  // stop as soon as the first plan is reported: the search returns it at once
  options.on_plan = [&](const PlanImprovement&) {
    ++plans;
    stop = true;
  };
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = planProblem(d, p, options);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.status, SearchStatus::Solved);
  EXPECT_EQ(plans, 1);
  EXPECT_EQ(r.plans, 1);
  EXPECT_LT(s, 30.0);  // far below the 60 s budget (the proof of 8 balls takes much longer)
}

TEST(Search, HeuristicsOrdering) {
  // h_max <= optimal cost <= ... and h_max <= h_add on random states of the initial task
  const Domain d = parseDomain(kGripper, "gripper.pddl");
  const Problem p = parseProblem(gripperProblem(3, 3, 5), d);
  const GroundTask task = ground(d, p);
  RelaxationHeuristic h(task);
  std::vector<std::uint64_t> words((static_cast<std::size_t>(task.numAtoms()) + 63) / 64, 0);
  for (const int a : task.init) words[static_cast<std::size_t>(a) / 64] |= 1ULL << (a % 64);
  const double hmax = h.hMax(words.data());
  const double hadd = h.hAdd(words.data());
  const double hff = h.hFf(words.data());
  const double lmcut = h.hLmCut(words.data());
  const auto opt = testing::optimalCost(LiftedModel(d, p));
  ASSERT_TRUE(opt);
  EXPECT_LE(hmax, *opt);
  EXPECT_LE(hmax, hadd);
  EXPECT_LE(hmax, hff);
  EXPECT_GT(hmax, 0.0);
  EXPECT_LE(hmax, lmcut);
  EXPECT_LE(lmcut, *opt);
  EXPECT_GT(lmcut, hmax);  // on this instance LM-cut is strictly more informed
}

}  // namespace
}  // namespace mobimo::assist
