#include <mobimo/imitation/live_imitation.hpp>

#include <algorithm>
#include <chrono>

namespace mobimo::imitation {
namespace {

// Mean of calibration frames: positions and centre of mass averaged, orientations by the
// normalized sum of sign-aligned quaternions (accurate for the small spread of a held pose).
MocapFrame meanFrame(const std::vector<MocapFrame>& frames) {
  MocapFrame mean = frames.back();
  mean.type = "tpose";
  const double n = static_cast<double>(frames.size());
  for (size_t s = 0; s < mean.segments.size(); ++s) {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Vector4d quaternion = Eigen::Vector4d::Zero();
    const Eigen::Vector4d first = frames.front().segments[s].orientation.coeffs();
    for (const MocapFrame& f : frames) {
      position += f.segments[s].position;
      const Eigen::Vector4d c = f.segments[s].orientation.coeffs();
      quaternion += c.dot(first) < 0.0 ? Eigen::Vector4d(-c) : c;
    }
    mean.segments[s].position = position / n;
    if (quaternion.norm() > 1e-12)
      mean.segments[s].orientation = Eigen::Quaterniond(quaternion.normalized());
  }
  if (std::all_of(frames.begin(), frames.end(),
                  [](const MocapFrame& f) { return f.center_of_mass.has_value(); })) {
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    for (const MocapFrame& f : frames) com += *f.center_of_mass;
    mean.center_of_mass = com / n;
  }
  return mean;
}

}  // namespace

LiveImitationResult runLiveImitation(mxtp::Receiver& receiver, ImitationPipeline& pipeline,
                                     const LiveImitationOptions& options,
                                     const std::function<void(const LiveOutput&)>& emit,
                                     const std::function<bool()>& stop) {
  using Clock = std::chrono::steady_clock;
  const auto seconds = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };
  const core::Model& model = pipeline.model();
  LiveImitationResult result;
  const auto started = Clock::now();
  auto last_frame = started;
  MocapFrame frame;
  Eigen::VectorXd held = pipeline.configuration(), blended = held;
  std::vector<MocapFrame> calibration;
  calibration.reserve(static_cast<size_t>(std::max(0, options.calibrate_frames)));
  double stall_start = 0.0;  // [s] since the last frame when the stall was detected
  bool stalled = false;
  double min_dt = 0.0;  // [s] smallest frame time step seen (the stream rate when unknown)
  const auto stall_wait =
      std::chrono::milliseconds(std::max(1, static_cast<int>(options.stall_ms)));
  const auto limitReached = [&] {
    return options.max_frames >= 0 &&
           static_cast<int64_t>(result.frames.size()) >= options.max_frames;
  };
  while (!limitReached() && !(stop && stop())) {
    // during a stall, outputs go out at the stream rate (at most every stall_ms)
    auto wait = stall_wait;
    const double period = result.rate_hz > 0.0 ? 1.0 / result.rate_hz : min_dt;
    if (stalled && period > 0.0)
      wait =
          std::min(wait, std::chrono::milliseconds(std::max(1, static_cast<int>(1000.0 * period))));
    const mxtp::ReceiveStatus status = receiver.receive(frame, wait);
    const double since_frame = seconds(Clock::now() - last_frame);
    if (status == mxtp::ReceiveStatus::Timeout) {
      if (result.frames.empty()) {
        if (seconds(Clock::now() - started) > options.timeout_s)
          throw MocapError("no MXTP frames within " + std::to_string(options.timeout_s) + " s");
        continue;
      }
      if (!stalled) {
        ++result.stalls;
        stalled = true;
        held = pipeline.configuration();  // the last emitted, stable configuration
        stall_start = since_frame;
      }
      // hold for blend_s, then blend towards the stance over blend_s
      const double blend_s = std::max(1e-3, options.blend_s);
      const double alpha = std::clamp((since_frame - stall_start - blend_s) / blend_s, 0.0, 1.0);
      if (alpha > 0.0) {
        ++result.blended_outputs;
        blended =
            model.clampToLimits((1.0 - alpha) * held + alpha * pipeline.stanceConfiguration());
      } else {
        ++result.held_outputs;
        blended = held;
      }
      if (emit) emit({result.frames.back().time + since_frame, -1, true, alpha, &blended});
      if (since_frame > options.timeout_s) {
        result.timed_out = true;
        break;
      }
      continue;
    }
    last_frame = Clock::now();
    const bool resumed = stalled;
    stalled = false;
    if (!pipeline.started()) {
      MocapMetadata metadata = receiver.metadata();
      if (metadata.body_parts[0] < 0) assignMvnBodyParts(metadata);
      result.rate_hz = metadata.frame_rate;
      if (metadata.reference() || options.calibrate_frames <= 0) {
        pipeline.start(metadata, &frame);
      } else {
        // the operator holds the T-pose: average the first calibrate_frames frames
        calibration.push_back(frame);
        if (emit) {
          LiveOutput out{frame.time, frame.index, false, 0.0, &pipeline.configuration()};
          out.calibrating = true;
          emit(out);
        }
        if (static_cast<int>(calibration.size()) < options.calibrate_frames) continue;
        const MocapFrame mean = meanFrame(calibration);
        pipeline.start(metadata, &mean);
        result.calibration_frames = static_cast<int64_t>(calibration.size());
        continue;
      }
    }
    double dt = 0.0;  // from the frame times
    if (resumed && !result.frames.empty()) {
      ++result.resumes;
      // continue from what the robot holds; the first step after the gap is one period
      if (options.blend_on_resume) pipeline.resumeFrom(blended);
      dt = result.rate_hz > 0.0 ? 1.0 / result.rate_hz : min_dt;
    } else if (!result.frames.empty()) {
      const double step = frame.time - result.frames.back().time;
      if (step > 1e-6 && (min_dt <= 0.0 || step < min_dt)) min_dt = step;
    }
    try {
      result.frames.push_back(pipeline.process(frame, dt));
    } catch (const ImitationError& e) {
      ++result.dropped_frames;
      if (result.dropped_messages.size() < 16) result.dropped_messages.emplace_back(e.what());
      continue;
    }
    LiveOutput out{frame.time, frame.index, false, 0.0, &pipeline.configuration()};
    out.resuming = pipeline.catchingUp();
    if (out.resuming) ++result.resuming_outputs;
    if (emit) emit(out);
  }
  result.stats = receiver.stats();
  if (result.rate_hz <= 0.0) result.rate_hz = receiver.metadata().frame_rate;
  if (result.rate_hz <= 0.0 && result.frames.size() >= 2) {
    // MXTP carries no rate: time span over sample-counter span (lost samples count too)
    const FrameResult& a = result.frames.front();
    const FrameResult& b = result.frames.back();
    if (b.index > a.index && b.time > a.time)
      result.rate_hz = static_cast<double>(b.index - a.index) / (b.time - a.time);
  }
  return result;
}

}  // namespace mobimo::imitation
