// The bci commands' work as library functions (include/mobimo/bci/experiments.hpp).
#include <mobimo/bci/experiments.hpp>
#include <mobimo/bci/fbcsp.hpp>
#include <mobimo/bci/sample_stream.hpp>
#include <mobimo/bci/synth.hpp>
#include <mobimo/bci/trials.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace mobimo::bci {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double millisecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::vector<std::string> taskNames() {
  std::vector<std::string> n;
  for (int k = 0; k < kTaskCount; ++k) n.emplace_back(taskName(static_cast<MentalTask>(k)));
  return n;
}

double accuracyOf(const std::vector<int>& truth, const std::vector<int>& pred) {
  std::size_t ok = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) ok += truth[i] == pred[i];
  return truth.empty() ? 0.0 : static_cast<double>(ok) / static_cast<double>(truth.size());
}

// A cue counts for its duration and 0.5 s after (the decoder lags the user's intent).
bool withinCue(const Annotation& a, double t) {
  return t >= a.onset_s && t < a.onset_s + std::max(0.0, a.duration_s) + 0.5;
}

}  // namespace

double nearestRankPercentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double rank = std::ceil(q * static_cast<double>(v.size())) - 1;  // 0-based
  const auto k = static_cast<std::size_t>(std::clamp(rank, 0.0, static_cast<double>(v.size() - 1)));
  return v[k];
}

std::vector<std::vector<int>> confusionMatrix(const std::vector<int>& truth,
                                              const std::vector<int>& predicted, int classes) {
  std::vector<std::vector<int>> m(static_cast<std::size_t>(classes),
                                  std::vector<int>(static_cast<std::size_t>(classes), 0));
  for (std::size_t i = 0; i < truth.size(); ++i)
    ++m[static_cast<std::size_t>(truth[i])][static_cast<std::size_t>(predicted[i])];
  return m;
}

Recording trialsSplitAt(const Recording& r, double fraction, bool before) {
  Recording out = r;
  out.annotations.clear();
  const double cut = fraction * r.durationS();
  for (const Annotation& a : r.annotations)
    if ((a.onset_s < cut) == before) out.annotations.push_back(a);
  return out;
}

Recording readRecordingFile(const std::string& path) {
  if (!fs::is_regular_file(path)) throw SignalError(path + ": no such file");
  return readRecording(path);
}

nlohmann::json toJson(const RecordingInfo& info, const std::string& file) {
  nlohmann::json channels = nlohmann::json::array(), annotations = nlohmann::json::array();
  for (const ChannelInfo& c : info.channels)
    channels.push_back({{"name", c.name},
                        {"rate_hz", c.rate_hz},
                        {"samples", c.samples},
                        {"unit", c.unit},
                        {"physical_min", c.physical_min},
                        {"physical_max", c.physical_max}});
  for (const Annotation& a : info.annotations)
    annotations.push_back({{"onset_s", a.onset_s}, {"duration_s", a.duration_s}, {"text", a.text}});
  return {{"file", file},
          {"format", info.format},
          {"duration_s", info.duration_s},
          {"channels", channels},
          {"annotations", annotations}};
}

std::vector<SynthFile> writeSynthCohort(const SynthCohortOptions& options,
                                        const std::function<void(const SynthFile&)>& on_file) {
  std::vector<SynthFile> files;
  const fs::path out(options.out);
  for (int s = 0; s < options.subjects; ++s) {
    for (int k = 0; k < options.sessions; ++k) {
      SynthOptions o;
      o.separability = options.separability;
      o.subject_seed = options.seed + static_cast<std::uint64_t>(s);
      o.session = k;
      TrialSchedule schedule;
      schedule.trials = options.trials;
      const Recording r =
          synthesizeSession(o, schedule, o.subject_seed * 1000 + static_cast<std::uint64_t>(k));
      fs::path file = out;
      if (options.subjects > 1 || options.sessions > 1)
        file = out.parent_path() / (out.stem().string() + "_sub" + std::to_string(o.subject_seed) +
                                    "_ses" + std::to_string(k) + out.extension().string());
      writeEdf(file.string(), r);
      files.push_back({file.string(), o.subject_seed, k, r.durationS(), options.trials});
      if (on_file) on_file(files.back());
    }
  }
  return files;
}

nlohmann::json toJson(const std::vector<SynthFile>& files, double separability) {
  nlohmann::json list = nlohmann::json::array();
  for (const SynthFile& f : files)
    list.push_back({{"file", f.file},
                    {"subject_seed", f.subject_seed},
                    {"session", f.session},
                    {"duration_s", f.duration_s},
                    {"trials", f.trials}});
  return {{"files", list}, {"separability", separability}, {"channels", 64}, {"rate_hz", 250}};
}

DecoderTrainingResult trainDecoder(const DecoderTrainingOptions& a) {
  if (a.files.empty()) throw std::invalid_argument("training needs at least one recording");
  std::vector<Recording> train_raw, test_raw;
  for (const auto& f : a.files) {
    const Recording r = readRecordingFile(f);
    if (a.test.empty()) {
      train_raw.push_back(trialsSplitAt(r, 1.0 - a.holdout, true));
      test_raw.push_back(trialsSplitAt(r, 1.0 - a.holdout, false));
    } else {
      train_raw.push_back(r);
    }
  }
  for (const auto& f : a.test) test_raw.push_back(readRecordingFile(f));
  const std::vector<std::string> channels = train_raw.front().channels;
  for (const auto& r : train_raw)
    if (r.channels != channels)
      throw std::invalid_argument("training files differ in their channels");
  const TrialWindow window;
  DecoderTrainingResult out;
  out.net = a.net;
  out.model = a.out;
  if (a.fbcsp_peer || a.net == "fbcsp") {  // the classical peer on the same split
    const auto t0 = Clock::now();
    const FbcspRun run = runFbcsp(train_raw, test_raw, window);
    out.fbcsp_accuracy = run.accuracy;
    out.fbcsp_confusion = confusionMatrix(run.truth, run.predicted, kTaskCount);
    out.fbcsp_train_s = secondsSince(t0);
    if (a.net == "fbcsp") {
      nlohmann::json model = run.model.toJson();
      model["format"] = "mobimo-bci-fbcsp";
      model["channels"] = channels;
      std::ofstream(a.out) << model.dump();
      out.accuracy = run.accuracy;
      out.confusion = out.fbcsp_confusion;
      out.train_s = out.fbcsp_train_s;
      out.trials_test = run.truth.size();
      return out;
    }
  }
  const auto kind = parseNetKind(a.net);
  if (!kind) throw std::invalid_argument("unknown net '" + a.net + "'");
  PreprocessOptions pre;
  Trials train, test;
  for (const auto& r : train_raw) append(train, cutTrials(preprocess(r, pre), window));
  for (const auto& r : test_raw) append(test, cutTrials(preprocess(r, pre), window));
  NetOptions no;
  no.kind = *kind;
  no.channels = static_cast<int>(channels.size());
  no.classes = kTaskCount;
  no.width = a.width;
  no.branch_elu = a.branch_elu;
  ConvNet net(no, a.seed);
  TrainOptions to;
  to.epochs = a.epochs;
  to.batch = a.batch;
  to.lr = a.lr;
  to.weight_decay = a.weight_decay;
  to.input_samples = a.crop;
  to.threads = a.threads;
  to.seed = a.seed;
  to.max_seconds = a.max_seconds;
  to.verbose = true;
  if (a.log)
    a.log("mobimo bci train: " + a.net + ", " + std::to_string(net.parameters()) +
          " parameters, receptive field " + std::to_string(net.receptiveField()) + " samples, " +
          std::to_string(train.size()) + " training trials");
  const TrainReport report = net.train(train, to);
  const std::vector<int> predicted = net.predict(test);
  out.accuracy = accuracyOf(test.y, predicted);
  ModelMeta meta;
  meta.channels = channels;
  meta.rate_hz = pre.rate_hz;
  meta.classes = taskNames();
  meta.extra = {{"preprocess",
                 {{"low_hz", pre.low_hz},
                  {"high_hz", pre.high_hz},
                  {"standardize_factor", pre.standardize_factor}}},
                {"accuracy", out.accuracy},
                {"fbcsp_accuracy", out.fbcsp_accuracy.value_or(-1.0)},
                {"trials_train", train.size()}};
  net.save(a.out, meta);
  out.confusion = confusionMatrix(test.y, predicted, kTaskCount);
  out.train_s = report.train_s;
  out.train_cpu_s = report.train_cpu_s;
  double load[1] = {0};
  out.load_average = getloadavg(load, 1) == 1 ? load[0] : -1.0;
  out.epochs = report.epochs;
  out.final_loss = report.epoch_loss.empty() ? 0.0 : report.epoch_loss.back();
  out.trials_train = train.size();
  out.trials_test = test.size();
  out.parameters = net.parameters();
  out.receptive_field = net.receptiveField();
  out.threads = a.threads;
  out.lr = a.lr;
  out.weight_decay = a.weight_decay;
  out.crop = a.crop;
  return out;
}

nlohmann::json toJson(const DecoderTrainingResult& r) {
  nlohmann::json out = {{"net", r.net},           {"classes", taskNames()},
                        {"accuracy", r.accuracy}, {"confusion", r.confusion},
                        {"train_s", r.train_s},   {"trials_test", r.trials_test},
                        {"model", r.model}};
  if (r.fbcsp_accuracy) {
    out["fbcsp_accuracy"] = *r.fbcsp_accuracy;
    out["fbcsp_confusion"] = r.fbcsp_confusion;
    out["fbcsp_train_s"] = r.fbcsp_train_s;
  }
  if (r.epochs) {
    out["epochs"] = *r.epochs;
    out["final_loss"] = r.final_loss;
    out["trials_train"] = r.trials_train;
    out["parameters"] = r.parameters;
    out["receptive_field"] = r.receptive_field;
    out["threads"] = r.threads;
    out["train_cpu_s"] = r.train_cpu_s;
    out["load_average"] = r.load_average;
    out["lr"] = r.lr;
    out["weight_decay"] = r.weight_decay;
    out["crop"] = r.crop;
  }
  return out;
}

DecoderModel loadDecoderModel(const std::string& path) {
  if (!fs::is_regular_file(path)) throw std::invalid_argument(path + ": no such model file");
  {
    std::ifstream in(path);
    if (in.peek() == '{')
      throw std::invalid_argument(
          path + ": an FBCSP model; online decoding needs a ConvNet (--net hybrid|deep4|shallow)");
  }
  DecoderModel out;
  out.net = ConvNet::load(path, &out.meta).exportDense();
  const auto& p = out.meta.extra.value("preprocess", nlohmann::json::object());
  out.preprocess.low_hz = p.value("low_hz", 4.0);
  out.preprocess.high_hz = p.value("high_hz", 38.0);
  out.preprocess.standardize_factor = p.value("standardize_factor", 1e-3);
  return out;
}

namespace {

// A command is correct when it names the task cued at that time (lagging the cue's end by
// 0.5 s); outside every cue it is a false command (the user rests). A trial is correct when its
// first command names its task.
void scoreAgainstCues(const std::vector<Annotation>& cues,
                      const std::vector<DecodedCommand>& commands, ReplayResult& out) {
  for (const auto& c : commands) {
    int cued = static_cast<int>(MentalTask::Rest);
    for (const Annotation& an : cues) {
      const auto task = parseTask(an.text);
      if (task && withinCue(an, c.time_s)) cued = static_cast<int>(*task);
    }
    out.correct_commands += c.task == cued;
    out.commands.push_back({c.time_s, c.task, cued, c.confidence});
  }
  for (const Annotation& an : cues) {
    const auto task = parseTask(an.text);
    if (!task) continue;
    ++out.trials;
    int first = static_cast<int>(MentalTask::Rest);
    for (const auto& c : commands) {
      if (withinCue(an, c.time_s)) {
        first = c.task;
        break;
      }
    }
    out.trials_correct += first == static_cast<int>(*task);
  }
}

void collectSteps(const OnlineDecoder& decoder, ReplayResult& out) {
  for (const auto& s : decoder.steps()) {
    out.latency_ms.push_back(s.latency_ms);
    out.cpu_ms.push_back(s.cpu_ms);
  }
  out.gaps = decoder.gaps();
}

}  // namespace

ReplayResult replayDecoding(const DecoderModel& m, const std::string& model_path,
                            const std::string& replay_path, const ReplayOptions& options) {
  const Recording rec = readRecordingFile(replay_path);
  std::optional<OnlineDecoder> decoder;
  try {
    decoder.emplace(m.net, m.meta, rec.channels, rec.rate_hz, m.preprocess, options.decoder);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(replay_path + ": " + e.what() + " (the model needs " +
                                std::to_string(m.meta.channels.size()) + " channels)");
  }
  ReplayResult out;
  out.model = model_path;
  out.replay = replay_path;
  out.options = options;
  const long block = std::lround(0.2 * rec.rate_hz);
  std::vector<DecodedCommand> commands;
  const auto wall0 = Clock::now();
  for (long at = 0; at + block <= rec.samples(); at += block) {
    const double t = static_cast<double>(at) / rec.rate_hz;
    if (options.gap_at >= 0 && t >= options.gap_at && t < options.gap_at + 0.5) continue;
    if (options.realtime) std::this_thread::sleep_until(wall0 + std::chrono::duration<double>(t));
    for (const auto& c : decoder->feed(rec.data.middleCols(at, block), t)) commands.push_back(c);
  }
  scoreAgainstCues(rec.annotations, commands, out);
  collectSteps(*decoder, out);
  return out;
}

ReplayResult decodeSocketStream(const DecoderModel& m, const std::string& model_path,
                                const SocketDecodeOptions& options) {
  std::vector<Annotation> cues;
  if (!options.cues.empty()) cues = readInfo(options.cues).annotations;
  SampleStreamListener listener(options.port);
  if (options.on_listening) options.on_listening(listener.port());
  SampleStreamConnection connection = listener.accept(options.accept_timeout_s);
  const StreamHeader& header = connection.header();
  const std::string source = "127.0.0.1:" + std::to_string(listener.port());
  std::optional<OnlineDecoder> decoder;
  try {
    decoder.emplace(m.net, m.meta, header.channels, header.rate_hz, m.preprocess, options.decoder);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what() + " (the model needs " +
                                std::to_string(m.meta.channels.size()) + " channels)");
  }
  ReplayResult out;
  out.model = model_path;
  out.replay = source;
  out.options.decoder = options.decoder;
  std::vector<DecodedCommand> commands;
  while (const auto frame = connection.next()) {
    const double t = static_cast<double>(frame->first_sample) / header.rate_hz;
    for (const auto& c : decoder->feed(frame->samples, t)) commands.push_back(c);
  }
  scoreAgainstCues(cues, commands, out);
  collectSteps(*decoder, out);
  return out;
}

nlohmann::json toJson(const ReplayResult& r) {
  nlohmann::json list = nlohmann::json::array();
  for (const ReplayCommand& c : r.commands)
    list.push_back({{"time_s", c.time_s},
                    {"command", std::string(taskName(static_cast<MentalTask>(c.task)))},
                    {"cued", std::string(taskName(static_cast<MentalTask>(c.cued)))},
                    {"confidence", c.confidence}});
  const double commands = static_cast<double>(r.commands.size());
  return {{"model", r.model},
          {"replay", r.replay},
          {"steps", r.latency_ms.size()},
          {"commands", r.commands.size()},
          {"correct_commands", r.correct_commands},
          {"command_accuracy", r.commands.empty() ? 0.0 : r.correct_commands / commands},
          {"trials", r.trials},
          {"trial_accuracy", r.trials ? static_cast<double>(r.trials_correct) / r.trials : 0.0},
          {"latency_ms_p50", nearestRankPercentile(r.latency_ms, 0.5)},
          {"latency_ms_p99", nearestRankPercentile(r.latency_ms, 0.99)},
          {"latency_cpu_ms_p50", nearestRankPercentile(r.cpu_ms, 0.5)},
          {"latency_cpu_ms_p99", nearestRankPercentile(r.cpu_ms, 0.99)},
          {"gaps", r.gaps},
          {"threshold", r.options.decoder.threshold},
          {"refractory_s", r.options.decoder.refractory_s},
          {"command_list", list}};
}

StepBenchmarkResult benchmarkDecodingStep(const StepBenchmarkOptions& options) {
  setTorchThreads(1);
  std::optional<ConvNet> torch_net;
  ModelMeta meta;
  const PreprocessOptions pre;
  if (!options.model.empty()) {
    torch_net.emplace(ConvNet::load(options.model, &meta));
  } else {
    const auto kind = parseNetKind(options.net);
    if (!kind) throw std::invalid_argument("unknown net '" + options.net + "'");
    NetOptions no;
    no.kind = *kind;
    no.channels = options.channels;
    torch_net.emplace(no, 1);
    meta.channels = electrodeNames();
    meta.rate_hz = 250;
  }
  const DenseNet net = torch_net->exportDense();
  const SynthOptions synth_options;
  EegSynthesizer synth(synth_options, 7);
  const int rf = net.receptiveField();
  const long step = 50;
  OnlineDecoder decoder(net, meta, electrodeNames(), 250.0, pre, {});
  for (int k = 0; k < (rf / step) + 3; ++k)  // warm-up: fill the receptive field
    decoder.feed(synth.generate(MentalTask::Rest, step), k * 0.2);
  const std::size_t warm_steps = decoder.steps().size();
  PreprocessOptions window_options = pre;
  window_options.channels = meta.channels;
  Preprocessor window_pre(electrodeNames(), 250.0, window_options);
  Eigen::MatrixXf window =
      Eigen::MatrixXf::Zero(static_cast<long>(meta.channels.size()), rf + step - 1);
  StepBenchmarkResult out;
  out.net = options.model.empty() ? options.net : options.model;
  out.channels = net.channels;
  out.receptive_field = rf;
  double t = static_cast<double>(warm_steps) * 0.2;
  for (int k = 0; k < options.steps; ++k, t += 0.2) {
    const Eigen::MatrixXf raw =
        synth.generate(k % 7 == 0 ? MentalTask::Feet : MentalTask::Rest, step);
    decoder.feed(raw, t);
    // peers: recompute the whole window (the outputs of its newest 50 samples) from scratch
    const Eigen::MatrixXf x = window_pre.process(raw);
    window.leftCols(window.cols() - step) = window.rightCols(window.cols() - step).eval();
    window.rightCols(step) = x;
    auto t0 = Clock::now();
    const Eigen::MatrixXf e = denseForward(net, window);
    out.recompute_eigen_ms.push_back(millisecondsSince(t0));
    t0 = Clock::now();
    const Eigen::MatrixXf tp = torch_net->denseLogProbs(window);
    out.recompute_torch_ms.push_back(millisecondsSince(t0));
    if (e.cols() != step || tp.cols() != step) throw std::logic_error("bench: window outputs");
  }
  for (std::size_t k = warm_steps; k < decoder.steps().size(); ++k) {
    out.step_ms.push_back(decoder.steps()[k].latency_ms);
    out.step_cpu_ms.push_back(decoder.steps()[k].cpu_ms);
  }
  double load[1] = {0};
  out.load_average = getloadavg(load, 1) == 1 ? load[0] : -1.0;
  return out;
}

nlohmann::json toJson(const StepBenchmarkResult& r) {
  const auto p = [](const std::vector<double>& v, double q) { return nearestRankPercentile(v, q); };
  return {{"channels", r.channels},
          {"rate_hz", 250},
          {"net", r.net},
          {"receptive_field", r.receptive_field},
          {"steps", r.step_ms.size()},
          {"threads", r.threads},
          {"step_ms_p50", p(r.step_ms, 0.5)},
          {"step_ms_p99", p(r.step_ms, 0.99)},
          {"step_ms_max", p(r.step_ms, 1.0)},
          {"step_cpu_ms_p50", p(r.step_cpu_ms, 0.5)},
          {"step_cpu_ms_p99", p(r.step_cpu_ms, 0.99)},
          {"load_average", r.load_average},
          {"recompute_eigen_ms_p50", p(r.recompute_eigen_ms, 0.5)},
          {"recompute_eigen_ms_p99", p(r.recompute_eigen_ms, 0.99)},
          {"recompute_torch_ms_p50", p(r.recompute_torch_ms, 0.5)},
          {"recompute_torch_ms_p99", p(r.recompute_torch_ms, 0.99)}};
}

}  // namespace mobimo::bci
