// References: every reference denotes exactly its object; state changes invalidate only affected
// ones.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace mobimo::assist
