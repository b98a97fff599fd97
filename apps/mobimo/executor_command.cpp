// `mobimo assist experiment fetch-and-carry|drinking`: the seed's experiments (Tables 6.2, 6.3)
// with the plan executor on the robot skills or in the simulated household.
#ifdef MOBIMO_HAS_ASSIST

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "mobimo/assist/experiment.hpp"

namespace mobimo::cli {
namespace {

namespace assist = mobimo::assist;

struct ExperimentArgs {
  std::string task;
  int runs = 10;
  std::uint64_t seed = 1;
  std::string domain = "scenes/assist/domestic.pddl";
  std::string problem = "scenes/assist/lab.pddl";
  std::string layout = "scenes/assist/lab.layout.json";
  std::string skills = "robot";
  std::string world = "worlds/lab.yaml";
  std::string maps;
  int ptrm_nodes = 5000;
  std::string pour_at = "table";
  std::vector<std::string> failure_rates;  // ACTION=RATE
  double moved_object_rate = 0.2;
  double closed_door_rate = 0.1;
  int max_failures = 4;
  double plan_time = 3.0;
  std::string planner = "gbfs-astar";
  bool no_faults = false;
  std::string report;
  bool json = false;
};

void runExperimentCommand(const ExperimentArgs& a) {
  assist::ExperimentOptions o;
  try {
    o.task = assist::parseExperimentTask(a.task);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  try {
    o.skills = assist::parseExperimentSkills(a.skills);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--skills: ") + e.what());
  }
  const bool robot = o.skills == assist::ExperimentSkills::kRobot;
  for (const std::string* file :
       robot ? std::vector<const std::string*>{&a.domain, &a.world}
             : std::vector<const std::string*>{&a.domain, &a.problem, &a.layout}) {
    if (!std::filesystem::is_regular_file(*file))
      throw InputError("cannot open file '" + *file + "'");
  }
  if (a.ptrm_nodes < 100) throw InputError("--ptrm-nodes must be at least 100");
  o.world_file = a.world;
  o.map_dir = a.maps;
  o.ptrm_nodes = a.ptrm_nodes;
  o.robot_pour_at = a.pour_at == "anywhere" ? "" : a.pour_at;
  if (a.runs < 1) throw InputError("--runs must be at least 1, got " + std::to_string(a.runs));
  if (a.max_failures < 1) throw InputError("--max-failures must be at least 1");
  if (!(a.plan_time > 0.0)) throw InputError("--plan-time must be positive");
  o.runs = a.runs;
  o.seed = a.seed;
  o.domain_file = a.domain;
  o.problem_file = a.problem;
  o.layout_file = a.layout;
  for (const auto& [rate, option] : {std::make_pair(a.moved_object_rate, "--moved-object-rate"),
                                     std::make_pair(a.closed_door_rate, "--closed-door-rate")}) {
    if (!(rate >= 0.0 && rate <= 1.0)) {
      throw InputError(std::string(option) + ": " + std::to_string(rate) +
                       " is not a rate in [0, 1]");
    }
  }
  o.moved_object_rate = a.moved_object_rate;
  o.closed_door_rate = a.closed_door_rate;
  o.executor.max_failures = a.max_failures;
  o.executor.plan_time_s = a.plan_time;
  o.executor.planner = assist::parseExecutorPlanner(a.planner);
  o.keep_timeline = !a.report.empty();
  for (const std::string& item : a.failure_rates) assist::setFailureRate(o, item);
  if (a.no_faults) assist::disableFaults(o);
  std::cerr << "mobimo assist experiment " << a.task << ": " << a.runs << " runs, seed " << a.seed
            << (robot ? " (robot skills in " + a.world + ")" : " (simulated household)")
            << std::endl;
  const assist::ExperimentResult r = assist::runExperiment(o);
  if (!a.report.empty()) {
    std::ofstream out(a.report, std::ios::binary);
    if (!out) throw InputError("cannot write '" + a.report + "'");
    out << assist::experimentReportHtml(r);
    std::cerr << "report: " << a.report << std::endl;
  }
  if (a.json) {
    nlohmann::json j = assist::toJson(r);  // deterministic for a seed; wall times beside it
    j["wall_s"] = r.wall_s;
    if (robot) j["setup_wall_s"] = r.setup_wall_s;
    printJson(j);
    return;
  }
  std::cout << a.task << ": task success " << 100.0 * r.task_success << " % over " << r.runs
            << " runs, " << r.time_per_task_s_mean << " s per task, " << r.kb_world_mismatches
            << " knowledge base / world mismatches, " << r.unconfirmed_actions
            << " unconfirmed actions, " << r.replans << " replans, " << r.retries << " retries\n";
  for (const assist::ActionTypeStats& s : r.actions) {
    std::cout << "  " << s.type << ": " << s.executed << " (" << s.scheduled << ") "
              << 100.0 * s.success_rate << " % " << s.runtime_s_mean << " s\n";
  }
}

}  // namespace

void addExecutorCommand(CLI::App& app, Context& context) {
  CLI::App* assist_group = app.get_subcommand("assist");
  auto a = std::make_shared<ExperimentArgs>();
  CLI::App* exp = assist_group->add_subcommand(
      "experiment",
      "Repeat the seed's real-robot experiments in simulation (docs/executor.md): the plan\n"
      "executor on a knowledge base of the lab world (two shelves, a table, the user), the\n"
      "robot's skills (--skills robot: BI2RRT* navigation on the grid map, the tracked mecanum\n"
      "base, PTRM manipulation) or the discrete-event simulated household (--skills simulated),\n"
      "faults at the seed's failure rates, someone moving an object the task needs or closing a\n"
      "door, a user who confirms every action. Per run the knowledge base is compared with the\n"
      "world fact by fact. Examples:\n"
      "  mobimo assist experiment fetch-and-carry --runs 10 --seed 1 --json\n"
      "  mobimo assist experiment drinking --runs 100 --maps maps --json   # road-map cached\n"
      "  mobimo assist experiment drinking --skills simulated --runs 100\n"
      "  mobimo assist experiment drinking --runs 100 --report drinking.html\n"
      "  mobimo assist experiment drinking --failure-rate drink=0.5 --max-failures 3");
  exp->add_option("task", a->task, "fetch-and-carry (Table 6.2) or drinking (Table 6.3)")
      ->required();
  exp->add_option("--runs", a->runs, "number of runs")->capture_default_str();
  exp->add_option("--seed", a->seed, "seed of run 1 (run k uses seed + k - 1)")
      ->capture_default_str();
  exp->add_option("--skills", a->skills,
                  "robot (the nav and manip skills in --world; the default since both tasks\n"
                  "succeed in >= 99 % of 100 runs) or simulated (the household of --problem and\n"
                  "--layout)")
      ->capture_default_str();
  exp->add_option("--world", a->world, "robot skills: the lab's world file")->capture_default_str();
  exp->add_option("--maps", a->maps,
                  "robot skills: folder of the PTRM road-map (upright.h5; built and saved there\n"
                  "when missing; default: built in memory)");
  exp->add_option("--ptrm-nodes", a->ptrm_nodes, "robot skills: nodes of a road-map built here")
      ->capture_default_str();
  exp->add_option("--pour-at", a->pour_at,
                  "robot skills: furniture type where pour is allowed (the seed's lab pours at\n"
                  "the table), or anywhere (the domain as written)")
      ->capture_default_str();
  exp->add_option("--domain", a->domain, "PDDL domain")->capture_default_str();
  exp->add_option("--problem", a->problem,
                  "simulated: the lab's PDDL problem (its goal is the drinking task)")
      ->capture_default_str();
  exp->add_option("--layout", a->layout, "simulated: approach poses and rooms of the lab (JSON)")
      ->capture_default_str();
  exp->add_option("--failure-rate", a->failure_rates,
                  "ACTION=RATE, repeatable (defaults: grasp=0.1 drop=0.11 drink=0.23, others 0)");
  exp->add_option("--moved-object-rate", a->moved_object_rate,
                  "probability per run that someone moves the object the task needs")
      ->capture_default_str();
  exp->add_option("--closed-door-rate", a->closed_door_rate,
                  "probability per run that someone closes a door of the layout")
      ->capture_default_str();
  exp->add_option("--max-failures", a->max_failures,
                  "failures of one action (retry and replans included) before the user is told")
      ->capture_default_str();
  exp->add_option("--plan-time", a->plan_time, "planning budget per plan [s]")
      ->capture_default_str();
  exp->add_option(
         "--planner", a->planner,
         "gbfs-astar (eager GBFS, then A* + LM-cut in the rest of the budget), portfolio\n"
         "(pddl plan's default: lazy GBFS, then A* + LM-cut bounded by its cost), anytime\n"
         "(lazy GBFS, weighted A* restarts, A* + LM-cut proof), astar (A* + LM-cut\n"
         "only, as the seed)")
      ->capture_default_str();
  exp->add_flag("--no-faults", a->no_faults, "no injected failures and no disturbances");
  exp->add_option("--report", a->report,
                  "write an HTML report: the tables beside the seed's,"
                  " a timeline and the base path per run");
  exp->add_flag(
      "--json", a->json,
      "one JSON object {task, skills, runs, task_success, time_per_task_s_mean,"
      " kb_world_mismatches,\n unconfirmed_actions, actions: [{type, executed, scheduled,"
      " success_rate, runtime_s_mean}],\n replans, retries, fill_error_mm_mean (drinking),"
      " assumptions, seed_figures}");
  exp->callback([a, &context] {
    runExperimentCommand(*a);
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli

#endif  // MOBIMO_HAS_ASSIST
