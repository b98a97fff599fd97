// References: every reference denotes exactly its object; state changes invalidate only affected
// ones.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "mobimo/assist/domestic_generator.hpp"
#include "mobimo/assist/references.hpp"

namespace mobimo::assist {
namespace {

const std::string kDir = std::string(MOBIMO_SOURCE_DIR) + "/scenes/assist/";

TEST(References, UnambiguousInTheState) {
  const Domain d = loadDomain(kDir + "domestic.pddl");
  DomesticGeneratorOptions g;
  g.objects = 60;
  const Problem p = parseProblem(generateDomesticProblem(g), d, "gen");
  ReferenceIndex refs(d, p);
  int relational = 0;
  for (int o = 0; o < static_cast<int>(p.objects.size()); ++o) {
    const Reference r = refs.reference(o);
    EXPECT_EQ(refs.denotation(r), std::vector<int>{o}) << refs.describe(r);
    relational += r.kind == Reference::Kind::Relational ? 1 : 0;
  }
  EXPECT_GT(relational, 10);
  EXPECT_EQ(refs.describe(*p.findObject("flowerbed")), "the flowerbed");
  EXPECT_EQ(refs.describe(*p.findObject("omnirob")), "omnirob");
}

TEST(References, ChangeInvalidatesOnlyAffected) {
  const Domain d = loadDomain(kDir + "domestic.pddl");
  const Problem p = loadProblem(kDir + "domestic-s4.pddl", d);
  ReferenceIndex refs(d, p);
  const int n = static_cast<int>(p.objects.size());
  for (int o = 0; o < n; ++o) refs.reference(o);
  const int position = *d.findPredicate("position");
  const int c1 = *p.findObject("c1");
  const int table = *p.findObject("dining-table");
  const int robot = *p.findObject("omnirob");
  const int invalidated = refs.applyChange({{position, {c1, robot}}}, {{position, {c1, table}}});
  EXPECT_GT(invalidated, 0);
  EXPECT_LT(invalidated, n / 2);
  EXPECT_FALSE(refs.cached(c1));
  EXPECT_TRUE(refs.cached(*p.findObject("kitchen")));
  for (int o = 0; o < n; ++o) {
    EXPECT_EQ(refs.denotation(refs.reference(o)), std::vector<int>{o}) << refs.describe(o);
  }
}

TEST(References, IncrementalEqualsRebuildFromScratchUnderRandomChanges) {
  const Domain d = loadDomain(kDir + "domestic.pddl");
  const int position = *d.findPredicate("position");
  const int color = *d.findPredicate("color");
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    DomesticGeneratorOptions g;
    g.objects = 50;
    g.seed = seed;
    const Problem p = parseProblem(generateDomesticProblem(g), d, "gen");
    const auto by_type = p.objectsByType(d);
    const auto& transportables = by_type[static_cast<std::size_t>(*d.findType("transportable"))];
    const auto& holders = by_type[static_cast<std::size_t>(*d.findType("furniture"))];
    const auto& colored = by_type[static_cast<std::size_t>(*d.findType("colored"))];
    const auto& colors = by_type[static_cast<std::size_t>(*d.findType("color"))];
    ReferenceIndex refs(d, p);
    const int n = static_cast<int>(p.objects.size());
    std::mt19937_64 rng(seed);
    const auto pick = [&](const std::vector<int>& v) {
      return v[std::uniform_int_distribution<std::size_t>(0, v.size() - 1)(rng)];
    };
    int invalidated_total = 0;
    for (int step = 0; step < 25; ++step) {
      for (int o = 0; o < n; ++o) refs.reference(o);
      // move a transportable or recolour an object (fluents: remove the old value)
      const bool move = step % 2 == 0;
      const int x = move ? pick(transportables) : pick(colored);
      const int value = move ? pick(holders) : pick(colors);
      const int pred = move ? position : color;
      std::vector<GroundAtom> removed;
      for (const GroundAtom& a : refs.state().atomsOf(x)) {
        if (a.predicate == pred && a.args[0] == x) removed.push_back(a);
      }
      const int invalidated = refs.applyChange({{pred, {x, value}}}, removed);
      invalidated_total += invalidated;
      EXPECT_LT(invalidated, n / 2);
      Problem q = p;
      q.init = refs.state().atoms();
      std::sort(q.init.begin(), q.init.end());
      ReferenceIndex fresh(d, q);
      for (int o = 0; o < n; ++o) {
        EXPECT_EQ(refs.reference(o), fresh.reference(o))
            << "seed " << seed << " step " << step << ": " << refs.describe(o) << " vs "
            << fresh.describe(o);
      }
    }
    EXPECT_GT(invalidated_total, 0);
  }
}

}  // namespace
}  // namespace mobimo::assist
