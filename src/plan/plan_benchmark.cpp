// The planner benchmark (ours and OMPL's) with OMPL's benchmark log format.
#include <mobimo/plan/bi2rrtstar.hpp>
#include <mobimo/plan/ompl_peers.hpp>
#include <mobimo/plan/path_validator.hpp>
#include <mobimo/plan/plan_benchmark.hpp>
#include <mobimo/plan/robot_problem.hpp>

#include <ompl/base/PlannerStatus.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace mobimo::plan {
namespace {

using Clock = std::chrono::steady_clock;
namespace ob = ompl::base;

/// One run of one planner.
struct RunRecord {
  std::uint64_t seed = 0;
  ob::PlannerStatus::StatusType status = ob::PlannerStatus::UNKNOWN;
  bool solved = false;  ///< exact solution returned
  bool valid = false;   ///< the returned path passes validatePath
  std::string invalid_reason;
  double first_solution_s = std::numeric_limits<double>::quiet_NaN();
  double cost = std::numeric_limits<double>::quiet_NaN();  ///< at the budget
  double time_s = 0;
  double max_violation = 0;
  std::size_t nodes = 0, waypoints = 0;
  std::vector<std::pair<double, double>> history;  ///< (time, best cost)
};

struct PlannerRecord {
  std::string name;
  std::map<std::string, std::string> common;  ///< "name = value" settings for the log
  std::vector<RunRecord> runs;
};

ob::PlannerStatus::StatusType omplStatus(PlannerStatus s) {
  switch (s) {
    case PlannerStatus::Solved:
      return ob::PlannerStatus::EXACT_SOLUTION;
    case PlannerStatus::Timeout:
      return ob::PlannerStatus::TIMEOUT;
    case PlannerStatus::InvalidStart:
      return ob::PlannerStatus::INVALID_START;
    case PlannerStatus::InvalidGoal:
      return ob::PlannerStatus::INVALID_GOAL;
  }
  return ob::PlannerStatus::UNKNOWN;
}

/// Waypoints with circular joints unwrapped (so that straight lines are the path).
void unwrap(const ConfigurationSpace& space, std::vector<Eigen::VectorXd>& path) {
  for (std::size_t i = 1; i < path.size(); ++i)
    for (int k = 0; k < space.dim(); ++k)
      if (space.wraps[static_cast<std::size_t>(k)])
        path[i][k] =
            path[i - 1][k] + std::remainder(path[i][k] - path[i - 1][k], 2 * std::numbers::pi);
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

nlohmann::json numberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

std::string logNumber(double v) {
  if (std::isnan(v)) return "";  // NULL for the statistics script
  if (std::isinf(v)) return "inf";
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

std::string hostName() {
  char buffer[256] = {};
  if (gethostname(buffer, sizeof(buffer) - 1) != 0) return "UNKNOWN";
  return buffer;
}

std::string cpuInfo() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model;
  int count = 0;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      ++count;
      if (model.empty()) model = line.substr(line.find(':') + 2);
    }
  }
  const unsigned hw = std::thread::hardware_concurrency();
  std::ostringstream s;
  s << (model.empty() ? "unknown CPU" : model) << " (" << count << " cores listed, " << hw
    << " hardware threads)\n";
  return s.str();
}

std::string isoTime(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[64];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%S", &tm);
  return buffer;
}

/// OMPL's Benchmark::saveResultsToStream layout (1.5), read by ompl_benchmark_statistics.py.
void writeLog(const std::string& path, const scene::Scene& scene,
              const std::vector<PlannerRecord>& planners, int runs, double time_s,
              std::uint64_t seed, std::time_t started, double total_s,
              const std::string& setup_info) {
  std::ofstream out(path);
  if (!out) throw std::invalid_argument(path + ": cannot write the benchmark log");
  out << "OMPL version " << omplVersion() << "\n";
  out << "Experiment mobimo_plan_" << scene.name << "\n";
  out << "Running on " << hostName() << "\n";
  out << "Starting at " << isoTime(started) << "\n";
  out << "<<<|\n" << setup_info << "|>>>\n";
  out << "<<<|\n" << cpuInfo() << "|>>>\n";
  out << seed << " is the random seed\n";
  out << time_s << " seconds per run\n";
  out << "0 MB per run\n";
  out << runs << " runs per planner\n";
  out << total_s << " seconds spent to collect the data\n";
  out << "1 enum type\nstatus";
  for (int i = 0; i < ob::PlannerStatus::TYPE_COUNT; ++i)
    out << '|' << ob::PlannerStatus(static_cast<ob::PlannerStatus::StatusType>(i)).asString();
  out << "\n";
  out << planners.size() << " planners\n";
  // per-run properties, sorted by name as OMPL prints them
  const std::vector<std::string> properties = {"best cost REAL",
                                               "first solution time REAL",
                                               "graph states INTEGER",
                                               "max constraint violation REAL",
                                               "path valid BOOLEAN",
                                               "seed INTEGER",
                                               "solution waypoints INTEGER",
                                               "solved BOOLEAN",
                                               "status ENUM",
                                               "time REAL"};
  const double period = std::max(0.1, time_s / 100.0);
  const int samples = std::max(1, static_cast<int>(std::floor(time_s / period + 1e-9)));
  for (const PlannerRecord& p : planners) {
    out << "geometric_" << p.name << "\n";
    out << p.common.size() << " common properties\n";
    for (const auto& [k, v] : p.common) out << k << " = " << v << "\n";
    out << properties.size() << " properties for each run\n";
    for (const std::string& name : properties) out << name << "\n";
    out << p.runs.size() << " runs\n";
    for (const RunRecord& r : p.runs) {
      const bool ok = r.solved && r.valid;
      out << logNumber(ok ? r.cost : std::numeric_limits<double>::infinity()) << "; "
          << logNumber(r.solved ? r.first_solution_s : std::numeric_limits<double>::quiet_NaN())
          << "; " << r.nodes << "; " << logNumber(r.max_violation) << "; " << (r.valid ? 1 : 0)
          << "; " << r.seed << "; " << r.waypoints << "; " << (r.solved ? 1 : 0) << "; "
          << static_cast<int>(r.status) << "; " << logNumber(r.time_s) << "; \n";
    }
    // progress: best cost sampled every `period` over the budget (inf before a solution)
    out << "2 progress properties for each run\nbest cost REAL\ntime REAL\n";
    out << p.runs.size() << " runs\n";
    for (const RunRecord& r : p.runs) {
      std::size_t h = 0;
      double best = std::numeric_limits<double>::infinity();
      for (int s = 1; s <= samples; ++s) {
        const double t = s * period;
        while (h < r.history.size() && r.history[h].first <= t) best = r.history[h++].second;
        out << logNumber(r.solved && r.valid ? best : std::numeric_limits<double>::infinity())
            << "," << logNumber(t) << ",;";
      }
      out << "\n";
    }
    out << ".\n";
  }
}

}  // namespace

const std::vector<std::string>& benchmarkPlannerNames() {
  static const std::vector<std::string> names = {
      "bi2rrtstar",           "birrtstar",   "informed_rrtstar", "rrtstar",
      "rrt_connect",          "rrt",         "ompl:RRTConnect",  "ompl:RRTstar",
      "ompl:InformedRRTstar", "ompl:BITstar"};
  return names;
}

std::vector<std::string> parsePlannerList(const std::string& list) {
  if (list == "all") return benchmarkPlannerNames();
  std::vector<std::string> out;
  std::stringstream in(list);
  std::string name;
  while (std::getline(in, name, ',')) {
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    if (name.empty()) continue;
    const auto& known = benchmarkPlannerNames();
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string all;
      for (const std::string& k : known) all += (all.empty() ? "" : ", ") + k;
      throw std::invalid_argument("unknown planner '" + name + "' (" + all + ", or all)");
    }
    out.push_back(name);
  }
  if (out.empty()) throw std::invalid_argument("no planners given");
  return out;
}

nlohmann::json runPlanBenchmark(const scene::Scene& scene, const std::vector<std::string>& planners,
                                int runs, double time_s, std::uint64_t seed,
                                const std::string& log_path, const BenchmarkProgress& progress) {
  if (runs < 1) throw std::invalid_argument("runs must be at least 1");
  if (!(time_s > 0)) throw std::invalid_argument("time must be positive");
  for (const std::string& name : planners) parsePlannerList(name);  // validates
  const std::time_t started = std::time(nullptr);
  const Clock::time_point t_begin = Clock::now();

  RobotProblemOptions popt;
  popt.seed = seed;
  RobotPlanningContext context(scene, popt);  // same roots and collision world for all
  const PlanningProblem problem = context.problem();
  PathValidationOptions vopt;
  vopt.resolution = problem.edge_resolution;

  std::vector<PlannerRecord> records;
  for (const std::string& name : planners) {
    PlannerRecord rec;
    rec.name = name;
    const auto variant = rrtVariantFromString(name);
    const auto ompl_planner = omplPlannerFromString(name);
    if (variant) {
      const Bi2RrtStarParams params = Bi2RrtStarParams::variant(*variant, true);
      rec.common["library"] = "mobimo";
      rec.common["mode"] = "improved";
      rec.common["step"] = logNumber(params.step);
      rec.common["goal_bias"] = logNumber(params.goal_bias);
    } else {
      rec.common["library"] = "OMPL " + omplVersion();
    }
    rec.common["edge_resolution"] = logNumber(problem.edge_resolution);
    for (int run = 0; run < runs; ++run) {
      RunRecord r;
      r.seed = seed + static_cast<std::uint64_t>(run);
      std::vector<Eigen::VectorXd> path;
      try {
        if (variant) {
          Bi2RrtStarParams params = Bi2RrtStarParams::variant(*variant, true);
          params.seed = r.seed;
          Bi2RrtStar planner(params);
          planner.setup(problem);
          const Clock::time_point t0 = Clock::now();
          const PlannerStatus status = planner.solve(timeLimit(time_s));
          r.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
          const PlannerStatistics& stats = planner.statistics();
          r.status = omplStatus(status);
          r.solved = status == PlannerStatus::Solved;
          r.nodes = stats.nodes;
          r.history = stats.cost_history;
          if (r.solved) {
            r.first_solution_s = stats.first_solution_s;
            r.cost = stats.best_cost;
            path = planner.path();
            unwrap(context.space(), path);
          }
        } else {
          OmplPeerOptions oopt;
          oopt.time_s = time_s;
          oopt.seed = static_cast<std::uint32_t>(r.seed);
          const OmplPeerResult o = solveWithOmpl(context, *ompl_planner, oopt);
          r.time_s = o.solve_time_s;
          r.status = omplStatus(o.status);
          r.solved = o.status == PlannerStatus::Solved;
          r.nodes = o.nodes;
          r.history = o.cost_history;
          if (r.solved) {
            r.first_solution_s = o.first_solution_s;
            r.cost = o.cost;
            path = o.path;
          }
          if (run == 0) {
            rec.common["space"] = o.projected ? "ProjectedStateSpace" : "RealVectorStateSpace";
            if (o.range > 0) rec.common["range"] = logNumber(o.range);
          }
        }
      } catch (const std::exception& e) {
        r.status = ob::PlannerStatus::CRASH;
        r.invalid_reason = e.what();
      }
      if (!path.empty()) {
        const PathValidation v = validatePath(context.model(), context.world(), scene.ee_link,
                                              context.constraint(), path, vopt);
        r.valid = v.valid;
        r.invalid_reason = v.reason;
        r.max_violation = v.max_constraint_violation;
        r.waypoints = path.size();
      }
      if (progress) {
        std::ostringstream line;
        line << scene.name << " " << name << " run " << run + 1 << "/" << runs << ": "
             << ob::PlannerStatus(r.status).asString();
        if (r.solved)
          line << ", first " << r.first_solution_s << " s, cost " << r.cost
               << (r.valid ? "" : ", INVALID (" + r.invalid_reason + ")");
        progress(line.str());
      }
      rec.runs.push_back(std::move(r));
    }
    records.push_back(std::move(rec));
  }
  const double total_s = std::chrono::duration<double>(Clock::now() - t_begin).count();

  nlohmann::json result = {
      {"scene", scene.name}, {"runs", runs}, {"time_s", time_s}, {"seed", seed}, {"log", log_path}};
  nlohmann::json list = nlohmann::json::array();
  for (const PlannerRecord& rec : records) {
    std::vector<double> first, cost;
    int invalid = 0, successes = 0;
    for (const RunRecord& r : rec.runs) {
      if (r.solved && !r.valid) ++invalid;
      if (!(r.solved && r.valid)) continue;
      ++successes;
      first.push_back(r.first_solution_s);
      cost.push_back(r.cost);
    }
    nlohmann::json entry = {{"name", rec.name},
                            {"success_rate", static_cast<double>(successes) / runs},
                            {"first_solution_s_median", numberOrNull(median(first))},
                            {"cost_at_budget_median", numberOrNull(median(cost))},
                            {"invalid_paths", invalid},
                            {"successes", successes}};
    if (rec.common.count("space")) entry["space"] = rec.common.at("space");
    list.push_back(entry);
  }
  result["planners"] = list;

  if (!log_path.empty()) {
    std::ostringstream setup;
    setup << "mobimo plan benchmark\nscene " << scene.name << " (" << scene.source << ")\n"
          << "robot " << scene.robot_path << ", end effector " << scene.ee_link << "\n"
          << "cost: prismatic + revolute path length; edge checks every " << problem.edge_resolution
          << " of joint distance; validity: joint limits, "
          << "collision world" << (context.constraint() ? ", task bounds" : "") << "\n"
          << "every returned path re-checked by mobimo::plan::validatePath\n"
          << "seed of run i = " << seed << " + i (OMPL: ompl::RNG::setSeed before each run)\n";
    writeLog(log_path, scene, records, runs, time_s, seed, started, total_s, setup.str());
  }
  return result;
}

}  // namespace mobimo::plan
