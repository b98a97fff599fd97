// Competition domains from the shared IPC sample (../shared/data/pddl-ipc, skipped when absent):
// every file parses, derived predicates evaluated on the ground task equal the validator's naive
// lifted fixpoint along random walks, and a small subset is planned and validated.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <string>

#include "mobimo/assist/grounding.hpp"
#include "mobimo/assist/pddl.hpp"
#include "mobimo/assist/pddl_bench.hpp"
#include "mobimo/assist/plan_validator.hpp"
#include "mobimo/assist/relaxation.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {
namespace {

namespace fs = std::filesystem;

const fs::path kIpc = fs::path(MOBIMO_SHARED_DIR) / "data" / "pddl-ipc";

std::vector<BenchProblemFiles> ipcProblems() {
  if (!fs::is_directory(kIpc)) return {};
  return findBenchProblems(kIpc);
}

const BenchProblemFiles* find(const std::vector<BenchProblemFiles>& all,
                              const std::string& domain) {
  for (const auto& f : all) {
    if (f.domain == domain) return &f;
  }
  return nullptr;
}

TEST(PddlIpc, EveryProblemParses) {
  const auto all = ipcProblems();
  if (all.empty()) GTEST_SKIP() << "no IPC sample under " << kIpc;
  EXPECT_EQ(all.size(), 50U);
  for (const auto& f : all) {
    try {
      const Domain d = loadDomain(f.domain_file);
      const Problem p = loadProblem(f.problem_file, d);
      EXPECT_FALSE(d.actions.empty()) << f.domain;
      EXPECT_NE(p.goal.kind, Formula::Kind::True) << f.domain;
    } catch (const PddlError& e) {
      ADD_FAILURE() << e.what();
    }
  }
}

// Random walks over the ground task: after every step the derived atoms computed by
// AxiomEvaluator equal those of LiftedModel::derive (every rule over every typed binding).
// Adds the number of derived atoms seen true to `derived_true`.
void compareDerived(const BenchProblemFiles& f, int walks, int length, std::uint64_t seed,
                    int& derived_true) {
  const Domain d = loadDomain(f.domain_file);
  const Problem p = loadProblem(f.problem_file, d);
  ASSERT_FALSE(d.axioms.empty());
  const GroundTask task = ground(d, p);
  ASSERT_FALSE(task.axioms.empty());
  AxiomEvaluator axioms(task);
  const LiftedModel model(d, p);
  const std::size_t words = (static_cast<std::size_t>(task.numAtoms()) + 63) / 64 + 1;
  std::mt19937_64 rng(seed);
  for (int w = 0; w < walks; ++w) {
    std::vector<std::uint64_t> state(words, 0);
    for (const int a : task.init) state[static_cast<unsigned>(a) >> 6U] |= 1ULL << (a & 63);
    axioms.evaluate(state.data());
    LiftedModel::State lifted = model.initialState();
    for (int step = 0; step <= length; ++step) {
      for (int atom = 0; atom < task.numAtoms(); ++atom) {
        const GroundAtom& ga = task.atoms[static_cast<std::size_t>(atom)];
        if (ga.predicate < 0 || ga.predicate >= static_cast<int>(d.predicates.size())) continue;
        if (!d.predicates[static_cast<std::size_t>(ga.predicate)].is_derived) continue;
        const bool ground_true = testBit(state.data(), atom);
        derived_true += ground_true ? 1 : 0;
        ASSERT_EQ(ground_true, lifted.count(ga) != 0)
            << f.domain << ": " << task.atomName(atom) << " walk " << w << " step " << step;
      }
      // lifted derived atoms the grounding does not know must be false
      for (const GroundAtom& a : lifted) {
        if (!d.predicates[static_cast<std::size_t>(a.predicate)].is_derived) continue;
        const bool known = std::find(task.atoms.begin(), task.atoms.end(), a) != task.atoms.end();
        ASSERT_TRUE(known) << f.domain << ": " << toString(d, p, a) << " is derived but not ground";
      }
      std::vector<int> applicable;
      for (std::size_t ai = 0; ai < task.actions.size(); ++ai) {
        const GroundAction& a = task.actions[ai];
        if (a.schema < 0) continue;
        const bool ok = std::all_of(a.pre_pos.begin(), a.pre_pos.end(),
                                    [&](int q) { return testBit(state.data(), q); }) &&
                        std::none_of(a.pre_neg.begin(), a.pre_neg.end(),
                                     [&](int q) { return testBit(state.data(), q); });
        if (!ok) continue;
        ASSERT_TRUE(model.isApplicable(lifted, a.schema, a.args)) << a.name;
        applicable.push_back(static_cast<int>(ai));
      }
      if (applicable.empty() || step == length) break;
      const GroundAction& a =
          task.actions[static_cast<std::size_t>(applicable[rng() % applicable.size()])];
      // ground successor: conditions read the old state, deletes before adds
      std::vector<std::uint64_t> next = state;
      std::vector<const GroundEffect*> firing;
      for (const GroundEffect& e : a.effects) {
        const bool fires = std::all_of(e.condition_pos.begin(), e.condition_pos.end(),
                                       [&](int q) { return testBit(state.data(), q); }) &&
                           std::none_of(e.condition_neg.begin(), e.condition_neg.end(),
                                        [&](int q) { return testBit(state.data(), q); });
        if (fires) firing.push_back(&e);
      }
      for (const GroundEffect* e : firing) {
        for (const int q : e->del) next[static_cast<unsigned>(q) >> 6U] &= ~(1ULL << (q & 63));
      }
      for (const GroundEffect* e : firing) {
        for (const int q : e->add) next[static_cast<unsigned>(q) >> 6U] |= 1ULL << (q & 63);
      }
      axioms.evaluate(next.data());
      state = std::move(next);
      lifted = model.apply(lifted, a.schema, a.args);
    }
  }
}

TEST(PddlIpc, DerivedPredicatesMatchTheLiftedFixpoint) {
  const auto all = ipcProblems();
  if (all.empty()) GTEST_SKIP() << "no IPC sample under " << kIpc;
  for (const char* domain : {"psr-middle", "philosophers", "optical-telegraphs"}) {
    const BenchProblemFiles* f = find(all, domain);
    ASSERT_NE(f, nullptr) << domain;
    // psr's derived atoms hold from the start; the philosophers' `blocked` only near a deadlock
    int seen = 0;
    compareDerived(*f, 3, 12, 5, seen);
    if (std::string(domain) == "psr-middle") {
      EXPECT_GT(seen, 0) << "a vacuous comparison";
    }
  }
}

// A subset covering the constructs that used to be refused ('?' inside a token, duplicate
// declaration names, derived predicates) and action costs; each first plan must validate.
TEST(PddlIpc, SubsetIsSolvedWithValidPlans) {
  const auto all = ipcProblems();
  if (all.empty()) GTEST_SKIP() << "no IPC sample under " << kIpc;
  std::vector<BenchProblemFiles> subset;
  for (const char* domain : {"zenotravel", "logistics00", "psr-middle", "philosophers", "blocks",
                             "elevators-sat08-strips", "gripper"}) {
    const BenchProblemFiles* f = find(all, domain);
    ASSERT_NE(f, nullptr) << domain;
    subset.push_back(*f);
  }
  BenchOptions options;
  options.planner.algorithm = SearchAlgorithm::LazyGbfs;
  options.planner.time_limit_s = 20.0;  // generous for a loaded CI machine; each takes < 1 s
  const BenchResult r = runBench(subset, options);
  EXPECT_EQ(r.parsed, static_cast<int>(subset.size()));
  for (const auto& p : r.per_problem) {
    EXPECT_TRUE(p.solved) << p.domain << ": " << p.error;
    EXPECT_TRUE(p.valid) << p.domain;
    EXPECT_GT(p.length, 0) << p.domain;
  }
}

// The anytime search proves optimality on small problems: its cost equals A* with LM-cut's.
TEST(PddlIpc, AnytimeProvesTheOptimumOfSmallProblems) {
  const auto all = ipcProblems();
  if (all.empty()) GTEST_SKIP() << "no IPC sample under " << kIpc;
  for (const char* domain : {"blocks", "gripper", "psr-middle"}) {
    const BenchProblemFiles* f = find(all, domain);
    ASSERT_NE(f, nullptr) << domain;
    const Domain d = loadDomain(f->domain_file);
    const Problem p = loadProblem(f->problem_file, d);
    PlannerOptions options;
    options.algorithm = SearchAlgorithm::Anytime;
    options.object_reduction = false;
    options.time_limit_s = 30.0;
    int improvements = 0;
    double last = std::numeric_limits<double>::infinity();
    options.on_plan = [&](const PlanImprovement& plan) {
      EXPECT_LE(plan.cost, last) << domain;  // each report is no worse than the one before
      last = plan.cost;
      ++improvements;
    };
    const PlanResult anytime = planProblem(d, p, options);
    options.algorithm = SearchAlgorithm::AStar;
    options.on_plan = nullptr;
    const PlanResult astar = planProblem(d, p, options);
    ASSERT_EQ(anytime.status, SearchStatus::Solved) << domain;
    ASSERT_EQ(astar.status, SearchStatus::Solved) << domain;
    EXPECT_TRUE(anytime.optimal) << domain;
    EXPECT_DOUBLE_EQ(anytime.cost, astar.cost) << domain;
    EXPECT_GE(improvements, 1) << domain;
    EXPECT_GE(anytime.first_plan_ms, 0.0) << domain;
  }
}

}  // namespace
}  // namespace mobimo::assist
