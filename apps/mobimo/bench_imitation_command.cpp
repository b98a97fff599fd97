// mobimo bench imitation: the imitation pipeline on every shared recording (improved,
// frame-by-frame and seed variants) plus one fault-injected live run over loopback; the issue's
// benchmark JSON.
#if defined(MOBIMO_HAS_IMITATION) && defined(MOBIMO_HAS_IMITATE_COMMAND)
#include "cli.hpp"
#include "imitation_json.hpp"

#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/model.hpp>
#include <mobimo/core/nearest_reachable.hpp>
#include <mobimo/core/semantic.hpp>
#include <mobimo/imitation/imitation_config.hpp>
#include <mobimo/imitation/imitation_pipeline.hpp>
#include <mobimo/imitation/live_imitation.hpp>
#include <mobimo/imitation/mvnx_reader.hpp>
#include <mobimo/imitation/mxtp_udp.hpp>

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

namespace mobimo::cli {

namespace {

namespace im = mobimo::imitation;
namespace fs = std::filesystem;

struct BenchImitationOptions {
  std::string data;
  std::string robot = "models/nao.urdf";
  std::string config;
  int repeat = 3;
  bool no_live = false;
  bool no_floor = false;
  bool json = false;
};

struct Robot {
  core::Model model;
  core::SemanticDescription semantic;
  im::RobotImitationConfig config;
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

std::vector<std::string> recordingsIn(const std::string& dir) {
  std::vector<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".mvnx" || ext == ".bvh"))
      files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The hands' certified joint-limit floor of one pass (optional, ~10 ms per hand and frame): the
// mean over frames and both arms of the nearest reachable point's distance to the mapped target
// (core::nearestReachablePosition); no pose does better.
struct PassAnalysis {
  bool floor = false;          ///< compute the hands' floor (in)
  double hand_floor_cm = 0.0;  ///< mean certified lower bound [cm]
};

// One pass over a recording; frames re-checked for stability from scratch by the caller.
std::vector<im::FrameResult> runOnce(const Robot& robot, const im::ImitationParams& params,
                                     const std::string& file, std::size_t& recheck_failures,
                                     double& rate, PassAnalysis* analysis = nullptr) {
  std::unique_ptr<im::MocapReader> reader = im::openMocapFile(file);
  const im::MocapMetadata& metadata = reader->metadata();
  im::ImitationPipeline pipeline(robot.model, robot.semantic, robot.config, params);
  im::MocapFrame frame;
  std::optional<im::MocapFrame> first;
  if (!metadata.reference()) {
    if (!reader->next(frame)) throw InputError(file + ": no frames");
    first = frame;
  }
  pipeline.start(metadata, first ? &*first : nullptr);
  core::Data check(robot.model);
  std::vector<im::FrameResult> results;
  // the arms' chains for the floor search
  std::vector<core::Chain> arms;
  std::vector<core::ChainData> arm_data;
  std::vector<core::NearestReachableWorkspace> arm_search;
  if (analysis != nullptr && analysis->floor)
    for (const im::Limb limb : {im::Limb::LeftArm, im::Limb::RightArm}) {
      const im::LimbConfig& c = robot.config.limbs[static_cast<std::size_t>(limb)];
      arms.emplace_back(robot.model, c.root, c.tip, c.locked);
    }
  for (const core::Chain& arm : arms) {
    arm_data.emplace_back(arm);
    arm_search.emplace_back(arm);
  }
  core::NearestReachableParams floor_search;
  floor_search.tolerance = 2e-4;
  double floor_sum = 0.0;
  const auto step = [&](const im::MocapFrame& f) {
    results.push_back(pipeline.process(f));
    const Eigen::VectorXd& q = pipeline.configuration();
    core::forwardKinematics(robot.model, check, q);
    if (!im::checkSupportStability(robot.model, check, pipeline.soles(),
                                   results.back().robot_support, params)
             .stable)
      ++recheck_failures;
    if (analysis == nullptr) return;
    for (std::size_t a = 0; a < arms.size(); ++a)
      floor_sum += core::nearestReachablePosition(arms[a], arm_data[a], arm_search[a],
                                                  pipeline.mappedTargets()[a], floor_search)
                       .lower_m;
  };
  if (first) step(*first);
  while (reader->next(frame)) step(frame);
  if (results.empty()) throw InputError(file + ": no frames");
  if (analysis != nullptr && analysis->floor)
    analysis->hand_floor_cm = 100.0 * floor_sum / (2.0 * static_cast<double>(results.size()));
  rate = metadata.frame_rate;
  return results;
}

// `repeat` passes; per frame the median wall and CPU time over the passes (the machine's other
// load shows up as outliers in single passes), errors from the first pass (deterministic).
nlohmann::json benchRecording(const Robot& robot, const im::ImitationParams& params,
                              const std::string& file, int repeat, bool floor) {
  std::vector<std::vector<im::FrameResult>> runs;
  std::size_t recheck_failures = 0;
  double rate = 0.0;
  PassAnalysis analysis;
  analysis.floor = floor;
  for (int r = 0; r < repeat; ++r)
    runs.push_back(
        runOnce(robot, params, file, recheck_failures, rate, r == 0 ? &analysis : nullptr));
  std::vector<im::FrameResult> merged = runs.front();
  std::vector<double> wall(runs.size()), cpu(runs.size());
  for (std::size_t k = 0; k < merged.size(); ++k) {
    for (std::size_t r = 0; r < runs.size(); ++r) {
      wall[r] = runs[r][k].total_ms;
      cpu[r] = runs[r][k].cpu_ms;
    }
    const auto mid = static_cast<std::ptrdiff_t>(runs.size() / 2);
    std::nth_element(wall.begin(), wall.begin() + mid, wall.end());
    std::nth_element(cpu.begin(), cpu.begin() + mid, cpu.end());
    merged[k].total_ms = wall[static_cast<std::size_t>(mid)];
    merged[k].cpu_ms = cpu[static_cast<std::size_t>(mid)];
  }
  nlohmann::json out = imitationSummaryJson(im::summarize(merged, rate));
  out.erase("error_definitions");
  out["recheck_unstable_frames"] = recheck_failures;
  if (floor) out["hand_floor_cm"] = analysis.hand_floor_cm;
  return out;
}

// The first MVNX recording streamed over 127.0.0.1 with 20% loss, 10% reordering, 5% duplicates
// and 5% garbage into the live loop; every output re-checked.
nlohmann::json benchLive(const Robot& robot, const std::string& file) {
  namespace mx = im::mxtp;
  im::ImitationPipeline pipeline(robot.model, robot.semantic, robot.config);
  mx::ReceiverOptions ro;
  ro.host = "127.0.0.1";
  ro.port = 0;
  mx::Receiver receiver(ro);
  mx::FaultInjection faults;
  faults.loss = 0.2;
  faults.reorder = 0.1;
  faults.duplicate = 0.05;
  faults.garbage = 0.05;
  faults.seed = 2026;
  mx::SenderStats sent;
  std::string sender_error;
  // read before streaming, so that the stream starts within the receiver's timeout
  im::MvnxReader reader(file);
  std::vector<im::MocapFrame> frames;
  for (im::MocapFrame f; reader.next(f);) frames.push_back(f);
  std::thread sender_thread([&] {
    try {
      mx::SenderOptions so;
      so.host = "127.0.0.1";
      so.port = receiver.port();
      so.rate_hz = 240.0;
      mx::Sender sender(so);
      sender.sendMetadata(reader.metadata());
      for (std::size_t k = 0; k < frames.size(); ++k) {
        sender.setFaults(k == 0 || k + 1 == frames.size() ? mx::FaultInjection{} : faults);
        sender.send(frames[k]);
      }
      sender.flush();
      sent = sender.stats();
    } catch (const std::exception& e) {
      sender_error = e.what();
    }
  });
  im::LiveImitationOptions options;
  options.stall_ms = 60.0;
  options.blend_s = 0.25;
  options.timeout_s = 0.8;
  std::vector<Eigen::VectorXd> qs;
  std::vector<bool> stalled;
  im::LiveImitationResult result;
  try {
    result = im::runLiveImitation(receiver, pipeline, options, [&](const im::LiveOutput& out) {
      qs.push_back(*out.q);
      stalled.push_back(out.stalled);
    });
  } catch (const im::MocapError& e) {
    sender_thread.join();
    throw InputError(file + ": live run: " + e.what() +
                     (sender_error.empty() ? "" : " (sender: " + sender_error + ")"));
  }
  sender_thread.join();
  if (!sender_error.empty()) throw InputError(file + ": " + sender_error);
  // every output re-checked from scratch: frames in their robot support mode, stall outputs
  // (held and blended poses) in double support
  core::Data check(robot.model);
  std::size_t unstable_outputs = 0, frame_output = 0;
  for (std::size_t i = 0; i < qs.size(); ++i) {
    const im::SupportMode mode = stalled[i] || frame_output >= result.frames.size()
                                     ? im::SupportMode::Double
                                     : result.frames[frame_output++].robot_support;
    core::forwardKinematics(robot.model, check, qs[i]);
    if (!im::checkSupportStability(robot.model, check, pipeline.soles(), mode, pipeline.params())
             .stable)
      ++unstable_outputs;
  }
  nlohmann::json out = imitationSummaryJson(im::summarize(result.frames, result.rate_hz));
  out.erase("error_definitions");
  out["file"] = fs::path(file).filename().string();
  out["faults"] = {{"loss", faults.loss},
                   {"reorder", faults.reorder},
                   {"duplicate", faults.duplicate},
                   {"garbage", faults.garbage}};
  out["sent"] = {
      {"frames", sent.frames},       {"datagrams", sent.datagrams},   {"lost", sent.lost},
      {"reordered", sent.reordered}, {"duplicated", sent.duplicated}, {"garbage", sent.garbage}};
  out["packets"] = result.stats.packets;
  out["lost"] = result.stats.lost;
  out["reordered"] = result.stats.reordered;
  out["duplicated"] = result.stats.duplicated;
  out["malformed"] = result.stats.malformed;
  out["stalls"] = result.stalls;
  out["outputs"] = qs.size();
  out["recheck_unstable_outputs"] = unstable_outputs;
  out["dropped_frames"] = result.dropped_frames;
  return out;
}

int runBenchImitation(const BenchImitationOptions& o) {
  if (o.repeat < 1) throw InputError("--repeat must be at least 1");
  const std::string dir = o.data.empty() ? defaultDataDir() : o.data;
  if (dir.empty())
    throw InputError("bench imitation: no shared mocap folder found; give --data DIR");
  if (!fs::is_directory(dir)) throw InputError(dir + ": not a directory");
  const std::vector<std::string> files = recordingsIn(dir);
  if (files.empty()) throw InputError(dir + ": no .mvnx or .bvh recordings");
  Robot robot{core::buildModelFromUrdfFile(o.robot), core::loadSemanticDescriptionFor(o.robot), {}};
  const std::string config = o.config.empty()
                                 ? (fs::path(o.robot).parent_path() / ".." / "config" / "robots" /
                                    (fs::path(o.robot).stem().string() + "_imitation.yaml"))
                                       .lexically_normal()
                                       .string()
                                 : o.config;
  robot.config = im::loadRobotImitationConfig(config);
  nlohmann::json recordings = nlohmann::json::array();
  bool ok = true;
  for (const std::string& file : files) {
    if (isatty(STDERR_FILENO)) std::cerr << "bench imitation: " << file << std::endl;
    nlohmann::json entry = {{"file", fs::path(file).filename().string()}};
    nlohmann::json improved =
        benchRecording(robot, im::ImitationParams{}, file, o.repeat, !o.no_floor);
    for (const auto& [key, value] : improved.items()) entry[key] = value;
    entry["variant"] = "improved";
    entry["frame_by_frame"] =
        benchRecording(robot, im::ImitationParams::frameByFrame(), file, o.repeat, false);
    entry["frame_by_frame"]["variant"] = "frame_by_frame";
    entry["seed"] = benchRecording(robot, im::ImitationParams::faithful(), file, o.repeat, false);
    entry["seed"]["variant"] = "seed";
    ok = ok && entry["unstable_frames"] == 0 && entry["recheck_unstable_frames"] == 0 &&
         entry["frame_by_frame"]["unstable_frames"] == 0 && entry["seed"]["unstable_frames"] == 0;
    recordings.push_back(entry);
  }
  nlohmann::json out = {
      {"data", dir}, {"robot", o.robot}, {"repeat", o.repeat}, {"recordings", recordings}};
  out["timing"] =
      "per frame: median over `repeat` passes of wall-clock (mean_ms, p50_ms, p99_ms, max_ms) "
      "and thread CPU time (cpu_*); one core";
  out["error_definitions"] = imitationSummaryJson(im::ImitationSummary{})["error_definitions"];
  out["error_definitions"]["variant"] =
      "improved: ImitationParams{} (capture-point stepping with planted feet, LM finish for "
      "arms, LM foot IK, workspace clamp, leg levelling, the foot that missed sets the support "
      "plane, retry from the last stable legs, gentle touch-down, hand speed limit in single "
      "support only); frame_by_frame: ImitationParams::frameByFrame() (the same with the seed's "
      "frame-by-frame offset control and Eq. 2.12 lean, early single-support entry); seed: "
      "ImitationParams::faithful()";
  out["error_definitions"]["hand_floor_cm"] =
      "certified joint-limit floor of hand_err_cm: mean over frames and both arms of the "
      "distance from the mapped target to the nearest tip position over the arm's joint limits "
      "(branch and bound, lower bounds within 0.02 cm); no pose does better";
  if (!o.no_live) {
    // the largest MVNX recording (MXTP carries MVN segments)
    std::string mvnx;
    for (const std::string& f : files)
      if (fs::path(f).extension() == ".mvnx" &&
          (mvnx.empty() || fs::file_size(f) > fs::file_size(mvnx)))
        mvnx = f;
    if (!mvnx.empty()) {
      out["live"] = benchLive(robot, mvnx);
      ok =
          ok && out["live"]["unstable_frames"] == 0 && out["live"]["recheck_unstable_outputs"] == 0;
    }
  }
  if (o.json) {
    printJson(out);
  } else {
    std::printf("%-28s %6s %8s %8s %8s %8s %8s %8s %8s %6s %6s\n", "recording", "frames",
                "cpu_mean", "cpu_p99", "cpu_max", "hand_cm", "floor_cm", "foot_cm", "hand_rch",
                "unstab", "held");
    for (const nlohmann::json& r : out["recordings"])
      for (const nlohmann::json* v : {&r, &r["frame_by_frame"], &r["seed"]})
        std::printf("%-28s %6d %8.3f %8.3f %8.3f %8.2f %8.2f %8.2f %8.2f %6d %6d\n",
                    (r["file"].get<std::string>() + (v == &r                     ? ""
                                                     : v == &r["frame_by_frame"] ? " (fbf)"
                                                                                 : " (seed)"))
                        .c_str(),
                    (*v)["frames"].get<int>(), (*v)["cpu_mean_ms"].get<double>(),
                    (*v)["cpu_p99_ms"].get<double>(), (*v)["cpu_max_ms"].get<double>(),
                    (*v)["hand_err_cm"].get<double>(), r.value("hand_floor_cm", -1.0),
                    (*v)["foot_err_cm"].get<double>(), (*v)["hand_err_reachable_cm"].get<double>(),
                    (*v)["unstable_frames"].get<int>(), (*v)["held_frames"].get<int>());
    if (out.contains("live"))
      std::printf(
          "live (20%% loss, 10%% reorder, 5%% dup, 5%% garbage): %d frames, p99 %.3f ms "
          "(cpu %.3f), unstable %d\n",
          out["live"]["frames"].get<int>(), out["live"]["p99_ms"].get<double>(),
          out["live"]["cpu_p99_ms"].get<double>(), out["live"]["unstable_frames"].get<int>());
  }
  return ok ? 0 : 1;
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
  cmd->add_option("--data", options->data,
                  "folder of recordings (default: the shared mocap folder, "
                  "$MOBIMO_SHARED_DIR/data/mocap or ../shared/data/mocap)");
  cmd->add_option("--robot", options->robot, "URDF of the robot (SRDF beside it)")
      ->capture_default_str();
  cmd->add_option("--config", options->config,
                  "robot imitation config (default: config/robots/<robot>_imitation.yaml)");
  cmd->add_option("--repeat", options->repeat,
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
