// The bci commands' library side (experiments.hpp): nearest-rank percentiles and confusion
// matrices on hand-computed cases, the chronological split, synthetic sessions read back from
// their files, FBCSP training whose confusion matrix agrees with its accuracy, and a replay
// through the online decoder scored against the recording's own cues.
#include <mobimo/bci/experiments.hpp>
#include <mobimo/bci/synth.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace mobimo::bci {
namespace {

std::string tempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("mobimo_bci_experiments_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

TEST(BciExperiments, NearestRankPercentile) {
  const std::vector<double> v = {5, 1, 4, 2, 3};
  EXPECT_EQ(nearestRankPercentile(v, 0.5), 3);   // rank ceil(2.5) = 3
  EXPECT_EQ(nearestRankPercentile(v, 0.99), 5);  // rank ceil(4.95) = 5
  EXPECT_EQ(nearestRankPercentile(v, 1.0), 5);
  EXPECT_EQ(nearestRankPercentile(v, 0.2), 1);  // rank 1
  EXPECT_EQ(nearestRankPercentile(v, 0.0), 1);  // clamped to the first
  EXPECT_EQ(nearestRankPercentile({}, 0.5), 0);
  std::vector<double> hundred;
  for (int i = 100; i >= 1; --i) hundred.push_back(i);
  EXPECT_EQ(nearestRankPercentile(hundred, 0.99), 99);
}

TEST(BciExperiments, ConfusionMatrixCountsTruthByPrediction) {
  const auto m = confusionMatrix({0, 0, 1, 2, 2, 2}, {0, 1, 1, 2, 0, 2}, 3);
  EXPECT_EQ(m, (std::vector<std::vector<int>>{{1, 1, 0}, {0, 1, 0}, {1, 0, 2}}));
}

TEST(BciExperiments, SplitKeepsTheTrialsOnEachSideOfTheCut) {
  Recording r;
  r.rate_hz = 10;
  r.channels = {"C3"};
  r.data = Eigen::MatrixXf::Zero(1, 100);  // 10 s
  r.annotations = {{1.0, 4.0, "left_hand"}, {5.0, 4.0, "feet"}, {9.0, 1.0, "rest"}};
  const Recording train = trialsSplitAt(r, 0.5, true), test = trialsSplitAt(r, 0.5, false);
  ASSERT_EQ(train.annotations.size(), 1u);
  EXPECT_EQ(train.annotations[0].text, "left_hand");
  ASSERT_EQ(test.annotations.size(), 2u);  // a cue at the cut belongs to the test side
  EXPECT_EQ(test.annotations[0].onset_s, 5.0);
  EXPECT_EQ(train.data.cols(), 100);  // the signal stays whole
}

TEST(BciExperiments, SynthCohortFilesReadBackWithTheirTrials) {
  const std::string dir = tempDir("synth");
  SynthCohortOptions o;
  o.subjects = 2;
  o.trials = 5;
  o.seed = 3;
  o.out = dir + "/s.edf";
  int calls = 0;
  const auto files = writeSynthCohort(o, [&](const SynthFile&) { ++calls; });
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(files[0].file, dir + "/s_sub3_ses0.edf");
  EXPECT_EQ(files[1].file, dir + "/s_sub4_ses0.edf");
  for (const SynthFile& f : files) {
    const RecordingInfo info = readInfo(f.file);
    EXPECT_EQ(info.channels.size(), 64u);
    EXPECT_EQ(info.channels[0].rate_hz, 250);
    int cues = 0;
    for (const Annotation& a : info.annotations) cues += parseTask(a.text).has_value();
    EXPECT_EQ(cues, 5);
    EXPECT_NEAR(info.duration_s, f.duration_s, 1.0);  // EDF stores whole data records
  }
  EXPECT_EQ(toJson(files, 1.0)["files"].size(), 2u);
  EXPECT_THROW(readRecordingFile(dir + "/none.edf"), SignalError);
  std::filesystem::remove_all(dir);
}

class TrainedOnSynth : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(tempDir("train"));
    SynthCohortOptions o;
    o.trials = 10;
    o.separability = 3.0;
    o.seed = 5;
    o.out = *dir_ + "/s.edf";
    writeSynthCohort(o);
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }
  static std::string* dir_;
};
std::string* TrainedOnSynth::dir_ = nullptr;

TEST_F(TrainedOnSynth, FbcspAccuracyAgreesWithItsConfusionMatrix) {
  DecoderTrainingOptions t;
  t.files = {*dir_ + "/s.edf"};
  t.net = "fbcsp";
  t.out = *dir_ + "/f.json";
  const DecoderTrainingResult r = trainDecoder(t);
  ASSERT_TRUE(r.fbcsp_accuracy.has_value());
  EXPECT_EQ(r.accuracy, *r.fbcsp_accuracy);
  EXPECT_FALSE(r.epochs.has_value());
  int total = 0, diagonal = 0;
  for (std::size_t i = 0; i < r.confusion.size(); ++i)
    for (std::size_t j = 0; j < r.confusion[i].size(); ++j) {
      total += r.confusion[i][j];
      diagonal += i == j ? r.confusion[i][j] : 0;
    }
  EXPECT_EQ(static_cast<std::size_t>(total), r.trials_test);
  const Recording rec = readRecording(*dir_ + "/s.edf");  // the cues of the last 20 %
  std::size_t held_out = 0;
  for (const Annotation& a : rec.annotations)
    held_out += parseTask(a.text).has_value() && a.onset_s >= 0.8 * rec.durationS();
  EXPECT_EQ(r.trials_test, held_out);
  EXPECT_DOUBLE_EQ(r.accuracy, static_cast<double>(diagonal) / total);
  std::ifstream in(t.out);
  const nlohmann::json model = nlohmann::json::parse(in);
  EXPECT_EQ(model["format"], "mobimo-bci-fbcsp");
  EXPECT_EQ(model["channels"].size(), 64u);
  // an FBCSP model cannot drive the online decoder; the message says why
  try {
    loadDecoderModel(t.out);
    FAIL() << "an FBCSP model was loaded as a ConvNet";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("an FBCSP model"), std::string::npos);
  }
  EXPECT_THROW(loadDecoderModel(*dir_ + "/none.pt"), std::invalid_argument);
}

TEST_F(TrainedOnSynth, ReplayScoresCommandsAgainstTheRecordingsCues) {
  DecoderTrainingOptions t;
  t.files = {*dir_ + "/s.edf"};
  t.net = "shallow";
  t.width = 0.1;
  t.epochs = 1;
  t.threads = 1;
  t.fbcsp_peer = false;
  t.out = *dir_ + "/n.pt";
  const DecoderTrainingResult trained = trainDecoder(t);
  ASSERT_TRUE(trained.epochs.has_value());
  EXPECT_FALSE(trained.fbcsp_accuracy.has_value());
  EXPECT_EQ(trained.trials_train + trained.trials_test, 10u);
  const DecoderModel model = loadDecoderModel(t.out);
  ReplayOptions o;
  o.decoder.threshold = 0.3;  // an untrained-looking net still emits some commands
  o.decoder.refractory_s = 0.5;
  const ReplayResult r = replayDecoding(model, t.out, *dir_ + "/s.edf", o);
  const Recording rec = readRecording(*dir_ + "/s.edf");
  int cues = 0;
  for (const Annotation& a : rec.annotations) cues += parseTask(a.text).has_value();
  EXPECT_EQ(r.trials, cues);
  int correct = 0;
  for (const ReplayCommand& c : r.commands) {
    int cued = static_cast<int>(MentalTask::Rest);  // the rule: a cue and 0.5 s after it
    for (const Annotation& a : rec.annotations)
      if (parseTask(a.text) && c.time_s >= a.onset_s &&
          c.time_s < a.onset_s + std::max(0.0, a.duration_s) + 0.5)
        cued = static_cast<int>(*parseTask(a.text));
    EXPECT_EQ(c.cued, cued) << c.time_s;
    correct += c.task == cued;
  }
  EXPECT_EQ(r.correct_commands, correct);
  EXPECT_EQ(r.gaps, 0);
  EXPECT_FALSE(r.latency_ms.empty());
  // a 0.5 s gap: the decoder notices it once and decodes fewer steps
  o.gap_at = 10.0;
  const ReplayResult gapped = replayDecoding(model, t.out, *dir_ + "/s.edf", o);
  EXPECT_EQ(gapped.gaps, 1);
  EXPECT_LT(gapped.latency_ms.size(), r.latency_ms.size());
  const nlohmann::json j = toJson(r);
  EXPECT_EQ(j["steps"], r.latency_ms.size());
  EXPECT_EQ(j["command_list"].size(), r.commands.size());
}

TEST(BciExperiments, StepBenchmarkMeasuresEveryStepAfterWarmUp) {
  StepBenchmarkOptions o;
  o.steps = 10;
  o.net = "shallow";
  const StepBenchmarkResult r = benchmarkDecodingStep(o);
  EXPECT_EQ(r.step_ms.size(), 10u);
  EXPECT_EQ(r.recompute_eigen_ms.size(), 10u);
  EXPECT_EQ(r.recompute_torch_ms.size(), 10u);
  EXPECT_EQ(r.channels, 64);
  NetOptions no;
  no.kind = NetKind::Shallow;
  EXPECT_EQ(r.receptive_field, ConvNet(no, 1).receptiveField());
  for (double ms : r.step_ms) EXPECT_GT(ms, 0.0);
  EXPECT_EQ(toJson(r)["steps"], 10u);
}

}  // namespace
}  // namespace mobimo::bci
