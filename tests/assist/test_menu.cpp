// Goal menu: the study tasks S1-S5 reachable in their minimal number of commands (an independent
// breadth-first search over command sequences, using only the public command interface, against
// the route the menu's own refinement order gives), back/other/any, only feasible entries, refresh
// after a knowledge-base change.
#include <gtest/gtest.h>

#include <deque>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>

#include "mobimo/assist/grounding.hpp"
#include "mobimo/assist/menu.hpp"
#include "mobimo/assist/plan_validator.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {
namespace {

const std::string kDir = std::string(MOBIMO_SOURCE_DIR) + "/scenes/assist/";

// the study goal holds once the candidate's goal atoms hold (fluent values overwritten)
bool achieves(const GoalAssistant& a, const LiftedModel& model, const GoalCandidate& c) {
  LiftedModel::State s;
  const auto atoms = a.state().atoms();
  const auto goal = a.goalAtoms(c);
  const Domain& d = a.domain();
  for (const GroundAtom& g : atoms) {
    bool replaced = false;
    for (const GroundAtom& h : goal) {
      if (d.predicates[static_cast<std::size_t>(g.predicate)].is_fluent &&
          h.predicate == g.predicate &&
          std::equal(g.args.begin(), g.args.end() - 1, h.args.begin()))
        replaced = true;
    }
    if (!replaced) s.insert(g);
  }
  s.insert(goal.begin(), goal.end());
  return model.goalHolds(s);
}

std::string key(const GoalMenu& m) {
  std::string k;
  for (const auto& p : m.path()) k += p + "|";
  return k + "#" + std::to_string(m.cursor());
}

// minimal number of commands (up, down, select, back) to a finished menu whose goals all achieve
// the target; with `selects_only`, moves are free (the seed's metric: refinements + back)
int minimalSteps(GoalMenu start, const std::function<bool(const GoalMenu&)>& target,
                 bool selects_only) {
  std::deque<std::pair<GoalMenu, int>> open;
  std::map<std::string, int> seen;
  open.emplace_back(start, 0);
  seen[key(start)] = 0;
  while (!open.empty()) {
    auto [m, g] = open.front();
    open.pop_front();
    if (m.finished()) {
      if (target(m)) return g;
      continue;
    }
    for (const MenuCommand c :
         {MenuCommand::Down, MenuCommand::Up, MenuCommand::Select, MenuCommand::Back}) {
      GoalMenu next = m;
      if (!next.command(c)) continue;
      const int cost = selects_only && (c == MenuCommand::Up || c == MenuCommand::Down) ? 0 : 1;
      const std::string k = key(next);
      if (seen.count(k) != 0 && seen[k] <= g + cost) continue;
      seen[k] = g + cost;
      if (cost == 0) {
        open.emplace_front(next, g);
      } else {
        open.emplace_back(next, g + cost);
      }
    }
  }
  return -1;
}

struct Task {
  std::string file;
  int commands = 0;  // BFS: up/down/select/back each 1
  int selects = 0;   // BFS: selects and backs only (the seed's step metric)
};

// replays `commands` on a copy of `menu`; true when it ends finished with an acceptable result
bool replayReaches(GoalMenu menu, const std::vector<MenuCommand>& commands,
                   const std::function<bool(const GoalMenu&)>& target) {
  for (const MenuCommand c : commands) {
    if (!menu.command(c)) return false;  // every command of the route must act
  }
  return menu.finished() && target(menu);
}

// BFS minimum vs. the menu's shortest route for one target; returns the BFS counts
Task check(const std::string& name, const GoalMenu& menu, const GoalAssistant& a,
           const std::function<bool(const GoalCandidate&)>& acceptable) {
  const auto target = [&](const GoalMenu& m) {
    const auto r = m.result();
    return !r.empty() && std::all_of(r.begin(), r.end(), acceptable);
  };
  const Task t{name, minimalSteps(menu, target, false), minimalSteps(menu, target, true)};
  const std::vector<MenuCommand> route = menu.shortestCommands(acceptable);
  EXPECT_GT(t.commands, 0) << name;
  EXPECT_EQ(static_cast<int>(route.size()), t.commands) << name;
  EXPECT_TRUE(replayReaches(menu, route, target)) << name;
  const auto selects = std::count_if(route.begin(), route.end(), [](MenuCommand c) {
    return c == MenuCommand::Select || c == MenuCommand::Back;
  });
  EXPECT_GE(static_cast<int>(selects), t.selects) << name;
  EXPECT_LE(t.selects, t.commands) << name;
  (void)a;
  return t;
}

TEST(GoalMenu, StudyTasksS1toS4InTheirMinimalNumberOfCommands) {
  const Domain d = loadDomain(kDir + "domestic.pddl");
  // pinned minima (BFS): a change in the refinement order shows up here and in docs/assist.md
  const std::map<std::string, std::pair<int, int>> expected = {
      {"s1", {3, 2}}, {"s2", {11, 4}}, {"s3", {9, 3}}, {"s4", {14, 4}}};
  for (const auto& [s, counts] : expected) {
    const Problem p = loadProblem(kDir + "domestic-" + s + ".pddl", d);
    GoalAssistant a(d, p);
    const LiftedModel model(d, p);
    const GoalMenu menu(a);
    const Task t = check(s, menu, a, [&](const GoalCandidate& c) { return achieves(a, model, c); });
    std::cout << s << ": " << t.commands << " commands, " << t.selects << " selects\n";
    EXPECT_EQ(t.commands, counts.first) << s;
    EXPECT_EQ(t.selects, counts.second) << s;
  }
}

// `problem_text` with its (:goal ...) section replaced by (:goal `goal`).
std::string withGoal(const std::string& problem_text, const std::string& goal) {
  const std::size_t start = problem_text.find("(:goal");
  EXPECT_NE(start, std::string::npos);
  int depth = 0;
  std::size_t end = start;
  for (; end < problem_text.size(); ++end) {
    if (problem_text[end] == '(') ++depth;
    if (problem_text[end] == ')' && --depth == 0) break;
  }
  return problem_text.substr(0, start) + "(:goal " + goal + ")" + problem_text.substr(end + 1);
}

// The menu's finished goal as PDDL (what the browser posts to the executor): planned on its own,
// its plan reaches the study task's goal of the problem file (checked by the validator against
// the file, not against the menu's formula).
TEST(GoalMenu, FinishedGoalAsPddlPlansToTheStudyGoal) {
  const Domain d = loadDomain(kDir + "domestic.pddl");
  for (const std::string s : {"s1", "s2", "s3", "s4"}) {
    const std::string file = kDir + "domestic-" + s + ".pddl";
    const Problem p = loadProblem(file, d);
    GoalAssistant a(d, p);
    const LiftedModel model(d, p);
    GoalMenu menu(a);
    EXPECT_EQ(menu.goalPddl(), "") << s;  // nothing chosen yet
    for (const MenuCommand c :
         menu.shortestCommands([&](const GoalCandidate& g) { return achieves(a, model, g); })) {
      menu.command(c);
    }
    ASSERT_TRUE(menu.finished()) << s;
    const std::string goal = menu.goalPddl();
    EXPECT_EQ(menu.view().value("goal_pddl", ""), goal) << s;
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    const Problem own = parseProblem(withGoal(text.str(), goal), d, s + " with the menu's goal");
    const PlanResult planned = planProblem(d, own);
    ASSERT_EQ(planned.status, SearchStatus::Solved) << s << ": " << goal;
    std::string plan_text;
    for (const std::string& step : planned.plan) plan_text += step + "\n";
    const ValidationResult v = validatePlan(d, p, parsePlan(plan_text));
    EXPECT_TRUE(v.valid) << s << ": the plan for " << goal
                         << " misses the study goal: " << v.reason;
  }
}

TEST(GoalMenu, ShortestRouteFromInsideTheMenuMayGoBack) {
  const Domain d = loadDomain(kDir + "domestic.pddl");
  const Problem p = loadProblem(kDir + "domestic-s1.pddl", d);
  GoalAssistant a(d, p);
  const LiftedModel model(d, p);
  GoalMenu menu(a);
  // enter the first schema that cannot achieve S1 (not move): the route must leave it
  int k = 0;
  while (menu.entries()[static_cast<std::size_t>(k)].label == "move") ++k;
  for (int m = 0; m < k; ++m) menu.command(MenuCommand::Down);
  ASSERT_TRUE(menu.command(MenuCommand::Select));
  const auto acceptable = [&](const GoalCandidate& c) { return achieves(a, model, c); };
  const Task t = check("s1 from inside", menu, a, acceptable);
  const auto route = menu.shortestCommands(acceptable);
  ASSERT_FALSE(route.empty());
  EXPECT_EQ(route.front(), MenuCommand::Back);
  EXPECT_GT(t.commands, 1);
}

TEST(GoalMenu, StudyTaskS5NeedsPourThenGive) {
  const Domain d = loadDomain(kDir + "domestic.pddl");
  const Problem p = loadProblem(kDir + "domestic-s5.pddl", d);
  GoalAssistant a(d, p);
  // menu 1: fill the balloon glass g2 with red wine
  const int g2 = *p.findObject("g2");
  const int wine = *p.findObject("red-wine");
  GoalMenu menu(a);
  const auto fills = [&](const GoalMenu& m) {
    const auto r = m.result();
    return r.size() == 1 && a.schemas()[static_cast<std::size_t>(r[0].schema)].name == "pour" &&
           a.goalAtoms(r[0]).front().args == std::vector<int>{g2, wine};
  };
  const auto fillsCandidate = [&](const GoalCandidate& c) {
    return a.schemas()[static_cast<std::size_t>(c.schema)].name == "pour" &&
           a.goalAtoms(c).front().args == std::vector<int>{g2, wine};
  };
  const int first = minimalSteps(menu, fills, false);
  ASSERT_GT(first, 0);
  EXPECT_EQ(check("s5 pour", menu, a, fillsCandidate).commands, first);
  // execute: the state changes (content g2 red-wine); only affected references are rebuilt
  const int content = *d.findPredicate("content");
  for (int o = 0; o < static_cast<int>(p.objects.size()); ++o) a.references().reference(o);
  const int before = a.references().builds();
  a.applyChange({{content, {g2, wine}}}, {});
  for (int o = 0; o < static_cast<int>(p.objects.size()); ++o) a.references().reference(o);
  const int rebuilt = a.references().builds() - before;
  EXPECT_GT(rebuilt, 0);
  EXPECT_LT(rebuilt, static_cast<int>(p.objects.size()) / 2);
  // menu 2: give that glass to the friend
  const LiftedModel model(d, p);
  GoalMenu menu2(a);
  const auto gives = [&](const GoalMenu& m) {
    const auto r = m.result();
    return r.size() == 1 && a.schemas()[static_cast<std::size_t>(r[0].schema)].name == "give" &&
           achieves(a, model, r[0]);
  };
  const int second = minimalSteps(menu2, gives, false);
  ASSERT_GT(second, 0);
  EXPECT_EQ(check("s5 give", menu2, a,
                  [&](const GoalCandidate& c) {
                    return a.schemas()[static_cast<std::size_t>(c.schema)].name == "give" &&
                           achieves(a, model, c);
                  })
                .commands,
            second);
  EXPECT_EQ(first, 13);
  EXPECT_EQ(second, 12);
  std::cout << "s5: " << first << " + " << second << " commands\n";
}

TEST(GoalMenu, EntriesAreFeasibleAndBackAnyOtherWork) {
  const Domain d = loadDomain(kDir + "domestic.pddl");
  const Problem p = loadProblem(kDir + "domestic-s4.pddl", d);
  GoalAssistant a(d, p);
  GoalMenu menu(a);
  // walk every first-level refinement: each entry's goals are relaxed-reachable
  const std::size_t roots = menu.entries().size();
  for (std::size_t k = 0; k < roots; ++k) {
    menu.reset();
    for (std::size_t m = 0; m < k; ++m) menu.command(MenuCommand::Down);
    ASSERT_TRUE(menu.command(MenuCommand::Select));
    if (menu.finished()) continue;
    for (const MenuEntry& e : menu.entries()) {
      if (e.kind == MenuEntry::Kind::Back) continue;
      ASSERT_FALSE(e.subset.empty()) << e.label;
      const auto& cands = a.candidates(menu.result().front().schema);
      EXPECT_TRUE(goalRelaxedReachable(
          d, a.goalProblem({cands[static_cast<std::size_t>(e.subset.front())]})))
          << e.label;
    }
    // back returns to the root
    const auto path = menu.path();
    EXPECT_EQ(path.size(), 1U);
    menu.command(MenuCommand::Back);
    EXPECT_TRUE(menu.path().empty());
  }
  // any: accepting every object for each parameter finishes with a goal set
  menu.reset();
  for (int m = 0; m < 3; ++m) menu.command(MenuCommand::Down);  // drop
  menu.command(MenuCommand::Select);
  const std::size_t all = menu.result().size();
  while (!menu.finished()) {
    int any = -1;
    for (std::size_t k = 0; k < menu.entries().size(); ++k) {
      if (menu.entries()[k].kind == MenuEntry::Kind::Any) any = static_cast<int>(k);
    }
    ASSERT_GE(any, 0);
    while (menu.cursor() != any) menu.command(MenuCommand::Down);
    menu.command(MenuCommand::Select);
  }
  EXPECT_EQ(menu.result().size(), all);
  EXPECT_TRUE(menu.view()["fully_specified"].get<bool>());
  // rest does nothing
  const auto v = menu.view();
  EXPECT_FALSE(menu.command(MenuCommand::Rest));
  EXPECT_EQ(menu.view(), v);
}

}  // namespace
}  // namespace mobimo::assist

namespace mobimo::assist {
namespace {

std::vector<std::pair<std::string, std::size_t>> rootOf(const GoalMenu& m) {
  std::vector<std::pair<std::string, std::size_t>> out;
  for (const MenuEntry& e : m.entries()) out.emplace_back(e.label, e.subset.size());
  return out;
}

TEST(GoalMenu, RefreshRebuildsOnlyChangedSchemasAndEqualsAFreshMenu) {
  const Domain d = loadDomain(kDir + "domestic.pddl");
  const Problem p = loadProblem(kDir + "domestic-s4.pddl", d);
  GoalAssistant a(d, p);
  GoalMenu menu(a);
  // the robot grasps c1: position, arm-empty change; move/approach candidates do not
  ObjectChange grasp;
  grasp.name = "c1";
  grasp.added = {{"position", {"c1", "omnirob"}}};
  const ChangeReport r1 = a.applyObjectChange(grasp);
  ObjectChange arm;
  arm.name = "omnirob";
  arm.removed = {{"arm-empty", {"omnirob"}}};
  ChangeReport r2 = a.applyObjectChange(arm);
  // the menu sees both changes: union of the changed schemas
  std::vector<int> changed = r1.schemas_changed;
  changed.insert(changed.end(), r2.schemas_changed.begin(), r2.schemas_changed.end());
  std::sort(changed.begin(), changed.end());
  changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
  r2.schemas_changed = changed;
  ASSERT_FALSE(changed.empty());
  EXPECT_LT(changed.size(), a.schemas().size());  // move and approach are untouched
  const int rebuilt = menu.refresh(r2);
  EXPECT_GT(rebuilt, 0);
  EXPECT_LE(rebuilt, static_cast<int>(changed.size()));
  const Problem now = a.currentProblem();
  GoalAssistant fresh(d, now);
  const GoalMenu fresh_menu(fresh);
  EXPECT_EQ(rootOf(menu), rootOf(fresh_menu));
}

}  // namespace
}  // namespace mobimo::assist
