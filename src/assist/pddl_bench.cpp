// PDDL benchmark over a folder of problems (see pddl_bench.hpp).
#include "mobimo/assist/pddl_bench.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "mobimo/assist/pddl.hpp"
#include "mobimo/assist/plan_validator.hpp"

namespace mobimo::assist {

namespace {

namespace fs = std::filesystem;

bool isPddl(const fs::path& p) {
  return p.extension() == ".pddl";
}

bool isDomainFile(const fs::path& p) {
  return p.filename().string().rfind("domain", 0) == 0;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

bool validates(const Domain& domain, const Problem& problem, const std::vector<std::string>& plan) {
  std::string text;
  for (const auto& step : plan) text += step + "\n";
  return validatePlan(domain, problem, parsePlan(text)).valid;
}

}  // namespace

std::vector<BenchProblemFiles> findBenchProblems(const fs::path& dir) {
  if (!fs::is_directory(dir)) {
    throw std::invalid_argument("'" + dir.string() + "' is not a folder");
  }
  std::vector<fs::path> domains;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_directory()) domains.push_back(entry.path());
  }
  std::sort(domains.begin(), domains.end());
  std::vector<BenchProblemFiles> out;
  for (const fs::path& d : domains) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(d)) {
      if (entry.is_regular_file() && isPddl(entry.path())) files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      if (isDomainFile(f)) continue;
      fs::path domain_file = d / ("domain_" + f.filename().string());
      if (!fs::is_regular_file(domain_file)) domain_file = d / "domain.pddl";
      if (!fs::is_regular_file(domain_file)) {
        throw std::invalid_argument("'" + f.string() + "' has no domain file (domain.pddl or " +
                                    ("domain_" + f.filename().string()) + ")");
      }
      out.push_back({d.filename().string(), f.stem().string(), domain_file, f});
    }
  }
  return out;
}

BenchResult runBench(const std::vector<BenchProblemFiles>& problems, const BenchOptions& options) {
  using Clock = std::chrono::steady_clock;
  BenchResult total;
  std::vector<double> times;
  std::vector<double> first_times;
  for (const BenchProblemFiles& files : problems) {
    if (!options.filter.empty() &&
        (files.domain + "/" + files.problem).find(options.filter) == std::string::npos) {
      continue;
    }
    BenchProblemResult r;
    r.domain = files.domain;
    r.problem = files.problem;
    ++total.problems;
    const auto t0 = Clock::now();
    const auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
    try {
      const Domain domain = loadDomain(files.domain_file);
      const Problem problem = loadProblem(files.problem_file, domain);
      r.parsed = true;
      r.parse_ms = seconds() * 1e3;
      PlannerOptions planner = options.planner;
      // the limit covers parsing, as the peer's covers its translator
      planner.time_limit_s = std::max(0.0, options.planner.time_limit_s - seconds());
      planner.on_plan = [&](const PlanImprovement& p) {
        if (r.first_time_s < 0) {
          r.first_time_s = seconds();
          r.first_plan = p.plan;
          r.first_cost = p.cost;
          r.first_length = static_cast<int>(p.plan.size());
        }
        if (options.planner.on_plan) options.planner.on_plan(p);
      };
      const PlanResult pr = planProblem(domain, problem, planner);
      r.time_s = seconds();
      r.ground_ms = pr.ground_ms;
      r.atoms = pr.atoms;
      r.actions = pr.actions;
      r.plans = pr.plans;
      r.optimal = pr.optimal;
      if (pr.status == SearchStatus::Solved) {
        r.solved = true;
        r.plan = pr.plan;
        r.cost = pr.cost;
        r.length = static_cast<int>(pr.plan.size());
        if (r.first_time_s < 0) {  // searches without callbacks (A*, eager GBFS)
          r.first_time_s = r.time_s;
          r.first_plan = pr.plan;
          r.first_cost = pr.cost;
          r.first_length = r.length;
        }
        r.valid = validates(domain, problem, r.plan);
        r.first_valid = validates(domain, problem, r.first_plan);
      }
    } catch (const std::exception& e) {
      r.error = e.what();
      r.time_s = seconds();
    }
    if (r.parsed) ++total.parsed;
    if (r.solved) {
      ++total.solved;
      times.push_back(r.time_s);
      first_times.push_back(r.first_time_s);
    }
    if (r.valid) ++total.valid;
    if (options.on_problem) options.on_problem(r);
    total.per_problem.push_back(std::move(r));
  }
  total.time_s_median = median(times);
  total.first_time_s_median = median(first_times);
  return total;
}

}  // namespace mobimo::assist
