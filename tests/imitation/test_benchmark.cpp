// imitation::benchmark() (the library function behind `mobimo bench imitation`) on one shared
// recording, linked into a scratch folder: each variant's numbers equal those of a plain
// pipeline run of the same parameters (timings aside), every frame passes the check from
// scratch, and the JSON carries the documented keys.
#include <mobimo/imitation/imitation_benchmark.hpp>
#include <mobimo/imitation/imitation_json.hpp>
#include <mobimo/imitation/imitation_pipeline.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "mocap_test_support.hpp"
#include "nao_test_robot.hpp"

namespace im = mobimo::imitation;
namespace fs = std::filesystem;

namespace {

im::ImitationSummary plainRun(const im::MocapRecording& recording, const im::ImitationParams& p) {
  const im::test::NaoTestRobot& robot = im::test::naoTestRobot();
  im::ImitationPipeline pipeline(robot.model, robot.semantic, robot.config, p);
  pipeline.start(recording.metadata, recording.frames.empty() ? nullptr : &recording.frames[0]);
  std::vector<im::FrameResult> frames;
  for (const im::MocapFrame& frame : recording.frames) frames.push_back(pipeline.process(frame));
  return im::summarize(frames, recording.metadata.frame_rate);
}

void expectSameNumbers(const im::ImitationSummary& a, const im::ImitationSummary& b) {
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.hand_err_cm, b.hand_err_cm);
  EXPECT_EQ(a.foot_err_cm, b.foot_err_cm);
  EXPECT_EQ(a.unstable_frames, b.unstable_frames);
  EXPECT_EQ(a.held_frames, b.held_frames);
  EXPECT_EQ(a.support_changes, b.support_changes);
  EXPECT_EQ(a.min_stability_margin_cm, b.min_stability_margin_cm);
  EXPECT_EQ(a.max_joint_speed_ratio, b.max_joint_speed_ratio);
  EXPECT_EQ(a.ik_iters_mean, b.ik_iters_mean);
}

}  // namespace

TEST(ImitationBenchmark, VariantsMatchPlainRunsAndTheJsonHasItsKeys) {
  MOBIMO_REQUIRE_SHARED(path, "mocap/test_mocap.bvh");
  const im::test::TempFile scratch("placeholder.txt", "");
  const fs::path dir = fs::path(scratch.path()).parent_path();
  fs::create_symlink(fs::absolute(path), dir / "test_mocap.bvh");
  const im::test::NaoTestRobot& robot = im::test::naoTestRobot();
  im::BenchmarkOptions options;
  options.data_dir = dir.string();
  options.repeat = 1;
  options.live = false;  // no MVNX in the folder anyway
  options.hand_floor = false;
  const im::ImitationBenchmark b =
      im::benchmark(robot.model, robot.semantic, robot.config, options);
  ASSERT_EQ(b.recordings.size(), 1u);
  const im::RecordingBenchmark& r = b.recordings[0];
  EXPECT_EQ(r.file, "test_mocap.bvh");
  const im::MocapRecording recording = im::loadMocapFile(path);
  expectSameNumbers(r.improved.summary, plainRun(recording, im::ImitationParams{}));
  expectSameNumbers(r.frame_by_frame.summary,
                    plainRun(recording, im::ImitationParams::frameByFrame()));
  expectSameNumbers(r.seed.summary, plainRun(recording, im::ImitationParams::faithful()));
  EXPECT_EQ(r.improved.recheck_unstable_frames, 0u);
  EXPECT_FALSE(r.improved.hand_floor_cm.has_value());
  EXPECT_FALSE(b.live.has_value());
  EXPECT_TRUE(b.passed());

  const nlohmann::json json = im::toJson(b);
  std::set<std::string> top;
  for (const auto& [key, value] : json.items()) top.insert(key);
  EXPECT_EQ(top,
            (std::set<std::string>{"data", "repeat", "recordings", "timing", "error_definitions"}));
  const nlohmann::json& entry = json["recordings"][0];
  for (const char* key : {"file", "variant", "frames", "hand_err_cm", "foot_err_cm",
                          "recheck_unstable_frames", "cpu_p99_ms", "max_joint_speed_ratio"})
    EXPECT_TRUE(entry.contains(key)) << key;
  EXPECT_EQ(entry["variant"], "improved");
  EXPECT_EQ(entry["seed"]["variant"], "seed");
  EXPECT_EQ(entry["frame_by_frame"]["frames"], recording.frames.size());
  EXPECT_FALSE(entry.contains("error_definitions"));  // once, at the top

  options.repeat = 0;
  EXPECT_THROW(im::benchmark(robot.model, robot.semantic, robot.config, options),
               im::ImitationError);
  options.repeat = 1;
  options.data_dir = (dir / "missing").string();
  EXPECT_THROW(im::benchmark(robot.model, robot.semantic, robot.config, options),
               im::ImitationError);
}
