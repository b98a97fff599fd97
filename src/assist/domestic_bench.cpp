// Benchmarks on the domestic domain (see domestic_bench.hpp).
#include "mobimo/assist/domestic_bench.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "mobimo/assist/domestic_generator.hpp"
#include "mobimo/assist/goal_assistant.hpp"
#include "mobimo/assist/menu.hpp"
#include "mobimo/assist/plan_validator.hpp"

namespace mobimo::assist {

namespace {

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

// Planning the study goal (parsing included), medians over min(repeat, 3) runs.
void benchPlanning(const Domain& domain, const std::string& text,
                   const DomesticBenchOptions& options, DomesticBenchSize& size) {
  std::vector<double> plan_cpu;
  std::vector<double> plan_wall;
  std::vector<double> first_plan;
  std::vector<double> first_plan_cpu;
  PlanResult r;
  for (int rep = 0; rep < std::min(options.repeat, 3); ++rep) {
    const double c0 = cpuMs();
    const double w0 = wallMs();
    const Problem problem = parseProblem(text, domain, "generated");
    const double parse_wall = wallMs() - w0;
    PlannerOptions planner;
    planner.algorithm = options.search;
    planner.time_limit_s = options.time_limit_s;
    double first_cpu = -1.0;
    planner.on_plan = [&](const PlanImprovement&) {
      if (first_cpu < 0) first_cpu = cpuMs() - c0;
    };
    r = planProblem(domain, problem, planner);
    // searches without callbacks (eager GBFS, A*) return their only plan
    first_plan_cpu.push_back(first_cpu >= 0 ? first_cpu : cpuMs() - c0);
    plan_cpu.push_back(cpuMs() - c0);
    plan_wall.push_back(wallMs() - w0);
    // wall time from the start of parsing to the first plan
    first_plan.push_back(r.first_plan_ms < 0 ? -1.0 : parse_wall + r.first_plan_ms);
  }
  size.plan_ms = median(plan_cpu);
  size.plan_wall_ms = median(plan_wall);
  size.first_plan_ms = median(first_plan_cpu);
  size.first_plan_wall_ms = median(first_plan);
  size.optimal = r.optimal;
  size.ground_ms = r.ground_ms;
  size.search_ms = r.search_ms;
  size.atoms = r.atoms;
  size.actions = r.actions;
  size.planned_objects = r.objects;
  size.expanded = r.expanded;
  size.solved = r.status == SearchStatus::Solved;
  size.plan_length = r.plan.size();
  size.cost = r.cost;
}

// Goal menu: the root (relaxed exploration, candidates, root entries) from the state, then every
// schema refined by always selecting the first entry; medians over `repeat` runs.
void benchMenu(const Domain& domain, const std::string& text, int repeat, DomesticBenchSize& size) {
  const Problem problem = parseProblem(text, domain, "generated");
  std::vector<double> root_cpu;
  std::vector<double> root_wall;
  std::vector<double> refine_cpu;
  std::vector<double> refine_wall;
  std::vector<double> explore_cpu;
  AssistantStats stats;
  int refinements = 0;
  for (int rep = 0; rep < repeat; ++rep) {
    const double c0 = cpuMs();
    const double w0 = wallMs();
    GoalAssistant assistant(domain, problem);
    GoalMenu menu(assistant);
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
      for (std::size_t m = 0; m < k; ++m) menu.command(MenuCommand::Down);
      for (int depth = 0; depth < 20 && (depth == 0 || !menu.finished()); ++depth) {
        const double c1 = cpuMs();
        const double w1 = wallMs();
        menu.command(MenuCommand::Select);
        worst_cpu = std::max(worst_cpu, cpuMs() - c1);
        worst_wall = std::max(worst_wall, wallMs() - w1);
        ++refinements;
      }
    }
    refine_cpu.push_back(worst_cpu);
    refine_wall.push_back(worst_wall);
  }
  size.root_ms = median(root_cpu);
  size.refine_ms_max = median(refine_cpu);
  size.root_wall_ms = median(root_wall);
  size.refine_wall_ms_max = median(refine_wall);
  size.explore_ms = median(explore_cpu);
  size.explore_join_steps = stats.join_steps;
  size.reachable_atoms = stats.reachable_atoms;
  size.goal_candidates = stats.candidates;
  size.refinements = refinements;
}

}  // namespace

DomesticBenchResult benchDomestic(const Domain& domain, const DomesticBenchOptions& options) {
  if (options.repeat < 1) throw std::invalid_argument("--repeat must be at least 1");
  DomesticBenchResult result;
  result.options = options;
  for (const int n : options.objects) {
    DomesticGeneratorOptions g;
    g.objects = n;
    g.seed = options.seed;
    g.goal = parseDomesticGoal(options.goal);
    const std::string text = generateDomesticProblem(g);
    DomesticBenchSize size;
    size.objects = n;
    benchPlanning(domain, text, options, size);
    benchMenu(domain, text, options.repeat, size);
    result.all_solved = result.all_solved && size.solved;
    result.sizes.push_back(size);
  }
  return result;
}

nlohmann::json toJson(const DomesticBenchResult& result) {
  nlohmann::json sizes = nlohmann::json::array();
  for (const DomesticBenchSize& s : result.sizes) {
    sizes.push_back({{"objects", s.objects},
                     {"root_ms", s.root_ms},
                     {"refine_ms_max", s.refine_ms_max},
                     {"plan_ms", s.plan_ms},
                     {"root_wall_ms", s.root_wall_ms},
                     {"refine_wall_ms_max", s.refine_wall_ms_max},
                     {"plan_wall_ms", s.plan_wall_ms},
                     {"first_plan_ms", s.first_plan_ms},
                     {"first_plan_wall_ms", s.first_plan_wall_ms},
                     {"optimal", s.optimal},
                     {"explore_ms", s.explore_ms},
                     {"explore_join_steps", s.explore_join_steps},
                     {"reachable_atoms", s.reachable_atoms},
                     {"goal_candidates", s.goal_candidates},
                     {"refinements", s.refinements},
                     {"ground_ms", s.ground_ms},
                     {"search_ms", s.search_ms},
                     {"atoms", s.atoms},
                     {"actions", s.actions},
                     {"planned_objects", s.planned_objects},
                     {"expanded", s.expanded},
                     {"solved", s.solved},
                     {"plan_length", s.plan_length},
                     {"cost", s.cost}});
  }
  return {{"goal", result.options.goal},
          {"seed", result.options.seed},
          {"search", toString(result.options.search)},
          {"repeat", result.options.repeat},
          {"time", "process CPU ms, median over repeat runs (plan: min(repeat, 3))"},
          {"sizes", sizes}};
}

std::string summaryLine(const DomesticBenchSize& s, int repeat) {
  std::ostringstream out;
  out << "objects " << s.objects << ": root_ms " << s.root_ms << ", refine_ms_max "
      << s.refine_ms_max << ", plan_ms " << s.plan_ms << " (CPU, median of " << repeat << "; "
      << s.reachable_atoms << " relaxed-reachable atoms, " << s.goal_candidates
      << " goal candidates, plan " << s.plan_length << " steps)";
  return out.str();
}

namespace {

// Plans `problem` with the benchmarked search (and, unless first_only, the reference).
DomesticOptimalityCase planCase(const Domain& domain, const Problem& problem, std::string name,
                                const DomesticOptimalityOptions& options, bool first_only) {
  DomesticOptimalityCase c;
  c.name = std::move(name);
  c.objects = static_cast<int>(problem.objects.size());
  c.first_plan_only = first_only;
  PlannerOptions planner;
  planner.algorithm = first_only ? SearchAlgorithm::LazyGbfs : options.search;
  planner.time_limit_s = options.time_limit_s;
  planner.cpu_time = options.cpu_time;
  const double c0 = cpuMs();
  planner.on_plan = [&](const PlanImprovement&) {
    if (c.first_plan_cpu_ms < 0) c.first_plan_cpu_ms = cpuMs() - c0;
  };
  const double w0 = wallMs();
  const PlanResult r = planProblem(domain, problem, planner);
  c.plan_ms = wallMs() - w0;
  c.plan_cpu_ms = cpuMs() - c0;
  c.solved = r.status == SearchStatus::Solved;
  c.cost = r.cost;
  c.length = r.plan.size();
  c.optimal = r.optimal;
  c.first_plan_ms = r.first_plan_ms;
  if (c.first_plan_cpu_ms < 0 && c.solved) c.first_plan_cpu_ms = c.plan_cpu_ms;
  if (c.solved) {
    std::string text;
    for (const auto& step : r.plan) text += step + "\n";
    c.valid = validatePlan(domain, problem, parsePlan(text)).valid;
  }
  if (first_only) return c;
  PlannerOptions reference;
  reference.algorithm = SearchAlgorithm::AStar;
  reference.admissible = AdmissibleHeuristic::LmCut;
  reference.time_limit_s = options.reference_time_limit_s;
  reference.cpu_time = options.cpu_time;
  const double r0 = wallMs();
  const PlanResult a = planProblem(domain, problem, reference);
  c.reference_ms = wallMs() - r0;
  c.reference_solved = a.status == SearchStatus::Solved;
  c.reference_cost = a.cost;
  c.cost_equal = c.solved && c.reference_solved && std::abs(c.cost - a.cost) < 1e-9;
  return c;
}

}  // namespace

DomesticOptimalityResult benchDomesticOptimality(
    const Domain& domain, const DomesticOptimalityOptions& options,
    const std::function<void(const DomesticOptimalityCase&)>& progress) {
  DomesticOptimalityResult result;
  result.options = options;
  auto add = [&](DomesticOptimalityCase c) {
    if (c.first_plan_only) {
      result.first_plan_ms_max = std::max(result.first_plan_ms_max, c.first_plan_ms);
      result.first_plan_cpu_ms_max = std::max(result.first_plan_cpu_ms_max, c.first_plan_cpu_ms);
    } else if (c.reference_solved) {
      ++result.compared;
      if (c.cost_equal) ++result.cost_equal;
      result.plan_ms_max = std::max(result.plan_ms_max, c.plan_ms);
      result.plan_cpu_ms_max = std::max(result.plan_cpu_ms_max, c.plan_cpu_ms);
    }
    if (progress) progress(c);
    result.cases.push_back(std::move(c));
  };
  for (const auto& file : options.problems) {
    const Problem problem = loadProblem(file, domain);
    add(planCase(domain, problem, file.stem().string(), options, false));
  }
  auto generated = [&](int n, const std::string& goal, std::uint64_t seed, bool first_only) {
    DomesticGeneratorOptions g;
    g.objects = n;
    g.seed = seed;
    g.goal = parseDomesticGoal(goal);
    const Problem problem = parseProblem(generateDomesticProblem(g), domain, "generated");
    add(planCase(domain, problem,
                 "gen-" + std::to_string(n) + "-" + goal + "-seed" + std::to_string(seed), options,
                 first_only));
  };
  for (const int n : options.objects) {
    for (const auto& goal : options.goals) {
      for (const std::uint64_t seed : options.seeds) generated(n, goal, seed, false);
    }
  }
  for (const int n : options.first_plan_objects) {
    for (const auto& goal : options.goals) {
      for (const std::uint64_t seed : options.seeds) generated(n, goal, seed, true);
    }
  }
  return result;
}

nlohmann::json toJson(const DomesticOptimalityResult& result) {
  nlohmann::json cases = nlohmann::json::array();
  for (const DomesticOptimalityCase& c : result.cases) {
    nlohmann::json j = {{"name", c.name},
                        {"objects", c.objects},
                        {"solved", c.solved},
                        {"valid", c.valid},
                        {"cost", c.cost},
                        {"length", c.length},
                        {"optimal", c.optimal},
                        {"plan_ms", c.plan_ms},
                        {"plan_cpu_ms", c.plan_cpu_ms},
                        {"first_plan_ms", c.first_plan_ms},
                        {"first_plan_cpu_ms", c.first_plan_cpu_ms},
                        {"first_plan_only", c.first_plan_only}};
    if (!c.first_plan_only) {
      j["reference_solved"] = c.reference_solved;
      j["reference_cost"] = c.reference_cost;
      j["reference_ms"] = c.reference_ms;
      j["cost_equal"] = c.cost_equal;
    }
    cases.push_back(j);
  }
  return {{"search", toString(result.options.search)},
          {"time_limit_s", result.options.time_limit_s},
          {"time_limit_clock", result.options.cpu_time ? "cpu" : "wall"},
          {"reference", "astar lmcut, full problem"},
          {"compared", result.compared},
          {"cost_equal", result.cost_equal},
          {"plan_ms_max", result.plan_ms_max},
          {"plan_cpu_ms_max", result.plan_cpu_ms_max},
          {"first_plan_ms_max", result.first_plan_ms_max},
          {"first_plan_cpu_ms_max", result.first_plan_cpu_ms_max},
          {"cases", cases}};
}

std::string summaryLine(const DomesticOptimalityCase& c) {
  std::ostringstream out;
  out << c.name << " (" << c.objects << " objects): ";
  if (!c.solved) {
    out << "no plan in " << c.plan_ms << " ms";
  } else {
    out << "cost " << c.cost << (c.optimal ? " (proved)" : "");
    if (!c.first_plan_only) {
      out << (c.reference_solved ? (c.cost_equal ? " = " : " != ") : " vs ") << "A* + LM-cut "
          << (c.reference_solved ? std::to_string(c.reference_cost) : "-");
    }
    out << ", " << c.plan_ms << " ms (first plan " << c.first_plan_ms << " ms)";
  }
  return out.str();
}

}  // namespace mobimo::assist
