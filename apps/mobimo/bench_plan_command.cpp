// mobimo bench plan: our tree planners against the OMPL peers on a scene, OMPL benchmark log.
#ifdef MOBIMO_HAS_PLAN
#include "cli.hpp"

#include <mobimo/plan/plan_benchmark.hpp>
#include <mobimo/plan/robot_problem.hpp>

#include <unistd.h>

#include <cmath>
#include <memory>

namespace mobimo::cli {
namespace {

struct BenchPlanOptions {
  std::string scene, planners = "all", out;
  int runs = 10;
  double time_s = 5.0;
  std::uint64_t seed = 1;
  bool json = false;
};

void printTable(const nlohmann::json& r) {
  std::cout << "scene " << r["scene"].get<std::string>() << ", " << r["runs"] << " runs x "
            << r["time_s"] << " s\n";
  std::cout << "planner                 success  first [s]  cost   invalid\n";
  for (const nlohmann::json& p : r["planners"]) {
    const auto num = [](const nlohmann::json& v) {
      if (v.is_null()) return std::string("-");
      char buffer[32];
      std::snprintf(buffer, sizeof(buffer), "%.3g", v.get<double>());
      return std::string(buffer);
    };
    char line[160];
    std::snprintf(line, sizeof(line), "%-22s  %6.0f%%  %9s  %6s  %d\n",
                  p["name"].get<std::string>().c_str(), 100 * p["success_rate"].get<double>(),
                  num(p["first_solution_s_median"]).c_str(),
                  num(p["cost_at_budget_median"]).c_str(), p["invalid_paths"].get<int>());
    std::cout << line;
  }
}

int runBenchPlan(const BenchPlanOptions& o) {
  std::vector<std::string> planners;
  try {
    planners = plan::parsePlannerList(o.planners);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--planners: ") + e.what());
  }
  if (o.runs < 1) throw InputError("--runs must be at least 1");
  if (!(o.time_s > 0)) throw InputError("--time must be positive");
  const scene::Scene scene = scene::loadScene(o.scene);
  plan::BenchmarkProgress progress;
  if (isatty(STDERR_FILENO))
    progress = [](const std::string& line) { std::cerr << line << std::endl; };
  const nlohmann::json r =
      plan::runPlanBenchmark(scene, planners, o.runs, o.time_s, o.seed, o.out, progress);
  if (o.json) {
    printJson(r);
  } else {
    printTable(r);
  }
  for (const nlohmann::json& p : r["planners"])
    if (p["invalid_paths"].get<int>() > 0) return 1;
  return 0;
}

}  // namespace

void addBenchPlanCommand(CLI::App& app, Context& context) {
  CLI::App* bench = app.get_subcommand("bench");
  auto options = std::make_shared<BenchPlanOptions>();
  CLI::App* cmd = bench->add_subcommand(
      "plan",
      "Our tree planners against OMPL's RRTConnect, RRTstar, InformedRRTstar, BITstar on a "
      "scene (OMPL benchmark log)");
  cmd->add_option("--scene", options->scene, "scene file (YAML, SCENES.md)")->required();
  cmd->add_option("--planners", options->planners,
                  "comma-separated: bi2rrtstar, birrtstar, informed_rrtstar, rrtstar, "
                  "rrt_connect, rrt, ompl:RRTConnect, ompl:RRTstar, ompl:InformedRRTstar, "
                  "ompl:BITstar, or all");
  cmd->add_option("--runs", options->runs, "runs per planner (seed of run i = seed + i)");
  cmd->add_option("--time", options->time_s, "time budget per run [s]");
  cmd->add_option("--seed", options->seed, "base random seed");
  cmd->add_option("--out", options->out, "write the OMPL benchmark log (.log) here");
  cmd->add_flag("--json", options->json, "print one JSON object");
  // SceneError and ProblemError are bad input: main() turns them into exit code 2.
  cmd->callback([options, &context] { context.exit_code = runBenchPlan(*options); });
}

}  // namespace mobimo::cli
#endif
