// mobimo reach build|invert|info: reachability maps and inverse maps (seed Algs. 3, 4); the
// stance queries (stance, eval) are in reach_stance_command.cpp.
#ifdef MOBIMO_HAS_REACH
#include "cli.hpp"
#include "cli_options.hpp"
#include "mpi_session.hpp"

#include <mobimo/reach/map_io.hpp>
#include <mobimo/reach/map_svg.hpp>
#include <mobimo/reach/reach_report.hpp>
#include <mobimo/reach/sharded_build.hpp>

#include <chrono>
#include <memory>

namespace mobimo::cli {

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
    p.mode = reach::reachModeFromString(b->mode);  // std::invalid_argument: exit code 2
    p.steps = reach::parseStepSpec(b->step);
    p.voxel_size = b->voxel;
    p.orientation_bin = b->faithful ? 0.0 : (b->orientation_bin > 0 ? b->orientation_bin : 0.3);
    p.stability_margin = b->margin;
    p.self_collision = !b->no_collision;
    p.swing_sole = b->swing_sole;
    p.stance_frame = b->stance_frame;
    const auto offset = parseNumberList(b->offset, 3, "--swing-offset");
    p.swing_offset.translation = Eigen::Vector3d(offset[0], offset[1], offset[2]);
    p.locked = b->lock == "auto"
                   ? reach::tipJointToLock(core::buildModelFromUrdfFile(b->robot), b->tip)
                   : splitNameList(b->lock);
    reach::SectionSvgParams svg;
    try {
      svg.color = reach::svgColorFromString(b->svg_color);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--svg-color: ") + e.what());
    }
    svg.horizontal_z = parseOptionalNumber(b->svg_z, "--svg-z");
    svg.vertical_y = parseOptionalNumber(b->svg_y, "--svg-y");
    checkWritable(b->out);  // on every rank: a failure must not leave the others waiting
    if (!b->svg.empty()) checkWritable(b->svg);
    if (mpi.isRoot()) p.progress = terminalProgressBar();
    p.shard_index = mpi.rank();
    p.shard_count = mpi.size();
    reach::ReachabilityMap map = reach::buildReachabilityMap(b->robot, p);
    if (mpi.size() > 1) {
      const std::vector<std::string> parts = mpi.gatherToRoot(reach::serializeShard(map));
      if (!mpi.isRoot()) {
        context.exit_code = 0;
        return;
      }
      map = reach::mergeSerializedShards(parts, map);
      map.build_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    reach::saveReachabilityMap(map, b->out);
    if (!b->svg.empty()) writeTextFile(b->svg, reach::reachabilityMapSvg(map, svg), "picture");
    const nlohmann::json out = reach::buildJson(map, b->out, mpi.size());
    if (b->json)
      printJson(out);
    else
      std::cout << "map " << b->out << ": " << map.configs_valid << " valid of "
                << map.configs_sampled << " sampled, " << map.numVoxels() << " voxels, "
                << map.numEntries() << " entries, " << map.build_seconds << " s, "
                << out["file_bytes"] << " bytes\n";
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
    const nlohmann::json out = reach::invertJson(
        irm, iv->out, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (iv->json)
      printJson(out);
    else
      std::cout << "inverse map " << iv->out << ": " << irm.numVoxels() << " voxels, "
                << irm.map.numEntries() << " configurations, " << irm.memoryBytes()
                << " bytes in memory\n";
    context.exit_code = 0;
  });

  addReachStanceCommands(*reach, context);  // stance, eval (reach_stance_command.cpp)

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
    const reach::MapFileInfo map = reach::describeMapFile(io->in);
    if (io->json)
      printJson(reach::toJson(map));
    else
      std::cout << io->in << ": " << (map.kind == "irm" ? "inverse" : "forward") << " map of "
                << map.robot << " " << map.root << " -> " << map.tip << ", " << map.entries
                << " entries in " << map.voxels << " voxels, checksum "
                << reach::checksumHex(map.checksum) << " (verified)\n";
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli
#endif  // MOBIMO_HAS_REACH
