// The live path end to end: a shared recording streamed over 127.0.0.1 (ephemeral port) with
// 20% loss, 10% reordering, 5% duplicates and 5% garbage into the loop `mobimo imitate --listen`
// uses. Every imitated frame and every stall output is re-checked for static stability; the
// receiver's counters equal the injected faults; when the sender stops, the last stable pose is
// held, then blended to the stance, and the loop ends after the timeout. Bounded in time
// (~2 s) and packets (one pass over a 112-frame recording).
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/model.hpp>
#include <mobimo/imitation/live_imitation.hpp>
#include <mobimo/imitation/mvnx_reader.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include "mocap_test_support.hpp"

namespace mobimo::imitation {
namespace {

const std::string kSource = MOBIMO_SOURCE_DIR;

/// A receiver on a free loopback port.
mxtp::ReceiverOptions loopbackReceiver() {
  mxtp::ReceiverOptions options;
  options.host = "127.0.0.1";
  options.port = 0;  // ephemeral
  return options;
}

/// A sender to `port` on loopback at 240 Hz (faster than the recording: bounded test time).
mxtp::SenderOptions loopbackSender(std::uint16_t port) {
  mxtp::SenderOptions options;
  options.host = "127.0.0.1";
  options.port = port;
  options.rate_hz = 240.0;
  return options;
}

/// The robot side of every live test: the NAO model, its SRDF and its imitation config.
struct NaoImitation {
  core::Model model;
  core::SemanticDescription semantic;
  RobotImitationConfig config;
};

NaoImitation loadNaoImitation() {
  return {core::buildModelFromUrdfFile(kSource + "/models/nao.urdf"),
          core::loadSemanticDescriptionFor(kSource + "/models/nao.urdf"),
          loadRobotImitationConfig(kSource + "/config/robots/nao_imitation.yaml")};
}

std::vector<MocapFrame> readAllFrames(MvnxReader& reader) {
  std::vector<MocapFrame> frames;
  for (MocapFrame f; reader.next(f);) frames.push_back(f);
  return frames;
}

TEST(LiveImitation, FaultInjectedStreamStaysStableAndStallBlendsToStance) {
  MOBIMO_REQUIRE_SHARED(path, "mocap/test_mocap.mvnx");
  const NaoImitation nao = loadNaoImitation();
  const auto& [model, semantic, config] = nao;
  ImitationPipeline pipeline(model, semantic, config);

  mxtp::Receiver receiver(loopbackReceiver());

  mxtp::FaultInjection faults;
  faults.loss = 0.2;
  faults.reorder = 0.1;
  faults.duplicate = 0.05;
  faults.garbage = 0.05;
  faults.seed = 2026;
  mxtp::SenderStats sent;
  std::thread sender_thread([&] {
    MvnxReader reader(path);
    mxtp::Sender sender(loopbackSender(receiver.port()));
    sender.sendMetadata(reader.metadata());
    const std::vector<MocapFrame> frames = readAllFrames(reader);
    // first and last samples clean: loss before the first or after the last sample is invisible
    for (size_t k = 0; k < frames.size(); ++k) {
      sender.setFaults(k == 0 || k + 1 == frames.size() ? mxtp::FaultInjection{} : faults);
      sender.send(frames[k]);
    }
    sender.flush();
    sent = sender.stats();
  });

  LiveImitationOptions options;
  options.stall_ms = 60.0;
  options.blend_s = 0.25;   // hold 0.25 s, blend over 0.25 s
  options.timeout_s = 0.8;  // then stop
  options.max_frames = 10000;
  std::vector<Eigen::VectorXd> outputs;
  std::vector<LiveOutput> meta;
  core::Data data(model);
  size_t unstable = 0, checked = 0;
  const ImitationParams& params = pipeline.params();
  const auto start = std::chrono::steady_clock::now();
  const LiveImitationResult result = runLiveImitation(receiver, pipeline, options,
                                                      [&](const LiveOutput& out) {
                                                        outputs.push_back(*out.q);
                                                        meta.push_back(out);
                                                        meta.back().q = nullptr;
                                                        EXPECT_TRUE(out.q->allFinite());
                                                      },
                                                      {});
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  sender_thread.join();

  // re-check every imitated frame independently (FrameResult carries the support mode)
  size_t frame_output = 0;
  for (size_t i = 0; i < outputs.size(); ++i) {
    SupportMode support = SupportMode::Double;
    if (!meta[i].stalled) support = result.frames[frame_output++].robot_support;
    core::forwardKinematics(model, data, outputs[i]);
    const SupportStability s =
        checkSupportStability(model, data, pipeline.soles(), support, params);
    ++checked;
    if (!s.stable) {
      ++unstable;
      ADD_FAILURE() << "output " << i << " (stalled " << meta[i].stalled << ", blend "
                    << meta[i].blend << ") margin " << s.margin_m << " contacts " << s.contacts_ok;
    }
  }
  EXPECT_EQ(frame_output, result.frames.size());
  EXPECT_EQ(unstable, 0u);

  const ImitationSummary summary = summarize(result.frames, result.rate_hz);
  std::cout << "live: sent frames " << sent.frames << " datagrams " << sent.datagrams << " lost "
            << sent.lost << " reordered " << sent.reordered << " duplicated " << sent.duplicated
            << " garbage " << sent.garbage << "\nlive: received packets " << result.stats.packets
            << " frames " << result.stats.frames << " lost " << result.stats.lost << " reordered "
            << result.stats.reordered << " duplicated " << result.stats.duplicated << " malformed "
            << result.stats.malformed << "; imitated " << result.frames.size() << " dropped "
            << result.dropped_frames << " unstable " << summary.unstable_frames << " held "
            << summary.held_frames << " p99 " << summary.p99_ms << " ms (cpu " << summary.cpu_p99_ms
            << ")\nlive: stalls " << result.stalls << " held outputs " << result.held_outputs
            << " blended outputs " << result.blended_outputs << " checked outputs " << checked
            << " elapsed " << elapsed << " s\n";

  // the injected faults happened and the receiver counted exactly them
  ASSERT_GT(sent.lost, 5u);
  ASSERT_GT(sent.reordered, 2u);
  ASSERT_GT(sent.garbage, 0u);
  EXPECT_EQ(result.stats.packets, sent.datagrams);
  EXPECT_EQ(result.stats.lost, sent.lost);
  EXPECT_EQ(result.stats.reordered, sent.reordered);
  EXPECT_EQ(result.stats.duplicated, sent.duplicated);
  EXPECT_EQ(result.stats.malformed, sent.garbage);
  // late (reordered) samples are dropped; every other sample is imitated, none rejected
  EXPECT_EQ(result.dropped_frames, 0);
  EXPECT_EQ(result.frames.size(), sent.frames - sent.lost - sent.reordered);
  EXPECT_EQ(summary.unstable_frames, 0u);

  // stall: one stall at the end; held outputs equal the last imitated configuration exactly,
  // blend factors rise monotonically, the last output is the stance; ended by the timeout
  EXPECT_EQ(result.stalls, 1);
  EXPECT_TRUE(result.timed_out);
  EXPECT_GT(result.held_outputs, 0);
  EXPECT_GT(result.blended_outputs, 0);
  size_t first_stall = outputs.size();
  for (size_t i = 0; i < meta.size(); ++i)
    if (meta[i].stalled) {
      first_stall = i;
      break;
    }
  ASSERT_GT(first_stall, 0u);
  ASSERT_LT(first_stall, outputs.size());
  const Eigen::VectorXd last_stable = outputs[first_stall - 1];
  double previous_blend = 0.0;
  for (size_t i = first_stall; i < outputs.size(); ++i) {
    ASSERT_TRUE(meta[i].stalled) << "output " << i << " after the stall began";
    EXPECT_GE(meta[i].blend, previous_blend);
    previous_blend = meta[i].blend;
    if (meta[i].blend == 0.0) {
      EXPECT_TRUE(outputs[i] == last_stable) << "held output " << i;
    }
    EXPECT_GT(meta[i].time, meta[first_stall - 1].time);
  }
  EXPECT_EQ(meta.back().blend, 1.0);
  EXPECT_LT((outputs.back() - model.clampToLimits(pipeline.stanceConfiguration())).norm(), 1e-12);
  // bounded: the stream lasts ~0.5 s, the stall ends the loop 0.8 s after the last frame
  EXPECT_LT(elapsed, 5.0);
}

// A stall in the middle of the stream, long enough for the blend to reach the stance, then the
// stream resumes: the robot approaches the live pose from the stance at the end-effector speed
// limits (every step re-checked for stability, tip steps bounded by the limits), then catches
// up with the live targets. With blend_on_resume off the first frame after the stall jumps by
// more than the limit, so the bound is not vacuous.
struct ResumeRun {
  std::vector<Eigen::VectorXd> outputs;
  std::vector<LiveOutput> meta;
  LiveImitationResult result;
  std::array<core::Sole, 2> soles{};
  std::array<Eigen::Vector3d, kLimbCount> final_targets{};
};

ResumeRun runWithMidStreamStall(const std::string& path, bool blend_on_resume,
                                const core::Model& model, const core::SemanticDescription& semantic,
                                const RobotImitationConfig& config) {
  ImitationPipeline pipeline(model, semantic, config);
  mxtp::Receiver receiver(loopbackReceiver());
  std::thread sender_thread([&] {
    MvnxReader reader(path);
    mxtp::Sender sender(loopbackSender(receiver.port()));
    sender.sendMetadata(reader.metadata());
    const std::vector<MocapFrame> frames = readAllFrames(reader);
    for (size_t k = 0; k < frames.size(); ++k) {
      if (k == 30) std::this_thread::sleep_for(std::chrono::milliseconds(400));  // the stall
      sender.send(frames[k]);
    }
    sender.flush();
  });
  LiveImitationOptions options;
  options.stall_ms = 40.0;
  options.blend_s = 0.1;    // hold 0.1 s, blend to the stance over 0.1 s
  options.timeout_s = 0.6;  // longer than the stall
  options.blend_on_resume = blend_on_resume;
  ResumeRun run;
  run.result = runLiveImitation(receiver, pipeline, options, [&](const LiveOutput& out) {
    run.outputs.push_back(*out.q);
    run.meta.push_back(out);
    run.meta.back().q = nullptr;
  });
  sender_thread.join();
  run.soles = pipeline.soles();
  run.final_targets = pipeline.mappedTargets();
  return run;
}

TEST(LiveImitation, ResumeAfterAStallBlendsBackFromTheStance) {
  MOBIMO_REQUIRE_SHARED(path, "mocap/test_mocap.mvnx");
  const NaoImitation nao = loadNaoImitation();
  const auto& [model, semantic, config] = nao;
  const ImitationParams params;
  const double dt = 1.0 / 60.0;  // test_mocap.mvnx rate
  const auto tips = [&](const Eigen::VectorXd& q) {
    core::Data data(model);
    core::forwardKinematics(model, data, q);
    const core::Transform root = core::framePose(model, data, model.frameIndex("torso")).inverse();
    std::array<Eigen::Vector3d, kLimbCount> t;
    for (size_t l = 0; l < kLimbCount; ++l)
      t[l] = root * core::framePose(model, data, model.frameIndex(config.limbs[l].tip)).translation;
    return t;
  };
  // index of the first frame output after the stall
  const auto firstResumed = [](const ResumeRun& run) {
    bool seen_stall = false;
    for (size_t i = 0; i < run.meta.size(); ++i) {
      if (run.meta[i].stalled) seen_stall = true;
      if (seen_stall && !run.meta[i].stalled) return i;
    }
    return run.meta.size();
  };

  const ResumeRun run = runWithMidStreamStall(path, true, model, semantic, config);
  ASSERT_GE(run.result.stalls, 2);  // the mid-stream stall and the one at the end
  ASSERT_EQ(run.result.resumes, 1);
  const size_t resumed = firstResumed(run);
  ASSERT_LT(resumed, run.outputs.size());
  // the stall reached the stance before the stream came back
  ASSERT_EQ(run.meta[resumed - 1].blend, 1.0);
  EXPECT_TRUE(run.meta[resumed].resuming);
  EXPECT_GT(run.result.resuming_outputs, 1);
  core::Data data(model);
  size_t unstable = 0;
  size_t frame = 0;
  for (size_t i = 0; i < run.outputs.size(); ++i) {
    const SupportMode mode =
        run.meta[i].stalled ? SupportMode::Double : run.result.frames[frame++].robot_support;
    core::forwardKinematics(model, data, run.outputs[i]);
    if (!checkSupportStability(model, data, run.soles, mode, params).stable) ++unstable;
  }
  EXPECT_EQ(unstable, 0u);
  // from the stance the hands move at most at their speed limit per frame while catching up
  for (size_t i = resumed; i < run.outputs.size() && run.meta[i].resuming; ++i) {
    const auto before = tips(run.outputs[i - 1]);
    const auto after = tips(run.outputs[i]);
    for (size_t l = 0; l < 2; ++l)
      EXPECT_LE((after[l] - before[l]).norm(), params.hand_speed_limit * dt + 1e-3)
          << "output " << i << " hand " << l;
  }
  // caught up before the end: the last frames track the live targets again
  size_t last_frame = run.outputs.size();
  while (last_frame > 0 && run.meta[last_frame - 1].stalled) --last_frame;
  ASSERT_GT(last_frame, resumed);
  EXPECT_FALSE(run.meta[last_frame - 1].resuming);
  EXPECT_LT(run.result.frames.back().reachable_error[1], 0.01);

  // without the resume blend the first frame after the stall jumps past the limit
  const ResumeRun jump = runWithMidStreamStall(path, false, model, semantic, config);
  const size_t jumped = firstResumed(jump);
  ASSERT_LT(jumped, jump.outputs.size());
  const auto before = tips(jump.outputs[jumped - 1]);
  const auto after = tips(jump.outputs[jumped]);
  EXPECT_GT(std::max((after[0] - before[0]).norm(), (after[1] - before[1]).norm()),
            3.0 * params.hand_speed_limit * dt);
}

// --calibrate-frames: a stream without a T-pose calibrates on the mean of its first N frames;
// those frames are not imitated, the robot shows its configured T-pose meanwhile, and the
// calibrated human reference lies within the spread of the N frames' own postures.
TEST(LiveImitation, CalibratesOnTheMeanOfTheFirstFrames) {
  MOBIMO_REQUIRE_SHARED(path, "mocap/test_mocap.mvnx");
  const NaoImitation nao = loadNaoImitation();
  const auto& [model, semantic, config] = nao;
  ImitationPipeline pipeline(model, semantic, config);
  const Eigen::VectorXd tpose = pipeline.configuration();
  mxtp::Receiver receiver(loopbackReceiver());
  constexpr int kCalibration = 8;
  const std::vector<MocapFrame> frames = [&] {
    MvnxReader reader(path);
    return readAllFrames(reader);
  }();
  std::thread sender_thread([&] {
    MvnxReader reader(path);
    mxtp::Sender sender(loopbackSender(receiver.port()));
    sender.sendMetadata(reader.metadata());
    for (const MocapFrame& f : frames) sender.send(f);
    sender.flush();
  });
  LiveImitationOptions options;
  options.stall_ms = 60.0;
  options.timeout_s = 0.2;
  options.calibrate_frames = kCalibration;
  int calibrating = 0;
  const LiveImitationResult result =
      runLiveImitation(receiver, pipeline, options, [&](const LiveOutput& out) {
        if (!out.calibrating) return;
        ++calibrating;
        EXPECT_TRUE(*out.q == tpose);
      });
  sender_thread.join();
  EXPECT_EQ(result.calibration_frames, kCalibration);
  EXPECT_EQ(calibrating, kCalibration);
  EXPECT_EQ(result.frames.size(), frames.size() - kCalibration);
  // the calibration posture within the spread of the calibration frames' postures
  MocapMetadata metadata = receiver.metadata();
  if (metadata.body_parts[0] < 0) assignMvnBodyParts(metadata);
  const bool legs = !metadata.upperBodyOnly();
  for (size_t l = 0; l < (legs ? kLimbCount : 2); ++l) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (int k = 0; k < kCalibration; ++k) {
      PostureExtractor extractor(metadata, legs);
      extractor.setReference(frames[static_cast<size_t>(k)]);
      lo = lo.cwiseMin(extractor.reference().end_effectors[l]);
      hi = hi.cwiseMax(extractor.reference().end_effectors[l]);
    }
    const Eigen::Vector3d p = pipeline.calibration().human_reference[l];
    EXPECT_TRUE(((p - lo).array() >= -1e-3).all() && ((hi - p).array() >= -1e-3).all())
        << "limb " << l << ": " << p.transpose() << " outside [" << lo.transpose() << "] - ["
        << hi.transpose() << "]";
  }
}

TEST(LiveImitation, NoDataIsAClearErrorAfterTheTimeout) {
  const NaoImitation nao = loadNaoImitation();
  const auto& [model, semantic, config] = nao;
  ImitationPipeline pipeline(model, semantic, config);
  mxtp::ReceiverOptions ro;
  ro.port = 0;
  mxtp::Receiver receiver(ro);
  LiveImitationOptions options;
  options.stall_ms = 20.0;
  options.timeout_s = 0.1;
  EXPECT_THROW(runLiveImitation(receiver, pipeline, options), MocapError);
  // a stop request ends the loop before any frame
  int polls = 0;
  const LiveImitationResult r =
      runLiveImitation(receiver, pipeline, options, {}, [&] { return ++polls > 3; });
  EXPECT_TRUE(r.frames.empty());
}

}  // namespace
}  // namespace mobimo::imitation
