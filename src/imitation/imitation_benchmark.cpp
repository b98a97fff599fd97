#include <mobimo/imitation/imitation_benchmark.hpp>

#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/nearest_reachable.hpp>
#include <mobimo/imitation/imitation_pipeline.hpp>
#include <mobimo/imitation/live_imitation.hpp>
#include <mobimo/imitation/mvnx_reader.hpp>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

namespace mobimo::imitation {
namespace {

namespace fs = std::filesystem;

struct Robot {
  const core::Model& model;
  const core::SemanticDescription& semantic;
  const RobotImitationConfig& config;
};

// The certified joint-limit floors of one run (cm): per frame and limb the distance from the
// mapped target to the nearest tip position over the limb's joint box
// (core::nearestReachablePosition, ~10 ms per limb and frame); no pose does better.
struct Floors {
  double hand_cm = 0.0, foot_cm = 0.0, swing_foot_cm = 0.0;
};

// One pass over a recording; every emitted frame re-checked for stability from scratch. With
// `floors`, also the limbs' certified floors: means over frames and both hands / both feet, and
// over the frames with the human on one leg for its lifted foot (as swing_foot_err_cm).
std::vector<FrameResult> runOnce(const Robot& robot, const ImitationParams& params,
                                 const std::string& file, std::size_t& recheck_failures,
                                 double& rate, std::optional<Floors>* floors) {
  std::unique_ptr<MocapReader> reader = openMocapFile(file);
  const MocapMetadata& metadata = reader->metadata();
  ImitationPipeline pipeline(robot.model, robot.semantic, robot.config, params);
  MocapFrame frame;
  std::optional<MocapFrame> first;
  if (!metadata.reference()) {
    if (!reader->next(frame)) throw ImitationError(file + ": no frames");
    first = frame;
  }
  pipeline.start(metadata, first ? &*first : nullptr);
  core::Data check(robot.model);
  std::vector<FrameResult> results;
  // the limbs' chains for the floor search
  std::vector<core::Chain> limbs;
  std::vector<core::ChainData> limb_data;
  std::vector<core::NearestReachableWorkspace> limb_search;
  if (floors != nullptr)
    for (const LimbConfig& c : robot.config.limbs)
      limbs.emplace_back(robot.model, c.root, c.tip, c.locked);
  for (const core::Chain& limb : limbs) {
    limb_data.emplace_back(limb);
    limb_search.emplace_back(limb);
  }
  core::NearestReachableParams floor_search;
  floor_search.tolerance = 2e-4;
  std::array<double, kLimbCount> floor_sum{};
  double swing_sum = 0.0;
  std::size_t swing_frames = 0;
  const auto step = [&](const MocapFrame& f) {
    results.push_back(pipeline.process(f));
    const Eigen::VectorXd& q = pipeline.configuration();
    core::forwardKinematics(robot.model, check, q);
    if (!checkSupportStability(robot.model, check, pipeline.soles(), results.back().robot_support,
                               params)
             .stable)
      ++recheck_failures;
    std::array<double, kLimbCount> floor{};
    for (std::size_t l = 0; l < limbs.size(); ++l) {
      floor[l] = core::nearestReachablePosition(limbs[l], limb_data[l], limb_search[l],
                                                pipeline.mappedTargets()[l], floor_search)
                     .lower_m;
      floor_sum[l] += floor[l];
    }
    const SupportMode human = results.back().human_support;
    if (!limbs.empty() && human != SupportMode::Double) {
      swing_sum += floor[static_cast<std::size_t>(human == SupportMode::Left ? Limb::RightLeg
                                                                             : Limb::LeftLeg)];
      ++swing_frames;
    }
  };
  if (first) step(*first);
  while (reader->next(frame)) step(frame);
  if (results.empty()) throw ImitationError(file + ": no frames");
  if (floors != nullptr) {
    const double n = 2.0 * static_cast<double>(results.size());
    Floors out;
    out.hand_cm = 100.0 * (floor_sum[0] + floor_sum[1]) / n;
    out.foot_cm = 100.0 * (floor_sum[2] + floor_sum[3]) / n;
    out.swing_foot_cm =
        swing_frames > 0 ? 100.0 * swing_sum / static_cast<double>(swing_frames) : 0.0;
    *floors = out;
  }
  rate = metadata.frame_rate;
  return results;
}

// `repeat` passes; per frame the median wall and CPU time over the passes (the machine's other
// load shows up as outliers in single passes), errors from the first pass (deterministic).
VariantBenchmark benchRecording(const Robot& robot, const ImitationParams& params,
                                const std::string& file, int repeat, bool hand_floor) {
  VariantBenchmark out;
  std::vector<std::vector<FrameResult>> runs;
  double rate = 0.0;
  std::optional<Floors> floors;
  for (int r = 0; r < repeat; ++r)
    runs.push_back(runOnce(robot, params, file, out.recheck_unstable_frames, rate,
                           r == 0 && hand_floor ? &floors : nullptr));
  if (floors) {
    out.hand_floor_cm = floors->hand_cm;
    out.foot_floor_cm = floors->foot_cm;
    out.swing_foot_floor_cm = floors->swing_foot_cm;
  }
  std::vector<FrameResult> merged = runs.front();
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
  out.summary = summarize(merged, rate);
  return out;
}

// The MVNX recording streamed over 127.0.0.1 with 20% loss, 10% reordering, 5% duplicates and
// 5% garbage into the live loop; every output re-checked.
LiveBenchmark benchLive(const Robot& robot, const std::string& file) {
  LiveBenchmark out;
  out.file = fs::path(file).filename().string();
  ImitationPipeline pipeline(robot.model, robot.semantic, robot.config);
  mxtp::ReceiverOptions ro;
  ro.host = "127.0.0.1";
  ro.port = 0;
  mxtp::Receiver receiver(ro);
  out.faults.loss = 0.2;
  out.faults.reorder = 0.1;
  out.faults.duplicate = 0.05;
  out.faults.garbage = 0.05;
  out.faults.seed = 2026;
  std::string sender_error;
  // read before streaming, so that the stream starts within the receiver's timeout
  MvnxReader reader(file);
  std::vector<MocapFrame> frames;
  for (MocapFrame f; reader.next(f);) frames.push_back(f);
  std::thread sender_thread([&] {
    try {
      mxtp::SenderOptions so;
      so.host = "127.0.0.1";
      so.port = receiver.port();
      so.rate_hz = 240.0;
      mxtp::Sender sender(so);
      sender.sendMetadata(reader.metadata());
      for (std::size_t k = 0; k < frames.size(); ++k) {
        sender.setFaults(k == 0 || k + 1 == frames.size() ? mxtp::FaultInjection{} : out.faults);
        sender.send(frames[k]);
      }
      sender.flush();
      out.sent = sender.stats();
    } catch (const std::exception& e) {
      sender_error = e.what();
    }
  });
  LiveImitationOptions options;
  options.stall_ms = 60.0;
  options.blend_s = 0.25;
  options.timeout_s = 0.8;
  std::vector<Eigen::VectorXd> qs;
  std::vector<bool> stalled;
  LiveImitationResult result;
  try {
    result = runLiveImitation(receiver, pipeline, options, [&](const LiveOutput& output) {
      qs.push_back(*output.q);
      stalled.push_back(output.stalled);
    });
  } catch (const MocapError& e) {
    sender_thread.join();
    throw ImitationError(file + ": live run: " + e.what() +
                         (sender_error.empty() ? "" : " (sender: " + sender_error + ")"));
  }
  sender_thread.join();
  if (!sender_error.empty()) throw ImitationError(file + ": " + sender_error);
  // every output re-checked from scratch: frames in their robot support mode, stall outputs
  // (held and blended poses) in double support
  core::Data check(robot.model);
  std::size_t frame_output = 0;
  for (std::size_t i = 0; i < qs.size(); ++i) {
    const SupportMode mode = stalled[i] || frame_output >= result.frames.size()
                                 ? SupportMode::Double
                                 : result.frames[frame_output++].robot_support;
    core::forwardKinematics(robot.model, check, qs[i]);
    if (!checkSupportStability(robot.model, check, pipeline.soles(), mode, pipeline.params())
             .stable)
      ++out.recheck_unstable_outputs;
  }
  out.summary = summarize(result.frames, result.rate_hz);
  out.received = result.stats;
  out.stalls = result.stalls;
  out.outputs = qs.size();
  out.dropped_frames = result.dropped_frames;
  return out;
}

bool stable(const VariantBenchmark& v) {
  return v.summary.unstable_frames == 0;
}

}  // namespace

bool ImitationBenchmark::passed() const {
  for (const RecordingBenchmark& r : recordings)
    if (!stable(r.improved) || r.improved.recheck_unstable_frames != 0 ||
        !stable(r.frame_by_frame) || !stable(r.seed))
      return false;
  return !live || (live->summary.unstable_frames == 0 && live->recheck_unstable_outputs == 0);
}

std::vector<std::string> benchmarkRecordings(const std::string& dir) {
  if (!fs::is_directory(dir)) throw ImitationError(dir + ": not a directory");
  std::vector<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".mvnx" || ext == ".bvh"))
      files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw ImitationError(dir + ": no .mvnx or .bvh recordings");
  return files;
}

ImitationBenchmark benchmark(const core::Model& model, const core::SemanticDescription& semantic,
                             const RobotImitationConfig& config, const BenchmarkOptions& options) {
  if (options.repeat < 1) throw ImitationError("--repeat must be at least 1");
  const std::vector<std::string> files = benchmarkRecordings(options.data_dir);
  const Robot robot{model, semantic, config};
  ImitationBenchmark out;
  out.data_dir = options.data_dir;
  out.repeat = options.repeat;
  for (const std::string& file : files) {
    if (options.on_recording) options.on_recording(file);
    RecordingBenchmark entry;
    entry.file = fs::path(file).filename().string();
    entry.improved =
        benchRecording(robot, ImitationParams{}, file, options.repeat, options.hand_floor);
    entry.frame_by_frame =
        benchRecording(robot, ImitationParams::frameByFrame(), file, options.repeat, false);
    entry.seed = benchRecording(robot, ImitationParams::faithful(), file, options.repeat, false);
    out.recordings.push_back(std::move(entry));
  }
  if (options.live) {
    // the largest MVNX recording (MXTP carries MVN segments)
    std::string mvnx;
    for (const std::string& f : files)
      if (fs::path(f).extension() == ".mvnx" &&
          (mvnx.empty() || fs::file_size(f) > fs::file_size(mvnx)))
        mvnx = f;
    if (!mvnx.empty()) out.live = benchLive(robot, mvnx);
  }
  return out;
}

}  // namespace mobimo::imitation
