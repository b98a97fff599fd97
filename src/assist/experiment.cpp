// The seed's fetch-and-carry and drinking experiments in the simulated household.
#include "mobimo/assist/experiment.hpp"

#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include "mobimo/assist/plan_validator.hpp"
#include "mobimo/core/xml_escape.hpp"
#include "mobimo/world/world.hpp"

namespace mobimo::assist {
namespace {

using nlohmann::json;

// Skill calls pass through here; each needs one confirmation of the same action granted before.
class AuditedSkills final : public ActionSkills {
 public:
  explicit AuditedSkills(ActionSkills& inner) : inner_(inner) {}
  void grant(const PlanAction& a) { granted_.push_back(a); }
  world::SkillResult execute(const PlanAction& a, const world::SkillHooks& hooks) override {
    const auto it = std::find(granted_.begin(), granted_.end(), a);
    if (it == granted_.end()) {
      ++unconfirmed_;
    } else {
      granted_.erase(it);
    }
    return inner_.execute(a, hooks);
  }
  std::vector<KbFact> robotFacts() const override { return inner_.robotFacts(); }
  double now() const override { return inner_.now(); }
  int unconfirmed() const { return unconfirmed_; }

 private:
  ActionSkills& inner_;
  std::deque<PlanAction> granted_;
  int unconfirmed_ = 0;
};

// The user of the experiments: confirms every action (the seed's subject did, with the BCI).
class ConfirmingUser final : public ExecutorUser {
 public:
  explicit ConfirmingUser(AuditedSkills& audit) : audit_(audit) {}
  bool confirm(const PlanAction& a, const std::string&) override {
    audit_.grant(a);
    ++confirmations_;
    return true;
  }
  void tell(const std::string& message) override { told_ = message; }
  int confirmations() const { return confirmations_; }

 private:
  AuditedSkills& audit_;
  int confirmations_ = 0;
  std::string told_;
};

// The lab one run happens in: who carries out the actions and how someone else disturbs it.
class LabWorld {
 public:
  virtual ~LabWorld() = default;
  virtual ActionSkills& skills() = 0;
  virtual const WorldObserver& observer() const = 0;
  virtual std::string robot() const = 0;
  /// false: the object could not be put there (no free placement)
  virtual bool moveObject(const std::string& object, const std::string& furniture) = 0;
  virtual void closeDoor(const std::string& a, const std::string& b) = 0;
  virtual void setStepCallback(std::function<void(double)> callback) = 0;
  virtual std::vector<Eigen::Vector2d> trace() const = 0;
  virtual std::vector<PourRecord> pours() const = 0;
};

class HouseholdLab final : public LabWorld {
 public:
  HouseholdLab(const Domain& domain, const Problem& problem, const HouseholdLayout& layout,
               const HouseholdOptions& options)
      : household_(domain, problem, layout, options) {}
  ActionSkills& skills() override { return household_; }
  const WorldObserver& observer() const override { return household_; }
  std::string robot() const override { return household_.robot(); }
  bool moveObject(const std::string& object, const std::string& furniture) override {
    household_.moveObject(object, furniture);
    return true;
  }
  void closeDoor(const std::string& a, const std::string& b) override {
    household_.setDoor(a, b, false);
  }
  void setStepCallback(std::function<void(double)> callback) override {
    household_.setStepCallback(std::move(callback));
  }
  std::vector<Eigen::Vector2d> trace() const override { return household_.trace(); }
  std::vector<PourRecord> pours() const override { return household_.pours(); }

 private:
  SimulatedHousehold household_;
};

class RobotLab final : public LabWorld {
 public:
  RobotLab(const Domain& domain, std::shared_ptr<manip::ManipSetup> setup, world::WorldState state,
           const RobotSkillsOptions& options)
      : skills_(domain, std::move(setup), std::move(state), options) {}
  ActionSkills& skills() override { return skills_; }
  const WorldObserver& observer() const override { return skills_; }
  std::string robot() const override { return skills_.robot(); }
  bool moveObject(const std::string& object, const std::string& furniture) override {
    try {
      skills_.moveObject(object, furniture);
      return true;
    } catch (const std::invalid_argument&) {
      return false;
    }
  }
  void closeDoor(const std::string& a, const std::string& b) override {
    skills_.setDoor(a, b, false);
  }
  void setStepCallback(std::function<void(double)> callback) override {
    skills_.setStepCallback(std::move(callback));
  }
  std::vector<Eigen::Vector2d> trace() const override { return skills_.trace(); }
  std::vector<PourRecord> pours() const override { return skills_.pours(); }
  std::string problemText() const { return skills_.problemText("world"); }
  const std::vector<RobotActionRecord>& records() const { return skills_.records(); }

 private:
  RobotSkills skills_;
};

std::set<KbFact> kbFacts(const KnowledgeBase& kb) {
  std::set<KbFact> facts;
  for (const KbObject& o : kb.query({})) facts.insert(o.facts.begin(), o.facts.end());
  return facts;
}

std::string valueOf(const std::set<KbFact>& facts, const std::string& fluent,
                    const std::string& subject) {
  for (const KbFact& f : facts) {
    if (f.predicate == fluent && f.args.size() == 2 && f.args[0] == subject) return f.args[1];
  }
  return {};
}

double meanOf(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (const double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double stdOf(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = meanOf(v);
  double s = 0.0;
  for (const double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

std::string escape(const std::string& s) {
  return core::escapeXml(s);
}

// The seed's figures (Tables 6.2 and 6.3, Sections 6.6.2 and 6.6.3).
json seedFigures(ExperimentTask task) {
  const auto row = [](const char* type, int executed, int scheduled, double success, double mean,
                      double std_dev) {
    return json{{"type", type},           {"executed", executed},
                {"scheduled", scheduled}, {"success_rate", success},
                {"runtime_s_mean", mean}, {"runtime_s_std", std_dev}};
  };
  if (task == ExperimentTask::kFetchAndCarry) {
    return {
        {"source", "seed Table 6.2 (10 runs, real omniRob)"},
        {"runs", 10},
        {"task_success", 0.80},
        {"time_per_task_s_mean", 140.63},
        {"time_per_task_s_std", 36.7},
        {"actions",
         {row("approach", 19, 20, 1.0, 33.05, 18.48), row("drop", 9, 10, 0.89, 34.13, 5.75),
          row("grasp", 10, 10, 0.90, 37.56, 4.62), row("total", 38, 40, 0.9474, 34.42, 14.02)}}};
  }
  return {{"source", "seed Table 6.3 (10 runs, real omniRob)"},
          {"runs", 10},
          {"task_success", 0.90},
          {"time_per_task_s_mean", 545.56},
          {"time_per_task_s_std", 67.38},
          {"fill_error_mm_mean", 6.9},
          {"fill_error_mm_std", 8.9},
          {"actions",
           {row("approach", 80, 80, 1.0, 20.91, 7.68), row("drink", 13, 10, 0.77, 57.10, 8.20),
            row("drop", 30, 30, 0.97, 37.59, 4.83), row("grasp", 34, 30, 0.91, 40.42, 10.31),
            row("pour", 10, 10, 1.0, 62.90, 7.19), row("total", 167, 160, 0.9586, 32.46, 15.51)}}};
}

}  // namespace

ExecutorPlanner parseExecutorPlanner(const std::string& name) {
  if (name == "anytime") return ExecutorPlanner::kAnytime;
  if (name == "gbfs-astar") return ExecutorPlanner::kGbfsThenAStar;
  if (name == "portfolio") return ExecutorPlanner::kPortfolio;
  if (name == "astar") return ExecutorPlanner::kAStar;
  throw std::invalid_argument("--planner must be gbfs-astar, portfolio, anytime or astar, got '" +
                              name + "'");
}

void setFailureRate(ExperimentOptions& options, const std::string& item) {
  const std::size_t eq = item.find('=');
  if (eq == std::string::npos)
    throw std::invalid_argument("--failure-rate: expected ACTION=RATE such as grasp=0.1, got '" +
                                item + "'");
  const std::string action = item.substr(0, eq), text = item.substr(eq + 1);
  if (options.household.actions.count(action) == 0)
    throw std::invalid_argument("--failure-rate: unknown action '" + action + "'");
  std::size_t used = 0;
  double rate = -1.0;
  try {
    rate = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !(rate >= 0.0 && rate <= 1.0))
    throw std::invalid_argument("--failure-rate: '" + text + "' is not a rate in [0, 1]");
  options.household.actions[action].failure_rate = rate;
  options.robot.failure_rates[action] = rate;
}

void disableFaults(ExperimentOptions& options) {
  for (auto& [name, model] : options.household.actions) model.failure_rate = 0.0;
  options.robot.failure_rates.clear();
  options.moved_object_rate = 0.0;
  options.closed_door_rate = 0.0;
}

const char* toString(ExperimentSkills skills) {
  return skills == ExperimentSkills::kRobot ? "robot" : "simulated";
}

ExperimentSkills parseExperimentSkills(const std::string& name) {
  if (name == "robot") return ExperimentSkills::kRobot;
  if (name == "simulated") return ExperimentSkills::kSimulated;
  throw std::invalid_argument("unknown skills '" + name + "' (simulated or robot)");
}

const char* toString(ExperimentTask task) {
  return task == ExperimentTask::kFetchAndCarry ? "fetch-and-carry" : "drinking";
}

ExperimentTask parseExperimentTask(const std::string& name) {
  if (name == "fetch-and-carry") return ExperimentTask::kFetchAndCarry;
  if (name == "drinking") return ExperimentTask::kDrinking;
  throw std::invalid_argument("unknown experiment '" + name + "' (fetch-and-carry or drinking)");
}

std::string readGoalText(const std::filesystem::path& problem_file) {
  std::ifstream in(problem_file, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot open '" + problem_file.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  // the first "(:goal", skipping comments
  std::size_t at = std::string::npos;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == ';') {
      while (i < s.size() && s[i] != '\n') ++i;
    } else if (s.compare(i, 6, "(:goal") == 0) {
      at = i;
      break;
    }
  }
  const std::size_t first = at == std::string::npos ? at : s.find('(', at + 1);
  int depth = 0;
  for (std::size_t j = first; first != std::string::npos && j < s.size(); ++j) {
    depth += s[j] == '(' ? 1 : s[j] == ')' ? -1 : 0;
    if (depth == 0) return s.substr(first, j - first + 1);
  }
  throw std::invalid_argument(problem_file.filename().string() + ": no (:goal ...) formula");
}

ExperimentResult runExperiment(const ExperimentOptions& options) {
  if (options.runs < 1) throw std::invalid_argument("--runs must be at least 1");
  const auto wall_start = std::chrono::steady_clock::now();
  const bool robot_skills = options.skills == ExperimentSkills::kRobot;
  const Domain domain = robot_skills && !options.robot_pour_at.empty()
                            ? restrictPourTo(loadDomain(options.domain_file), options.robot_pour_at)
                            : loadDomain(options.domain_file);
  std::filesystem::path dir = options.work_dir;
  if (dir.empty()) {
    dir = std::filesystem::temp_directory_path() /
          ("mobimo-experiment-" + std::to_string(::getpid()));
  }
  std::filesystem::create_directories(dir);

  // the lab: its problem (simulated household) or its world (robot skills)
  std::shared_ptr<const world::WorldDescription> description;
  std::shared_ptr<manip::ManipSetup> setup;
  HouseholdLayout layout;
  Problem base;
  std::string drinking_goal;
  std::vector<std::pair<std::string, std::string>> doors;
  ExperimentResult result;
  if (robot_skills) {
    description =
        std::make_shared<const world::WorldDescription>(world::loadWorld(options.world_file));
    manip::ManipParams params;
    params.map_nodes = options.ptrm_nodes;
    setup = options.manip_setup ? options.manip_setup
                                : std::make_shared<manip::ManipSetup>(
                                      description, options.map_dir.string(), params);
    const auto t0 = std::chrono::steady_clock::now();
    result.ptrm_nodes = static_cast<int>(setup->map("upright").positions.size());
    result.setup_wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const RobotSkills initial(domain, setup, world::WorldState(description), options.robot);
    base = parseProblem(initial.problemText("world"), domain, options.world_file.string());
    drinking_goal = options.robot_drinking_goal;
    doors = description->connectedRooms();
    // the report's map: walls and furniture footprints, names at the furniture and persons
    const auto box = [](const Eigen::Vector2d& c, double yaw, const Eigen::Vector2d& half) {
      const Eigen::Rotation2Dd r(yaw);
      std::vector<Eigen::Vector2d> out;
      for (const auto& [u, v] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}})
        out.push_back(c + r * Eigen::Vector2d(u * half.x(), v * half.y()));
      return out;
    };
    for (const world::Wall& w : description->walls) {
      const Eigen::Vector2d d = w.to - w.from;
      result.map_outlines.push_back(box(0.5 * (w.from + w.to), std::atan2(d.y(), d.x()),
                                        {0.5 * d.norm(), 0.5 * w.thickness}));
    }
    for (const world::Furniture& f : description->furniture) {
      result.map_outlines.push_back(box(f.pose.head<2>(), f.pose.z(), 0.5 * f.size.head<2>()));
      result.map_points.emplace_back(f.name, f.pose.head<2>());
    }
    for (const world::Person& p : description->persons)
      result.map_points.emplace_back(p.name, p.pose.head<2>());
  } else {
    base = loadProblem(options.problem_file, domain);
    layout = loadHouseholdLayout(options.layout_file);
    drinking_goal = readGoalText(options.problem_file);
    for (const auto& [rooms, at] : layout.doors) {
      doors.push_back(rooms);
      result.map_points.emplace_back("door " + rooms.first + " - " + rooms.second, at);
    }
    for (const auto& [name, pose] : layout.approach_poses)
      result.map_points.emplace_back(name, pose.head<2>());
  }

  // furniture and transportables of the lab, from the problem
  const auto furniture_type = domain.findType("furniture");
  const auto transportable_type = domain.findType("transportable");
  std::vector<std::string> furniture;
  std::vector<std::string> transportables;
  for (std::size_t o = 0; o < base.objects.size(); ++o) {
    const int oi = static_cast<int>(o);
    if (furniture_type && base.isOfType(domain, oi, *furniture_type) &&
        base.objects[o].name != "flowerbed")
      furniture.push_back(base.objects[o].name);
    if (transportable_type && base.isOfType(domain, oi, *transportable_type))
      transportables.push_back(base.objects[o].name);
  }
  if (furniture.size() < 2 || transportables.empty())
    throw std::invalid_argument(
        (robot_skills ? options.world_file : options.problem_file).string() +
        ": needs two pieces of furniture and a transportable");

  result.task = options.task;
  result.options = options;
  result.runs = options.runs;
  std::vector<double> task_times;
  std::vector<double> fill_errors;
  std::map<std::string, std::vector<double>> plan_ms;  // robot skills: wall planning per call
  std::map<std::string, int> faults;                   // robot skills: injected faults
  int successes = 0;
  for (int k = 0; k < options.runs; ++k) {
    ExperimentRun run;
    run.index = k;
    run.seed = options.seed + static_cast<std::uint64_t>(k);
    std::mt19937_64 rng(run.seed * 0x9E3779B97F4A7C15ULL + 17);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto pick = [&](const std::vector<std::string>& from) {
      return from[static_cast<std::size_t>(u(rng) * static_cast<double>(from.size())) %
                  from.size()];
    };
    const std::filesystem::path db = dir / ("run-" + std::to_string(k) + ".sqlite");
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db.string() + suffix);
    KnowledgeBaseOptions kb_options;
    kb_options.synchronous_full = false;
    KnowledgeBase kb(domain, db, kb_options);

    // the world of this run; random initial placement for fetch-and-carry (as the seed did)
    std::unique_ptr<LabWorld> lab;
    const bool place_at_random = options.task == ExperimentTask::kFetchAndCarry;
    if (robot_skills) {
      RobotSkillsOptions robot_options = options.robot;
      robot_options.seed = run.seed;
      auto robot =
          std::make_unique<RobotLab>(domain, setup, world::WorldState(description), robot_options);
      for (const auto& [object, where] : options.robot_drinking_placements) {
        if (place_at_random) break;
        if (!robot->moveObject(object, where))
          throw std::invalid_argument("no free placement for " + object + " on " + where);
      }
      for (const std::string& t : transportables) {
        if (!place_at_random) break;
        // a free placement within reach; another piece of furniture when this one is full
        for (int attempt = 0; attempt < 8 && !robot->moveObject(t, pick(furniture)); ++attempt) {
        }
      }
      kb.importProblem(parseProblem(robot->problemText(), domain, "<world>"));
      lab = std::move(robot);
    } else {
      kb.importProblem(base);
      for (const std::string& t : transportables) {
        if (!place_at_random) break;
        KbPatch p;
        p.add.push_back(KbFact{"position", {t, pick(furniture)}});
        kb.patch(t, p);
      }
      HouseholdOptions household_options = options.household;
      household_options.seed = run.seed;
      lab =
          std::make_unique<HouseholdLab>(domain, kb.toProblem("world"), layout, household_options);
    }

    // the task of this run
    std::string needed;  // the object a disturbance moves
    if (options.task == ExperimentTask::kFetchAndCarry) {
      // a random object to carry to another place
      needed = pick(transportables);
      const std::string from = valueOf(kbFacts(kb), "position", needed);
      std::vector<std::string> targets;
      for (const std::string& f : furniture)
        if (f != from) targets.push_back(f);
      run.goal = "(= (position " + needed + ") " + pick(targets) + ")";
    } else {
      run.goal = drinking_goal;
      needed = pick(transportables);
    }

    AuditedSkills audit(lab->skills());
    ConfirmingUser user(audit);
    Executor executor(kb, audit, user, options.executor);
    executor.setObserver(&lab->observer());
    kb.setChangeListener([&executor](const KbChange& c) { executor.notifyChange(c); });
    if (options.keep_timeline) {
      executor.setEventSink([&run](const ExecutorEvent& e) {
        if (e.kind != ExecutorEvent::Kind::kPose && e.kind != ExecutorEvent::Kind::kProgress)
          run.timeline.push_back(e);
      });
    }

    // disturbances: at a random time someone moves the needed object (unless the robot holds
    // it) or closes a door; perception tells the knowledge base at once
    const bool move_object = u(rng) < options.moved_object_rate;
    const double move_at = u(rng) * options.disturbance_window_s;
    const std::string move_to = pick(furniture);
    const bool close_door = !doors.empty() && u(rng) < options.closed_door_rate;
    const double close_at = u(rng) * options.disturbance_window_s;
    const std::pair<std::string, std::string> door =
        doors.empty() ? std::pair<std::string, std::string>{}
                      : doors[static_cast<std::size_t>(u(rng) * static_cast<double>(doors.size())) %
                              doors.size()];
    bool moved = false;
    bool closed = false;
    lab->setStepCallback([&](double t) {
      if (move_object && !moved && t >= move_at) {
        moved = true;
        const auto world = lab->observer().observedFacts();
        const std::string where = valueOf({world.begin(), world.end()}, "position", needed);
        if (where == lab->robot() || where == move_to || where.empty() ||
            !lab->moveObject(needed, move_to)) {
          run.disturbances.push_back("t=" + std::to_string(t) + " s: " + needed +
                                     " was not moved (held, already at " + move_to +
                                     " or no free place there)");
        } else {
          KbPatch p;
          p.add.push_back(KbFact{"position", {needed, move_to}});
          kb.patch(needed, p);
          run.disturbances.push_back("t=" + std::to_string(t) + " s: someone moved " + needed +
                                     " from " + where + " to " + move_to);
        }
      }
      if (close_door && !closed && t >= close_at) {
        closed = true;
        const auto& [a, b] = door;
        lab->closeDoor(a, b);
        for (const auto& [from, to] : {std::make_pair(a, b), std::make_pair(b, a)}) {
          KbPatch p;
          p.remove.push_back(KbFact{"connected", {from, to}});
          kb.patch(from, p);
        }
        run.disturbances.push_back("t=" + std::to_string(t) + " s: someone closed the door " + a +
                                   " - " + b);
      }
    });

    run.report = executor.run(run.goal);
    kb.setChangeListener(nullptr);

    // independent checks: the world's facts against the knowledge base's, the goal in both
    const std::set<KbFact> kb_now = kbFacts(kb);
    const std::vector<KbFact> world_now = lab->observer().observedFacts();
    run.kb_world_match = kb_now == std::set<KbFact>(world_now.begin(), world_now.end());
    const bool goal_holds = validatePlan(domain, kb.toProblem("check", run.goal), {}).valid;
    run.task_success =
        run.report.status == ExecutionStatus::kSucceeded && goal_holds && run.kb_world_match;
    run.unconfirmed_actions = audit.unconfirmed();
    run.confirmations = user.confirmations();
    run.pours = lab->pours();
    if (const auto* robot = dynamic_cast<const RobotLab*>(lab.get())) {
      for (const RobotActionRecord& a : robot->records()) {
        plan_ms[a.action.name].push_back(a.plan_ms);
        faults[a.action.name] += a.fault_injected ? 1 : 0;
      }
    }
    if (options.keep_timeline) run.base_path = lab->trace();

    successes += run.task_success ? 1 : 0;
    result.kb_world_mismatches += run.kb_world_match ? 0 : 1;
    result.unconfirmed_actions += run.unconfirmed_actions;
    result.replans += run.report.replans;
    result.retries += run.report.retries;
    result.interruptions += run.report.interruptions;
    result.first_plans_optimal += run.report.first_plan.optimal ? 1 : 0;
    result.first_plan_ms_max =
        std::max(result.first_plan_ms_max, run.report.first_plan.first_plan_ms);
    for (const double s : run.report.stop_latency_s)
      result.max_stop_latency_s = std::max(result.max_stop_latency_s, s);
    for (const double ms : run.report.replan_latency_ms)
      result.max_replan_latency_ms = std::max(result.max_replan_latency_ms, ms);
    task_times.push_back(run.report.end_s - run.report.start_s);
    for (const PourRecord& p : run.pours) fill_errors.push_back(p.error_mm());
    result.run_details.push_back(std::move(run));
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db.string() + suffix);
  }
  if (options.work_dir.empty()) std::filesystem::remove_all(dir);
  result.task_success = static_cast<double>(successes) / options.runs;
  result.time_per_task_s_mean = meanOf(task_times);
  result.time_per_task_s_std = stdOf(task_times);
  result.fill_error_mm_mean = meanOf(fill_errors);
  result.fill_error_mm_std = stdOf(fill_errors);
  std::vector<double> abs_errors;
  for (const double e : fill_errors) abs_errors.push_back(std::abs(e));
  result.fill_abs_error_mm_mean = meanOf(abs_errors);
  result.pours = static_cast<int>(fill_errors.size());

  // per action type: executed calls, first-plan (scheduled) steps, success, runtime
  std::map<std::string, std::vector<double>> runtimes;
  std::map<std::string, int> ok;
  std::map<std::string, int> scheduled;
  for (const ExperimentRun& r : result.run_details) {
    for (const PlanAction& a : r.report.first_plan.steps) ++scheduled[a.name];
    for (const ActionRecord& a : r.report.actions) {
      runtimes[a.action.name].push_back(a.end_s - a.start_s);
      ok[a.action.name] += a.status == world::SkillStatus::kSucceeded ? 1 : 0;
    }
  }
  std::set<std::string> types;
  for (const auto& [t, n] : scheduled) types.insert(t);
  for (const auto& [t, v] : runtimes) types.insert(t);
  ActionTypeStats total;
  total.type = "total";
  std::vector<double> all;
  int all_ok = 0;
  for (const std::string& t : types) {
    ActionTypeStats s;
    s.type = t;
    const std::vector<double>& v = runtimes[t];
    s.executed = static_cast<int>(v.size());
    s.scheduled = scheduled[t];
    s.success_rate = v.empty() ? 0.0 : static_cast<double>(ok[t]) / static_cast<double>(v.size());
    s.runtime_s_mean = meanOf(v);
    s.runtime_s_std = stdOf(v);
    s.plan_ms_mean = meanOf(plan_ms[t]);
    s.faults_injected = faults[t];
    total.faults_injected += s.faults_injected;
    total.executed += s.executed;
    total.scheduled += s.scheduled;
    all.insert(all.end(), v.begin(), v.end());
    all_ok += ok[t];
    result.actions.push_back(s);
  }
  total.success_rate =
      all.empty() ? 0.0 : static_cast<double>(all_ok) / static_cast<double>(all.size());
  total.runtime_s_mean = meanOf(all);
  total.runtime_s_std = stdOf(all);
  std::vector<double> all_plan_ms;
  for (const auto& [t, v] : plan_ms) all_plan_ms.insert(all_plan_ms.end(), v.begin(), v.end());
  total.plan_ms_mean = meanOf(all_plan_ms);
  result.actions.push_back(total);
  result.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

json toJson(const ExperimentResult& r) {
  json actions = json::array();
  for (const ActionTypeStats& s : r.actions) {
    actions.push_back({{"type", s.type},
                       {"executed", s.executed},
                       {"scheduled", s.scheduled},
                       {"success_rate", s.success_rate},
                       {"runtime_s_mean", s.runtime_s_mean},
                       {"runtime_s_std", s.runtime_s_std}});
    if (r.options.skills == ExperimentSkills::kRobot) {
      actions.back()["plan_ms_mean"] = s.plan_ms_mean;
      actions.back()["faults_injected"] = s.faults_injected;
    }
  }
  const bool robot = r.options.skills == ExperimentSkills::kRobot;
  json failure_rates = json::object();
  if (robot) {
    for (const auto& [name, rate] : r.options.robot.failure_rates) failure_rates[name] = rate;
  } else {
    for (const auto& [name, model] : r.options.household.actions)
      failure_rates[name] = model.failure_rate;
  }
  json j = {
      {"task", toString(r.task)},
      {"skills", toString(r.options.skills)},
      {"skills_detail",
       robot ? "robot skills: nav (BI2RRT* on the world's grid map, waypoint tracker on the "
               "simulated mecanum base with noise) and manip (PTRM, task-space controller, "
               "attach/detach) in " +
                   r.options.world_file.string() + ", injected faults"
             : "simulated household (discrete-event simulation, injected faults)"},
      {"runs", r.runs},
      {"seed", r.options.seed},
      {"task_success", r.task_success},
      {"time_per_task_s_mean", r.time_per_task_s_mean},
      {"time_per_task_s_std", r.time_per_task_s_std},
      {"kb_world_mismatches", r.kb_world_mismatches},
      {"unconfirmed_actions", r.unconfirmed_actions},
      {"replans", r.replans},
      {"retries", r.retries},
      {"interruptions", r.interruptions},
      {"first_plans_optimal", r.first_plans_optimal},
      {"first_plan_ms_max", r.first_plan_ms_max},
      {"max_stop_latency_ms", 1000.0 * r.max_stop_latency_s},
      {"max_replan_latency_ms", r.max_replan_latency_ms},
      {"actions", actions},
      {"assumptions",
       {{"failure_rates", failure_rates},
        {"moved_object_rate", r.options.moved_object_rate},
        {"closed_door_rate", r.options.closed_door_rate},
        {"max_failures_per_action", r.options.executor.max_failures},
        {"time", robot ? "simulated seconds of the skills' control loops (tracker 20 Hz, arm "
                         "controller 100 Hz); planning wall time not added (plan_ms_mean)"
                       : "simulated seconds; manipulation durations calibrated to the seed's mean "
                         "runtimes, navigation from path lengths"}}},
      {"seed_figures", seedFigures(r.task)}};
  if (robot) {
    j["assumptions"]["faults"] =
        "an injected fault stops the skill's main arm motion at a uniform point of it "
        "(before the object changes hands)";
    j["ptrm_nodes"] = r.ptrm_nodes;
  } else {
    j["assumptions"]["base_speed_m_s"] = r.options.household.base_speed;
    j["assumptions"]["tcp_speed_m_s"] = r.options.household.tcp_speed;
  }
  if (r.task == ExperimentTask::kDrinking) {
    j["fill_error_mm_mean"] = r.fill_error_mm_mean;
    j["fill_error_mm_std"] = r.fill_error_mm_std;
    j["fill_abs_error_mm_mean"] = r.fill_abs_error_mm_mean;
    j["pours"] = r.pours;
  }
  return j;
}

std::string experimentReportHtml(const ExperimentResult& r) {
  const json ours = toJson(r);
  const json seed = seedFigures(r.task);
  std::ostringstream h;
  h.setf(std::ios::fixed);
  h.precision(2);
  h << "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>mobimo " << toString(r.task)
    << " experiment</title><style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
       "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #aaa;padding:2px 8px;"
       "text-align:right}td:first-child{text-align:left}.fail{color:#b00}.plan{color:#06c}"
       "details{margin:.5em 0}</style></head><body>";
  h << "<h1>" << toString(r.task) << ": " << r.runs << " runs, seed " << r.options.seed
    << "</h1><p>Skills: " << escape(ours["skills_detail"].get<std::string>()) << ". Task success "
    << 100.0 * r.task_success << " % (seed " << 100.0 * seed["task_success"].get<double>()
    << " %), time per task " << r.time_per_task_s_mean << " &plusmn; " << r.time_per_task_s_std
    << " s (seed " << seed["time_per_task_s_mean"].get<double>() << " &plusmn; "
    << seed["time_per_task_s_std"].get<double>() << " s), knowledge base / world mismatches "
    << r.kb_world_mismatches << ", unconfirmed actions " << r.unconfirmed_actions << ", replans "
    << r.replans << ", retries " << r.retries << ".</p>";
  if (r.task == ExperimentTask::kDrinking && r.options.skills == ExperimentSkills::kSimulated) {
    h << "<p>Pour fill-level error " << r.fill_error_mm_mean << " &plusmn; " << r.fill_error_mm_std
      << " mm over " << r.pours << " pours (seed 6.9 &plusmn; 8.9 mm).</p>";
  }
  h << "<table><tr><th>action</th><th>executed (scheduled)</th><th>success %</th><th>runtime "
       "s mean</th><th>std</th><th>seed: executed (scheduled)</th><th>success %</th><th>mean"
       "</th><th>std</th></tr>";
  for (const ActionTypeStats& s : r.actions) {
    h << "<tr><td>" << escape(s.type) << "</td><td>" << s.executed << " (" << s.scheduled
      << ")</td><td>" << 100.0 * s.success_rate << "</td><td>" << s.runtime_s_mean << "</td><td>"
      << s.runtime_s_std << "</td>";
    bool found = false;
    for (const json& row : seed["actions"]) {
      if (row["type"] == s.type) {
        found = true;
        h << "<td>" << row["executed"].get<int>() << " (" << row["scheduled"].get<int>()
          << ")</td><td>" << 100.0 * row["success_rate"].get<double>() << "</td><td>"
          << row["runtime_s_mean"].get<double>() << "</td><td>"
          << row["runtime_s_std"].get<double>() << "</td>";
      }
    }
    if (!found) h << "<td colspan=4>-</td>";
    h << "</tr>";
  }
  h << "</table><p>Assumptions: <code>" << escape(ours["assumptions"].dump()) << "</code></p>";
  h << "<h2>Runs</h2>";
  for (const ExperimentRun& run : r.run_details) {
    h << "<details><summary>run " << run.index << " (seed " << run.seed
      << "): " << toString(run.report.status)
      << (run.task_success ? "" : " <b class=fail>failed</b>") << ", " << run.report.actions.size()
      << " actions, " << run.report.end_s - run.report.start_s << " s, goal <code>"
      << escape(run.goal) << "</code></summary>";
    for (const std::string& d : run.disturbances) h << "<p>" << escape(d) << "</p>";
    if (!run.report.message.empty()) h << "<p class=fail>" << escape(run.report.message) << "</p>";
    // the base path over the map
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    const auto extend = [&](double x, double y) {
      x0 = std::min(x0, x);
      y0 = std::min(y0, y);
      x1 = std::max(x1, x);
      y1 = std::max(y1, y);
    };
    for (const auto& p : run.base_path) extend(p.x(), p.y());
    for (const auto& outline : r.map_outlines)
      for (const auto& p : outline) extend(p.x(), p.y());
    for (const auto& [name, p] : r.map_points) extend(p.x(), p.y());
    if (!run.base_path.empty()) {
      const double scale = 300.0 / std::max({x1 - x0, y1 - y0, 1.0});
      const auto sx = [&](double x) { return 10.0 + (x - x0) * scale; };
      const auto sy = [&](double y) { return 10.0 + (y1 - y) * scale; };
      h << "<svg width=\"" << sx(x1) + 10 << "\" height=\"" << sy(y0) + 10
        << "\" style=\"border:1px solid #ccc\">";
      for (const auto& outline : r.map_outlines) {
        h << "<polygon fill=\"#eee\" stroke=\"#888\" points=\"";
        for (const auto& p : outline) h << sx(p.x()) << "," << sy(p.y()) << " ";
        h << "\"/>";
      }
      for (const auto& [name, p] : r.map_points) {
        h << "<circle cx=\"" << sx(p.x()) << "\" cy=\"" << sy(p.y())
          << "\" r=\"2\" fill=\"#888\"/><text x=\"" << sx(p.x()) + 3 << "\" y=\"" << sy(p.y()) - 3
          << "\" font-size=\"8\" fill=\"#555\">" << escape(name) << "</text>";
      }
      h << "<polyline fill=\"none\" stroke=\"#06c\" points=\"";
      for (std::size_t i = 0; i < run.base_path.size(); i += 5) {
        h << sx(run.base_path[i].x()) << "," << sy(run.base_path[i].y()) << " ";
      }
      h << "\"/></svg>";
    }
    h << "<table><tr><th>t (s)</th><th>event</th><th>action</th><th>detail</th></tr>";
    for (const ExecutorEvent& e : run.timeline) {
      const bool bad = e.kind == ExecutorEvent::Kind::kActionFailed ||
                       e.kind == ExecutorEvent::Kind::kInterrupted ||
                       e.kind == ExecutorEvent::Kind::kMismatch;
      const bool plan =
          e.kind == ExecutorEvent::Kind::kPlanned || e.kind == ExecutorEvent::Kind::kReplanned;
      h << "<tr"
        << (bad    ? " class=fail"
            : plan ? " class=plan"
                   : "")
        << "><td>" << e.sim_time_s << "</td><td>" << toString(e.kind) << "</td><td>"
        << (e.action ? escape(e.action->text()) : "") << "</td><td>";
      if (plan) {
        h << e.plan.size() << " steps, cost " << e.cost << (e.optimal ? " (optimal)" : "");
        if (!e.reason.empty()) h << "; " << escape(e.reason);
      } else {
        h << escape(e.reason);
      }
      h << "</td></tr>";
    }
    h << "</table></details>";
  }
  h << "</body></html>\n";
  return h.str();
}

}  // namespace mobimo::assist
