// mobimo plan: task-constrained motion planning with BI²RRT* and its variants on a scene file.
#ifdef MOBIMO_HAS_PLAN
#include "cli.hpp"

#include <mobimo/core/kinematics.hpp>
#include <mobimo/plan/bi2rrtstar.hpp>
#include <mobimo/plan/path_validator.hpp>
#include <mobimo/plan/robot_problem.hpp>

#include <cmath>
#include <fstream>
#include <memory>
#include <numbers>

namespace mobimo::cli {
namespace {

struct PlanOptions {
  std::string scene, planner = "bi2rrtstar", out, checker = "fcl";
  double time_s = 5.0;
  std::uint64_t seed = 1;
  bool faithful = false, json = false, no_shortcut = false;
};

nlohmann::json poseJson(const core::Transform& t) {
  const Eigen::Vector3d rpy = core::rpyFromRotation(t.rotation);
  return {{"xyz", {t.translation.x(), t.translation.y(), t.translation.z()}},
          {"rpy", {rpy.x(), rpy.y(), rpy.z()}}};
}

int runPlan(const PlanOptions& o) {
  const auto variant = plan::rrtVariantFromString(o.planner);
  if (!variant)
    throw InputError("unknown planner '" + o.planner +
                     "' (bi2rrtstar, birrtstar, informed_rrtstar, rrtstar, rrt_connect, rrt)");
  const scene::Scene scene = scene::loadScene(o.scene);
  plan::RobotProblemOptions popt;
  popt.improved = !o.faithful;
  popt.seed = o.seed;
  try {
    popt.checker = plan::parseCollisionChecker(o.checker);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--checker: ") + e.what());
  }
  if (o.faithful && popt.checker != plan::CollisionCheckerKind::Fcl)
    throw InputError("--checker " + o.checker + ": the faithful planner checks with FCL only");
  plan::RobotPlanningContext context(scene, popt);
  plan::Bi2RrtStarParams params = plan::Bi2RrtStarParams::variant(*variant, !o.faithful);
  params.seed = o.seed;
  if (o.no_shortcut) params.shortcut = false;
  plan::Bi2RrtStar planner(params);
  planner.setup(context.problem());
  const plan::PlannerStatus status = planner.solve(plan::timeLimit(o.time_s));
  const plan::PlannerStatistics& stats = planner.statistics();
  std::vector<Eigen::VectorXd> path = planner.path();
  // unwrap circular joints so that straight-line interpolation of the file is the path
  for (std::size_t i = 1; i < path.size(); ++i)
    for (int k = 0; k < context.model().nq; ++k)
      if (context.space().wraps[static_cast<std::size_t>(k)])
        path[i][k] =
            path[i - 1][k] + std::remainder(path[i][k] - path[i - 1][k], 2 * std::numbers::pi);
  plan::PathValidation validation;
  plan::PathValidationOptions checks;  // 5x finer than the planner's edges, base in the scene
  checks.base_bounds = plan::sceneBaseBounds(scene);
  // and at the planner's own edge resolution: its contract (the finer check can see a contact
  // between two of its samples, docs/plan.md)
  plan::PathValidation coarse;
  if (!path.empty()) {
    validation = plan::validatePath(context.model(), context.world(), scene.ee_link,
                                    context.constraint(), path, checks);
    plan::PathValidationOptions at_planner_resolution = checks;
    at_planner_resolution.resolution = context.problem().edge_resolution;
    coarse = validation.valid
                 ? validation
                 : plan::validatePath(context.model(), context.world(), scene.ee_link,
                                      context.constraint(), path, at_planner_resolution);
  }
  nlohmann::json result = {
      {"scene", scene.name},
      {"planner", o.planner},
      {"mode", o.faithful ? "faithful" : "improved"},
      {"checker", plan::collisionCheckerName(popt.checker)},
      {"status", plan::toString(status)},
      {"solved", status == plan::PlannerStatus::Solved},
      {"cost", path.empty() ? nlohmann::json(nullptr) : nlohmann::json(stats.best_cost)},
      {"first_solution_s", stats.first_solution_s < 0 ? nlohmann::json(nullptr)
                                                      : nlohmann::json(stats.first_solution_s)},
      {"tree_cost",
       std::isfinite(stats.tree_cost) ? nlohmann::json(stats.tree_cost) : nlohmann::json(nullptr)},
      {"shortcuts", stats.shortcuts},
      {"iterations", stats.iterations},
      {"nodes", stats.nodes},
      {"waypoints", path.size()},
      {"max_constraint_violation", validation.max_constraint_violation},
      {"valid", validation.valid},
      {"valid_at_planner_resolution", coarse.valid},
  };
  if (!validation.valid && !path.empty())
    result["invalid_reason"] = validation.colliding_pair.empty()
                                   ? validation.reason
                                   : validation.reason + " (" + validation.colliding_pair + ")";
  if (!o.out.empty()) {
    const core::Model& model = context.model();
    nlohmann::json waypoints = nlohmann::json::array();
    for (const Eigen::VectorXd& q : path)
      waypoints.push_back(std::vector<double>(q.data(), q.data() + q.size()));
    core::Transform ee_in_flange;
    if (const auto flange = model.findFrame("lwr_flange")) {
      core::Data data(model);
      core::forwardKinematics(model, data, context.start());
      ee_in_flange = core::framePose(model, data, *flange).inverse() *
                     core::framePose(model, data, context.eeFrame());
    }
    nlohmann::json file = {{"joint_names", model.variable_names},
                           {"waypoints", waypoints},
                           {"ee_link", scene.ee_link},
                           {"ee_in_flange", poseJson(ee_in_flange)}};
    if (const auto& c = context.constraint()) {
      file["task_frame"] = poseJson(c->frame);
      nlohmann::json bounds = nlohmann::json::array();
      std::vector<int> tcc;
      for (int i = 0; i < 6; ++i) {
        bounds.push_back({c->lower[i], c->upper[i]});
        tcc.push_back(c->t_cc[static_cast<std::size_t>(i)] ? 1 : 0);
      }
      file["t_cc"] = tcc;
      file["bounds"] = bounds;
    } else {
      file["task_frame"] = nullptr;
      file["t_cc"] = {0, 0, 0, 0, 0, 0};
      file["bounds"] = nlohmann::json::array();
    }
    std::ofstream out(o.out);
    if (!out) throw InputError(o.out + ": cannot write the path file");
    out << file.dump(1) << "\n";
  }
  if (o.json) {
    printJson(result);
  } else {
    std::cout << o.planner << " on " << scene.name << ": " << plan::toString(status);
    if (!path.empty())
      std::cout << ", cost " << stats.best_cost << ", first solution after "
                << stats.first_solution_s << " s, " << path.size() << " waypoints, "
                << (validation.valid ? "valid"
                    : coarse.valid   ? "valid at the planner's resolution, not 5x finer (" +
                                         validation.reason + ")"
                                   : "INVALID (" + validation.reason + ")");
    std::cout << ", " << stats.iterations << " iterations\n";
  }
  return status == plan::PlannerStatus::Solved && coarse.valid ? 0 : 1;
}

}  // namespace

void addPlanCommand(CLI::App& app, Context& context) {
  auto options = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plan", "Plan a (task-constrained) path on a scene with BI²RRT* or one of its variants");
  cmd->add_option("--scene", options->scene, "scene file (YAML, docs/scenes.md)")->required();
  cmd->add_option("--planner", options->planner,
                  "bi2rrtstar | birrtstar | informed_rrtstar | rrtstar | rrt_connect | rrt");
  cmd->add_option("--time", options->time_s, "planning time [s]");
  cmd->add_option("--seed", options->seed, "random seed");
  cmd->add_option("--out", options->out, "write the path (JSON) here");
  cmd->add_option("--checker", options->checker,
                  "collision checker: fcl (the URDF shapes, edges sampled; default) or spheres "
                  "(models/*.spheres.yaml, edges certified between samples; docs/collision.md)");
  cmd->add_flag("--faithful", options->faithful, "the reference code's choices (no improvements)");
  cmd->add_flag("--no-shortcut", options->no_shortcut,
                "improved bi2rrtstar without shortcutting its best path (the tree's own path)");
  cmd->add_flag("--json", options->json, "print one JSON object");
  // SceneError and ProblemError are bad input: main() turns them into exit code 2.
  cmd->callback([options, &context] { context.exit_code = runPlan(*options); });
}

}  // namespace mobimo::cli
#endif
