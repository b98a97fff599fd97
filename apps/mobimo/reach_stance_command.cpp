// mobimo reach stance|eval: stance selection on an inverse reachability map (seed Alg. 5) and
// the seed's experiment 4.9.2 (IRM versus random RM stances). Added to the `reach` group by
// addReachCommand (reach_command.cpp).
#ifdef MOBIMO_HAS_REACH
#include "cli.hpp"
#include "cli_options.hpp"

#include <mobimo/reach/map_io.hpp>
#include <mobimo/reach/map_svg.hpp>
#include <mobimo/reach/reach_report.hpp>

#include <memory>

namespace mobimo::cli {

void addReachStanceCommands(CLI::App& reach, Context& context) {
  // ---- stance
  struct StanceOptions {
    std::string in, grasp, scene, robot, method = "indexed", svg;
    double tolerance = 0.1;
    bool json = false, no_refine = false;
  };
  auto so = std::make_shared<StanceOptions>();
  CLI::App* stance = reach.add_subcommand("stance", "Best stance for a grasp (Alg. 5)");
  stance->add_option("map", so->in, "inverse map (HDF5)")->required();
  stance->add_option("--grasp", so->grasp, "x,y,z,roll,pitch,yaw of the tip [m, rad]")->required();
  stance->add_option(
      "--scene", so->scene,
      "scene YAML (docs/scenes.md): its obstacles and attached objects; robot and task "
      "may be absent");
  stance->add_option("--robot", so->robot, "URDF to check the map against");
  stance->add_option("--method", so->method, "indexed (floor-invariant) or faithful (Alg. 5)")
      ->capture_default_str();
  stance->add_option("--tolerance", so->tolerance, "roll/pitch tolerance [rad]")
      ->capture_default_str();
  stance->add_flag("--no-refine", so->no_refine, "return the stored configuration (faithful)");
  stance->add_option("--svg", so->svg,
                     "write the IRM cut and the floor candidates at the grasp (seed Figs. 4.11, "
                     "4.12) to this SVG");
  stance->add_flag("--json", so->json, "print one JSON object");
  stance->callback([so, &context] {
    const auto g = parseNumberList(so->grasp, 6, "--grasp");
    if (so->method != "indexed" && so->method != "faithful")
      throw InputError("--method must be indexed or faithful");
    const reach::InverseReachabilityMap irm = reach::loadInverseReachabilityMap(so->in);
    if (!so->robot.empty()) {
      const core::Model model = core::buildModelFromUrdfFile(so->robot);
      if (model.name != irm.map.robot_name)
        throw InputError(so->in + ": map is for robot '" + irm.map.robot_name + "', not '" +
                         model.name + "' (" + so->robot + ")");
    }
    reach::StanceSelector selector(irm);
    if (!so->scene.empty()) {
      const scene::Scene s = scene::loadSceneWorld(so->scene);
      reach::addSceneObjects(s, selector.robot().world());
      std::cerr << "scene " << so->scene << ": " << s.obstacles.size() << " obstacles"
                << (s.octomap ? " and an OctoMap" : "") << ", " << s.attached.size()
                << " attached objects\n";
    }
    reach::StanceParams p;
    p.method =
        so->method == "faithful" ? reach::StanceMethod::Faithful : reach::StanceMethod::Indexed;
    p.roll_pitch_tolerance = so->tolerance;
    p.refine = !so->no_refine;
    if (!so->svg.empty()) checkWritable(so->svg);
    const core::Transform grasp = core::transformFromXyzRpy({g[0], g[1], g[2]}, {g[3], g[4], g[5]});
    const reach::StanceReport r = reach::queryStance(selector, grasp, p, !so->svg.empty());
    if (r.floor_candidates)
      writeTextFile(so->svg, reach::stanceSvg(irm, grasp, *r.floor_candidates, r.stance),
                    "picture");
    const reach::StanceResult& s = r.stance;
    if (so->json)
      printJson(reach::toJson(r, irm));
    else if (s.found)
      std::cout << "stance " << irm.map.stance_frame << " at x " << s.x << " y " << s.y << " yaw "
                << s.yaw << ", manipulability " << s.manipulability << " (" << s.query_ms
                << " ms)\n";
    else
      std::cout << "no stance reaches the grasp\n";
    context.exit_code = 0;
  });

  // ---- eval
  struct EvalOptions {
    std::string in;
    int grasps = 100, restarts = 20;
    std::uint64_t seed = 1;
    bool json = false, no_faithful = false;
  };
  auto eo = std::make_shared<EvalOptions>();
  CLI::App* eval = reach.add_subcommand(
      "eval",
      "IRM versus random RM stances (seed 4.9.2) on random feasible grasps; every figure is\n"
      "verified by the same exact IK from the stance (feet fixed, stable, collision-free).\n"
      "irm_success: first indexed stance; irm_refined_success: with refinement, up to 16\n"
      "candidates (refined_ms_*: its total time); rm_random_success: one random stance (the\n"
      "seed's baseline); rm_random_candidates_success: 16 random stances, like the IRM.\n"
      "Example: mobimo reach eval omnirob_irm.h5 --grasps 200 --seed 1 --json");
  eval->add_option("map", eo->in, "inverse map (HDF5)")->required();
  eval->add_option("--grasps", eo->grasps, "number of random feasible grasps")
      ->capture_default_str();
  eval->add_option("--seed", eo->seed, "random seed")->capture_default_str();
  eval->add_option("--restarts", eo->restarts, "random restarts of the verification IK")
      ->capture_default_str();
  eval->add_flag("--no-faithful", eo->no_faithful, "skip the (slow) faithful query");
  eval->add_flag("--json", eo->json, "print one JSON object");
  eval->callback([eo, &context] {
    if (eo->grasps <= 0) throw InputError("--grasps must be positive");
    const reach::InverseReachabilityMap irm = reach::loadInverseReachabilityMap(eo->in);
    reach::StanceSelector selector(irm);
    reach::EvalParams p;
    p.grasps = eo->grasps;
    p.seed = eo->seed;
    p.verify_restarts = eo->restarts;
    p.faithful = !eo->no_faithful;
    p.progress = terminalProgressBar();
    const reach::EvalResult r = reach::evaluateStanceSelection(selector, p);
    const nlohmann::json out = reach::toJson(r, irm.memoryBytes());
    if (eo->json)
      printJson(out);
    else
      std::cout << "IRM " << 100 * r.irm_success << "% (refined, " << r.candidates
                << " candidates: " << 100 * r.irm_refined_success << "%) vs random RM "
                << 100 * r.rm_random_success << "% (" << r.candidates
                << " candidates: " << 100 * r.rm_random_candidates_success << "%) of " << r.samples
                << " grasps; query " << r.query_ms_mean << " ms mean, " << r.query_ms_p99
                << " ms p99, refined query " << r.refined_ms_mean << " ms mean\n";
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli
#endif  // MOBIMO_HAS_REACH
