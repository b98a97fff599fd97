// `mobimo pddl plan|ground|validate`: thin over assist (task_search, grounding, plan_validator,
// pddl_report). The benchmarks are in pddl_bench_command.cpp.
#ifdef MOBIMO_HAS_ASSIST

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "cli.hpp"
#include "mobimo/assist/pddl_report.hpp"

namespace mobimo::cli {

namespace {

namespace assist = mobimo::assist;
namespace fs = std::filesystem;

struct PddlArgs {
  std::string domain, problem, plan;
  std::string search = "portfolio";
  std::string heuristic = "lmcut";
  double time_limit = 10.0;
  bool full_grounding = false, no_reduction = false, json = false;
};

std::pair<assist::Domain, assist::Problem> load(const PddlArgs& a) {
  requireInputFile(a.domain);
  requireInputFile(a.problem);
  assist::Domain domain = assist::loadDomain(a.domain);
  assist::Problem problem = assist::loadProblem(a.problem, domain);
  return {std::move(domain), std::move(problem)};
}

int runPlan(const PddlArgs& a) {
  const auto [domain, problem] = load(a);
  assist::PlannerOptions options;
  options.algorithm = assist::parseSearchAlgorithm(a.search);
  if (a.heuristic != "lmcut" && a.heuristic != "hmax") {
    throw InputError("unknown heuristic '" + a.heuristic + "' (expected lmcut or hmax)");
  }
  options.admissible = a.heuristic == "hmax" ? assist::AdmissibleHeuristic::HMax
                                             : assist::AdmissibleHeuristic::LmCut;
  requirePositiveSeconds(a.time_limit, "--time-limit");
  options.time_limit_s = a.time_limit;
  options.incremental_grounding = !a.full_grounding;
  options.object_reduction = !a.no_reduction;
  if (!a.json) {
    options.on_plan = [](const auto& p) { std::cerr << assist::improvementLine(p) << "\n"; };
  }
  const assist::PlanResult r = assist::planProblem(domain, problem, options);
  if (a.json) {
    printJson(assist::toJson(r, options.algorithm));
  } else {
    for (const auto& step : r.plan) std::cout << step << "\n";
    std::cerr << assist::summaryLine(r) << "\n";
  }
  return r.status == assist::SearchStatus::Solved ? 0 : 1;
}

int runValidate(const PddlArgs& a) {
  const auto [domain, problem] = load(a);
  requireInputFile(a.plan);
  std::ifstream in(a.plan, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  const auto plan = assist::parsePlan(text.str(), fs::path(a.plan).filename().string());
  const assist::ValidationResult v = assist::validatePlan(domain, problem, plan);
  if (a.json) {
    printJson(assist::toJson(v, plan.size()));
  } else if (v.valid) {
    std::cout << "valid: " << plan.size() << " steps, cost " << v.cost << "\n";
  } else {
    std::cout << "invalid: " << v.reason << "\n";
  }
  return v.valid ? 0 : 1;
}

int runGround(const PddlArgs& a) {
  const auto [domain, problem] = load(a);
  const nlohmann::json j = assist::groundSummary(domain, assist::ground(domain, problem));
  if (a.json) {
    printJson(j);
  } else {
    std::cout << j.dump() << "\n";
  }
  return 0;
}

}  // namespace

void addPddlCommand(CLI::App& app, Context& context) {
  CLI::App* pddl = app.add_subcommand("pddl", "PDDL planning: plan, validate, ground");
  pddl->require_subcommand(1);
  auto p = std::make_shared<PddlArgs>();
  CLI::App* plan = addRunCommand(
      pddl, "plan", "Plan a PDDL problem; prints one (action args) per line (exit 1: no plan)", p,
      context, runPlan);
  plan->add_option("domain", p->domain, "domain file")->required();
  plan->add_option("problem", p->problem, "problem file")->required();
  plan->add_option("--search", p->search, assist::searchAlgorithmHelp())->capture_default_str();
  plan->add_option("--heuristic", p->heuristic, "astar: lmcut or hmax (both admissible)")
      ->capture_default_str();
  plan->add_option("--time-limit", p->time_limit,
                   "wall-clock budget [s] of grounding and search (portfolio and anytime use all "
                   "of it unless they prove the plan optimal first)")
      ->capture_default_str();
  plan->add_flag("--full-grounding", p->full_grounding,
                 "gbfs: ground the whole reachable task at once");
  plan->add_flag("--no-reduction", p->no_reduction,
                 "gbfs: plan on the full problem only (no object-importance reduction)");
  plan->add_flag("--json", p->json,
                 "print {solved, plan, cost, length, optimal, first_plan_ms, expanded, search_ms, "
                 "ground_ms, ...}");

  auto g = std::make_shared<PddlArgs>();
  CLI::App* ground =
      addRunCommand(pddl, "ground", "Ground a problem and print its size", g, context, runGround);
  ground->add_option("domain", g->domain, "domain file")->required();
  ground->add_option("problem", g->problem, "problem file")->required();
  ground->add_flag("--json", g->json, "print {atoms, actions, layers, ground_ms, ...}");

  auto v = std::make_shared<PddlArgs>();
  CLI::App* validate = addRunCommand(
      pddl, "validate", "Replay a plan and check every precondition and the goal (exit 1: invalid)",
      v, context, runValidate);
  validate->add_option("domain", v->domain, "domain file")->required();
  validate->add_option("problem", v->problem, "problem file")->required();
  validate->add_option("plan", v->plan, "plan file: one (action args) per line")->required();
  validate->add_flag("--json", v->json, "print {valid, failed_step, reason, cost, steps}");
}

}  // namespace mobimo::cli

#endif  // MOBIMO_HAS_ASSIST
