// mobimo collision spheres: write the conservative sphere model beside a URDF.
// mobimo bench collision: the sphere checker against FCL on random states of a scene.
#ifdef MOBIMO_HAS_PLAN
#include "cli.hpp"

#include <mobimo/collision/sphere_model.hpp>
#include <mobimo/plan/collision_benchmark.hpp>

#include <cmath>
#include <memory>

namespace mobimo::cli {
namespace {

struct SpheresOptions {
  std::string urdf, out;
  double max_overshoot = collision::SphereModelOptions{}.max_overshoot;
  double padding = collision::SphereModelOptions{}.padding;
  bool json = false;
};

int runSpheres(const SpheresOptions& o) {
  requireInputFile(o.urdf);
  if (!(o.max_overshoot > 0) || !std::isfinite(o.max_overshoot))
    throw InputError("--max-overshoot must be a positive number of metres");
  if (!(o.padding >= 0) || !std::isfinite(o.padding))
    throw InputError("--padding must be a non-negative number of metres");
  collision::SphereModelOptions options;
  options.max_overshoot = o.max_overshoot;
  options.padding = o.padding;
  const collision::SphereModel model = collision::generateSphereModelForUrdf(o.urdf, options);
  const std::string out = o.out.empty() ? collision::sphereModelPathFor(o.urdf) : o.out;
  collision::writeSphereModel(model, out);
  nlohmann::json links = nlohmann::json::object();
  for (const collision::LinkSpheres& l : model.links) links[l.link] = l.spheres.size();
  const nlohmann::json r = {{"file", out},
                            {"spheres", model.numSpheres()},
                            {"links", links},
                            {"allowed_pairs", model.allowed_pairs.size()},
                            {"max_overshoot", options.max_overshoot},
                            {"padding", options.padding}};
  if (o.json)
    printJson(r);
  else
    std::cout << out << ": " << model.numSpheres() << " spheres on " << model.links.size()
              << " links, " << model.allowed_pairs.size() << " allowed pairs\n";
  return 0;
}

struct BenchCollisionOptions {
  std::string scene, robot;
  long states = 1000000;
  long scalar_states = 1000000;
  std::uint64_t seed = 1;
  bool json = false;
};

int runBenchCollision(const BenchCollisionOptions& o) {
  requireInputFile(o.scene);
  if (!o.robot.empty()) requireInputFile(o.robot);
  if (o.states < 1) throw InputError("--states must be at least 1");
  if (o.scalar_states < 0) throw InputError("--scalar-states must not be negative");
  plan::CollisionBenchmarkOptions options;
  options.states = o.states;
  options.scalar_states = o.scalar_states;
  options.seed = o.seed;
  options.robot = o.robot;
  options.progress = [](const std::string& line) { std::cerr << line << std::endl; };
  const plan::CollisionBenchmarkResult r =
      plan::runCollisionBenchmark(scene::loadScene(o.scene), options);
  if (o.json) {
    printJson(plan::toJson(r));
  } else {
    std::cout << r.robot << " in " << r.scene << ", " << r.states
              << " random states: " << r.false_free << " false free, false colliding "
              << 100 * r.false_colliding_rate << " % of the FCL-free states; check " << r.check_ns
              << " ns (" << r.kernel << "), scalar " << r.check_ns_scalar << " ns, FCL "
              << r.fcl_check_ns << " ns\n";
  }
  return r.false_free == 0 ? 0 : 1;
}

}  // namespace

void addCollisionCommands(CLI::App& app, Context& context) {
  CLI::App* group = app.add_subcommand(
      "collision",
      "Collision models: the conservative sphere model of a robot (docs/collision.md)");
  group->require_subcommand(1);
  auto spheres = std::make_shared<SpheresOptions>();
  CLI::App* s = group->add_subcommand(
      "spheres",
      "Cover every URDF collision shape with spheres that enclose it (no point of a shape "
      "outside its link's spheres) and write them, with the SRDF's allowed pairs, beside the "
      "URDF (models/X.urdf -> models/X.spheres.yaml), the file the sphere checker reads.");
  s->add_option("urdf", spheres->urdf, "URDF file (the SRDF beside it gives the allowed pairs)")
      ->required();
  s->add_option("--max-overshoot", spheres->max_overshoot,
                "[m] how far a sphere may reach beyond its shape: smaller is tighter (fewer "
                "false collisions) but costs more spheres")
      ->capture_default_str();
  s->add_option("--padding", spheres->padding,
                "[m] added to every radius (covers FCL's contact tolerance)")
      ->capture_default_str();
  s->add_option("--out", spheres->out, "write here instead of beside the URDF");
  s->add_flag("--json", spheres->json, "print one JSON object");
  s->footer("Example: mobimo collision spheres models/omnirob.urdf --max-overshoot 0.04");
  s->callback([spheres, &context] { context.exit_code = runSpheres(*spheres); });

  CLI::App* bench = app.get_subcommand("bench");
  auto options = std::make_shared<BenchCollisionOptions>();
  CLI::App* b = bench->add_subcommand(
      "collision",
      "The sphere checker against FCL on uniform random states of a scene (base in the "
      "scene's bounds, joints in their limits), same states, same process: false_free (the "
      "spheres call free what FCL finds colliding; must be 0, exit 1 otherwise), "
      "false_colliding_rate (of the FCL-free states), check_ns and fcl_check_ns (thread CPU "
      "per state, forward kinematics included; spheres in blocks of four).");
  b->add_option("--scene", options->scene, "scene file (YAML, docs/scenes.md)")->required();
  b->add_option("--states", options->states, "random states")->capture_default_str();
  b->add_option("--robot", options->robot,
                "URDF of another robot placed in the scene's world (e.g. models/nao.urdf)");
  b->add_option("--scalar-states", options->scalar_states,
                "time the scalar kernel on this many of the states too (verdicts compared)")
      ->capture_default_str();
  b->add_option("--seed", options->seed, "random seed")->capture_default_str();
  b->add_flag("--json", options->json, "print one JSON object");
  b->footer(
      "Example: mobimo bench collision --scene scenes/plan/collision_free.yaml --states "
      "10000000 --json");
  b->callback([options, &context] { context.exit_code = runBenchCollision(*options); });
}

}  // namespace mobimo::cli
#endif
