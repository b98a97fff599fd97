#pragma once
// The imitation benchmark (`mobimo bench imitation`, the bindings, the web server): the pipeline
// on every recording (.mvnx, .bvh) of a folder in three variants (improved = ImitationParams{},
// frame_by_frame = frameByFrame(), seed = faithful()), every emitted frame re-checked for
// static stability from scratch, the hands' certified joint-limit floor, and one live run of
// the largest MVNX recording streamed over loopback MXTP with injected faults.
//
//   const imitation::ImitationBenchmark b = imitation::benchmark(model, semantic, config, {dir});
//   std::cout << imitation::toJson(b).dump(2);   // imitation_json.hpp
#include <mobimo/core/model.hpp>
#include <mobimo/core/semantic.hpp>
#include <mobimo/imitation/imitation_config.hpp>
#include <mobimo/imitation/imitation_summary.hpp>
#include <mobimo/imitation/mxtp_protocol.hpp>
#include <mobimo/imitation/mxtp_udp.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace mobimo::imitation {

struct BenchmarkOptions {
  std::string data_dir;  ///< folder of recordings (every .mvnx and .bvh in it, sorted)
  int repeat = 3;        ///< passes per recording and variant; timings are per-frame medians
  bool live = true;      ///< the fault-injected live run
  /// The limbs' certified joint-limit floors of the improved variant (a branch-and-bound search
  /// per limb and frame: ~40 s for 1000 frames).
  bool hand_floor = true;
  /// Called with each recording's path before it runs (progress on a terminal).
  std::function<void(const std::string& file)> on_recording;
};

/// One variant on one recording.
struct VariantBenchmark {
  /// Per frame the median wall and CPU time over the passes, errors from the first pass (the
  /// pipeline is deterministic).
  ImitationSummary summary;
  std::size_t recheck_unstable_frames = 0;  ///< over all passes, checked from scratch
  /// Mean over frames and both arms of the distance from the mapped target to the nearest tip
  /// position over the arm's joint limits [cm] (improved variant, when asked for).
  std::optional<double> hand_floor_cm;
  /// The same for the feet (the leg chains), over both feet, and over the lifted foot in the
  /// frames with the human on one leg (beside swing_foot_err_cm) [cm].
  std::optional<double> foot_floor_cm, swing_foot_floor_cm;
};

struct RecordingBenchmark {
  std::string file;  ///< file name (no folder)
  VariantBenchmark improved, frame_by_frame, seed;
};

/// The live run: MXTP over 127.0.0.1 at 240 Hz into runLiveImitation().
struct LiveBenchmark {
  std::string file;             ///< file name of the streamed recording
  mxtp::FaultInjection faults;  ///< injected on every frame but the first and the last
  mxtp::SenderStats sent;       ///< what the sender did
  mxtp::MxtpStats received;     ///< what the receiver saw
  ImitationSummary summary;     ///< of the imitated frames
  std::int64_t stalls = 0;      ///< stall episodes of the live loop
  std::size_t outputs = 0;      ///< configurations emitted (frames, held and blended poses)
  std::size_t recheck_unstable_outputs = 0;  ///< of them, failing a check from scratch
  std::int64_t dropped_frames = 0;           ///< frames the pipeline rejected
};

struct ImitationBenchmark {
  std::string data_dir;
  int repeat = 0;
  std::vector<RecordingBenchmark> recordings;
  std::optional<LiveBenchmark> live;
  /// Every emitted frame of every variant and the live run stable (also from scratch).
  bool passed() const;
};

/// The .mvnx and .bvh files of `dir`, sorted; throws ImitationError when `dir` is not a folder
/// or holds none.
std::vector<std::string> benchmarkRecordings(const std::string& dir);

/// Runs the benchmark; throws ImitationError (or MocapError from a reader) naming the input on
/// a bad folder, recording or option (repeat < 1).
ImitationBenchmark benchmark(const core::Model& model, const core::SemanticDescription& semantic,
                             const RobotImitationConfig& config, const BenchmarkOptions& options);

}  // namespace mobimo::imitation
