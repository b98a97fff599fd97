// `mobimo pddl ...` (plan, validate, ground) and `mobimo assist ...` (generate, bench).
#ifdef MOBIMO_HAS_ASSIST

#include <termios.h>
#include <time.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "mobimo/assist/domestic_generator.hpp"
#include "mobimo/assist/goal_assistant.hpp"
#include "mobimo/assist/grounding.hpp"
#include "mobimo/assist/menu.hpp"
#include "mobimo/assist/pddl.hpp"
#include "mobimo/assist/pddl_bench.hpp"
#include "mobimo/assist/plan_validator.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::cli {

namespace {

namespace assist = mobimo::assist;

void requireFile(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError("cannot open file '" + path + "'");
}

std::string readText(const std::string& path) {
  requireFile(path);
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

assist::SearchAlgorithm parseSearch(const std::string& name) {
  if (name == "anytime") return assist::SearchAlgorithm::Anytime;
  if (name == "lazy-gbfs") return assist::SearchAlgorithm::LazyGbfs;
  if (name == "astar") return assist::SearchAlgorithm::AStar;
  if (name == "gbfs") return assist::SearchAlgorithm::Gbfs;
  throw InputError("unknown search '" + name + "' (expected anytime, lazy-gbfs, gbfs or astar)");
}

constexpr const char* kSearchHelp =
    "anytime: lazy GBFS (h_FF + landmarks, preferred operators), then weighted A* restarts "
    "w=5,3,2,1, then A* + LM-cut to prove the best plan optimal, within --time-limit; "
    "lazy-gbfs: its first plan only; gbfs: eager GBFS with h_FF; astar: A* (optimal)";

void checkTimeLimit(double seconds) {
  if (!std::isfinite(seconds) || seconds <= 0) {
    throw InputError("--time-limit must be a positive number of seconds");
  }
}

struct PlanArgs {
  std::string domain;
  std::string problem;
  std::string search = "anytime";
  std::string heuristic = "lmcut";
  double time_limit = 10.0;
  bool full_grounding = false;
  bool no_reduction = false;
  bool json = false;
};

struct ValidateArgs {
  std::string domain;
  std::string problem;
  std::string plan;
  bool json = false;
};

struct GenerateArgs {
  int objects = 50;
  std::uint64_t seed = 1;
  std::string goal = "s5";
  std::string out;
};

struct MenuArgs {
  std::string domain;
  std::string problem;
  bool json = false;
};

struct BenchArgs {
  std::string domain = "scenes/assist/domestic.pddl";
  std::vector<int> objects = {50, 200, 1000};
  std::uint64_t seed = 1;
  std::string goal = "s5";
  std::string search = "gbfs";
  double time_limit = 10.0;
  int repeat = 5;
  bool json = false;
};

// process CPU time [ms] (the machine is shared: wall time depends on the load)
double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double wallMs() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int runPlan(const PlanArgs& a) {
  requireFile(a.domain);
  requireFile(a.problem);
  const assist::Domain domain = assist::loadDomain(a.domain);
  const assist::Problem problem = assist::loadProblem(a.problem, domain);
  assist::PlannerOptions options;
  options.algorithm = parseSearch(a.search);
  if (a.heuristic != "lmcut" && a.heuristic != "hmax") {
    throw InputError("unknown heuristic '" + a.heuristic + "' (expected lmcut or hmax)");
  }
  options.admissible = a.heuristic == "hmax" ? assist::AdmissibleHeuristic::HMax
                                             : assist::AdmissibleHeuristic::LmCut;
  checkTimeLimit(a.time_limit);
  options.time_limit_s = a.time_limit;
  options.incremental_grounding = !a.full_grounding;
  options.object_reduction = !a.no_reduction;
  if (!a.json) {
    options.on_plan = [](const assist::PlanImprovement& p) {
      std::cerr << "plan: cost " << p.cost << ", " << p.plan.size() << " steps at " << p.ms
                << " ms (" << p.phase << (p.optimal ? ", optimal" : "") << ")\n";
    };
  }
  const assist::PlanResult r = assist::planProblem(domain, problem, options);
  const bool solved = r.status == assist::SearchStatus::Solved;
  if (a.json) {
    printJson({{"solved", solved},
               {"status", assist::toString(r.status)},
               {"plan", r.plan},
               {"cost", r.cost},
               {"length", r.plan.size()},
               {"optimal", r.optimal},
               {"first_plan_ms", r.first_plan_ms},
               {"plans", r.plans},
               {"phase", r.phase},
               {"expanded", r.expanded},
               {"search_ms", r.search_ms},
               {"ground_ms", r.ground_ms},
               {"atoms", r.atoms},
               {"actions", r.actions},
               {"landmarks", r.landmarks},
               {"objects", r.objects},
               {"reductions", r.reductions},
               {"search", a.search}});
  } else {
    for (const auto& step : r.plan) std::cout << step << "\n";
    std::cerr << (solved ? "solved" : assist::toString(r.status)) << ": " << r.plan.size()
              << " steps, cost " << r.cost << (r.optimal ? " (optimal)" : "") << ", " << r.expanded
              << " expanded, ground " << r.ground_ms << " ms, search " << r.search_ms << " ms\n";
  }
  return solved ? 0 : 1;
}

int runValidate(const ValidateArgs& a) {
  requireFile(a.domain);
  requireFile(a.problem);
  const assist::Domain domain = assist::loadDomain(a.domain);
  const assist::Problem problem = assist::loadProblem(a.problem, domain);
  const auto plan =
      assist::parsePlan(readText(a.plan), std::filesystem::path(a.plan).filename().string());
  const assist::ValidationResult v = assist::validatePlan(domain, problem, plan);
  if (a.json) {
    nlohmann::json j = {{"valid", v.valid},
                        {"reason", v.reason},
                        {"cost", v.cost},
                        {"steps", plan.size()},
                        {"steps_applied", v.steps_applied}};
    j["failed_step"] = v.failed_step ? nlohmann::json(*v.failed_step + 1) : nlohmann::json(nullptr);
    printJson(j);
  } else if (v.valid) {
    std::cout << "valid: " << plan.size() << " steps, cost " << v.cost << "\n";
  } else {
    std::cout << "invalid: " << v.reason << "\n";
  }
  return v.valid ? 0 : 1;
}

int runGround(const PlanArgs& a) {
  requireFile(a.domain);
  requireFile(a.problem);
  const assist::Domain domain = assist::loadDomain(a.domain);
  const assist::Problem problem = assist::loadProblem(a.problem, domain);
  const assist::GroundTask task = assist::ground(domain, problem);
  nlohmann::json by_schema = nlohmann::json::object();
  for (const auto& action : task.actions) {
    if (action.schema < 0) continue;
    auto& slot = by_schema[domain.actions[static_cast<std::size_t>(action.schema)].name];
    slot = slot.is_null() ? 1 : slot.get<int>() + 1;
  }
  const nlohmann::json j = {{"atoms", task.numAtoms()},
                            {"actions_by_schema", by_schema},
                            {"actions", task.numRealActions()},
                            {"layers", task.stats.layers},
                            {"goal_relaxed_reachable", task.stats.goal_relaxed_reachable},
                            {"join_steps", task.stats.join_steps},
                            {"axioms", task.axioms.size()},
                            {"mutex_pairs", task.stats.mutex_pairs},
                            {"mutex_pruned_actions", task.stats.mutex_pruned_actions},
                            {"mutex_ms", task.stats.mutex_ms},
                            {"ground_ms", task.stats.ms}};
  if (a.json) {
    printJson(j);
  } else {
    std::cout << j.dump() << "\n";
  }
  return 0;
}

struct PddlBenchArgs {
  std::string dir;
  double time_limit = 10.0;
  std::string search = "anytime";
  std::string filter;
  std::string plans_dir;
  bool no_reduction = false;
  bool json = false;
};

nlohmann::json toJson(const assist::BenchProblemResult& r) {
  nlohmann::json j = {{"domain", r.domain},
                      {"problem", r.problem},
                      {"parsed", r.parsed},
                      {"solved", r.solved},
                      {"valid", r.valid},
                      {"length", r.length},
                      {"cost", r.cost},
                      {"time_s", r.time_s},
                      {"optimal", r.optimal},
                      {"plans", r.plans},
                      {"first_length", r.first_length},
                      {"first_cost", r.first_cost},
                      {"first_time_s", r.first_time_s},
                      {"first_valid", r.first_valid},
                      {"parse_ms", r.parse_ms},
                      {"ground_ms", r.ground_ms},
                      {"atoms", r.atoms},
                      {"actions", r.actions}};
  if (!r.error.empty()) j["error"] = r.error;
  return j;
}

void writePlan(const std::filesystem::path& file, const std::vector<std::string>& plan) {
  std::ofstream out(file, std::ios::binary);
  if (!out) throw InputError("cannot write file '" + file.string() + "'");
  for (const auto& step : plan) out << step << "\n";
}

int runPddlBench(const PddlBenchArgs& a) {
  checkTimeLimit(a.time_limit);
  if (!std::filesystem::is_directory(a.dir)) throw InputError("'" + a.dir + "' is not a folder");
  if (!a.plans_dir.empty() && !std::filesystem::is_directory(a.plans_dir)) {
    throw InputError("--plans '" + a.plans_dir + "' is not a folder");
  }
  assist::BenchOptions options;
  options.planner.algorithm = parseSearch(a.search);
  options.planner.time_limit_s = a.time_limit;
  options.planner.object_reduction = !a.no_reduction;
  options.filter = a.filter;
  options.on_problem = [&](const assist::BenchProblemResult& r) {
    std::cerr << r.domain << "/" << r.problem << ": "
              << (!r.parsed ? "not parsed: " + r.error
                  : r.solved
                      ? std::string(r.valid ? "valid" : "INVALID") + " plan, " +
                            std::to_string(r.length) + " steps, cost " + std::to_string(r.cost)
                  : !r.error.empty() ? "error: " + r.error
                                     : std::string("no plan"))
              << " (" << r.time_s << " s, first plan " << r.first_time_s << " s)\n";
    if (a.plans_dir.empty() || !r.solved) return;
    const std::filesystem::path base =
        std::filesystem::path(a.plans_dir) / (r.domain + "__" + r.problem);
    writePlan(base.string() + ".plan", r.plan);
    writePlan(base.string() + ".first.plan", r.first_plan);
  };
  const assist::BenchResult b = assist::runBench(assist::findBenchProblems(a.dir), options);
  nlohmann::json per = nlohmann::json::array();
  for (const auto& r : b.per_problem) per.push_back(toJson(r));
  const nlohmann::json j = {{"problems", b.problems},
                            {"parsed", b.parsed},
                            {"solved", b.solved},
                            {"valid", b.valid},
                            {"time_s_median", b.time_s_median},
                            {"first_time_s_median", b.first_time_s_median},
                            {"time_limit_s", a.time_limit},
                            {"search", a.search},
                            {"per_problem", per}};
  if (a.json) {
    printJson(j);
  } else {
    std::cout << b.problems << " problems: " << b.parsed << " parsed, " << b.solved << " solved, "
              << b.valid << " valid; median " << b.time_s_median << " s (first plan "
              << b.first_time_s_median << " s)\n";
  }
  return 0;
}

int runGenerate(const GenerateArgs& a) {
  assist::DomesticGeneratorOptions options;
  options.objects = a.objects;
  options.seed = a.seed;
  options.goal = assist::parseDomesticGoal(a.goal);
  const std::string text = assist::generateDomesticProblem(options);
  if (a.out.empty()) {
    std::cout << text;
  } else {
    std::ofstream out(a.out, std::ios::binary);
    if (!out) throw InputError("cannot write file '" + a.out + "'");
    out << text;
  }
  return 0;
}

int runBench(const BenchArgs& a) {
  requireFile(a.domain);
  if (a.repeat < 1) throw InputError("--repeat must be at least 1");
  const assist::Domain domain = assist::loadDomain(a.domain);
  nlohmann::json sizes = nlohmann::json::array();
  bool all_solved = true;
  for (const int n : a.objects) {
    assist::DomesticGeneratorOptions g;
    g.objects = n;
    g.seed = a.seed;
    g.goal = assist::parseDomesticGoal(a.goal);
    const std::string text = assist::generateDomesticProblem(g);
    // planning the study goal (parsing included), median over min(repeat, 3) runs
    std::vector<double> plan_cpu;
    std::vector<double> plan_wall;
    std::vector<double> first_plan;
    std::vector<double> first_plan_cpu;
    assist::PlanResult r;
    for (int rep = 0; rep < std::min(a.repeat, 3); ++rep) {
      const double c0 = cpuMs();
      const double w0 = wallMs();
      const assist::Problem problem = assist::parseProblem(text, domain, "generated");
      const double parse_wall = wallMs() - w0;
      assist::PlannerOptions options;
      options.algorithm = parseSearch(a.search);
      options.time_limit_s = a.time_limit;
      double first_cpu = -1.0;
      options.on_plan = [&](const assist::PlanImprovement&) {
        if (first_cpu < 0) first_cpu = cpuMs() - c0;
      };
      r = assist::planProblem(domain, problem, options);
      // searches without callbacks (eager GBFS, A*) return their only plan
      first_plan_cpu.push_back(first_cpu >= 0 ? first_cpu : cpuMs() - c0);
      plan_cpu.push_back(cpuMs() - c0);
      plan_wall.push_back(wallMs() - w0);
      // wall time from the start of parsing to the first plan
      first_plan.push_back(r.first_plan_ms < 0 ? -1.0 : parse_wall + r.first_plan_ms);
    }
    const bool solved = r.status == assist::SearchStatus::Solved;
    all_solved = all_solved && solved;
    // goal menu: root (relaxed exploration, candidates, root entries) from the state, then every
    // schema refined by always selecting the first entry; medians over `repeat` runs
    const assist::Problem problem = assist::parseProblem(text, domain, "generated");
    std::vector<double> root_cpu;
    std::vector<double> root_wall;
    std::vector<double> refine_cpu;
    std::vector<double> refine_wall;
    std::vector<double> explore_cpu;
    assist::AssistantStats stats;
    int refinements = 0;
    for (int rep = 0; rep < a.repeat; ++rep) {
      const double c0 = cpuMs();
      const double w0 = wallMs();
      assist::GoalAssistant assistant(domain, problem);
      assist::GoalMenu menu(assistant);
      root_cpu.push_back(cpuMs() - c0);
      root_wall.push_back(wallMs() - w0);
      stats = assistant.stats();
      explore_cpu.push_back(stats.explore_ms);
      double worst_cpu = 0.0;
      double worst_wall = 0.0;
      refinements = 0;
      const std::size_t schemas = menu.entries().size();
      for (std::size_t k = 0; k < schemas; ++k) {
        menu.reset();
        for (std::size_t m = 0; m < k; ++m) menu.command(assist::MenuCommand::Down);
        for (int depth = 0; depth < 20 && (depth == 0 || !menu.finished()); ++depth) {
          const double c1 = cpuMs();
          const double w1 = wallMs();
          menu.command(assist::MenuCommand::Select);
          worst_cpu = std::max(worst_cpu, cpuMs() - c1);
          worst_wall = std::max(worst_wall, wallMs() - w1);
          ++refinements;
        }
      }
      refine_cpu.push_back(worst_cpu);
      refine_wall.push_back(worst_wall);
    }
    sizes.push_back({{"objects", n},
                     {"root_ms", median(root_cpu)},
                     {"refine_ms_max", median(refine_cpu)},
                     {"plan_ms", median(plan_cpu)},
                     {"root_wall_ms", median(root_wall)},
                     {"refine_wall_ms_max", median(refine_wall)},
                     {"plan_wall_ms", median(plan_wall)},
                     {"first_plan_ms", median(first_plan_cpu)},
                     {"first_plan_wall_ms", median(first_plan)},
                     {"optimal", r.optimal},
                     {"explore_ms", median(explore_cpu)},
                     {"explore_join_steps", stats.join_steps},
                     {"reachable_atoms", stats.reachable_atoms},
                     {"goal_candidates", stats.candidates},
                     {"refinements", refinements},
                     {"ground_ms", r.ground_ms},
                     {"search_ms", r.search_ms},
                     {"atoms", r.atoms},
                     {"actions", r.actions},
                     {"planned_objects", r.objects},
                     {"expanded", r.expanded},
                     {"solved", solved},
                     {"plan_length", r.plan.size()},
                     {"cost", r.cost}});
    if (!a.json) {
      std::cout << "objects " << n << ": root_ms " << median(root_cpu) << ", refine_ms_max "
                << median(refine_cpu) << ", plan_ms " << median(plan_cpu) << " (CPU, median of "
                << a.repeat << "; " << stats.reachable_atoms << " relaxed-reachable atoms, "
                << stats.candidates << " goal candidates, plan " << r.plan.size() << " steps)\n";
    }
  }
  if (a.json) {
    printJson({{"goal", a.goal},
               {"seed", a.seed},
               {"search", a.search},
               {"repeat", a.repeat},
               {"time", "process CPU ms, median over repeat runs (plan: min(repeat, 3))"},
               {"sizes", sizes}});
  }
  return all_solved ? 0 : 1;
}

// one command from the keyboard (raw terminal) or a typed word (otherwise); nullopt at the end
std::optional<assist::MenuCommand> readCommand(bool tty) {
  if (!tty) {
    std::string word;
    while (std::cin >> word) {
      if (word == "quit" || word == "q") return std::nullopt;
      if (const auto c = assist::parseMenuCommand(word)) return c;
      std::cerr << "unknown command '" << word << "' (up, down, select, back, rest)\n";
    }
    return std::nullopt;
  }
  while (true) {
    const int ch = std::getchar();
    if (ch == EOF || ch == 'q' || ch == 3 || ch == 4) return std::nullopt;
    if (ch == 'w') return assist::MenuCommand::Up;
    if (ch == 's') return assist::MenuCommand::Down;
    if (ch == '\n' || ch == '\r') return assist::MenuCommand::Select;
    if (ch == 127 || ch == 8) return assist::MenuCommand::Back;
    if (ch == ' ' || ch == 'r') return assist::MenuCommand::Rest;
    if (ch == 27 && std::getchar() == '[') {
      const int code = std::getchar();
      if (code == 'A') return assist::MenuCommand::Up;
      if (code == 'B') return assist::MenuCommand::Down;
      if (code == 'D') return assist::MenuCommand::Back;
      if (code == 'C') return assist::MenuCommand::Select;
    }
  }
}

int runMenu(const MenuArgs& a) {
  requireFile(a.domain);
  requireFile(a.problem);
  const assist::Domain domain = assist::loadDomain(a.domain);
  const assist::Problem problem = assist::loadProblem(a.problem, domain);
  assist::GoalAssistant assistant(domain, problem);
  assist::GoalMenu menu(assistant);
  const bool tty = isatty(STDIN_FILENO) != 0;
  termios saved{};
  if (tty) {
    tcgetattr(STDIN_FILENO, &saved);
    termios raw = saved;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    tcsetattr(STDIN_FILENO, TCSANOW, &raw);
    std::cerr << "arrows or w/s: move, enter: select, backspace: back, space: rest, q: quit\n";
  }
  int steps = 0;
  if (!a.json) std::cerr << menu.render();
  while (!menu.finished()) {
    const auto c = readCommand(tty);
    if (!c) break;
    if (*c != assist::MenuCommand::Rest) ++steps;
    menu.command(*c);
    if (!a.json) std::cerr << "\n" << menu.render();
  }
  if (tty) tcsetattr(STDIN_FILENO, TCSANOW, &saved);
  if (!menu.finished()) {
    if (a.json)
      printJson({{"finished", false}, {"steps", steps}, {"view", menu.view()}});
    else
      std::cout << "no goal chosen\n";
    return 1;
  }
  const auto goals = menu.result();
  const assist::PlanResult r = assistant.plan(goals);
  const bool solved = r.status == assist::SearchStatus::Solved;
  if (a.json) {
    nlohmann::json names = nlohmann::json::array();
    for (const auto& g : goals) names.push_back(assistant.candidateName(g));
    printJson({{"finished", true},
               {"steps", steps},
               {"goal", menu.goalText()},
               {"goals", names},
               {"path", menu.path()},
               {"solved", solved},
               {"plan", r.plan},
               {"cost", r.cost}});
  } else {
    std::cout << "goal: " << menu.goalText() << "\n";
    for (const auto& g : goals) std::cout << "  " << assistant.candidateName(g) << "\n";
    std::cout << (solved ? "plan:" : "no plan found") << "\n";
    for (const auto& step : r.plan) std::cout << step << "\n";
  }
  return solved ? 0 : 1;
}

}  // namespace

void addPddlCommand(CLI::App& app, Context& context) {
  // ---------------------------------------------------------------- pddl
  CLI::App* pddl = app.add_subcommand("pddl", "PDDL planning: plan, validate, ground");
  pddl->require_subcommand(1);

  auto plan_args = std::make_shared<PlanArgs>();
  CLI::App* plan = pddl->add_subcommand(
      "plan", "Plan a PDDL problem; prints one (action args) per line (exit 1: no plan)");
  plan->add_option("domain", plan_args->domain, "domain file")->required();
  plan->add_option("problem", plan_args->problem, "problem file")->required();
  plan->add_option("--search", plan_args->search, kSearchHelp)->capture_default_str();
  plan->add_option("--heuristic", plan_args->heuristic, "astar: lmcut or hmax (both admissible)")
      ->capture_default_str();
  plan->add_option("--time-limit", plan_args->time_limit,
                   "wall-clock budget [s] of grounding and search (anytime uses all of it unless "
                   "it proves the plan optimal first)")
      ->capture_default_str();
  plan->add_flag("--full-grounding", plan_args->full_grounding,
                 "gbfs: ground the whole reachable task at once");
  plan->add_flag("--no-reduction", plan_args->no_reduction,
                 "gbfs: plan on the full problem only (no object-importance reduction)");
  plan->add_flag("--json", plan_args->json,
                 "print {solved, plan, cost, length, optimal, first_plan_ms, expanded, search_ms, "
                 "ground_ms, ...}");
  plan->callback([plan_args, &context] { context.exit_code = runPlan(*plan_args); });

  auto ground_args = std::make_shared<PlanArgs>();
  CLI::App* ground = pddl->add_subcommand("ground", "Ground a problem and print its size");
  ground->add_option("domain", ground_args->domain, "domain file")->required();
  ground->add_option("problem", ground_args->problem, "problem file")->required();
  ground->add_flag("--json", ground_args->json, "print {atoms, actions, layers, ground_ms, ...}");
  ground->callback([ground_args, &context] { context.exit_code = runGround(*ground_args); });

  auto validate_args = std::make_shared<ValidateArgs>();
  CLI::App* validate = pddl->add_subcommand(
      "validate", "Replay a plan and check every precondition and the goal (exit 1: invalid)");
  validate->add_option("domain", validate_args->domain, "domain file")->required();
  validate->add_option("problem", validate_args->problem, "problem file")->required();
  validate->add_option("plan", validate_args->plan, "plan file: one (action args) per line")
      ->required();
  validate->add_flag("--json", validate_args->json,
                     "print {valid, failed_step, reason, cost, steps}");
  validate->callback(
      [validate_args, &context] { context.exit_code = runValidate(*validate_args); });

  auto pbench_args = std::make_shared<PddlBenchArgs>();
  CLI::App* pbench = pddl->add_subcommand(
      "bench",
      "Plan every problem of a folder laid out like ../shared/data/pddl-ipc/ (one folder per\n"
      "domain: domain.pddl and problems, or domain_<problem>.pddl per problem) and check every\n"
      "plan with the validator. time_s is wall time from reading the files until the planner\n"
      "returned (anytime: the whole budget unless proved optimal); first_time_s until the first\n"
      "plan. Example: mobimo pddl bench ../shared/data/pddl-ipc --time-limit 10 --json");
  pbench->add_option("dir", pbench_args->dir, "folder of domain folders")->required();
  pbench->add_option("--time-limit", pbench_args->time_limit, "seconds per problem")
      ->capture_default_str();
  pbench->add_option("--search", pbench_args->search, kSearchHelp)->capture_default_str();
  pbench->add_option("--filter", pbench_args->filter,
                     "only problems whose domain/problem contains this text");
  pbench->add_option("--plans", pbench_args->plans_dir,
                     "write DOMAIN__PROBLEM.plan (returned) and .first.plan here (for VAL)");
  pbench->add_flag("--no-reduction", pbench_args->no_reduction,
                   "plan on the full problems only (no object-importance reduction)");
  pbench->add_flag("--json", pbench_args->json,
                   "print {problems, parsed, solved, valid, time_s_median, per_problem:[{domain, "
                   "problem, solved, valid, length, cost, time_s, ...}]}");
  pbench->callback([pbench_args, &context] { context.exit_code = runPddlBench(*pbench_args); });

  // ---------------------------------------------------------------- assist
  CLI::App* assist_app =
      app.add_subcommand("assist", "Service assistant: problem generator, bench");
  assist_app->require_subcommand(1);

  auto gen_args = std::make_shared<GenerateArgs>();
  CLI::App* generate =
      assist_app->add_subcommand("generate", "Write a random problem of the domestic domain");
  generate->add_option("--objects", gen_args->objects, "number of objects (>= 20)")
      ->capture_default_str();
  generate->add_option("--seed", gen_args->seed, "random seed")->capture_default_str();
  generate->add_option("--goal", gen_args->goal, "study task s1..s5")->capture_default_str();
  generate->add_option("--out", gen_args->out, "output file (default: stdout)");
  generate->callback([gen_args, &context] { context.exit_code = runGenerate(*gen_args); });

  auto menu_args = std::make_shared<MenuArgs>();
  CLI::App* menu_app = assist_app->add_subcommand(
      "menu", "Goal formulation menu driven by up/down/select/back/rest; prints goal and plan");
  menu_app->add_option("--domain", menu_args->domain, "domain file")->required();
  menu_app->add_option("--problem", menu_args->problem, "problem file")->required();
  menu_app->add_flag("--json", menu_args->json, "print {finished, steps, goal, goals, plan, ...}");
  menu_app->callback([menu_args, &context] { context.exit_code = runMenu(*menu_args); });

  auto bench_args = std::make_shared<BenchArgs>();
  CLI::App* bench = assist_app->add_subcommand(
      "bench",
      "Time the goal menu and planning on generated problems of growing size.\n"
      "Per size: root_ms (relaxed exploration + goal candidates + root menu, from a new state),\n"
      "refine_ms_max (the slowest select while refining every action), plan_ms (parse + plan the\n"
      "study goal); process CPU ms, medians over --repeat runs. Goals at 1000 objects: root <= "
      "50,\n"
      "refine <= 20, plan <= 1000.");
  bench->add_option("--domain", bench_args->domain, "domain file")->capture_default_str();
  bench->add_option("--objects", bench_args->objects, "sizes, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  bench->add_option("--seed", bench_args->seed, "random seed")->capture_default_str();
  bench->add_option("--goal", bench_args->goal, "study task s1..s5")->capture_default_str();
  bench->add_option("--search", bench_args->search, kSearchHelp)->capture_default_str();
  bench->add_option("--time-limit", bench_args->time_limit, "planning budget [s] per run")
      ->capture_default_str();
  bench
      ->add_option("--repeat", bench_args->repeat,
                   "runs per size; times are CPU medians (planning: at most 3 runs)")
      ->capture_default_str();
  bench->add_flag("--json", bench_args->json,
                  "print {sizes:[{objects, root_ms, refine_ms_max, plan_ms, ...}]}");
  bench->callback([bench_args, &context] { context.exit_code = runBench(*bench_args); });
}

}  // namespace mobimo::cli

#endif  // MOBIMO_HAS_ASSIST
