#pragma once
// A goal-menu session (`mobimo assist menu`): commands from a source until a goal is chosen or
// the source ends, then the plan for the chosen goal. The terminal (raw keys or typed words) is
// the front end's; this holds the loop and its typed result.
#include <functional>
#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mobimo/assist/goal_assistant.hpp"
#include "mobimo/assist/menu.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {

/// Next command of the user; nullopt ends the session.
using MenuCommandSource = std::function<std::optional<MenuCommand>()>;

struct MenuSessionResult {
  bool finished = false;           ///< a goal was chosen
  int steps = 0;                   ///< commands other than `rest`
  std::string goal;                ///< GoalMenu::goalText() (finished)
  std::vector<std::string> goals;  ///< names of the chosen goal candidates (finished)
  std::vector<std::string> path;   ///< GoalMenu::path() (finished)
  nlohmann::json view;             ///< GoalMenu::view() when not finished
  PlanResult plan;                 ///< the plan of the chosen goals (finished)
};

/// Applies commands from `next` to `menu` until it is finished or `next` ends, calling `show`
/// (optional) with the menu before the first command and after each one; then plans the chosen
/// goals with GoalAssistant::plan.
MenuSessionResult runMenuSession(GoalAssistant& assistant, GoalMenu& menu,
                                 const MenuCommandSource& next,
                                 const std::function<void(const GoalMenu&)>& show = {});

/// Finished: {finished, steps, goal, goals, path, solved, plan, cost}; else {finished, steps,
/// view}.
nlohmann::json toJson(const MenuSessionResult& result);

/// A command from typed words ("up", "down", "select", "back", "rest"; "quit" or the end of
/// `in` end the session); unknown words are reported on `err` and skipped.
std::optional<MenuCommand> readMenuWord(std::istream& in, std::ostream& err);

/// A command from raw terminal keys read by `key` (arrows or w/s, enter, backspace, space or r;
/// q, ^C, ^D or EOF end the session).
std::optional<MenuCommand> readMenuKey(const std::function<int()>& key);

}  // namespace mobimo::assist
