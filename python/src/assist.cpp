// mobimo.assist: PDDL (parse, plan, validate) and the goal menu of the service assistant (seed
// Chapter 6).
#include "bindings.hpp"

#include <mobimo/assist/goal_assistant.hpp>
#include <mobimo/assist/menu.hpp>
#include <mobimo/assist/pddl.hpp>
#include <mobimo/assist/plan_validator.hpp>
#include <mobimo/assist/task_search.hpp>

#include <sstream>

namespace mobimo::python {

namespace {

namespace as = mobimo::assist;

as::SearchAlgorithm searchFromName(const std::string& name) {
  if (name == "anytime") return as::SearchAlgorithm::Anytime;
  if (name == "lazy-gbfs") return as::SearchAlgorithm::LazyGbfs;
  if (name == "astar") return as::SearchAlgorithm::AStar;
  if (name == "gbfs") return as::SearchAlgorithm::Gbfs;
  throw std::invalid_argument("unknown search '" + name +
                              "' (expected anytime, lazy-gbfs, gbfs or astar)");
}

// As `mobimo pddl plan`: the same options from the same names.
as::PlanResult plan(const as::Domain& domain, const as::Problem& problem, const std::string& search,
                    const std::string& heuristic, double time_limit, bool full_grounding,
                    bool object_reduction) {
  as::PlannerOptions options;
  options.algorithm = searchFromName(search);
  if (heuristic != "lmcut" && heuristic != "hmax")
    throw std::invalid_argument("unknown heuristic '" + heuristic + "' (expected lmcut or hmax)");
  options.admissible =
      heuristic == "hmax" ? as::AdmissibleHeuristic::HMax : as::AdmissibleHeuristic::LmCut;
  if (!(time_limit > 0)) throw std::invalid_argument("time_limit must be a positive number");
  options.time_limit_s = time_limit;
  options.incremental_grounding = !full_grounding;
  options.object_reduction = object_reduction;
  py::gil_scoped_release release;
  return as::planProblem(domain, problem, options);
}

// A plan as steps "(action arg ...)" (what plan() returns) or as the text of a plan file.
as::ValidationResult validate(const as::Domain& domain, const as::Problem& problem,
                              const std::vector<std::string>& steps) {
  std::ostringstream text;
  for (const std::string& step : steps) text << step << "\n";
  return as::validatePlan(domain, problem, as::parsePlan(text.str()));
}

as::ValidationResult validateText(const as::Domain& domain, const as::Problem& problem,
                                  const std::string& text, const std::string& file) {
  return as::validatePlan(domain, problem, as::parsePlan(text, file));
}

bool command(as::GoalMenu& menu, const std::string& word) {
  const auto c = as::parseMenuCommand(word);
  if (!c)
    throw std::invalid_argument("menu command must be up, down, select, back or rest, not '" +
                                word + "'");
  return menu.command(*c);
}

std::vector<std::string> entryLabels(const as::GoalMenu& menu) {
  std::vector<std::string> labels;
  for (const as::MenuEntry& e : menu.entries()) labels.push_back(e.label);
  return labels;
}

}  // namespace

void bindAssist(py::module_& m) {
  m.doc() =
      "The robotic service assistant (seed Chapter 6): PDDL 3.1 domains and problems, the "
      "anytime planner, the plan validator, the goal menu. Planning releases the GIL.";
  py::class_<as::Domain>(m, "Domain")
      .def_readonly("name", &as::Domain::name)
      .def_readonly("file", &as::Domain::file)
      .def_readonly("requirements", &as::Domain::requirements)
      .def_readonly("uses_action_costs", &as::Domain::uses_action_costs)
      .def_property_readonly("action_names", [](const as::Domain& d) {
        std::vector<std::string> names;
        for (const as::Action& a : d.actions) names.push_back(a.name);
        return names;
      });
  py::class_<as::Problem>(m, "Problem")
      .def_readonly("name", &as::Problem::name)
      .def_readonly("file", &as::Problem::file)
      .def_readonly("domain_name", &as::Problem::domain_name)
      .def_readonly("minimize_total_cost", &as::Problem::minimize_total_cost)
      .def_property_readonly("object_names", [](const as::Problem& p) {
        std::vector<std::string> names;
        for (const as::Object& o : p.objects) names.push_back(o.name);
        return names;
      });
  m.def(
      "load_domain", [](const std::string& path) { return as::loadDomain(path); }, py::arg("path"),
      "Read a PDDL domain; PddlError 'file:line:column: reason' on bad input.");
  m.def(
      "load_problem",
      [](const std::string& path, const as::Domain& domain) {
        return as::loadProblem(path, domain);
      },
      py::arg("path"), py::arg("domain"));
  m.def(
      "parse_domain",
      [](const std::string& text, const std::string& file) { return as::parseDomain(text, file); },
      py::arg("text"), py::arg("file") = "<domain>");
  m.def(
      "parse_problem",
      [](const std::string& text, const as::Domain& domain, const std::string& file) {
        return as::parseProblem(text, domain, file);
      },
      py::arg("text"), py::arg("domain"), py::arg("file") = "<problem>");

  py::enum_<as::SearchStatus>(m, "SearchStatus")
      .value("Solved", as::SearchStatus::Solved)
      .value("Unsolvable", as::SearchStatus::Unsolvable)
      .value("Limit", as::SearchStatus::Limit);
  py::class_<as::PlanResult>(m, "PlanResult")
      .def_readonly("status", &as::PlanResult::status)
      .def_property_readonly(
          "solved", [](const as::PlanResult& r) { return r.status == as::SearchStatus::Solved; })
      .def_readonly("plan", &as::PlanResult::plan, "Steps '(action arg ...)'.")
      .def_readonly("cost", &as::PlanResult::cost)
      .def_readonly("expanded", &as::PlanResult::expanded)
      .def_readonly("ground_ms", &as::PlanResult::ground_ms)
      .def_readonly("search_ms", &as::PlanResult::search_ms)
      .def_readonly("atoms", &as::PlanResult::atoms)
      .def_readonly("actions", &as::PlanResult::actions)
      .def_readonly("groundings", &as::PlanResult::groundings)
      .def_readonly("reductions", &as::PlanResult::reductions)
      .def_readonly("objects", &as::PlanResult::objects)
      .def_readonly("optimal", &as::PlanResult::optimal)
      .def_readonly("first_plan_ms", &as::PlanResult::first_plan_ms)
      .def_readonly("plans", &as::PlanResult::plans)
      .def_readonly("phase", &as::PlanResult::phase)
      .def_readonly("landmarks", &as::PlanResult::landmarks);
  m.def("plan", &plan, py::arg("domain"), py::arg("problem"), py::arg("search") = "anytime",
        py::arg("heuristic") = "lmcut", py::arg("time_limit") = 10.0,
        py::arg("full_grounding") = false, py::arg("object_reduction") = true,
        "Plan as `mobimo pddl plan`: search 'anytime' (lazy GBFS, weighted A* restarts, A* + "
        "LM-cut proof), 'lazy-gbfs' (its first plan), 'gbfs' or 'astar'.");

  py::class_<as::ValidationResult>(m, "ValidationResult")
      .def_readonly("valid", &as::ValidationResult::valid)
      .def_readonly("failed_step", &as::ValidationResult::failed_step, "0-based, or None.")
      .def_readonly("reason", &as::ValidationResult::reason)
      .def_readonly("cost", &as::ValidationResult::cost)
      .def_readonly("steps_applied", &as::ValidationResult::steps_applied);
  m.def("validate", &validate, py::arg("domain"), py::arg("problem"), py::arg("plan"),
        "Replay a plan (steps '(action arg ...)') from the initial state and check the goal.");
  m.def("validate_text", &validateText, py::arg("domain"), py::arg("problem"), py::arg("text"),
        py::arg("file") = "<plan>", "The same for the text of a plan file.");

  py::class_<as::GoalAssistant> assistant_class(
      m, "GoalAssistant", "Feasible goals of a problem's state (relaxed reachability).");
  py::class_<as::GoalMenu> menu_class(
      m, "GoalMenu",
      "The goal menu (seed Section 6.2.3) driven by five commands: up, down, select, back, rest.");
  assistant_class
      .def(py::init<const as::Domain&, const as::Problem&>(), py::arg("domain"), py::arg("problem"),
           py::keep_alive<1, 2>(), py::keep_alive<1, 3>())
      .def(
          "goal_names",
          [](const as::GoalAssistant& a, const as::GoalMenu& menu) {
            std::vector<std::string> names;
            for (const as::GoalCandidate& g : menu.result()) names.push_back(a.candidateName(g));
            return names;
          },
          py::arg("menu"), "Names of the goals a menu has chosen (all remaining candidates).")
      .def(
          "plan",
          [](const as::GoalAssistant& a, const as::GoalMenu& menu) {
            const std::vector<as::GoalCandidate> goals = menu.result();
            py::gil_scoped_release release;
            return a.plan(goals);
          },
          py::arg("menu"), "Plan the menu's goal set (as `mobimo assist menu` does).");
  menu_class.def(py::init<as::GoalAssistant&>(), py::arg("assistant"), py::keep_alive<1, 2>())
      .def("command", &command, py::arg("command"),
           "Apply 'up', 'down', 'select', 'back' or 'rest'; False when it had no effect.")
      .def_property_readonly("entries", &entryLabels)
      .def_property_readonly("cursor", &as::GoalMenu::cursor)
      .def_property_readonly("finished", &as::GoalMenu::finished)
      .def_property_readonly("path", &as::GoalMenu::path)
      .def_property_readonly("goal_text", &as::GoalMenu::goalText)
      .def(
          "view", [](const as::GoalMenu& menu) { return toPython(menu.view()); },
          "The JSON view a GUI draws (dict).")
      .def("render", &as::GoalMenu::render)
      .def("reset", &as::GoalMenu::reset);
}

}  // namespace mobimo::python
