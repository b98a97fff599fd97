// mobimo bench imitation: imitation::benchmark() (imitation/imitation_benchmark.hpp) on the
// shared recordings; parses, calls, prints.
#if defined(MOBIMO_HAS_IMITATION) && defined(MOBIMO_HAS_IMITATE_COMMAND)
#include "cli.hpp"

#include <mobimo/core/model.hpp>
#include <mobimo/core/semantic.hpp>
#include <mobimo/imitation/imitation_benchmark.hpp>
#include <mobimo/imitation/imitation_config.hpp>
#include <mobimo/imitation/imitation_json.hpp>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

namespace mobimo::cli {

namespace {

namespace im = mobimo::imitation;
namespace fs = std::filesystem;

struct BenchImitationOptions {
  std::string robot = "models/nao.urdf";
  std::string config;
  im::BenchmarkOptions bench;
  bool no_live = false;
  bool no_floor = false;
  bool json = false;
};

// The shared recordings: $MOBIMO_SHARED_DIR/data/mocap, ../shared/data/mocap from the working
// directory, or beside the checkout of this executable (build/bin/mobimo -> ../../../shared).
std::string defaultDataDir() {
  std::vector<fs::path> candidates;
  if (const char* shared = std::getenv("MOBIMO_SHARED_DIR"))
    candidates.push_back(fs::path(shared) / "data" / "mocap");
  candidates.push_back(fs::path("..") / "shared" / "data" / "mocap");
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    candidates.push_back(exe.parent_path() / ".." / ".." / ".." / "shared" / "data" / "mocap");
  for (const fs::path& p : candidates)
    if (fs::is_directory(p, ec)) return p.lexically_normal().string();
  return {};
}

void printTable(const nlohmann::json& out) {
  std::printf("%-28s %6s %8s %8s %8s %8s %8s %8s %8s %6s %6s\n", "recording", "frames", "cpu_mean",
              "cpu_p99", "cpu_max", "hand_cm", "floor_cm", "foot_cm", "hand_rch", "unstab", "held");
  for (const nlohmann::json& r : out["recordings"])
    for (const char* variant : {"", "frame_by_frame", "seed"}) {
      const nlohmann::json& v = *variant ? r[variant] : r;
      const std::string name =
          r["file"].get<std::string>() + (*variant == 0                    ? ""
                                          : std::string(variant) == "seed" ? " (seed)"
                                                                           : " (fbf)");
      std::printf("%-28s %6d %8.3f %8.3f %8.3f %8.2f %8.2f %8.2f %8.2f %6d %6d\n", name.c_str(),
                  v["frames"].get<int>(), v["cpu_mean_ms"].get<double>(),
                  v["cpu_p99_ms"].get<double>(), v["cpu_max_ms"].get<double>(),
                  v["hand_err_cm"].get<double>(), r.value("hand_floor_cm", -1.0),
                  v["foot_err_cm"].get<double>(), v["hand_err_reachable_cm"].get<double>(),
                  v["unstable_frames"].get<int>(), v["held_frames"].get<int>());
    }
  if (out.contains("live"))
    std::printf(
        "live (20%% loss, 10%% reorder, 5%% dup, 5%% garbage): %d frames, p99 %.3f ms "
        "(cpu %.3f), unstable %d\n",
        out["live"]["frames"].get<int>(), out["live"]["p99_ms"].get<double>(),
        out["live"]["cpu_p99_ms"].get<double>(), out["live"]["unstable_frames"].get<int>());
}

int runBenchImitation(BenchImitationOptions o) {
  if (o.bench.repeat < 1) throw InputError("--repeat must be at least 1");
  if (o.bench.data_dir.empty()) o.bench.data_dir = defaultDataDir();
  if (o.bench.data_dir.empty())
    throw InputError("bench imitation: no shared mocap folder found; give --data DIR");
  o.bench.live = !o.no_live;
  o.bench.hand_floor = !o.no_floor;
  if (isatty(STDERR_FILENO))
    o.bench.on_recording = [](const std::string& file) {
      std::fprintf(stderr, "bench imitation: %s\n", file.c_str());
    };
  const std::string config = o.config.empty()
                                 ? (fs::path(o.robot).parent_path() / ".." / "config" / "robots" /
                                    (fs::path(o.robot).stem().string() + "_imitation.yaml"))
                                       .lexically_normal()
                                       .string()
                                 : o.config;
  const core::Model model = core::buildModelFromUrdfFile(o.robot);
  const core::SemanticDescription semantic = core::loadSemanticDescriptionFor(o.robot);
  const im::RobotImitationConfig robot_config = im::loadRobotImitationConfig(config);
  im::ImitationBenchmark result;
  try {
    result = im::benchmark(model, semantic, robot_config, o.bench);
  } catch (const im::ImitationError& e) {
    throw InputError(e.what());
  }
  nlohmann::json out = im::toJson(result);
  out["robot"] = o.robot;
  if (o.json)
    printJson(out);
  else
    printTable(out);
  return result.passed() ? 0 : 1;
}

}  // namespace

void addBenchImitationCommand(CLI::App& app, Context& context) {
  CLI::App* bench = app.get_subcommand("bench");
  auto options = std::make_shared<BenchImitationOptions>();
  CLI::App* cmd = bench->add_subcommand(
      "imitation",
      "The imitation pipeline on every recording (.mvnx, .bvh) of a folder, improved,\n"
      "frame-by-frame and seed variants, plus a live run over loopback with 20% loss, 10% "
      "reordering, 5% duplicates and\n"
      "5% garbage. Per recording the `mobimo imitate --json` fields; exit 1 on an unstable frame.\n"
      "Example: mobimo bench imitation --json");
  cmd->add_option("--data", options->bench.data_dir,
                  "folder of recordings (default: the shared mocap folder, "
                  "$MOBIMO_SHARED_DIR/data/mocap or ../shared/data/mocap)");
  cmd->add_option("--robot", options->robot, "URDF of the robot (SRDF beside it)")
      ->capture_default_str();
  cmd->add_option("--config", options->config,
                  "robot imitation config (default: config/robots/<robot>_imitation.yaml)");
  cmd->add_option("--repeat", options->bench.repeat,
                  "passes per recording and variant; timings are per-frame medians")
      ->capture_default_str();
  cmd->add_flag("--no-live", options->no_live, "skip the fault-injected live run");
  cmd->add_flag("--no-floor", options->no_floor,
                "skip the hands' certified joint-limit floor (hand_floor_cm, a branch-and-bound "
                "search per hand and frame: ~20 s for 1000 frames)");
  cmd->add_flag("--json", options->json, "print one JSON object");
  cmd->callback([options, &context] { context.exit_code = runBenchImitation(*options); });
}

}  // namespace mobimo::cli
#endif
