// mobimo reach build|invert|stance|eval: reachability maps, inverse maps, stance selection.
#ifdef MOBIMO_HAS_REACH
#include "cli.hpp"
#include "mpi_session.hpp"

#include <mobimo/collision/shapes.hpp>
#include <mobimo/reach/map_io.hpp>
#include <mobimo/reach/map_svg.hpp>
#include <mobimo/reach/sharded_build.hpp>
#include <mobimo/scene/scene.hpp>

#include <unistd.h>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>

namespace mobimo::cli {
namespace {

std::vector<double> parseNumbers(const std::string& text, std::size_t count, const char* what) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError(std::string(what) + ": '" + item + "' is not a number");
    }
  }
  if (v.size() != count)
    throw InputError(std::string(what) + ": expected " + std::to_string(count) +
                     " comma-separated numbers, got '" + text + "'");
  return v;
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty() && item != "none") out.push_back(item);
  return out;
}

// Progress bar on stderr when it is a terminal.
std::function<void(double)> progressBar() {
  if (!isatty(STDERR_FILENO)) return {};
  return [](double f) {
    const int width = 40, done = static_cast<int>(f * width);
    std::cerr << "\r[" << std::string(static_cast<size_t>(done), '#')
              << std::string(static_cast<size_t>(width - done), ' ') << "] "
              << static_cast<int>(100 * f) << "%" << (f >= 1.0 ? "\n" : "") << std::flush;
  };
}

// The world of a scene file (scene:: reads it, docs/scenes.md): its obstacles and OctoMap become
// environment objects, its attached objects are fixed to the robot's links.
void addSceneObjects(const std::string& path, collision::CollisionWorld& world) {
  const scene::Scene s = scene::loadSceneWorld(path);
  for (const scene::Obstacle& o : s.obstacles) world.addObject(o.name, o.shape, o.pose);
  if (s.octomap)
    world.addObject("octomap", collision::OctoMap{*s.octomap, nullptr},
                    core::Transform::identity());
  for (const scene::AttachedObject& a : s.attached) {
    try {
      world.attachObject(a.name, a.link, a.shape, a.pose);
    } catch (const std::exception& e) {
      throw InputError(path + ": attached object '" + a.name + "': " + e.what());
    }
  }
  std::cerr << "scene " << path << ": " << s.obstacles.size() << " obstacles"
            << (s.octomap ? " and an OctoMap" : "") << ", " << s.attached.size()
            << " attached objects\n";
}

void writeSvg(const std::string& path, const std::string& svg) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write the picture");
  out << svg;
  if (!out) throw InputError(path + ": cannot write the picture");
  std::cerr << "picture " << path << "\n";
}

std::optional<double> optionalNumber(const std::string& text, const char* what) {
  if (text.empty()) return std::nullopt;
  return parseNumbers(text, 1, what)[0];
}

void checkWritable(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::absolute(path).parent_path();
  if (!std::filesystem::is_directory(parent))
    throw InputError(path + ": the folder " + parent.string() + " does not exist");
}

std::string hex(std::uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
  return text;
}

void checkRobot(const reach::ReachabilityMap& map, const std::string& robot,
                const std::string& file) {
  if (robot.empty()) return;
  const core::Model model = core::buildModelFromUrdfFile(robot);
  if (model.name != map.robot_name)
    throw InputError(file + ": map is for robot '" + map.robot_name + "', not '" + model.name +
                     "' (" + robot + ")");
}

}  // namespace

void addReachCommand(CLI::App& app, Context& context) {
  CLI::App* reach = app.add_subcommand("reach", "Reachability maps and stance selection");
  reach->require_subcommand(1);

  // ---- build
  struct BuildOptions {
    std::string robot, root, tip, mode = "arm", step = "default=0.3", out, lock = "auto",
                                  stance_frame, swing_sole, offset = "0,0.1,0", svg,
                                  svg_color = "manipulability", svg_z, svg_y;
    double voxel = 0.02, orientation_bin = 0.0, margin = 0.01;
    bool faithful = false, json = false, no_collision = false;
  };
  auto b = std::make_shared<BuildOptions>();
  CLI::App* build = reach->add_subcommand("build", "Build a forward reachability map (Alg. 3)");
  build->add_option("--robot", b->robot, "URDF file (SRDF beside it)")->required();
  build->add_option("--root", b->root, "chain root link")->required();
  build->add_option("--tip", b->tip, "chain tip link")->required();
  build->add_option("--mode", b->mode, "double-support or arm")->capture_default_str();
  build->add_option("--step", b->step, "joint steps NAME=VALUE,... [rad] (group/prefix/joint)")
      ->capture_default_str();
  build->add_option("--voxel", b->voxel, "voxel edge [m]")->capture_default_str();
  build->add_option("--orientation-bin", b->orientation_bin,
                    "[rad] > 0: position x orientation cells, best per cell (improved); "
                    "default 0.3 unless --faithful");
  build->add_flag("--faithful", b->faithful, "3-D voxels keeping every configuration (the seed)");
  build
      ->add_option("--lock", b->lock,
                   "joints frozen at 0 (comma list, 'none'); auto = the joint whose child is "
                   "the tip (a gripper)")
      ->capture_default_str();
  build->add_option("--swing-offset", b->offset, "swing sole x,y,z in the support sole frame")
      ->capture_default_str();
  build->add_option("--swing-sole", b->swing_sole, "swing sole link (default: the other sole)");
  build->add_option("--stance-frame", b->stance_frame, "floor frame returned by stance queries");
  build->add_option("--margin", b->margin, "stability margin [m]")->capture_default_str();
  build->add_flag("--no-collision", b->no_collision, "skip self-collision checks");
  build->add_option("--out", b->out, "output HDF5 file")->required();
  build->add_option("--svg", b->svg,
                    "write horizontal and vertical cross-sections (seed Fig. 4.8) to this SVG");
  build->add_option("--svg-color", b->svg_color, "voxel colour: manipulability or reachability")
      ->capture_default_str();
  build->add_option("--svg-z", b->svg_z,
                    "[m] height of the horizontal cut (root frame; default: busiest layer)");
  build->add_option("--svg-y", b->svg_y,
                    "[m] y of the vertical cut (root frame; default: busiest layer)");
  build->add_flag("--json", b->json, "print one JSON object");
  build->footer(
      "Multi-process: `mpirun -n K mobimo reach build ...` shards the part-A samples over the K\n"
      "ranks (TBB threads inside each) and merges them on rank 0 into the map one process would\n"
      "build (same checksum); rank 0 writes the file and prints; the other ranks print nothing.\n"
      "As root in a container: OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1.");
  build->callback([b, &context] {
    MpiSession mpi;  // one rank unless started by mpirun
    const auto t0 = std::chrono::steady_clock::now();
    reach::BuildParams p;
    p.root = b->root;
    p.tip = b->tip;
    try {
      p.mode = reach::reachModeFromString(b->mode);
      p.steps = reach::parseStepSpec(b->step);
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
    p.voxel_size = b->voxel;
    p.orientation_bin = b->faithful ? 0.0 : (b->orientation_bin > 0 ? b->orientation_bin : 0.3);
    p.stability_margin = b->margin;
    p.self_collision = !b->no_collision;
    p.swing_sole = b->swing_sole;
    p.stance_frame = b->stance_frame;
    const auto offset = parseNumbers(b->offset, 3, "--swing-offset");
    p.swing_offset.translation = Eigen::Vector3d(offset[0], offset[1], offset[2]);
    if (b->lock == "auto") {
      const core::Model model = core::buildModelFromUrdfFile(b->robot);
      const core::Frame& tip = model.frames[static_cast<size_t>(model.frameIndex(b->tip))];
      const std::string& joint = model.bodies[static_cast<size_t>(tip.body)].joint_name;
      if (!joint.empty() && tip.parent_joint == joint) p.locked.push_back(joint);
    } else {
      p.locked = splitList(b->lock);
    }
    reach::SectionSvgParams svg;
    try {
      svg.color = reach::svgColorFromString(b->svg_color);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--svg-color: ") + e.what());
    }
    svg.horizontal_z = optionalNumber(b->svg_z, "--svg-z");
    svg.vertical_y = optionalNumber(b->svg_y, "--svg-y");
    checkWritable(b->out);  // on every rank: a failure must not leave the others waiting
    if (!b->svg.empty()) checkWritable(b->svg);
    if (mpi.isRoot()) p.progress = progressBar();
    p.shard_index = mpi.rank();
    p.shard_count = mpi.size();
    reach::ReachabilityMap map = reach::buildReachabilityMap(b->robot, p);
    if (mpi.size() > 1) {
      const std::vector<std::string> parts = mpi.gatherToRoot(reach::serializeShard(map));
      if (!mpi.isRoot()) {
        context.exit_code = 0;
        return;
      }
      std::vector<reach::ReachabilityMap> shards;
      for (const std::string& bytes : parts) shards.push_back(reach::deserializeShard(bytes, map));
      map = reach::mergeReachabilityShards(std::move(shards));
      map.build_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    reach::saveReachabilityMap(map, b->out);
    if (!b->svg.empty()) writeSvg(b->svg, reach::reachabilityMapSvg(map, svg));
    const auto bytes = std::filesystem::file_size(b->out);
    nlohmann::json out = {{"configs_sampled", map.configs_sampled},
                          {"configs_valid", map.configs_valid},
                          {"voxels", map.numVoxels()},
                          {"entries", map.numEntries()},
                          {"build_s", map.build_seconds},
                          {"file_bytes", bytes},
                          {"joints", map.joint_names},
                          {"locked", map.locked},
                          {"part_a_valid", map.a_samples.size()},
                          {"part_a_sampled", map.a_sampled},
                          {"part_b_valid", map.b_valid},
                          {"part_b_sampled", map.b_sampled},
                          {"cells", map.orientation_bin > 0 ? "voxel-orientation" : "voxel"},
                          {"ranks", mpi.size()},
                          {"checksum", hex(reach::mapFileChecksum(b->out))}};
    if (b->json) {
      printJson(out);
    } else {
      std::cout << "map " << b->out << ": " << map.configs_valid << " valid of "
                << map.configs_sampled << " sampled, " << map.numVoxels() << " voxels, "
                << map.numEntries() << " entries, " << map.build_seconds << " s, " << bytes
                << " bytes\n";
    }
    context.exit_code = 0;
  });

  // ---- invert
  struct InvertOptions {
    std::string in, out;
    double tilt_bin = 0.1;
    bool json = false;
  };
  auto iv = std::make_shared<InvertOptions>();
  CLI::App* invert = reach->add_subcommand("invert", "Invert a forward map (Alg. 4)");
  invert->add_option("map", iv->in, "forward map (HDF5)")->required();
  invert->add_option("--out", iv->out, "output HDF5 file")->required();
  invert->add_option("--tilt-bin", iv->tilt_bin, "bin of the floor-invariant index")
      ->capture_default_str();
  invert->add_flag("--json", iv->json, "print one JSON object");
  invert->callback([iv, &context] {
    const auto t0 = std::chrono::steady_clock::now();
    reach::InverseReachabilityMap irm =
        reach::invertReachabilityMap(reach::loadReachabilityMap(iv->in), iv->tilt_bin);
    reach::saveInverseReachabilityMap(irm, iv->out);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json out = {{"voxels", irm.numVoxels()},
                          {"configs", irm.map.numEntries()},
                          {"memory_bytes", irm.memoryBytes()},
                          {"bins", irm.bin_keys.size()},
                          {"file_bytes", std::filesystem::file_size(iv->out)},
                          {"invert_s", seconds}};
    if (iv->json)
      printJson(out);
    else
      std::cout << "inverse map " << iv->out << ": " << irm.numVoxels() << " voxels, "
                << irm.map.numEntries() << " configurations, " << irm.memoryBytes()
                << " bytes in memory\n";
    context.exit_code = 0;
  });

  // ---- stance
  struct StanceOptions {
    std::string in, grasp, scene, robot, method = "indexed", svg;
    double tolerance = 0.1;
    bool json = false, no_refine = false;
  };
  auto so = std::make_shared<StanceOptions>();
  CLI::App* stance = reach->add_subcommand("stance", "Best stance for a grasp (Alg. 5)");
  stance->add_option("map", so->in, "inverse map (HDF5)")->required();
  stance->add_option("--grasp", so->grasp, "x,y,z,roll,pitch,yaw of the tip [m, rad]")->required();
  stance->add_option("--scene", so->scene,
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
    const auto g = parseNumbers(so->grasp, 6, "--grasp");
    if (so->method != "indexed" && so->method != "faithful")
      throw InputError("--method must be indexed or faithful");
    const reach::InverseReachabilityMap irm = reach::loadInverseReachabilityMap(so->in);
    checkRobot(irm.map, so->robot, so->in);
    reach::StanceSelector selector(irm);
    if (!so->scene.empty()) addSceneObjects(so->scene, selector.robot().world());
    reach::StanceParams p;
    p.method =
        so->method == "faithful" ? reach::StanceMethod::Faithful : reach::StanceMethod::Indexed;
    p.roll_pitch_tolerance = so->tolerance;
    p.refine = !so->no_refine;
    if (!so->svg.empty()) checkWritable(so->svg);
    const core::Transform grasp = core::transformFromXyzRpy({g[0], g[1], g[2]}, {g[3], g[4], g[5]});
    const reach::StanceResult s = selector.select(grasp, p);
    std::size_t candidates = 0;
    if (!so->svg.empty()) {
      const auto all = selector.candidates(grasp, p);
      candidates = all.size();
      writeSvg(so->svg, reach::stanceSvg(irm, grasp, all, s));
    }
    nlohmann::json configuration = nlohmann::json::object();
    const core::Model& model = selector.robot().model();
    if (s.found) {
      for (std::size_t k = 1; k < model.bodies.size(); ++k) {
        const core::Body& body = model.bodies[k];
        configuration[body.joint_name] = body.multiplier * s.q[body.variable] + body.offset;
      }
    }
    nlohmann::json out = {{"found", s.found},
                          {"stance", s.found ? nlohmann::json{s.x, s.y, s.yaw} : nlohmann::json()},
                          {"stance_frame", irm.map.stance_frame},
                          {"configuration", configuration},
                          {"manipulability", s.manipulability},
                          {"refined", s.refined},
                          {"position_error_m", s.position_error_m},
                          {"orientation_error_rad", s.orientation_error_rad},
                          {"candidates", s.candidates},
                          {"query_ms", s.query_ms},
                          {"total_ms", s.total_ms}};
    if (!so->svg.empty()) out["floor_candidates"] = candidates;
    if (so->json)
      printJson(out);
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
  CLI::App* eval = reach->add_subcommand(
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
    p.progress = progressBar();
    const reach::EvalResult r = reach::evaluateStanceSelection(selector, p);
    nlohmann::json out = {{"irm_success", r.irm_success},
                          {"irm_refined_success", r.irm_refined_success},
                          {"rm_random_success", r.rm_random_success},
                          {"rm_random_candidates_success", r.rm_random_candidates_success},
                          {"candidates", r.candidates},
                          {"samples", r.samples},
                          {"query_ms_mean", r.query_ms_mean},
                          {"query_ms_p50", r.query_ms_p50},
                          {"query_ms_p99", r.query_ms_p99},
                          {"refined_ms_mean", r.refined_ms_mean},
                          {"refined_ms_p50", r.refined_ms_p50},
                          {"refined_ms_p99", r.refined_ms_p99},
                          {"memory_bytes", irm.memoryBytes()}};
    if (p.faithful) {
      out["irm_faithful_success"] = r.irm_faithful_success;
      out["faithful_query_ms_mean"] = r.faithful_ms_mean;
      out["faithful_query_ms_p99"] = r.faithful_ms_p99;
    }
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

  // ---- info
  struct InfoOptions {
    std::string in;
    bool json = false;
  };
  auto io = std::make_shared<InfoOptions>();
  CLI::App* info = reach->add_subcommand(
      "info", "Check a map file (checksum, version, kind) and print what it holds");
  info->add_option("map", io->in, "forward or inverse map (HDF5)")->required();
  info->add_flag("--json", io->json, "print one JSON object");
  info->footer(
      "Two maps hold the same content exactly when their checksums are equal (the checksum\n"
      "covers every dataset and defining attribute, not the build time).");
  info->callback([io, &context] {
    const std::string kind = reach::mapFileKind(io->in);
    reach::InverseReachabilityMap irm;
    if (kind == "irm")
      irm = reach::loadInverseReachabilityMap(io->in);
    else
      irm.map = reach::loadReachabilityMap(io->in);  // verifies the checksum
    const reach::ReachabilityMap& map = irm.map;
    std::ostringstream steps;
    for (std::size_t i = 0; i < map.joint_names.size(); ++i)
      steps << (i ? "," : "") << map.joint_names[i] << "=" << map.steps[i];
    nlohmann::json out = {{"kind", kind},
                          {"robot", map.robot_name},
                          {"root", map.root},
                          {"tip", map.tip},
                          {"mode", reach::toString(map.mode)},
                          {"stance_frame", map.stance_frame},
                          {"steps", steps.str()},
                          {"voxel_size", map.voxel_size},
                          {"orientation_bin", map.orientation_bin},
                          {"configs_sampled", map.configs_sampled},
                          {"configs_valid", map.configs_valid},
                          {"entries", map.numEntries()},
                          {"voxels", map.numVoxels()},
                          {"memory_bytes", kind == "irm" ? irm.memoryBytes() : map.memoryBytes()},
                          {"build_s", map.build_seconds},
                          {"file_bytes", std::filesystem::file_size(io->in)},
                          {"checksum", hex(reach::mapFileChecksum(io->in))}};
    if (io->json)
      printJson(out);
    else
      std::cout << io->in << ": " << (kind == "irm" ? "inverse" : "forward") << " map of "
                << map.robot_name << " " << map.root << " -> " << map.tip << ", "
                << map.numEntries() << " entries in " << map.numVoxels() << " voxels, checksum "
                << hex(reach::mapFileChecksum(io->in)) << " (verified)\n";
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli
#endif  // MOBIMO_HAS_REACH
