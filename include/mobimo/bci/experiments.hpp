#pragma once
// The bci commands' work as library functions with typed results, and their JSON (what
// `mobimo bci info|synth|train|decode|bench` print; the Python bindings and the web server call
// the same functions). The study (`bci study`) is runStudy in study.hpp.
//
//   DecoderTrainingOptions t;  t.files = {"s1.edf"};  t.net = "hybrid";  t.out = "s1.pt";
//   const DecoderTrainingResult trained = trainDecoder(t);   // ConvNet and the FBCSP peer
//   const ReplayResult r = replayDecoding(loadDecoderModel("s1.pt"), "s2.edf", {});
//   nlohmann::json j = toJson(r);
#include <mobimo/bci/nets.hpp>
#include <mobimo/bci/preprocess.hpp>
#include <mobimo/bci/signal.hpp>
#include <mobimo/bci/streaming.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace mobimo::bci {

/// The q-quantile (q in [0, 1]) by the nearest-rank method: the smallest sample with at least
/// q of the samples at or below it; 0 for no samples.
double nearestRankPercentile(std::vector<double> samples, double q);

/// Confusion matrix [truth][predicted] of class labels 0..classes-1.
std::vector<std::vector<int>> confusionMatrix(const std::vector<int>& truth,
                                              const std::vector<int>& predicted, int classes);

/// The recording with only the trials whose cue lies before (`before`) or at/after `fraction` of
/// its duration: a chronological train/test split of one session.
Recording trialsSplitAt(const Recording& recording, double fraction, bool before);

/// Reads an EEG file; throws SignalError naming it (also when it does not exist).
Recording readRecordingFile(const std::string& path);

/// {file, format, duration_s, channels: [{name, rate_hz, samples, unit, physical_min,
/// physical_max}], annotations: [{onset_s, duration_s, text}]}.
nlohmann::json toJson(const RecordingInfo& info, const std::string& file);

// ---- bci synth: sessions of synthetic EEG as EDF+ files
struct SynthCohortOptions {
  int subjects = 1, sessions = 1;
  int trials = 100;           ///< per session
  double separability = 1.0;  ///< scale of the class effects
  std::uint64_t seed = 1;     ///< subject k uses seed + k
  std::string out;            ///< file; several: STEM_sub<seed>_ses<k>.EXT beside it
};
struct SynthFile {
  std::string file;
  std::uint64_t subject_seed = 0;
  int session = 0;
  double duration_s = 0.0;
  int trials = 0;
};
/// Writes every session (subject-major); `on_file` is called after each file is written.
std::vector<SynthFile> writeSynthCohort(const SynthCohortOptions& options,
                                        const std::function<void(const SynthFile&)>& on_file = {});
/// {files: [{file, subject_seed, session, duration_s, trials}], separability, channels, rate_hz}.
nlohmann::json toJson(const std::vector<SynthFile>& files, double separability);

// ---- bci train: a ConvNet (or FBCSP alone) with the FBCSP + shrinkage LDA peer on one split
struct DecoderTrainingOptions {
  std::vector<std::string> files;  ///< training recordings (task cues as annotations)
  std::vector<std::string> test;   ///< held-out sessions; empty: the last `holdout` of each file
  double holdout = 0.2;
  std::string net = "hybrid";  ///< hybrid | deep4 | shallow | fbcsp
  std::string out;             ///< model file (ConvNet: libtorch archive; fbcsp: JSON)
  int epochs = 30, batch = 32, threads = 2;
  int crop = 0;  ///< 0: whole trial windows (dense cropped training); > 0: shifted windows
  double lr = 1e-3, weight_decay = 0.0, max_seconds = 0.0, width = 1.0;
  bool branch_elu = false;
  bool fbcsp_peer = true;  ///< also train and test FBCSP (always for net == "fbcsp")
  std::uint64_t seed = 1;
  std::function<void(const std::string&)> log;  ///< one line per event (e.g. to stderr)
};
struct DecoderTrainingResult {
  std::string net, model;
  double accuracy = 0.0;  ///< held-out trial accuracy of `net`
  std::vector<std::vector<int>> confusion;
  double train_s = 0.0;
  double train_cpu_s = 0.0;    ///< process CPU time of the training (all threads)
  double load_average = -1.0;  ///< 1-minute load of the machine after training
  std::size_t trials_test = 0;
  std::optional<double> fbcsp_accuracy;  ///< the peer, when it ran
  std::vector<std::vector<int>> fbcsp_confusion;
  double fbcsp_train_s = 0.0;
  // ConvNet only
  std::optional<int> epochs;
  double final_loss = 0.0;
  std::size_t trials_train = 0;
  std::int64_t parameters = 0;
  int receptive_field = 0, threads = 0;
  double lr = 0.0, weight_decay = 0.0;
  int crop = 0;
};
/// Trains, evaluates on the held-out trials and saves the model. Throws SignalError (files),
/// std::invalid_argument (channels differ between files, too few trials).
DecoderTrainingResult trainDecoder(const DecoderTrainingOptions& options);
nlohmann::json toJson(const DecoderTrainingResult& result);

// ---- bci decode: a replayed recording through the online decoder
/// A ConvNet model file as the streaming decoder needs it.
struct DecoderModel {
  DenseNet net;
  ModelMeta meta;
  PreprocessOptions preprocess;  ///< as stored in the model's metadata
};
/// Throws std::invalid_argument naming the file (missing, an FBCSP model, not a model).
DecoderModel loadDecoderModel(const std::string& path);

struct ReplayOptions {
  DecoderOptions decoder;
  bool realtime = false;  ///< pace the replay at real-time speed
  double gap_at = -1.0;   ///< >= 0: drop 0.5 s of samples at this stream time (fault injection)
};
struct ReplayCommand {
  double time_s = 0.0;
  int task = 0;  ///< MentalTask of the command
  int cued = 0;  ///< MentalTask cued at that time (Rest outside every cue)
  double confidence = 0.0;
};
struct ReplayResult {
  std::string model, replay;
  ReplayOptions options;
  std::vector<ReplayCommand> commands;
  int correct_commands = 0;  ///< commands naming the task cued at their time
  int trials = 0;            ///< cued trials in the recording
  int trials_correct = 0;    ///< trials whose first command (cue + 0.5 s) names the cued task
  std::vector<double> latency_ms, cpu_ms;  ///< per 200-ms decoding step
  int gaps = 0;
};
/// Replays `replay_path` in 200-ms blocks through an OnlineDecoder of `model` and scores the
/// commands against the recording's cues (a command counts while a cue lasts and 0.5 s after).
/// Throws SignalError (file) or std::invalid_argument naming the file (channels missing).
ReplayResult replayDecoding(const DecoderModel& model, const std::string& model_path,
                            const std::string& replay_path, const ReplayOptions& options);
/// The same decoding on samples that arrive over a local socket (sample_stream.hpp): listens on
/// 127.0.0.1:port, accepts one sender, decodes its frames until it closes the stream. `cues`: a
/// recording whose annotations score the commands (as replayDecoding does); empty: unscored.
struct SocketDecodeOptions {
  DecoderOptions decoder;
  int port = 0;  ///< 0: the system picks one (reported to on_listening)
  double accept_timeout_s = 60.0;
  std::string cues;
  std::function<void(int port)> on_listening;
};
/// Throws StreamError (socket, framing) or std::invalid_argument (channels missing).
ReplayResult decodeSocketStream(const DecoderModel& model, const std::string& model_path,
                                const SocketDecodeOptions& options);
/// {model, replay, steps, commands, correct_commands, command_accuracy, trials, trial_accuracy,
/// latency_ms_p50/p99, latency_cpu_ms_p50/p99, gaps, threshold, refractory_s, command_list}.
nlohmann::json toJson(const ReplayResult& result);

// ---- bci bench: latency of one 200-ms step, streaming versus recomputing the window
struct StepBenchmarkOptions {
  int steps = 300;             ///< decoding steps measured
  int channels = 64;           ///< of a random net
  std::string net = "hybrid";  ///< random net of this kind when `model` is empty
  std::string model;           ///< a trained ConvNet file instead
};
struct StepBenchmarkResult {
  std::string net;  ///< the kind or the model file
  int channels = 0, receptive_field = 0, threads = 1;
  std::vector<double> step_ms, step_cpu_ms;                    ///< streaming decoder, per step
  std::vector<double> recompute_eigen_ms, recompute_torch_ms;  ///< whole window, per step
  double load_average = -1.0;  ///< of the machine during the run (-1: unknown)
};
/// One thread (libtorch too); synthetic 64-channel EEG at 250 Hz; warm-up until the receptive
/// field is full. Throws std::invalid_argument on a bad model file.
StepBenchmarkResult benchmarkDecodingStep(const StepBenchmarkOptions& options);
/// {channels, rate_hz, net, receptive_field, steps, threads, step_ms_p50/p99/max,
/// step_cpu_ms_p50/p99, load_average, recompute_eigen_ms_p50/p99, recompute_torch_ms_p50/p99}.
nlohmann::json toJson(const StepBenchmarkResult& result);

}  // namespace mobimo::bci
