// The world's knowledge-base problem has exactly the initial state of the study problem S1.
#include <mobimo/world/world_pddl.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

namespace mw = mobimo::world;

namespace {
// every atomic fact "(...)" of the :init section, whitespace normalised
std::multiset<std::string> initFacts(const std::string& problem) {
  const std::size_t begin = problem.find("(:init");
  const std::size_t end = problem.find("(:goal");
  std::string init = problem.substr(begin + 6, end - begin - 6);
  init = std::regex_replace(init, std::regex(R"(;[^\n]*)"), "");
  init = std::regex_replace(init, std::regex(R"(\s+)"), " ");
  std::multiset<std::string> facts;
  // facts are "(name args)" or "(= (f args) v)"
  const std::regex fact(R"(\(= \([^()]*\) [^()]*\)|\([^()=]*\))");
  for (auto it = std::sregex_iterator(init.begin(), init.end(), fact); it != std::sregex_iterator();
       ++it)
    facts.insert(it->str());
  return facts;
}
// the types of scenes/assist/domestic.pddl that furniture and objects use
bool domesticType(const std::string& t) {
  static const std::set<std::string> types = {"table", "shelf", "flowerbed", "bottle", "cup",
                                              "glass", "vase",  "rose",      "tulip",  "sunflower"};
  return types.count(t) > 0;
}
std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST(WorldPddl, ApartmentSeedsTheStudyProblem) {
  const std::string root = MOBIMO_SOURCE_DIR;
  const auto world = std::make_shared<const mw::WorldDescription>(
      mw::loadWorld(root + "/worlds/apartment.yaml", root));
  const mw::WorldState state(world);
  const std::string generated = mw::pddlProblem(state, "apartment", "domestic", "", domesticType);
  EXPECT_EQ(generated.find("couch "), std::string::npos);  // not a type of the domain
  const std::string s1 = readFile(root + "/scenes/assist/domestic-s1.pddl");
  ASSERT_FALSE(s1.empty());
  const auto expected = initFacts(s1);
  const auto got = initFacts(generated);
  EXPECT_GT(expected.size(), 50u);
  EXPECT_EQ(got, expected) << generated;
}

TEST(WorldPddl, StateChangesShowInTheFacts) {
  const std::string root = MOBIMO_SOURCE_DIR;
  const auto world = std::make_shared<const mw::WorldDescription>(
      mw::loadWorld(root + "/worlds/apartment.yaml", root));
  mw::WorldState state(world);
  state.attach("g5");
  state.at = "couch-table";
  const auto facts = initFacts(mw::pddlProblem(state, "p"));
  EXPECT_TRUE(facts.count("(= (position g5) omnirob)"));
  EXPECT_TRUE(facts.count("(= (at omnirob) couch-table)"));
  EXPECT_FALSE(facts.count("(arm-empty omnirob)"));
}
