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

/// The validator's resolution = the planners' edge resolution / this.
constexpr double kValidationRefinement = 5.0;

/// One run of one planner.
struct RunRecord {
  std::string planner;
  int run = 0, shard = 0;
  std::uint64_t seed = 0;
  ob::PlannerStatus::StatusType status = ob::PlannerStatus::UNKNOWN;
  bool solved = false;  ///< exact solution returned
  bool valid = false;   ///< the returned path passes validatePath (5x finer, base bounds)
  /// ... and at the planners' own edge resolution (what the planners check)
  bool valid_at_planner_resolution = false;
  std::string invalid_reason;
  double first_solution_s = std::numeric_limits<double>::quiet_NaN();
  double first_solution_cpu_s = std::numeric_limits<double>::quiet_NaN();  ///< thread CPU
  /// ours: validity checks until the first solution (NaN: OMPL or none)
  double first_solution_checks = std::numeric_limits<double>::quiet_NaN();
  double cost = std::numeric_limits<double>::quiet_NaN();       ///< at the budget
  double tree_cost = std::numeric_limits<double>::quiet_NaN();  ///< ours: without shortcuts
  /// OMPL (plain space): og::PathSimplifier after the budget, if its path passes validatePath
  double simplified_cost = std::numeric_limits<double>::quiet_NaN();
  double simplify_time_s = std::numeric_limits<double>::quiet_NaN();
  double time_s = 0;
  long iterations = 0;
  double max_violation = 0;
  std::size_t nodes = 0, waypoints = 0;
  std::vector<std::pair<double, double>> history;  ///< (time, best cost)
  nlohmann::json deviation;                        ///< along the path (constrained scenes)
};

double jsonNumber(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_number()) return std::numeric_limits<double>::quiet_NaN();
  return j[key].get<double>();
}

nlohmann::json toJson(const RunRecord& r) {
  const auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  nlohmann::json history = nlohmann::json::array();
  for (const auto& [t, c] : r.history) history.push_back({t, c});
  return {{"planner", r.planner},
          {"run", r.run},
          {"seed", r.seed},
          {"shard", r.shard},
          {"status", static_cast<int>(r.status)},
          {"solved", r.solved},
          {"valid", r.valid},
          {"valid_at_planner_resolution", r.valid_at_planner_resolution},
          {"invalid_reason", r.invalid_reason},
          {"first_solution_s", num(r.first_solution_s)},
          {"first_solution_cpu_s", num(r.first_solution_cpu_s)},
          {"first_solution_checks", num(r.first_solution_checks)},
          {"cost", num(r.cost)},
          {"tree_cost", num(r.tree_cost)},
          {"simplified_cost", num(r.simplified_cost)},
          {"simplify_time_s", num(r.simplify_time_s)},
          {"time_s", r.time_s},
          {"iterations", r.iterations},
          {"nodes", r.nodes},
          {"waypoints", r.waypoints},
          {"max_violation", r.max_violation},
          {"history", history},
          {"deviation", r.deviation}};
}

RunRecord fromJson(const nlohmann::json& j) {
  RunRecord r;
  r.planner = j.at("planner").get<std::string>();
  r.run = j.at("run").get<int>();
  r.seed = j.at("seed").get<std::uint64_t>();
  r.shard = j.value("shard", 0);
  r.status = static_cast<ob::PlannerStatus::StatusType>(j.at("status").get<int>());
  r.solved = j.at("solved").get<bool>();
  r.valid = j.at("valid").get<bool>();
  r.valid_at_planner_resolution = j.value("valid_at_planner_resolution", r.valid);
  r.invalid_reason = j.value("invalid_reason", std::string());
  r.first_solution_s = jsonNumber(j, "first_solution_s");
  r.first_solution_cpu_s = jsonNumber(j, "first_solution_cpu_s");
  if (j.contains("first_solution_checks"))
    r.first_solution_checks = jsonNumber(j, "first_solution_checks");
  r.cost = jsonNumber(j, "cost");
  r.tree_cost = jsonNumber(j, "tree_cost");
  r.simplified_cost = jsonNumber(j, "simplified_cost");
  r.simplify_time_s = jsonNumber(j, "simplify_time_s");
  r.time_s = j.at("time_s").get<double>();
  r.iterations = j.value("iterations", 0L);
  r.nodes = j.value("nodes", std::size_t{0});
  r.waypoints = j.value("waypoints", std::size_t{0});
  r.max_violation = j.value("max_violation", 0.0);
  for (const nlohmann::json& h : j.at("history"))
    r.history.emplace_back(h.at(0).get<double>(), h.at(1).get<double>());
  r.deviation = j.value("deviation", nlohmann::json());
  return r;
}

/// Displacement of the constrained task coordinates at `samples` points evenly spaced in joint
/// distance along the (unwrapped) path: {coordinates, s, values: [[dx_i per coordinate]...]}.
nlohmann::json deviationProfile(RobotPlanningContext& context,
                                const std::vector<Eigen::VectorXd>& path, int samples) {
  const auto& c = context.constraint();
  if (!c || !c->any() || path.size() < 2) return nullptr;
  static const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  nlohmann::json coords = nlohmann::json::array();
  for (int i = 0; i < 6; ++i)
    if (c->t_cc[static_cast<std::size_t>(i)]) coords.push_back(names[i]);
  std::vector<double> arc(path.size(), 0.0);
  for (std::size_t i = 1; i < path.size(); ++i)
    arc[i] = arc[i - 1] + (path[i] - path[i - 1]).norm();
  nlohmann::json s = nlohmann::json::array(), values = nlohmann::json::array();
  std::size_t seg = 0;
  for (int k = 0; k < samples; ++k) {
    const double f = static_cast<double>(k) / (samples - 1);
    const double target = f * arc.back();
    while (seg + 2 < path.size() && arc[seg + 1] < target) ++seg;
    const double len = arc[seg + 1] - arc[seg];
    const double t = len > 0 ? std::clamp((target - arc[seg]) / len, 0.0, 1.0) : 0.0;
    const Eigen::VectorXd q = path[seg] + t * (path[seg + 1] - path[seg]);
    const core::Vector6d dx = taskDisplacement(c->frame, context.eePose(q));
    nlohmann::json row = nlohmann::json::array();
    for (int i = 0; i < 6; ++i)
      if (c->t_cc[static_cast<std::size_t>(i)]) row.push_back(dx[i]);
    s.push_back(f);
    values.push_back(row);
  }
  return {{"coordinates", coords}, {"s", s}, {"values", values}};
}

/// A benchmark name's collision checker suffix: "<planner>@fcl" or "<planner>@spheres"; no
/// suffix: nullopt (the benchmark's default checker). Returns the name without the suffix.
std::pair<std::string, std::optional<CollisionCheckerKind>> splitChecker(const std::string& name) {
  const auto at = name.rfind('@');
  if (at == std::string::npos) return {name, std::nullopt};
  try {
    return {name.substr(0, at), parseCollisionChecker(name.substr(at + 1))};
  } catch (const std::invalid_argument&) {
    return {name, std::nullopt};  // not a checker: the name stays unknown
  }
}

/// Our planner for a benchmark name: a variant, "_faithful" (seed's choices), "_noshortcut",
/// "_shortstep" (improved without the long first-solution step and the bisection edge check,
/// i.e. the improved mode before they existed, also without motion culling), "_noculling"
/// (improved without the motion-culled edge check), "_fs<step>" (that first-solution step).
std::optional<Bi2RrtStarParams> ourParams(const std::string& name) {
  std::string base = splitChecker(name).first;
  bool faithful = false, no_shortcut = false, short_step = false, no_best_parent = false,
       no_culling = false;
  std::optional<double> first_step;
  if (const auto at = base.rfind("_fs"); at != std::string::npos && at + 3 < base.size()) {
    try {
      std::size_t used = 0;
      const double v = std::stod(base.substr(at + 3), &used);
      if (at + 3 + used == base.size() && v >= 0) {
        first_step = v;
        base.resize(at);
      }
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }
  const auto strip = [&](const std::string& suffix, bool& flag) {
    if (base.size() > suffix.size() &&
        base.compare(base.size() - suffix.size(), suffix.size(), suffix) == 0) {
      base.resize(base.size() - suffix.size());
      flag = true;
    }
  };
  strip("_noculling", no_culling);
  strip("_faithful", faithful);
  strip("_noshortcut", no_shortcut);
  strip("_nobp", no_best_parent);
  strip("_shortstep", short_step);
  const auto variant = rrtVariantFromString(base);
  if (!variant) return std::nullopt;
  Bi2RrtStarParams p = Bi2RrtStarParams::variant(*variant, !faithful);
  if (no_shortcut) p.shortcut = false;
  if (short_step) p.first_solution_step = 0, p.bisection_edge_check = false;
  if (short_step || no_culling) p.motion_culling = false;
  if (first_step) p.first_solution_step = *first_step;
  if (no_best_parent) p.best_parent_before_solution = false;
  return p;
}

/// An OMPL peer for a benchmark name: "ompl:<Planner>", with the suffix "_plain" the plain
/// (RealVector) space with the task bounds in the validity check also on constrained scenes
/// (states outside the bounds rejected, no projection), with "_culled" our motion-culled edge
/// check as its motion validator (plain space as well).
struct OmplPeerName {
  OmplPlanner planner;
  bool culled = false;
  bool plain = false;
};
std::optional<OmplPeerName> omplPeer(const std::string& name) {
  if (name.rfind("ompl:", 0) != 0) return std::nullopt;
  std::string base = splitChecker(name).first;
  OmplPeerName peer{};
  const auto strip = [&](const std::string& suffix) {
    if (base.size() <= suffix.size() ||
        base.compare(base.size() - suffix.size(), suffix.size(), suffix) != 0)
      return false;
    base.resize(base.size() - suffix.size());
    return true;
  };
  peer.culled = strip("_culled");
  peer.plain = strip("_plain") || peer.culled;
  const auto planner = omplPlannerFromString(base);
  if (!planner) return std::nullopt;
  peer.planner = *planner;
  return peer;
}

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
  static const std::vector<std::string> names = {"bi2rrtstar",
                                                 "bi2rrtstar_faithful",
                                                 "bi2rrtstar_noshortcut",
                                                 "birrtstar",
                                                 "informed_rrtstar",
                                                 "rrtstar",
                                                 "rrt_connect",
                                                 "rrt",
                                                 "ompl:RRTConnect",
                                                 "ompl:RRTstar",
                                                 "ompl:InformedRRTstar",
                                                 "ompl:BITstar"};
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
    // besides the listed names: our variants with the ablation suffixes of ourParams
    if (std::find(known.begin(), known.end(), name) == known.end() && !ourParams(name) &&
        !omplPeer(name)) {
      std::string all;
      for (const std::string& k : known) all += (all.empty() ? "" : ", ") + k;
      throw std::invalid_argument("unknown planner '" + name + "' (" + all +
                                  ", a variant with _shortstep, _noculling or _fs<step>, an "
                                  "OMPL peer with _plain or _culled, either with @fcl or "
                                  "@spheres, or all)");
    }
    out.push_back(name);
  }
  if (out.empty()) throw std::invalid_argument("no planners given");
  return out;
}

namespace {

void checkOptions(const PlanBenchmarkOptions& o) {
  if (o.runs < 1) throw std::invalid_argument("runs must be at least 1");
  if (!(o.time_s > 0)) throw std::invalid_argument("time must be positive");
  if (o.iterations < 0) throw std::invalid_argument("iterations must not be negative");
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
    throw std::invalid_argument("shard index must be in [0, shard count)");
  if (o.planners.empty()) throw std::invalid_argument("no planners given");
  for (const std::string& name : o.planners) parsePlannerList(name);  // validates
}

RobotPlanningContext makeContext(const scene::Scene& scene, std::uint64_t seed) {
  RobotProblemOptions popt;
  popt.seed = seed;
  return RobotPlanningContext(scene, popt);  // same roots and collision world for all
}

}  // namespace

nlohmann::json runPlanBenchmarkRecords(const scene::Scene& scene,
                                       const PlanBenchmarkOptions& options) {
  checkOptions(options);
  RobotPlanningContext context = makeContext(scene, options.seed);
  const PlanningProblem problem = context.problem();
  // planners on the sphere checker (a "@spheres" name, or every name without "@fcl" when it is
  // the default) get a context of their own, on the same roots
  std::unique_ptr<RobotPlanningContext> sphere_context;
  PlanningProblem sphere_problem;
  const auto checkerOf = [&](const std::string& name) {
    return splitChecker(name).second.value_or(options.checker);
  };
  for (const std::string& name : options.planners)
    if (checkerOf(name) == CollisionCheckerKind::Spheres && !sphere_context) {
      RobotProblemOptions popt;
      popt.seed = options.seed;
      popt.checker = CollisionCheckerKind::Spheres;
      sphere_context = std::make_unique<RobotPlanningContext>(scene, popt);
      sphere_problem = sphere_context->problem();
      sphere_problem.start = problem.start;
      sphere_problem.goal = problem.goal;
    }
  // faithful planners get the faithful retraction (and no angle wrap), on the same roots
  std::optional<RobotPlanningContext> faithful_context;
  PlanningProblem faithful_problem;
  for (const std::string& name : options.planners)
    if (const auto ours = ourParams(name); ours && !ours->improved && !faithful_context) {
      faithful_context.emplace(scene, [&] {
        RobotProblemOptions popt;
        popt.seed = options.seed;
        popt.improved = false;
        return popt;
      }());
      faithful_problem = faithful_context->problem();
      faithful_problem.start = problem.start;
      faithful_problem.goal = problem.goal;
    }
  // the validator looks 5x finer than the planners' edge checks and keeps the base in the scene
  PathValidationOptions vopt;
  vopt.resolution = problem.edge_resolution / kValidationRefinement;
  vopt.base_bounds = sceneBaseBounds(scene);
  PathValidationOptions coarse = vopt;  // what the planners themselves check
  coarse.resolution = problem.edge_resolution;

  nlohmann::json records = nlohmann::json::array();
  for (int run = options.shard_index; run < options.runs; run += options.shard_count) {
    for (const std::string& name : options.planners) {
      const auto ours = ourParams(name);
      const auto ompl_peer = omplPeer(name);
      RunRecord r;
      r.planner = name;
      r.run = run;
      r.shard = options.shard_index;
      r.seed = options.seed + static_cast<std::uint64_t>(run);
      std::vector<Eigen::VectorXd> path;
      try {
        if (ours) {
          Bi2RrtStarParams params = *ours;
          params.seed = r.seed;
          Bi2RrtStar planner(params);
          if (checkerOf(name) == CollisionCheckerKind::Spheres) {
            if (!params.improved)
              throw std::invalid_argument("the faithful planners run with the FCL checker");
            planner.setup(sphere_problem);
          } else {
            planner.setup(params.improved ? problem : faithful_problem);
          }
          TerminationCondition stop = timeLimit(options.time_s);
          if (options.iterations > 0)
            stop = [left = options.iterations]() mutable { return left-- <= 0; };
          const Clock::time_point t0 = Clock::now();
          const PlannerStatus status = planner.solve(stop);
          r.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
          const PlannerStatistics& stats = planner.statistics();
          r.status = omplStatus(status);
          r.solved = status == PlannerStatus::Solved;
          r.nodes = stats.nodes;
          r.iterations = stats.iterations;
          r.history = stats.cost_history;
          if (r.solved) {
            r.first_solution_s = stats.first_solution_s;
            r.first_solution_cpu_s = stats.first_solution_cpu_s;
            r.first_solution_checks = static_cast<double>(stats.first_solution_checks);
            r.cost = stats.best_cost;
            r.tree_cost = stats.tree_cost;
            path = planner.path();
            unwrap(context.space(), path);
          }
        } else {
          OmplPeerOptions oopt;
          oopt.time_s = options.time_s;
          oopt.seed = static_cast<std::uint32_t>(r.seed);
          oopt.simplify_s = 1.0;
          oopt.motion_culling = ompl_peer->culled;
          oopt.projected = !ompl_peer->plain;
          const OmplPeerResult o = solveWithOmpl(
              checkerOf(name) == CollisionCheckerKind::Spheres ? *sphere_context : context,
              ompl_peer->planner, oopt);
          if (!o.simplified_path.empty()) {
            const PathValidation v = validatePath(context.model(), context.world(), scene.ee_link,
                                                  context.constraint(), o.simplified_path, vopt);
            if (v.valid) r.simplified_cost = o.simplified_cost;
            r.simplify_time_s = o.simplify_time_s;
          }
          r.time_s = o.solve_time_s;
          r.status = omplStatus(o.status);
          r.solved = o.status == PlannerStatus::Solved;
          r.nodes = o.nodes;
          r.history = o.cost_history;
          if (r.solved) {
            r.first_solution_s = o.first_solution_s;
            r.first_solution_cpu_s = o.first_solution_cpu_s;
            r.cost = o.cost;
            r.tree_cost = o.cost;
            path = o.path;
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
        r.invalid_reason =
            v.colliding_pair.empty() ? v.reason : v.reason + " (" + v.colliding_pair + ")";
        r.valid_at_planner_resolution =
            v.valid || validatePath(context.model(), context.world(), scene.ee_link,
                                    context.constraint(), path, coarse)
                           .valid;
        r.max_violation = v.max_constraint_violation;
        r.waypoints = path.size();
        r.deviation = deviationProfile(context, path, 51);
      }
      if (options.progress) {
        std::ostringstream line;
        line << scene.name << " " << name << " run " << run + 1 << "/" << options.runs << ": "
             << ob::PlannerStatus(r.status).asString();
        if (r.solved)
          line << ", first " << r.first_solution_s << " s, cost " << r.cost
               << (r.valid ? "" : ", INVALID (" + r.invalid_reason + ")");
        options.progress(line.str());
      }
      nlohmann::json record = toJson(r);
      if (options.on_record) options.on_record(record);
      records.push_back(std::move(record));
    }
  }
  return records;
}

nlohmann::json summarizePlanBenchmark(const scene::Scene& scene,
                                      const PlanBenchmarkOptions& options,
                                      const nlohmann::json& records,
                                      const PlanBenchmarkOutputs& outputs) {
  checkOptions(options);
  // per planner, runs ordered by index (one record per run index; a repeated index keeps the
  // first record)
  std::vector<PlannerRecord> planners;
  for (const std::string& name : options.planners) {
    PlannerRecord rec;
    rec.name = name;
    std::map<int, RunRecord> by_run;
    for (const nlohmann::json& j : records)
      if (j.at("planner").get<std::string>() == name) {
        RunRecord r = fromJson(j);
        by_run.emplace(r.run, std::move(r));
      }
    for (auto& [run, r] : by_run) rec.runs.push_back(std::move(r));
    rec.common["collision checker"] =
        collisionCheckerName(splitChecker(name).second.value_or(options.checker));
    if (const auto ours = ourParams(name)) {
      rec.common["library"] = "mobimo";
      rec.common["mode"] = ours->improved ? "improved" : "faithful";
      rec.common["shortcut"] = ours->shortcut ? "1" : "0";
      rec.common["step"] = logNumber(ours->step);
      rec.common["first solution step"] = logNumber(ours->first_solution_step);
      rec.common["bisection edge check"] = ours->bisection_edge_check ? "1" : "0";
      rec.common["motion culling"] = ours->motion_culling ? "1" : "0";
      rec.common["goal_bias"] = logNumber(ours->goal_bias);
      if (options.iterations > 0) rec.common["iterations"] = std::to_string(options.iterations);
    } else {
      rec.common["library"] = "OMPL " + omplVersion();
      const auto peer = omplPeer(name);
      const bool projected =
          scene.constraint.has_value() && peer && !peer->plain &&
          (peer->planner == OmplPlanner::RrtConnect || peer->planner == OmplPlanner::RrtStar);
      rec.common["space"] = projected ? "ProjectedStateSpace" : "RealVectorStateSpace";
      rec.common["motion validator"] = peer && peer->culled && !projected
                                           ? "mobimo motion-culled edge check"
                                           : "DiscreteMotionValidator";
    }
    planners.push_back(std::move(rec));
  }

  int shards = options.shard_count;  // merged records name the shard that planned them
  for (const nlohmann::json& j : records) shards = std::max(shards, j.value("shard", 0) + 1);
  nlohmann::json result = {{"scene", scene.name},      {"runs", options.runs},
                           {"time_s", options.time_s}, {"seed", options.seed},
                           {"log", outputs.log_path},  {"shards", shards}};
  if (options.iterations > 0) result["iterations"] = options.iterations;
  if (scene.constraint) {
    static const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
    nlohmann::json coords = nlohmann::json::array(), lower = coords, upper = coords;
    for (std::size_t i = 0; i < 6; ++i)
      if (scene.constraint->t_cc[i]) {
        coords.push_back(names[i]);
        lower.push_back(scene.constraint->bounds[i][0]);
        upper.push_back(scene.constraint->bounds[i][1]);
      }
    result["constraint"] = {{"coordinates", coords}, {"lower", lower}, {"upper", upper}};
  }
  if (!outputs.report_path.empty()) result["report"] = outputs.report_path;
  nlohmann::json list = nlohmann::json::array();
  for (const PlannerRecord& rec : planners) {
    std::vector<double> first, first_cpu, first_checks, cost, tree_cost, simplified;
    int invalid = 0, invalid_coarse = 0, successes = 0;
    for (const RunRecord& r : rec.runs) {
      if (r.solved && !r.valid) ++invalid;
      if (r.solved && !r.valid_at_planner_resolution) ++invalid_coarse;
      if (!(r.solved && r.valid)) continue;
      ++successes;
      first.push_back(r.first_solution_s);
      if (std::isfinite(r.first_solution_cpu_s)) first_cpu.push_back(r.first_solution_cpu_s);
      if (std::isfinite(r.first_solution_checks)) first_checks.push_back(r.first_solution_checks);
      cost.push_back(r.cost);
      if (std::isfinite(r.tree_cost)) tree_cost.push_back(r.tree_cost);
      if (std::isfinite(r.simplified_cost)) simplified.push_back(r.simplified_cost);
    }
    const int done = static_cast<int>(rec.runs.size());
    nlohmann::json entry = {
        {"name", rec.name},
        {"success_rate", done > 0 ? static_cast<double>(successes) / done : 0.0},
        {"first_solution_s_median", numberOrNull(median(first))},
        {"first_solution_cpu_s_median", numberOrNull(median(first_cpu))},
        {"cost_at_budget_median", numberOrNull(median(cost))},
        {"tree_cost_at_budget_median", numberOrNull(median(tree_cost))},
        {"simplified_cost_median", numberOrNull(median(simplified))},
        {"invalid_paths", invalid},
        {"invalid_at_planner_resolution", invalid_coarse},
        {"successes", successes},
        {"runs_done", done}};
    if (!first_checks.empty()) entry["first_solution_checks_median"] = median(first_checks);
    if (rec.common.count("space")) entry["space"] = rec.common.at("space");
    if (rec.common.count("mode")) entry["mode"] = rec.common.at("mode");
    list.push_back(entry);
  }
  result["planners"] = list;

  if (!outputs.log_path.empty()) {
    const PlanningProblem problem = makeContext(scene, options.seed).problem();
    std::ostringstream setup;
    setup << "mobimo plan benchmark\nscene " << scene.name << " (" << scene.source << ")\n"
          << "robot " << scene.robot_path << ", end effector " << scene.ee_link << "\n"
          << "cost: prismatic + revolute path length; edge checks every " << problem.edge_resolution
          << " of joint distance; validity: joint limits, "
          << "collision world" << (scene.constraint ? ", task bounds" : "") << "\n"
          << "every returned path re-checked by mobimo::plan::validatePath every "
          << problem.edge_resolution / kValidationRefinement
          << " of joint distance, with the scene's base bounds\n"
          << "seed of run i = " << options.seed
          << " + i (OMPL: ompl::RNG::setSeed before each run)\n"
          << "runs sharded over " << options.shard_count << " process(es): run i on shard i mod "
          << options.shard_count << "\n";
    int runs_done = 0;
    for (const PlannerRecord& p : planners)
      runs_done = std::max(runs_done, static_cast<int>(p.runs.size()));
    writeLog(outputs.log_path, scene, planners, runs_done, options.time_s, options.seed,
             outputs.started != 0 ? outputs.started : std::time(nullptr), outputs.total_s,
             setup.str());
  }
  if (!outputs.report_path.empty()) {
    std::ofstream out(outputs.report_path);
    if (!out) throw std::invalid_argument(outputs.report_path + ": cannot write the report");
    out << planBenchmarkReportHtml(result, records);
  }
  return result;
}

nlohmann::json runPlanBenchmark(const scene::Scene& scene, const std::vector<std::string>& planners,
                                int runs, double time_s, std::uint64_t seed,
                                const std::string& log_path, const BenchmarkProgress& progress) {
  PlanBenchmarkOptions options;
  options.planners = planners;
  options.runs = runs;
  options.time_s = time_s;
  options.seed = seed;
  options.progress = progress;
  checkOptions(options);
  PlanBenchmarkOutputs outputs;
  outputs.log_path = log_path;
  outputs.started = std::time(nullptr);
  const Clock::time_point t0 = Clock::now();
  const nlohmann::json records = runPlanBenchmarkRecords(scene, options);
  outputs.total_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return summarizePlanBenchmark(scene, options, records, outputs);
}

}  // namespace mobimo::plan
