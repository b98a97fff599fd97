// The portfolio search (first plan, then A* + LM-cut bounded by its cost) against A* with LM-cut
// and the lifted uniform-cost oracle; LM-cut with incremental cost updates against its
// invariants (admissible: <= the optimal cost from the state; dominates h_max).
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "lifted_search.hpp"
#include "mobimo/assist/domestic_generator.hpp"
#include "mobimo/assist/grounding.hpp"
#include "mobimo/assist/pddl.hpp"
#include "mobimo/assist/plan_validator.hpp"
#include "mobimo/assist/relaxation.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {
namespace {

const std::string kScenes = std::string(MOBIMO_SOURCE_DIR) + "/scenes/assist/";

bool validates(const Domain& d, const Problem& p, const std::vector<std::string>& plan) {
  std::string text;
  for (const auto& step : plan) text += step + "\n";
  return validatePlan(d, p, parsePlan(text)).valid;
}

// The study tasks' optimal costs (docs/assist.md): what the executor must execute.
TEST(TaskSearchPortfolio, StudyTasksGetTheCostOfAStarWithLmCut) {
  const Domain d = loadDomain(kScenes + "domestic.pddl");
  const double optimal[] = {3, 19, 10, 13, 19};
  for (int k = 1; k <= 5; ++k) {
    const Problem p = loadProblem(kScenes + "domestic-s" + std::to_string(k) + ".pddl", d);
    PlannerOptions portfolio;
    portfolio.algorithm = SearchAlgorithm::Portfolio;
    portfolio.time_limit_s = 30.0;  // a loaded CI machine; the benchmark measures the speed
    int plans = 0;
    portfolio.on_plan = [&](const PlanImprovement&) { ++plans; };
    const PlanResult r = planProblem(d, p, portfolio);
    ASSERT_EQ(r.status, SearchStatus::Solved) << "S" << k;
    EXPECT_DOUBLE_EQ(r.cost, optimal[k - 1]) << "S" << k;
    if (k == 1 || k == 3 || k == 4) {
      // the unbounded A* + LM-cut as well where it is fast (S2 and S5 take seconds; their
      // optimal costs were found by it, docs/assist.md)
      PlannerOptions astar;
      astar.algorithm = SearchAlgorithm::AStar;
      astar.time_limit_s = 60.0;
      const PlanResult a = planProblem(d, p, astar);
      ASSERT_EQ(a.status, SearchStatus::Solved) << "S" << k;
      EXPECT_DOUBLE_EQ(r.cost, a.cost) << "S" << k;
    }
    EXPECT_TRUE(r.optimal) << "S" << k;  // the bounded A* finished
    EXPECT_TRUE(validates(d, p, r.plan)) << "S" << k;
    EXPECT_GE(r.first_plan_ms, 0.0) << "S" << k;
    EXPECT_GE(plans, 1) << "S" << k;
  }
}

// Small generated problems: the portfolio's cost equals the exhaustive lifted search's.
TEST(TaskSearchPortfolio, MatchesTheLiftedOracleOnSmallGeneratedProblems) {
  const Domain d = loadDomain(kScenes + "domestic.pddl");
  int compared = 0;
  for (const DomesticGoal goal : {DomesticGoal::S1, DomesticGoal::S3, DomesticGoal::S4}) {
    DomesticGeneratorOptions g;
    g.objects = 20;
    g.seed = 3;
    g.goal = goal;
    const Problem p = parseProblem(generateDomesticProblem(g), d, "generated");
    PlannerOptions portfolio;
    portfolio.algorithm = SearchAlgorithm::Portfolio;
    portfolio.time_limit_s = 30.0;
    const PlanResult r = planProblem(d, p, portfolio);
    ASSERT_EQ(r.status, SearchStatus::Solved);
    EXPECT_TRUE(r.optimal);
    const auto oracle = testing::optimalCost(LiftedModel(d, p), 100000);
    if (!oracle) continue;  // too many lifted states for the oracle
    EXPECT_DOUBLE_EQ(r.cost, *oracle);
    ++compared;
  }
  EXPECT_GE(compared, 1);
}

// LM-cut (incremental h_max updates after each cut) stays between h_max and the optimal cost
// from the state, along random walks; the optimal cost comes from A* with h_max (a different
// heuristic) on the task restarted at that state.
TEST(TaskSearchPortfolio, LmCutIsAdmissibleAndDominatesHMaxAlongRandomWalks) {
  const Domain d = loadDomain(kScenes + "domestic.pddl");
  const Problem p = loadProblem(kScenes + "domestic-s3.pddl", d);
  const GroundTask task = ground(d, p);
  RelaxationHeuristic h(task);
  std::mt19937_64 rng(7);
  const std::size_t words = (static_cast<std::size_t>(task.numAtoms()) + 63) / 64 + 1;
  int checked = 0;
  for (int walk = 0; walk < 4; ++walk) {
    std::vector<std::uint64_t> s(words, 0);
    for (const int a : task.init) s[static_cast<unsigned>(a) >> 6U] |= 1ULL << (a & 63);
    std::vector<int> init_atoms(task.init.begin(), task.init.end());
    for (int step = 0; step < 6; ++step) {
      const double lmcut = h.hLmCut(s.data());
      const double hmax = h.hMax(s.data());
      GroundTask from = task;
      from.init.clear();
      for (int atom = 0; atom < task.numAtoms(); ++atom) {
        if (testBit(s.data(), atom)) from.init.push_back(atom);
      }
      SearchOptions so;
      so.algorithm = SearchAlgorithm::AStar;
      so.admissible = AdmissibleHeuristic::HMax;
      so.time_limit_s = 20.0;
      const SearchResult opt = search(from, so);
      if (opt.status == SearchStatus::Solved) {
        EXPECT_LE(lmcut, opt.cost + 1e-9) << "walk " << walk << " step " << step;
        ++checked;
      }
      EXPECT_GE(lmcut, hmax - 1e-9) << "walk " << walk << " step " << step;
      // a random applicable action
      std::vector<int> applicable;
      for (std::size_t a = 0; a < task.actions.size(); ++a) {
        const GroundAction& ga = task.actions[a];
        if (ga.schema < 0) continue;
        bool ok = true;
        for (const int q : ga.pre_pos) ok = ok && testBit(s.data(), q);
        for (const int q : ga.pre_neg) ok = ok && !testBit(s.data(), q);
        if (ok) applicable.push_back(static_cast<int>(a));
      }
      if (applicable.empty()) break;
      const GroundAction& ga =
          task.actions[static_cast<std::size_t>(applicable[rng() % applicable.size()])];
      std::vector<std::uint64_t> next = s;
      for (const GroundEffect& e : ga.effects) {
        bool fires = true;
        for (const int q : e.condition_pos) fires = fires && testBit(s.data(), q);
        for (const int q : e.condition_neg) fires = fires && !testBit(s.data(), q);
        if (!fires) continue;
        for (const int q : e.del) next[static_cast<unsigned>(q) >> 6U] &= ~(1ULL << (q & 63));
      }
      for (const GroundEffect& e : ga.effects) {
        bool fires = true;
        for (const int q : e.condition_pos) fires = fires && testBit(s.data(), q);
        for (const int q : e.condition_neg) fires = fires && !testBit(s.data(), q);
        if (!fires) continue;
        for (const int q : e.add) next[static_cast<unsigned>(q) >> 6U] |= 1ULL << (q & 63);
      }
      s = next;
    }
  }
  EXPECT_GE(checked, 10);
}

// Names round-trip; an unknown name is refused with the choices.
TEST(TaskSearchPortfolio, SearchNamesRoundTrip) {
  for (const SearchAlgorithm a :
       {SearchAlgorithm::AStar, SearchAlgorithm::Gbfs, SearchAlgorithm::LazyGbfs,
        SearchAlgorithm::Anytime, SearchAlgorithm::Portfolio}) {
    EXPECT_EQ(parseSearchAlgorithm(toString(a)), a);
  }
  EXPECT_THROW(parseSearchAlgorithm("dfs"), std::invalid_argument);
}

}  // namespace
}  // namespace mobimo::assist
