// Goal-menu session loop (see menu_session.hpp).
#include "mobimo/assist/menu_session.hpp"

#include <cstdio>

namespace mobimo::assist {

MenuSessionResult runMenuSession(GoalAssistant& assistant, GoalMenu& menu,
                                 const MenuCommandSource& next,
                                 const std::function<void(const GoalMenu&)>& show) {
  MenuSessionResult r;
  if (show) show(menu);
  while (!menu.finished()) {
    const auto c = next();
    if (!c) break;
    if (*c != MenuCommand::Rest) ++r.steps;
    menu.command(*c);
    if (show) show(menu);
  }
  if (!menu.finished()) {
    r.view = menu.view();
    return r;
  }
  r.finished = true;
  const auto goals = menu.result();
  r.goal = menu.goalText();
  for (const auto& g : goals) r.goals.push_back(assistant.candidateName(g));
  r.path = menu.path();
  r.plan = assistant.plan(goals);
  return r;
}

nlohmann::json toJson(const MenuSessionResult& r) {
  if (!r.finished) return {{"finished", false}, {"steps", r.steps}, {"view", r.view}};
  return {{"finished", true},    {"steps", r.steps},
          {"goal", r.goal},      {"goals", r.goals},
          {"path", r.path},      {"solved", r.plan.status == SearchStatus::Solved},
          {"plan", r.plan.plan}, {"cost", r.plan.cost}};
}

std::optional<MenuCommand> readMenuWord(std::istream& in, std::ostream& err) {
  std::string word;
  while (in >> word) {
    if (word == "quit" || word == "q") return std::nullopt;
    if (const auto c = parseMenuCommand(word)) return c;
    err << "unknown command '" << word << "' (up, down, select, back, rest)\n";
  }
  return std::nullopt;
}

std::optional<MenuCommand> readMenuKey(const std::function<int()>& key) {
  while (true) {
    const int ch = key();
    if (ch == EOF || ch == 'q' || ch == 3 || ch == 4) return std::nullopt;
    if (ch == 'w') return MenuCommand::Up;
    if (ch == 's') return MenuCommand::Down;
    if (ch == '\n' || ch == '\r') return MenuCommand::Select;
    if (ch == 127 || ch == 8) return MenuCommand::Back;
    if (ch == ' ' || ch == 'r') return MenuCommand::Rest;
    if (ch == 27 && key() == '[') {
      const int code = key();
      if (code == 'A') return MenuCommand::Up;
      if (code == 'B') return MenuCommand::Down;
      if (code == 'D') return MenuCommand::Back;
      if (code == 'C') return MenuCommand::Select;
    }
  }
}

}  // namespace mobimo::assist
