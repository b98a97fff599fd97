// mobimo bench plan: our tree planners against the OMPL peers on a scene, OMPL benchmark log.
#ifdef MOBIMO_HAS_PLAN
#include "cli.hpp"
#include "mpi_session.hpp"

#include <mobimo/plan/plan_benchmark.hpp>
#include <mobimo/plan/robot_problem.hpp>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <memory>
#include <sstream>

namespace mobimo::cli {
namespace {

struct BenchPlanOptions {
  std::string scene, planners = "all", out, report, records, checker = "fcl";
  std::vector<std::string> from;
  int runs = 10;
  double time_s = 5.0;
  long iterations = 0;
  std::uint64_t seed = 1;
  bool json = false, progress = false;
};

/// Records of JSON-lines files (one run per line), for --from.
nlohmann::json readRecords(const std::vector<std::string>& files) {
  nlohmann::json records = nlohmann::json::array();
  for (const std::string& file : files) {
    std::ifstream in(file);
    if (!in) throw InputError(file + ": cannot read");
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
      if (line.empty()) continue;
      try {
        records.push_back(nlohmann::json::parse(line));
      } catch (const nlohmann::json::exception& e) {
        throw InputError(file + ":" + std::to_string(number) + ": not a run record (" + e.what() +
                         ")");
      }
    }
  }
  return records;
}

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
  if (o.iterations < 0) throw InputError("--iterations must not be negative");
  const scene::Scene scene = scene::loadScene(o.scene);

  const MpiSession mpi;  // one rank unless started by mpirun
  plan::PlanBenchmarkOptions options;
  options.planners = planners;
  options.runs = o.runs;
  options.time_s = o.time_s;
  options.iterations = o.iterations;
  options.seed = o.seed;
  try {
    options.checker = plan::parseCollisionChecker(o.checker);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--checker: ") + e.what());
  }
  options.shard_index = mpi.rank();
  options.shard_count = mpi.size();
  if (o.progress || isatty(STDERR_FILENO)) {
    const std::string prefix = mpi.size() > 1 ? "[rank " + std::to_string(mpi.rank()) + "] " : "";
    options.progress = [prefix](const std::string& line) {
      std::cerr << prefix << line << std::endl;
    };
  }
  std::ofstream records_out;
  if (!o.records.empty() && o.from.empty()) {
    const std::string path =
        mpi.size() > 1 ? o.records + ".rank" + std::to_string(mpi.rank()) : o.records;
    records_out.open(path);
    if (!records_out) throw InputError(path + ": cannot write the run records");
    options.on_record = [&records_out](const nlohmann::json& record) {
      records_out << record.dump() << std::endl;  // flushed: an interrupted run keeps its runs
    };
  }

  plan::PlanBenchmarkOutputs outputs;
  outputs.log_path = o.out;
  outputs.report_path = o.report;
  outputs.started = std::time(nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  nlohmann::json records;
  if (!o.from.empty()) {
    if (!mpi.isRoot()) return 0;
    records = readRecords(o.from);
  } else {
    const nlohmann::json mine = plan::runPlanBenchmarkRecords(scene, options);
    const std::vector<std::string> gathered = mpi.gatherToRoot(mine.dump());
    if (!mpi.isRoot()) return 0;
    records = nlohmann::json::array();
    for (const std::string& bytes : gathered)
      for (nlohmann::json& r : nlohmann::json::parse(bytes)) records.push_back(std::move(r));
  }
  outputs.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::json r = plan::summarizePlanBenchmark(scene, options, records, outputs);
  if (o.json) {
    printJson(r);
  } else {
    printTable(r);
  }
  for (const nlohmann::json& p : r["planners"])
    if (p["invalid_at_planner_resolution"].get<int>() > 0) return 1;
  return 0;
}

}  // namespace

void addBenchPlanCommand(CLI::App& app, Context& context) {
  CLI::App* bench = app.get_subcommand("bench");
  auto options = std::make_shared<BenchPlanOptions>();
  CLI::App* cmd = bench->add_subcommand(
      "plan",
      "Our tree planners against OMPL's RRTConnect, RRTstar, InformedRRTstar, BITstar on a "
      "scene (OMPL benchmark log). Every returned path is re-checked 5x finer than the "
      "planners' edge checks and against the scene's base bounds (success = it passes; "
      "invalid_paths = it does not); exit 1 when a path fails even at the planners' own "
      "resolution (invalid_at_planner_resolution).");
  cmd->add_option("--scene", options->scene, "scene file (YAML, docs/scenes.md)")->required();
  cmd->add_option("--planners", options->planners,
                  "comma-separated: bi2rrtstar (improved, with shortcuts), bi2rrtstar_faithful "
                  "(seed Alg. 7-9 as the reference code), bi2rrtstar_noshortcut, birrtstar, "
                  "informed_rrtstar, rrtstar, rrt_connect, rrt, ompl:RRTConnect, ompl:RRTstar, "
                  "ompl:InformedRRTstar, ompl:BITstar, or all; ablations of ours: suffix "
                  "_shortstep (improved without the long first-solution step and the bisection "
                  "edge check), _noculling (improved without the motion-culled edge check), "
                  "_nobp (no best-parent retry before the first solution), _fs<step> last "
                  "(that first-solution step, e.g. bi2rrtstar_fs3); OMPL peers with suffix "
                  "_culled (e.g. ompl:RRTConnect_culled) check motions with our motion-culled "
                  "edge check instead of OMPL's DiscreteMotionValidator (plain space), with "
                  "_plain plan on the plain space with the task bounds in the validity check "
                  "also on constrained scenes (default there: ProjectedStateSpace); any name "
                  "with @fcl or @spheres picks its collision checker (e.g. "
                  "bi2rrtstar@spheres,ompl:RRTConnect_culled@fcl,ompl:RRTConnect_culled@spheres)");
  cmd->add_option("--checker", options->checker,
                  "collision checker of the names without @: fcl (the URDF shapes, edges "
                  "sampled every 0.025; default) or spheres (the conservative sphere model "
                  "beside the SRDF, edges certified between samples; docs/collision.md)")
      ->capture_default_str();
  cmd->add_option("--runs", options->runs, "runs per planner (seed of run i = seed + i)");
  cmd->add_option("--time", options->time_s, "time budget per run [s]");
  cmd->add_option("--iterations", options->iterations,
                  "our planners stop after this many iterations instead (deterministic; the "
                  "OMPL peers keep --time)");
  cmd->add_option("--seed", options->seed, "base random seed");
  cmd->add_option("--out", options->out, "write the OMPL benchmark log (.log) here");
  cmd->add_option("--report", options->report,
                  "write an HTML report (success vs cost, time vs cost, success vs time, "
                  "constraint deviation along the path; inline SVG) here");
  cmd->add_option("--records", options->records,
                  "write every finished run as one JSON line to this file at once (under mpirun: "
                  "FILE.rankR per rank), so an interrupted benchmark keeps its runs");
  cmd->add_option("--from", options->from,
                  "plan nothing: merge these --records files (give the same --scene, "
                  "--planners, --runs, --time, --seed) into --json/--out/--report")
      ->expected(1, -1);
  cmd->add_flag("--progress", options->progress,
                "one line per finished run on stderr (default when stderr is a terminal)");
  cmd->add_flag("--json", options->json, "print one JSON object");
  cmd->footer(
      "Sharding: `mpirun -n K mobimo bench plan ...` plans run i on rank i mod K (seed of run i "
      "= seed + i on every rank) and rank 0 merges the runs into one summary, log and report.\n"
      "Example: mobimo bench plan --scene scenes/plan/collision_free.yaml --planners "
      "bi2rrtstar,ompl:InformedRRTstar --runs 10 --time 5 --out cf.log --report cf.html --json");
  // SceneError and ProblemError are bad input: main() turns them into exit code 2.
  cmd->callback([options, &context] { context.exit_code = runBenchPlan(*options); });
}

}  // namespace mobimo::cli
#endif
