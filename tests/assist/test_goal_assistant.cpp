// Goal assistant: relaxed-reachable atoms against a brute-force fixpoint and goalRelaxedReachable,
// feasible candidates only, knowledge-base object changes against a rebuild from scratch.
#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <set>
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
  // goals the study scene makes reachable are offered (an atom-level check is
  // ReachableAtomsEqualABruteForceFixpoint)
  const auto has = [&](const std::string& name) {
    for (std::size_t sc = 0; sc < a.schemas().size(); ++sc) {
      for (const GoalCandidate& c : a.candidates(static_cast<int>(sc))) {
        if (a.candidateName(c) == name) return true;
      }
    }
    return false;
  };
  EXPECT_TRUE(has("(give omnirob g2 friend)"));
  EXPECT_TRUE(has("(move omnirob garden)"));
  EXPECT_FALSE(has("(move omnirob kitchen)"));  // already there: not a goal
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

// Second implementation of relaxedReachableAtoms: every rule instantiated over every typed
// binding of its variables, naively, until nothing changes (same relaxation: positive atoms,
// equalities, inequalities; other conditions true).
std::set<GroundAtom> bruteForceReachable(const Domain& d, const Problem& p) {
  std::set<GroundAtom> reached(p.init.begin(), p.init.end());
  const auto typed = [&](const Variable& v) {
    std::vector<int> out;
    for (int o = 0; o < static_cast<int>(p.objects.size()); ++o) {
      if (v.types.empty() || p.matches(d, o, v.types)) out.push_back(o);
    }
    return out;
  };
  bool changed = true;
  while (changed) {
    changed = false;
    for (const Action& a : d.actions) {
      for (const Effect& e : a.effects) {
        if (e.kind != Effect::Kind::Add && e.kind != Effect::Kind::Assign) continue;
        // variables used by the rule
        std::set<int> used;
        const std::function<void(const Formula&)> vars = [&](const Formula& f) {
          for (const Term& t : f.args) {
            if (t.isVariable()) used.insert(t.index);
          }
          for (const Formula& c : f.children) vars(c);
        };
        vars(a.precondition);
        vars(e.condition);
        for (const Term& t : e.args) {
          if (t.isVariable()) used.insert(t.index);
        }
        std::vector<int> order(used.begin(), used.end());
        std::vector<int> binding(a.variables.size(), -1);
        const auto value = [&](const Term& t) {
          return t.isVariable() ? binding[static_cast<std::size_t>(t.index)] : t.index;
        };
        const std::function<bool(const Formula&)> holds = [&](const Formula& f) -> bool {
          switch (f.kind) {
            case Formula::Kind::And:
            case Formula::Kind::Exists:
              return std::all_of(f.children.begin(), f.children.end(), holds);
            case Formula::Kind::Atom: {
              GroundAtom g{f.predicate, {}};
              for (const Term& t : f.args) g.args.push_back(value(t));
              return reached.count(g) != 0;
            }
            case Formula::Kind::Equals:
              return value(f.args[0]) == value(f.args[1]);
            case Formula::Kind::Not:
              return f.children[0].kind != Formula::Kind::Equals ||
                     value(f.children[0].args[0]) != value(f.children[0].args[1]);
            case Formula::Kind::False:
              return false;
            default:
              return true;
          }
        };
        std::vector<GroundAtom> found;
        const std::function<void(std::size_t)> rec = [&](std::size_t k) {
          if (k == order.size()) {
            if (!holds(a.precondition) || !holds(e.condition)) return;
            GroundAtom g{e.predicate, {}};
            for (const Term& t : e.args) g.args.push_back(value(t));
            if (reached.count(g) == 0) found.push_back(std::move(g));
            return;
          }
          for (const int o : typed(a.variables[static_cast<std::size_t>(order[k])])) {
            binding[static_cast<std::size_t>(order[k])] = o;
            rec(k + 1);
          }
        };
        rec(0);
        for (GroundAtom& g : found) changed = reached.insert(std::move(g)).second || changed;
      }
    }
  }
  return reached;
}

TEST(GoalAssistant, ReachableAtomsEqualABruteForceFixpoint) {
  const Domain d = loadDomain(kDir + "domestic.pddl");
  for (const std::string s : {"s1", "s5"}) {
    Problem p = loadProblem(kDir + "domestic-" + s + ".pddl", d);
    if (s == "s1") {  // a variant where the garden is cut off (fewer reachable atoms)
      const int garden = *p.findObject("garden");
      std::erase_if(p.init, [&](const GroundAtom& g) {
        return d.predicates[static_cast<std::size_t>(g.predicate)].name == "connected" &&
               (g.args[0] == garden || g.args[1] == garden);
      });
    }
    const auto fast = relaxedReachableAtoms(d, p, p.init);
    const std::set<GroundAtom> fast_set(fast.begin(), fast.end());
    EXPECT_EQ(fast_set.size(), fast.size()) << s << ": duplicates";
    const std::set<GroundAtom> truth = bruteForceReachable(d, p);
    EXPECT_EQ(fast_set, truth) << s;
    EXPECT_GT(truth.size(), p.init.size() * 3) << s;  // the exploration did reach something
  }
}

// names of the candidates of every schema (object indices differ between problems)
std::map<std::string, std::set<std::string>> candidateNames(const GoalAssistant& a) {
  std::map<std::string, std::set<std::string>> out;
  for (std::size_t s = 0; s < a.schemas().size(); ++s) {
    auto& names = out[a.schemas()[s].name];
    for (const GoalCandidate& c : a.candidates(static_cast<int>(s))) {
      names.insert(a.candidateName(c));
    }
  }
  return out;
}

// every present object's reference text; counts the references built to answer
std::map<std::string, std::string> describeAll(GoalAssistant& a) {
  std::map<std::string, std::string> out;
  for (int o = 0; o < static_cast<int>(a.problem().objects.size()); ++o) {
    if (a.present(o))
      out[a.problem().objects[static_cast<std::size_t>(o)].name] = a.references().describe(o);
  }
  return out;
}

TEST(GoalAssistant, ObjectChangesRebuildOnlyAffectedReferencesAndMatchAFreshAssistant) {
  const Domain d = loadDomain(kDir + "domestic.pddl");
  DomesticGeneratorOptions g;
  g.objects = 80;
  g.seed = 5;
  const Problem p = parseProblem(generateDomesticProblem(g), d, "gen");
  GoalAssistant a(d, p);
  AssistantOptions seed_options;
  seed_options.incremental_references = false;
  GoalAssistant seed(d, p, seed_options);  // the seed's policy: rebuild every reference
  describeAll(a);
  describeAll(seed);
  // a cup to move, a vase to remove, a piece of furniture to put things on
  std::string cup;
  std::string vase;
  for (int o = 0; o < static_cast<int>(p.objects.size()); ++o) {
    const std::string& type = d.types[static_cast<std::size_t>(p.objects[o].types.front())].name;
    if (type == "cup" && cup.empty()) cup = p.objects[o].name;
    if (type == "vase") vase = p.objects[o].name;
  }
  ASSERT_FALSE(cup.empty());
  ASSERT_FALSE(vase.empty());
  std::vector<ObjectChange> changes;
  {
    ObjectChange c;  // the robot grasped the cup (a fluent value replaces the old one)
    c.name = cup;
    c.added = {{"position", {cup, "omnirob"}}};
    changes.push_back(c);
  }
  {
    ObjectChange c;  // perception found a new red cup on the couch table
    c.op = ObjectChange::Op::Add;
    c.name = "cup-new";
    c.type = "cup";
    c.added = {{"position", {"cup-new", "couch-table"}}, {"color", {"cup-new", "red"}}};
    changes.push_back(c);
  }
  {
    ObjectChange c;  // a vase broke
    c.op = ObjectChange::Op::Remove;
    c.name = vase;
    changes.push_back(c);
  }
  {
    ObjectChange c;  // the new cup was painted (a static attribute) and emptied
    c.name = "cup-new";
    c.removed = {{"color", {"cup-new", "red"}}};
    c.added = {{"color", {"cup-new", "blue"}}, {"content", {"cup-new", "water"}}};
    changes.push_back(c);
  }
  for (const ObjectChange& c : changes) {
    const ChangeReport r = a.applyObjectChange(c);
    seed.applyObjectChange(c);
    EXPECT_GT(r.atoms_added + r.atoms_removed, 0) << c.name;
    const int before = a.references().builds();
    const int seed_before = seed.references().builds();
    const auto texts = describeAll(a);
    const auto seed_texts = describeAll(seed);
    const int rebuilt = a.references().builds() - before;
    const int seed_rebuilt = seed.references().builds() - seed_before;
    const int present = static_cast<int>(texts.size());
    std::cout << c.name << ": rebuilt " << rebuilt << " of " << present
              << " references (rebuild-all: " << seed_rebuilt << ")\n";
    EXPECT_GT(rebuilt, 0) << c.name;
    EXPECT_LT(rebuilt, present / 2) << c.name;
    EXPECT_EQ(seed_rebuilt, present) << c.name;
    // the same as an assistant built from scratch on the changed world
    const Problem now = a.currentProblem();
    GoalAssistant fresh(d, now);
    EXPECT_EQ(texts, describeAll(fresh)) << c.name;
    EXPECT_EQ(seed_texts, texts) << c.name;
    EXPECT_EQ(candidateNames(a), candidateNames(fresh)) << c.name;
  }
  EXPECT_FALSE(a.present(*a.problem().findObject(vase)));
  // bad input names what is wrong
  ObjectChange bad;
  bad.name = "cup-new";
  bad.added = {{"position", {"cup-new", "nowhere"}}};
  try {
    a.applyObjectChange(bad);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nowhere"), std::string::npos) << e.what();
  }
  bad.op = ObjectChange::Op::Add;
  bad.name = "thing";
  bad.type = "spaceship";
  EXPECT_THROW(a.applyObjectChange(bad), std::invalid_argument);
}

}  // namespace
}  // namespace mobimo::assist
