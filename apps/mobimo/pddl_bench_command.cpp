// `mobimo pddl bench|bench-domestic`: the planner's benchmarks, thin over assist (pddl_bench,
// domestic_bench, pddl_report). Added to the `pddl` group of pddl_command.cpp.
#ifdef MOBIMO_HAS_ASSIST

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "mobimo/assist/domestic_bench.hpp"
#include "mobimo/assist/pddl_report.hpp"

namespace mobimo::cli {

namespace {

namespace assist = mobimo::assist;
namespace fs = std::filesystem;

struct BenchArgs {
  std::string domain, dir, filter, plans_dir;
  std::string search = "anytime";
  std::string landmarks = "past-future";
  double time_limit = 10.0;
  double reference_time_limit = 60.0;
  std::vector<int> objects = {50, 100, 200};
  bool no_reduction = false, cpu_time = false, wall_time = false, json = false;
  bool no_reasonable_orders = false, landmark_preferred = false;
};

int runIpcBench(const BenchArgs& a) {
  requirePositiveSeconds(a.time_limit, "--time-limit");
  if (!fs::is_directory(a.dir)) throw InputError("'" + a.dir + "' is not a folder");
  if (!a.plans_dir.empty() && !fs::is_directory(a.plans_dir)) {
    throw InputError("--plans '" + a.plans_dir + "' is not a folder");
  }
  assist::BenchOptions options;
  options.planner.algorithm = assist::parseSearchAlgorithm(a.search);
  options.planner.time_limit_s = a.time_limit;
  options.planner.object_reduction = !a.no_reduction;
  options.planner.cpu_time = a.cpu_time;
  options.planner.landmark_progression = assist::parseLandmarkProgression(a.landmarks);
  options.planner.reasonable_orders = !a.no_reasonable_orders;
  options.planner.landmark_preferred_operators = a.landmark_preferred;
  options.filter = a.filter;
  options.on_problem = [&](const assist::BenchProblemResult& r) {
    std::cerr << assist::progressLine(r) << "\n";
    if (!a.plans_dir.empty()) assist::writeBenchPlans(a.plans_dir, r);
  };
  const assist::BenchResult b = assist::runBench(assist::findBenchProblems(a.dir), options);
  if (a.json) {
    printJson(assist::toJson(b, options));
  } else {
    std::cout << assist::summaryLine(b) << "\n";
  }
  return 0;
}

int runBenchDomestic(const BenchArgs& a) {
  requirePositiveSeconds(a.time_limit, "--time-limit");
  requireInputFile(a.domain);
  const assist::Domain domain = assist::loadDomain(a.domain);
  assist::DomesticOptimalityOptions options;
  for (int s = 1; s <= 5; ++s) {
    const fs::path file = fs::path(a.dir) / ("domestic-s" + std::to_string(s) + ".pddl");
    requireInputFile(file.string());
    options.problems.push_back(file);
  }
  options.search = assist::parseSearchAlgorithm(a.search);
  options.time_limit_s = a.time_limit;
  requirePositiveSeconds(a.reference_time_limit, "--reference-time-limit");
  options.reference_time_limit_s = a.reference_time_limit;
  options.objects = a.objects;
  options.cpu_time = !a.wall_time;
  const auto r = assist::benchDomesticOptimality(
      domain, options, [](const auto& c) { std::cerr << assist::summaryLine(c) << "\n"; });
  if (a.json) printJson(assist::toJson(r));
  std::cerr << r.cost_equal << " of " << r.compared
            << " costs equal A* + LM-cut's; plan <= " << r.plan_ms_max
            << " ms; first plan <= " << r.first_plan_ms_max << " ms\n";
  return r.cost_equal == r.compared ? 0 : 1;
}

}  // namespace

void addPddlBenchCommand(CLI::App& app, Context& context) {
  CLI::App* pddl = app.get_subcommand("pddl");
  auto b = std::make_shared<BenchArgs>();
  CLI::App* bench = addRunCommand(
      pddl, "bench",
      "Plan every problem of a folder laid out like ../shared/data/pddl-ipc/ (one folder per\n"
      "domain: domain.pddl and problems, or domain_<problem>.pddl per problem) and check every\n"
      "plan with the validator. time_s is wall time from reading the files until the planner\n"
      "returned (anytime: the whole budget unless proved optimal); first_time_s until the first\n"
      "plan. Example: mobimo pddl bench ../shared/data/pddl-ipc --time-limit 10 --json",
      b, context, runIpcBench);
  bench->add_option("dir", b->dir, "folder of domain folders")->required();
  bench->add_option("--time-limit", b->time_limit, "seconds per problem")->capture_default_str();
  bench->add_option("--search", b->search, assist::searchAlgorithmHelp())->capture_default_str();
  bench->add_option("--filter", b->filter, "only problems whose domain/problem contains this text");
  bench->add_option("--plans", b->plans_dir,
                    "write DOMAIN__PROBLEM.plan (returned) and .first.plan here (for VAL)");
  bench
      ->add_option("--landmarks", b->landmarks,
                   "landmark heuristic: past-future (Fast Downward's progression, reasonable "
                   "orders, dead ends) or accepted (the first version)")
      ->capture_default_str();
  bench->add_flag("--no-reasonable-orders", b->no_reasonable_orders,
                  "landmarks without reasonable orders");
  bench->add_flag("--landmark-preferred", b->landmark_preferred,
                  "landmark achievers as preferred operators too (lama-first: h_FF's only)");
  bench->add_flag("--cpu-time", b->cpu_time,
                  "the limit counts CPU time, not wall-clock time (Fast Downward's limits are "
                  "CPU time)");
  bench->add_flag("--no-reduction", b->no_reduction,
                  "plan on the full problems only (no object-importance reduction)");
  bench->add_flag("--json", b->json,
                  "print {problems, parsed, solved, valid, time_s_median, per_problem:[{domain, "
                  "problem, solved, valid, length, cost, time_s, ...}]}");

  auto d = std::make_shared<BenchArgs>();
  d->domain = "scenes/assist/domestic.pddl";
  d->dir = "scenes/assist";
  d->time_limit = 1.0;
  d->search = "portfolio";
  CLI::App* domestic = addRunCommand(
      pddl, "bench-domestic",
      "Issue 15's planning goals in one run: S1-S5 (DIR/domestic-s1..s5.pddl) and generated\n"
      "problems of --objects sizes (goals s1..s5) planned with --search within --time-limit,\n"
      "each cost compared with A* + LM-cut on the full problem; the first plan at 1000 objects.\n"
      "Exit 1 when a cost differs. Example: mobimo pddl bench-domestic --json",
      d, context, runBenchDomestic);
  domestic->add_option("--domain", d->domain, "domain file")->capture_default_str();
  domestic->add_option("--dir", d->dir, "folder of domestic-s1..s5.pddl")->capture_default_str();
  domestic->add_option("--search", d->search, assist::searchAlgorithmHelp())->capture_default_str();
  domestic->add_option("--time-limit", d->time_limit, "budget [s] per problem")
      ->capture_default_str();
  domestic->add_option("--objects", d->objects, "sizes of the generated problems, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  domestic
      ->add_option("--reference-time-limit", d->reference_time_limit,
                   "budget [s] of the reference A* + LM-cut per problem")
      ->capture_default_str();
  domestic->add_flag("--wall-time", d->wall_time,
                     "budgets count wall-clock time (default: process CPU time)");
  domestic->add_flag("--json", d->json,
                     "print {compared, cost_equal, plan_ms_max, first_plan_ms_max, cases:[...]}");
}

}  // namespace mobimo::cli

#endif  // MOBIMO_HAS_ASSIST
