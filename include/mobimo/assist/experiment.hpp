#pragma once
// The seed's real-robot experiments (Section 6.6.2 fetch-and-carry, Table 6.2; Section 6.6.3
// drinking, Table 6.3) repeated in simulation: the executor (executor.hpp) on a knowledge base of
// the lab world, the simulated household (simulated_household.hpp) with injected faults and
// disturbances (someone moves an object the task needs, closes a door), a scripted user who
// confirms every action. After each run the knowledge base is compared with the world fact by
// fact, and every skill call is checked against the user's confirmations.
#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mobimo/assist/executor.hpp"
#include "mobimo/assist/robot_skills.hpp"
#include "mobimo/assist/simulated_household.hpp"

namespace mobimo::assist {

enum class ExperimentTask { kFetchAndCarry, kDrinking };
/// Who carries out the actions: the discrete-event simulated household, or the robot's real
/// navigation and manipulation skills in the lab world (robot_skills.hpp).
enum class ExperimentSkills { kSimulated, kRobot };
const char* toString(ExperimentSkills skills);
/// "simulated" or "robot"; throws std::invalid_argument otherwise.
ExperimentSkills parseExperimentSkills(const std::string& name);
const char* toString(ExperimentTask task);
/// "fetch-and-carry" or "drinking"; throws std::invalid_argument otherwise.
ExperimentTask parseExperimentTask(const std::string& name);

struct ExperimentOptions {
  ExperimentTask task = ExperimentTask::kFetchAndCarry;
  int runs = 10;
  std::uint64_t seed = 1;  ///< run k uses seed + k
  std::filesystem::path domain_file = "scenes/assist/domestic.pddl";
  std::filesystem::path problem_file = "scenes/assist/lab.pddl";
  std::filesystem::path layout_file = "scenes/assist/lab.layout.json";
  /// Folder for the runs' knowledge-base files (created; empty: a temporary folder).
  std::filesystem::path work_dir;
  /// kSimulated: problem_file + layout_file; kRobot: world_file (the knowledge base is seeded
  /// from the world, the drinking goal is `robot_drinking_goal`). The CLI defaults to kRobot.
  ExperimentSkills skills = ExperimentSkills::kSimulated;
  std::filesystem::path world_file = "worlds/lab.yaml";
  /// The drinking task in the lab world's names (its table is `table`, the bottle stands on
  /// shelf-left beside the cup).
  std::string robot_drinking_goal =
      "(and (drank me water c1) (= (position c1) table) (= (position b1) shelf-left))";
  /// Robot drinking runs start with these objects moved to free placements on this furniture
  /// (default none: the world file's places, the cup and the bottle on shelf-left).
  std::vector<std::pair<std::string, std::string>> robot_drinking_placements;
  /// Robot skills: the furniture type where `pour` is allowed (restrictPourTo, robot_skills.hpp;
  /// the seed's lab pours at the table); empty: anywhere, the domain as written (the faithful
  /// domain, whose planner may pour into a cup under a shelf board, which the arm cannot reach).
  std::string robot_pour_at = "table";
  /// PTRM road-maps: read from / built into this folder (empty: built in memory per process).
  std::filesystem::path map_dir;
  int ptrm_nodes = 5000;  ///< nodes of a road-map built here
  /// A robot setup (with its road-maps) to reuse instead of building one; it must describe
  /// `world_file`'s world.
  std::shared_ptr<manip::ManipSetup> manip_setup;
  RobotSkillsOptions robot;    ///< fault rates of the robot skills (its seed is set per run)
  HouseholdOptions household;  ///< fault rates and timing (its seed is set per run)
  ExecutorOptions executor;
  /// Probability per run that someone moves an object the task needs to another place (once,
  /// at a random time in the first `disturbance_window_s` of the run; perception reports it to
  /// the knowledge base at once).
  double moved_object_rate = 0.2;
  /// Probability per run that a door of the layout is closed (and reported) the same way.
  double closed_door_rate = 0.1;
  double disturbance_window_s = 120.0;
  bool keep_timeline = true;  ///< keep each run's events (without poses) and base path
};

/// One run.
struct ExperimentRun {
  int index = 0;
  std::uint64_t seed = 0;
  std::string goal;
  ExecutionReport report;
  bool task_success = false;    ///< succeeded and the goal holds in the world
  bool kb_world_match = false;  ///< every fact equal at the end
  int unconfirmed_actions = 0;  ///< skill calls without a confirmation (independent count)
  int confirmations = 0;
  std::vector<std::string> disturbances;  ///< what someone else did, with the simulated time
  std::vector<ExecutorEvent> timeline;    ///< without pose and progress events
  std::vector<Eigen::Vector2d> base_path;
  std::vector<PourRecord> pours;
};

/// Per action type, over all runs (the columns of Tables 6.2 / 6.3).
struct ActionTypeStats {
  std::string type;
  int executed = 0;           ///< skill calls
  int scheduled = 0;          ///< steps of the first plans
  double success_rate = 0.0;  ///< of the executed calls
  double runtime_s_mean = 0.0;
  double runtime_s_std = 0.0;
  double plan_ms_mean = 0.0;  ///< robot skills: wall time of base and arm planning per call
  int faults_injected = 0;    ///< robot skills: calls stopped by an injected fault
};

struct ExperimentResult {
  ExperimentTask task = ExperimentTask::kFetchAndCarry;
  int ptrm_nodes = 0;         ///< robot skills: nodes of the upright road-map used
  double setup_wall_s = 0.0;  ///< robot skills: road-map load or build [s] (not in toJson)
  double wall_s = 0.0;        ///< whole experiment [s] (not in toJson: runs are deterministic)
  ExperimentOptions options;
  int runs = 0;
  double task_success = 0.0;  ///< fraction of runs
  double time_per_task_s_mean = 0.0;
  double time_per_task_s_std = 0.0;
  int kb_world_mismatches = 0;  ///< runs that ended with the knowledge base and world disagreeing
  int unconfirmed_actions = 0;
  int replans = 0;
  int retries = 0;
  int interruptions = 0;
  int first_plans_optimal = 0;  ///< first plans proved optimal by A* with LM-cut
  double first_plan_ms_max = 0.0;
  double max_stop_latency_s = 0.0;     ///< simulated, request -> standstill
  double max_replan_latency_ms = 0.0;  ///< wall, change reached the executor -> replan began
  double fill_error_mm_mean = 0.0;     ///< drinking: pour level error
  double fill_error_mm_std = 0.0;
  double fill_abs_error_mm_mean = 0.0;
  int pours = 0;
  std::vector<ActionTypeStats> actions;  ///< sorted by type, plus "total" last
  /// The map under the base paths of the report: closed outlines (robot skills: walls and
  /// furniture footprints of the world) and named points (simulated household: the layout's
  /// approach poses and doors; robot skills: furniture and persons) [m].
  std::vector<std::vector<Eigen::Vector2d>> map_outlines;
  std::vector<std::pair<std::string, Eigen::Vector2d>> map_points;
  std::vector<ExperimentRun> run_details;
};

/// The text of the `(:goal ...)` formula of a problem file, as written (the parsed formula
/// prints quantified variables without their types). Throws std::invalid_argument naming the
/// file when it has no goal.
std::string readGoalText(const std::filesystem::path& problem_file);

/// "anytime", "gbfs-astar" or "astar"; throws std::invalid_argument naming the choices.
ExecutorPlanner parseExecutorPlanner(const std::string& name);
/// "ACTION=RATE" (e.g. "grasp=0.1") for both the simulated household and the robot skills;
/// throws std::invalid_argument for an unknown action or a rate outside [0, 1].
void setFailureRate(ExperimentOptions& options, const std::string& item);
/// No injected faults and no disturbances.
void disableFaults(ExperimentOptions& options);

/// Runs the experiment. Throws std::invalid_argument / PddlError for bad files or options.
ExperimentResult runExperiment(const ExperimentOptions& options);

/// {task, runs, task_success, time_per_task_s_mean, kb_world_mismatches, unconfirmed_actions,
/// actions: [{type, executed, scheduled, success_rate, runtime_s_mean, runtime_s_std}], ...,
/// seed: the seed's figures, assumptions}.
nlohmann::json toJson(const ExperimentResult& result);
/// An HTML page: our table beside the seed's, a timeline per run and the base path over the map.
std::string experimentReportHtml(const ExperimentResult& result);

}  // namespace mobimo::assist
