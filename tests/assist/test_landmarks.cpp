// Landmark orders and the landmark-count progressions (landmarks.hpp): reasonable orders against
// the textbook example of Hoffmann, Porteous & Sebastia (2004), dead ends against an independent
// breadth-first search over the ground task, and plans of both progressions by the validator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <queue>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "mobimo/assist/grounding.hpp"
#include "mobimo/assist/landmarks.hpp"
#include "mobimo/assist/pddl.hpp"
#include "mobimo/assist/plan_validator.hpp"
#include "mobimo/assist/relaxation.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {
namespace {

const char* kBlocks = R"((define (domain blocks)
  (:requirements :strips)
  (:predicates (on ?x ?y) (ontable ?x) (clear ?x) (handempty) (holding ?x))
  (:action pick-up :parameters (?x)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x)))
  (:action put-down :parameters (?x)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (handempty) (ontable ?x)))
  (:action stack :parameters (?x ?y)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (handempty) (on ?x ?y)))
  (:action unstack :parameters (?x ?y)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (handempty)) (not (on ?x ?y))))))";

const char* kTower = R"((define (problem tower) (:domain blocks)
  (:objects a b c)
  (:init (ontable a) (ontable b) (ontable c) (clear a) (clear b) (clear c) (handempty))
  (:goal (and (on a b) (on b c)))))";

// Floortile in one column: the robot paints the tile above or below it and cannot step on a
// painted tile, so painting in the wrong order leaves a tile that can never be painted.
const char* kColumn = R"((define (domain column)
  (:requirements :typing)
  (:types tile)
  (:predicates (robot-at ?t - tile) (clear ?t - tile) (painted ?t - tile) (up ?x ?y - tile))
  (:action paint-up :parameters (?x ?y - tile)
    :precondition (and (robot-at ?y) (up ?x ?y) (clear ?x))
    :effect (and (painted ?x) (not (clear ?x))))
  (:action paint-down :parameters (?x ?y - tile)
    :precondition (and (robot-at ?y) (up ?y ?x) (clear ?x))
    :effect (and (painted ?x) (not (clear ?x))))
  (:action move-up :parameters (?x ?y - tile)
    :precondition (and (robot-at ?y) (up ?x ?y) (clear ?x))
    :effect (and (robot-at ?x) (not (clear ?x)) (clear ?y) (not (robot-at ?y))))
  (:action move-down :parameters (?x ?y - tile)
    :precondition (and (robot-at ?y) (up ?y ?x) (clear ?x))
    :effect (and (robot-at ?x) (not (clear ?x)) (clear ?y) (not (robot-at ?y))))))";

const char* kColumnProblem = R"((define (problem column4) (:domain column)
  (:objects t0 t1 t2 t3 - tile)
  (:init (robot-at t1) (clear t0) (clear t2) (clear t3) (up t1 t0) (up t2 t1) (up t3 t2))
  (:goal (and (painted t1) (painted t2) (painted t3)))))";

// A key that can be thrown away: after the throw the door's landmark (the key) is required
// again and no action gives it back.
const char* kKey = R"((define (domain key)
  (:requirements :strips)
  (:predicates (have-key) (door-open) (in-lake) (walked))
  (:action open :parameters () :precondition (have-key) :effect (door-open))
  (:action throw :parameters () :precondition (have-key)
    :effect (and (not (have-key)) (in-lake)))
  (:action walk :parameters () :precondition () :effect (walked))))";

const char* kKeyProblem = R"((define (problem key1) (:domain key)
  (:init (have-key)) (:goal (and (door-open) (walked)))))";

int atomId(const GroundTask& task, const std::string& name) {
  for (int i = 0; i < task.numAtoms(); ++i) {
    if (task.atomName(i) == name) return i;
  }
  ADD_FAILURE() << "no atom " << name;
  return -1;
}

int landmarkOf(const GroundTask& task, const LandmarkGraph& g, const std::string& name) {
  const int atom = atomId(task, name);
  return atom < 0 ? -1 : g.of_atom[static_cast<std::size_t>(atom)];
}

bool orderedBefore(const std::vector<int>& parents, int lm) {
  return std::find(parents.begin(), parents.end(), lm) != parents.end();
}

// An independent ground successor function (STRIPS with conditional effects and negative
// conditions; no derived predicates): delete first, then add.
using State = std::vector<char>;

bool holds(const State& s, const std::vector<int>& pos, const std::vector<int>& neg) {
  return std::all_of(pos.begin(), pos.end(),
                     [&](int p) { return s[static_cast<std::size_t>(p)] != 0; }) &&
         std::none_of(neg.begin(), neg.end(),
                      [&](int p) { return s[static_cast<std::size_t>(p)] != 0; });
}

State applyGround(const GroundAction& a, const State& s) {
  State next = s;
  for (const GroundEffect& e : a.effects) {
    if (!holds(s, e.condition_pos, e.condition_neg)) continue;
    for (const int d : e.del) next[static_cast<std::size_t>(d)] = 0;
  }
  for (const GroundEffect& e : a.effects) {
    if (!holds(s, e.condition_pos, e.condition_neg)) continue;
    for (const int p : e.add) next[static_cast<std::size_t>(p)] = 1;
  }
  return next;
}

bool goalReachable(const GroundTask& task, const State& from) {
  std::set<State> seen;
  seen.insert(from);
  std::queue<State> open;
  open.push(from);
  while (!open.empty()) {
    const State s = open.front();
    open.pop();
    if (holds(s, task.goal_pos, task.goal_neg)) return true;
    for (const GroundAction& a : task.actions) {
      if (!holds(s, a.pre_pos, a.pre_neg)) continue;
      State next = applyGround(a, s);
      if (seen.insert(next).second) open.push(std::move(next));
    }
  }
  return false;
}

std::vector<std::uint64_t> pack(const State& s) {
  std::vector<std::uint64_t> words((s.size() + 63) / 64 + 1, 0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != 0) words[i >> 6U] |= 1ULL << (i & 63U);
  }
  return words;
}

State initialState(const GroundTask& task) {
  State s(static_cast<std::size_t>(task.numAtoms()), 0);
  for (const int p : task.init) s[static_cast<std::size_t>(p)] = 1;
  return s;
}

TEST(Landmarks, ReasonableOrderOfATowerAsInHoffmannEtAl) {
  const Domain d = parseDomain(kBlocks, "blocks.pddl");
  const Problem p = parseProblem(kTower, d);
  const GroundTask task = ground(d, p);
  ASSERT_FALSE(task.mutex_rows.empty());
  // h^2 knows that b cannot be clear while a is on it
  EXPECT_TRUE(task.mutex(atomId(task, "(clear b)"), atomId(task, "(on a b)")));
  const LandmarkGraph g = findLandmarks(task);
  const int ab = landmarkOf(task, g, "(on a b)");
  const int bc = landmarkOf(task, g, "(on b c)");
  ASSERT_GE(ab, 0);
  ASSERT_GE(bc, 0);
  // (on b c) cannot be achieved while (on a b) holds: build the tower bottom up
  EXPECT_TRUE(orderedBefore(g.reasonable_parents[static_cast<std::size_t>(ab)], bc));
  EXPECT_FALSE(orderedBefore(g.reasonable_parents[static_cast<std::size_t>(bc)], ab));
  // stack a b needs (holding a) and (clear b): both greedy necessary for (on a b)
  const auto& gn = g.gn_parents[static_cast<std::size_t>(ab)];
  EXPECT_TRUE(orderedBefore(gn, landmarkOf(task, g, "(holding a)")));
  EXPECT_TRUE(orderedBefore(gn, landmarkOf(task, g, "(clear b)")));
  const LandmarkGraph plain = findLandmarks(task, {false});
  EXPECT_EQ(plain.reasonable_orders, 0);
}

TEST(Landmarks, PastFutureCountsAGoalAchievedTooEarlyAgain) {
  const Domain d = parseDomain(kBlocks, "blocks.pddl");
  const Problem p = parseProblem(kTower, d);
  const GroundTask task = ground(d, p);
  const LandmarkGraph g = findLandmarks(task);
  const auto ab = static_cast<std::size_t>(landmarkOf(task, g, "(on a b)"));
  const LandmarkCountHeuristic past_future(task, g, LandmarkProgression::PastFuture);
  const LandmarkCountHeuristic accepted(task, g, LandmarkProgression::Accepted);
  const auto action = [&](const std::string& name) {
    for (const GroundAction& a : task.actions) {
      if (a.name == name) return a;
    }
    ADD_FAILURE() << "no action " << name;
    return GroundAction{};
  };
  // a on b first: the wrong order
  State s0 = initialState(task);
  const State s1 = applyGround(action("(pick-up a)"), s0);
  const State s2 = applyGround(action("(stack a b)"), s1);
  const auto w0 = pack(s0);
  const auto w1 = pack(s1);
  const auto w2 = pack(s2);
  std::vector<std::uint64_t> pf0(past_future.statusWords()), pf1(pf0), pf2(pf0);
  past_future.initial(w0.data(), pf0.data());
  past_future.progress(pf0.data(), w0.data(), w1.data(), pf1.data());
  past_future.progress(pf1.data(), w1.data(), w2.data(), pf2.data());
  const std::size_t words = std::max<std::size_t>(1, g.words());
  const auto future = [&](const std::vector<std::uint64_t>& st, std::size_t lm) {
    return ((st[words + (lm >> 6U)] >> (lm & 63U)) & 1U) != 0;
  };
  const auto past = [&](const std::vector<std::uint64_t>& st, std::size_t lm) {
    return ((st[lm >> 6U] >> (lm & 63U)) & 1U) != 0;
  };
  EXPECT_TRUE(past(pf2, ab));
  EXPECT_TRUE(future(pf2, ab));  // its reasonable parent (on b c) is not past
  std::vector<std::uint64_t> ac0(accepted.statusWords()), ac1(ac0), ac2(ac0);
  accepted.initial(w0.data(), ac0.data());
  accepted.progress(ac0.data(), w0.data(), w1.data(), ac1.data());
  accepted.progress(ac1.data(), w1.data(), w2.data(), ac2.data());
  // the first version accepts it for good and counts one landmark less
  EXPECT_LT(accepted.value(w2.data(), ac2.data(), true),
            past_future.value(w2.data(), pf2.data(), true));
}

// Every state the landmark heuristic calls a dead end has no plan (breadth-first search over the
// ground task), on random walks; and the detection fires on the walks that throw the key away.
void checkDeadEnds(const char* domain_text, const char* problem_text, int walks, int length,
                   int expected_dead_ends_at_least) {
  const Domain d = parseDomain(domain_text, "d.pddl");
  const Problem p = parseProblem(problem_text, d);
  const GroundTask task = ground(d, p);
  const LandmarkGraph g = findLandmarks(task);
  const LandmarkCountHeuristic h(task, g, LandmarkProgression::PastFuture);
  std::mt19937 rng(7);
  int dead_ends = 0;
  for (int w = 0; w < walks; ++w) {
    State s = initialState(task);
    auto words = pack(s);
    std::vector<std::uint64_t> status(h.statusWords());
    h.initial(words.data(), status.data());
    for (int step = 0; step < length; ++step) {
      const double value = h.value(words.data(), status.data(), true);
      if (value == RelaxationHeuristic::kInfinity) {
        ++dead_ends;
        EXPECT_FALSE(goalReachable(task, s)) << "walk " << w << " step " << step;
        break;
      }
      std::vector<const GroundAction*> applicable;
      for (const GroundAction& a : task.actions) {
        if (holds(s, a.pre_pos, a.pre_neg)) applicable.push_back(&a);
      }
      if (applicable.empty()) break;
      const GroundAction& a =
          *applicable[std::uniform_int_distribution<std::size_t>(0, applicable.size() - 1)(rng)];
      State next = applyGround(a, s);
      auto next_words = pack(next);
      std::vector<std::uint64_t> next_status(status.size());
      h.progress(status.data(), words.data(), next_words.data(), next_status.data());
      s = std::move(next);
      words = std::move(next_words);
      status = std::move(next_status);
    }
  }
  EXPECT_GE(dead_ends, expected_dead_ends_at_least);
}

TEST(Landmarks, DeadEndsHaveNoPlan) {
  checkDeadEnds(kKey, kKeyProblem, 40, 6, 5);
  checkDeadEnds(kColumn, kColumnProblem, 60, 12, 0);
}

TEST(Landmarks, BothProgressionsPlanValidly) {
  const struct {
    const char* domain;
    const char* problem;
  } cases[] = {{kBlocks, kTower}, {kColumn, kColumnProblem}, {kKey, kKeyProblem}};
  for (const auto& c : cases) {
    const Domain d = parseDomain(c.domain, "d.pddl");
    const Problem p = parseProblem(c.problem, d);
    for (const auto progression :
         {LandmarkProgression::PastFuture, LandmarkProgression::Accepted}) {
      PlannerOptions options;
      options.algorithm = SearchAlgorithm::LazyGbfs;
      options.landmark_progression = progression;
      options.time_limit_s = 10.0;
      const PlanResult r = planProblem(d, p, options);
      ASSERT_EQ(r.status, SearchStatus::Solved) << p.name << " " << toString(progression);
      std::string text;
      for (const std::string& step : r.plan) text += step + "\n";
      EXPECT_TRUE(validatePlan(d, p, parsePlan(text)).valid) << p.name;
    }
  }
  EXPECT_EQ(parseLandmarkProgression("accepted"), LandmarkProgression::Accepted);
  EXPECT_EQ(parseLandmarkProgression(toString(LandmarkProgression::PastFuture)),
            LandmarkProgression::PastFuture);
  EXPECT_THROW(parseLandmarkProgression("rhw"), std::invalid_argument);
}

}  // namespace
}  // namespace mobimo::assist
