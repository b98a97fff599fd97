#pragma once
// The live imitation loop (`mobimo imitate --listen`): frames from an MXTP receiver through the
// imitation pipeline, one robot configuration per frame. When the stream stalls the last stable
// configuration is held, then blended towards the pipeline's safe stance; the loop ends after
// `max_frames` imitated frames, `stop()` returning true, or `timeout_s` without data.
#include <mobimo/imitation/imitation_pipeline.hpp>
#include <mobimo/imitation/mxtp_udp.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace mobimo::imitation {

struct LiveImitationOptions {
  int64_t max_frames = -1;  ///< stop after this many imitated frames; < 0: no limit
  double stall_ms = 200.0;  ///< [ms] a gap this long without a frame starts a stall
  /// [s] on a stall the last stable pose is held this long, then blended to the stance over the
  /// same time
  double blend_s = 2.0;
  double timeout_s = 10.0;  ///< [s] give up after this long without data (before or after frames)
  /// When the stream carries no reference posture: calibrate on the mean of the first N frames
  /// (the operator holds the T-pose meanwhile; these frames are not imitated and the robot's
  /// configured T-pose is emitted); 0 calibrates on the first frame.
  int calibrate_frames = 0;
  /// After a stall, continue from the pose the robot holds (held or blended towards the stance)
  /// and approach the live pose at the end-effector speed limits (ImitationPipeline::resumeFrom)
  /// instead of jumping to it; false jumps.
  bool blend_on_resume = true;
};

/// One configuration sent to the robot.
struct LiveOutput {
  double time = 0.0;           ///< [s] frame time; during a stall last frame time + gap
  int64_t index = -1;          ///< source sample index; -1 for outputs during a stall
  bool stalled = false;        ///< emitted during a stall (held or blended)
  double blend = 0.0;          ///< 0 = last stable pose held, 1 = stance
  const Eigen::VectorXd* q{};  ///< the configuration, dim model.nq
  bool calibrating = false;    ///< a calibration frame (calibrate_frames): the robot's T-pose
  bool resuming = false;       ///< after a stall, still catching up with the live pose
};

struct LiveImitationResult {
  std::vector<FrameResult> frames;  ///< one per imitated frame
  mxtp::MxtpStats stats;            ///< the receiver's counters at the end
  double rate_hz = 0.0;  ///< stream frame rate (else estimated from time codes and sample counters)
  int64_t stalls = 0;    ///< stalls started
  int64_t held_outputs = 0;                   ///< stall outputs holding the last stable pose
  int64_t blended_outputs = 0;                ///< stall outputs blending towards the stance
  int64_t dropped_frames = 0;                 ///< frames the pipeline rejected (ImitationError)
  std::vector<std::string> dropped_messages;  ///< their errors (first 16)
  bool timed_out = false;                     ///< ended by timeout_s without data
  int64_t calibration_frames = 0;             ///< frames averaged for the calibration
  int64_t resumes = 0;                        ///< stalls the stream recovered from
  int64_t resuming_outputs = 0;               ///< frames emitted while catching up
};

/// Runs the live loop on `receiver` (already bound). The pipeline is started on the first frame
/// (calibrated on it unless the stream's metadata carries a reference). `emit` gets every output
/// (frames and stall outputs); `stop` is polled once per loop (nullptr: never). Throws MocapError
/// when no frame arrives within timeout_s.
LiveImitationResult runLiveImitation(mxtp::Receiver& receiver, ImitationPipeline& pipeline,
                                     const LiveImitationOptions& options,
                                     const std::function<void(const LiveOutput&)>& emit = {},
                                     const std::function<bool()>& stop = {});

}  // namespace mobimo::imitation
