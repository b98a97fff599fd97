// mobimo bci info | synth | train | decode | bench | study: EEG decoding from file to menu
// command (seed Section 6.2, Table 6.1). Thin over mobimo::bci.
#ifdef MOBIMO_HAS_BCI
#include "cli.hpp"

#include <mobimo/bci/fbcsp.hpp>
#include <mobimo/bci/nets.hpp>
#include <mobimo/bci/signal.hpp>
#include <mobimo/bci/streaming.hpp>
#include <mobimo/bci/study.hpp>
#include <mobimo/bci/synth.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <cstdlib>

namespace mobimo::cli {
namespace {

namespace fs = std::filesystem;
using namespace mobimo::bci;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::min<double>(
      static_cast<double>(v.size() - 1), std::ceil(q * static_cast<double>(v.size())) - 1));
  return v[k];
}

std::vector<std::string> taskNames() {
  std::vector<std::string> n;
  for (int k = 0; k < kTaskCount; ++k) n.emplace_back(taskName(static_cast<MentalTask>(k)));
  return n;
}

Recording readOrFail(const std::string& path) {
  if (!fs::is_regular_file(path)) throw InputError(path + ": no such file");
  try {
    return readRecording(path);
  } catch (const SignalError& e) {
    throw InputError(e.what());
  }
}

// trials of `r` whose cue lies before (train) or after (test) `fraction` of the recording
Recording annotationsBefore(const Recording& r, double fraction, bool before) {
  Recording out = r;
  out.annotations.clear();
  const double cut = fraction * r.durationS();
  for (const Annotation& a : r.annotations) {
    if ((a.onset_s < cut) == before) out.annotations.push_back(a);
  }
  return out;
}

nlohmann::json confusionJson(const std::vector<int>& truth, const std::vector<int>& pred,
                             int classes) {
  std::vector<std::vector<int>> m(static_cast<std::size_t>(classes),
                                  std::vector<int>(static_cast<std::size_t>(classes), 0));
  for (std::size_t i = 0; i < truth.size(); ++i)
    ++m[static_cast<std::size_t>(truth[i])][static_cast<std::size_t>(pred[i])];
  return m;
}

double accuracyOf(const std::vector<int>& truth, const std::vector<int>& pred) {
  std::size_t ok = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) ok += truth[i] == pred[i];
  return truth.empty() ? 0.0 : static_cast<double>(ok) / static_cast<double>(truth.size());
}

struct LoadedNet {
  DenseNet net;
  ModelMeta meta;
  PreprocessOptions preprocess;
};

LoadedNet loadNet(const std::string& path) {
  if (!fs::is_regular_file(path)) throw InputError(path + ": no such model file");
  {
    std::ifstream in(path);
    if (in.peek() == '{')
      throw InputError(
          path + ": an FBCSP model; online decoding needs a ConvNet (--net hybrid|deep4|shallow)");
  }
  LoadedNet out;
  try {
    const ConvNet net = ConvNet::load(path, &out.meta);
    out.net = net.exportDense();
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  const auto& p = out.meta.extra.value("preprocess", nlohmann::json::object());
  out.preprocess.low_hz = p.value("low_hz", 4.0);
  out.preprocess.high_hz = p.value("high_hz", 38.0);
  out.preprocess.standardize_factor = p.value("standardize_factor", 1e-3);
  return out;
}

void addInfo(CLI::App& bci, Context& context) {
  auto* cmd = bci.add_subcommand(
      "info", "Header, channels (names, rates) and annotations of an EDF/EDF+/BDF/BDF+/GDF file");
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("FILE", *file, "EEG file")->required();
  cmd->add_flag("--json", *json, "print one JSON object");
  cmd->callback([file, json, &context] {
    if (!fs::is_regular_file(*file)) throw InputError(*file + ": no such file");
    RecordingInfo info;
    try {
      info = readInfo(*file);
    } catch (const SignalError& e) {
      throw InputError(e.what());
    }
    nlohmann::json channels = nlohmann::json::array(), ann = nlohmann::json::array();
    for (const ChannelInfo& c : info.channels) {
      channels.push_back({{"name", c.name},
                          {"rate_hz", c.rate_hz},
                          {"samples", c.samples},
                          {"unit", c.unit},
                          {"physical_min", c.physical_min},
                          {"physical_max", c.physical_max}});
    }
    for (const Annotation& a : info.annotations) {
      ann.push_back({{"onset_s", a.onset_s}, {"duration_s", a.duration_s}, {"text", a.text}});
    }
    const nlohmann::json j = {{"file", *file},
                              {"format", info.format},
                              {"duration_s", info.duration_s},
                              {"channels", channels},
                              {"annotations", ann}};
    if (*json) {
      printJson(j);
    } else {
      std::cout << *file << ": " << info.format << ", " << info.channels.size() << " channels, "
                << info.duration_s << " s, " << info.annotations.size() << " annotations\n";
      for (const ChannelInfo& c : info.channels)
        std::cout << "  " << c.name << "  " << c.rate_hz << " Hz  " << c.unit << "\n";
    }
    context.exit_code = 0;
  });
}

void addSynth(CLI::App& bci, Context& context) {
  auto* cmd = bci.add_subcommand(
      "synth", "Synthetic 64-channel EEG of the five mental tasks as EDF+ with cue annotations");
  struct Args {
    int subjects = 1, sessions = 1, trials = 100;
    double separability = 1.0;
    std::uint64_t seed = 1;
    std::string out;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--subjects", a->subjects, "subjects (anatomy and rhythm frequencies differ)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--sessions", a->sessions,
                  "sessions per subject (electrode gains, frequency drift)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--trials", a->trials,
                  "trials per session, classes balanced, 4 s each + 1.5-2.5 s rest")
      ->check(CLI::Range(5, 100000));
  cmd->add_option("--separability", a->separability,
                  "scale of the class effects (0 none, 1 textbook)")
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--seed", a->seed, "first subject's seed (subject k uses seed + k)");
  cmd->add_option("--out", a->out,
                  "EDF+ file; with several subjects or sessions STEM_subK_sesJ.edf")
      ->required();
  cmd->add_flag("--json", a->json, "print one JSON object");
  cmd->callback([a, &context] {
    nlohmann::json files = nlohmann::json::array();
    const fs::path out(a->out);
    for (int s = 0; s < a->subjects; ++s) {
      for (int k = 0; k < a->sessions; ++k) {
        SynthOptions o;
        o.separability = a->separability;
        o.subject_seed = a->seed + static_cast<std::uint64_t>(s);
        o.session = k;
        TrialSchedule sched;
        sched.trials = a->trials;
        const Recording r =
            synthesizeSession(o, sched, o.subject_seed * 1000 + static_cast<std::uint64_t>(k));
        fs::path file = out;
        if (a->subjects > 1 || a->sessions > 1) {
          file =
              out.parent_path() / (out.stem().string() + "_sub" + std::to_string(o.subject_seed) +
                                   "_ses" + std::to_string(k) + out.extension().string());
        }
        try {
          writeEdf(file.string(), r);
        } catch (const SignalError& e) {
          throw InputError(e.what());
        }
        std::cerr << "mobimo bci synth: " << file.string() << " (" << r.durationS() << " s)\n";
        files.push_back({{"file", file.string()},
                         {"subject_seed", o.subject_seed},
                         {"session", k},
                         {"duration_s", r.durationS()},
                         {"trials", a->trials}});
      }
    }
    if (a->json)
      printJson({{"files", files},
                 {"separability", a->separability},
                 {"channels", 64},
                 {"rate_hz", 250}});
    context.exit_code = 0;
  });
}

void addTrain(CLI::App& bci, Context& context) {
  auto* cmd = bci.add_subcommand("train",
                                 "Train a decoder (held-out accuracy; FBCSP + shrinkage LDA on the "
                                 "same split in the same run)");
  struct Args {
    std::vector<std::string> files, test;
    std::string net = "hybrid", out;
    int epochs = 30, threads = 2, batch = 32;
    double lr = 1e-3, holdout = 0.2, max_s = 0;
    double width = 1.0;
    bool branch_elu = false, json = false, no_fbcsp = false;
    std::uint64_t seed = 1;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("FILE", a->files, "training recordings (EDF+/BDF+ with task cues)")->required();
  cmd->add_option("--test", a->test,
                  "held-out sessions; without it the last --holdout of each file's trials");
  cmd->add_option("--holdout", a->holdout, "fraction of each file held out when no --test is given")
      ->check(CLI::Range(0.05, 0.9));
  cmd->add_option("--net", a->net, "hybrid | deep4 | shallow | fbcsp")
      ->check(CLI::IsMember({"hybrid", "deep4", "shallow", "fbcsp"}));
  cmd->add_option("--out", a->out, "model file (ConvNet: libtorch archive; fbcsp: JSON)")
      ->required();
  cmd->add_option("--epochs", a->epochs, "training epochs (cosine annealing over all of them)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--batch", a->batch, "batch size")->check(CLI::Range(1, 1024));
  cmd->add_option("--lr", a->lr, "AdamW learning rate");
  cmd->add_option("--threads", a->threads, "libtorch threads")->check(CLI::Range(1, 64));
  cmd->add_option("--max-seconds", a->max_s,
                  "stop after the epoch that crosses this training time");
  cmd->add_option("--width", a->width, "filter-count multiplier (1: braindecode's sizes)")
      ->check(CLI::Range(0.05, 4.0));
  cmd->add_flag("--branch-elu", a->branch_elu,
                "hybrid: ELU after each branch's final conv (the seed's text)");
  cmd->add_flag("--no-fbcsp", a->no_fbcsp, "skip the FBCSP peer");
  cmd->add_option("--seed", a->seed, "initialisation and crop sampling seed");
  cmd->add_flag("--json", a->json, "print one JSON object");
  cmd->callback([a, &context] {
    std::vector<Recording> train_raw, test_raw;
    for (const auto& f : a->files) {
      const Recording r = readOrFail(f);
      if (a->test.empty()) {
        train_raw.push_back(annotationsBefore(r, 1.0 - a->holdout, true));
        test_raw.push_back(annotationsBefore(r, 1.0 - a->holdout, false));
      } else {
        train_raw.push_back(r);
      }
    }
    for (const auto& f : a->test) test_raw.push_back(readOrFail(f));
    const std::vector<std::string> channels = train_raw.front().channels;
    for (const auto& r : train_raw) {
      if (r.channels != channels) throw InputError("training files differ in their channels");
    }
    const TrialWindow window;
    nlohmann::json out = {{"net", a->net}, {"classes", taskNames()}};
    // the classical peer on the same split
    double fbcsp_acc = -1;
    if (!a->no_fbcsp || a->net == "fbcsp") {
      const auto t0 = std::chrono::steady_clock::now();
      FbcspRun run;
      try {
        run = runFbcsp(train_raw, test_raw, window);
      } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
      }
      fbcsp_acc = run.accuracy;
      out["fbcsp_accuracy"] = run.accuracy;
      out["fbcsp_confusion"] = confusionJson(run.truth, run.predicted, kTaskCount);
      out["fbcsp_train_s"] =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (a->net == "fbcsp") {
        nlohmann::json model = run.model.toJson();
        model["format"] = "mobimo-bci-fbcsp";
        model["channels"] = channels;
        std::ofstream(a->out) << model.dump();
        out["accuracy"] = run.accuracy;
        out["confusion"] = out["fbcsp_confusion"];
        out["train_s"] = out["fbcsp_train_s"];
        out["trials_test"] = run.truth.size();
      }
    }
    if (a->net != "fbcsp") {
      PreprocessOptions pre;
      Trials train, test;
      for (const auto& r : train_raw) append(train, cutTrials(preprocess(r, pre), window));
      for (const auto& r : test_raw) append(test, cutTrials(preprocess(r, pre), window));
      NetOptions no;
      no.kind = *parseNetKind(a->net);
      no.channels = static_cast<int>(channels.size());
      no.classes = kTaskCount;
      no.width = a->width;
      no.branch_elu = a->branch_elu;
      ConvNet net(no, a->seed);
      TrainOptions to;
      to.epochs = a->epochs;
      to.batch = a->batch;
      to.lr = a->lr;
      to.threads = a->threads;
      to.seed = a->seed;
      to.max_seconds = a->max_s;
      to.verbose = true;
      std::cerr << "mobimo bci train: " << a->net << ", " << net.parameters()
                << " parameters, receptive field " << net.receptiveField() << " samples, "
                << train.size() << " training trials\n";
      const TrainReport rep = net.train(train, to);
      const std::vector<int> pred = net.predict(test);
      const double acc = accuracyOf(test.y, pred);
      ModelMeta meta;
      meta.channels = channels;
      meta.rate_hz = pre.rate_hz;
      meta.classes = taskNames();
      meta.extra = {{"preprocess",
                     {{"low_hz", pre.low_hz},
                      {"high_hz", pre.high_hz},
                      {"standardize_factor", pre.standardize_factor}}},
                    {"accuracy", acc},
                    {"fbcsp_accuracy", fbcsp_acc},
                    {"trials_train", train.size()}};
      net.save(a->out, meta);
      out["accuracy"] = acc;
      out["confusion"] = confusionJson(test.y, pred, kTaskCount);
      out["train_s"] = rep.train_s;
      out["epochs"] = rep.epochs;
      out["final_loss"] = rep.epoch_loss.empty() ? 0.0 : rep.epoch_loss.back();
      out["trials_train"] = train.size();
      out["trials_test"] = test.size();
      out["parameters"] = net.parameters();
      out["receptive_field"] = net.receptiveField();
      out["threads"] = a->threads;
    }
    out["model"] = a->out;
    if (a->json) {
      printJson(out);
    } else {
      std::cout << a->net << ": held-out accuracy " << out["accuracy"].get<double>() * 100 << " %";
      if (fbcsp_acc >= 0) std::cout << " (FBCSP+LDA " << fbcsp_acc * 100 << " %)";
      std::cout << "\n";
    }
    context.exit_code = 0;
  });
}

void addDecode(CLI::App& bci, Context& context) {
  auto* cmd = bci.add_subcommand("decode",
                                 "Online decoding of a replayed recording: a prediction every 200 "
                                 "ms, commands above a threshold");
  struct Args {
    std::string model, replay;
    bool realtime = false, json = false;
    double threshold = 0.55, refractory = 1.0, gap_at = -1, smoothing = 0.6;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("MODEL", a->model, "ConvNet model file (bci train)")->required();
  cmd->add_option("--replay", a->replay, "EEG file replayed block by block")->required();
  cmd->add_flag("--realtime", a->realtime,
                "pace the replay at real-time speed (default: as fast as possible)");
  cmd->add_option("--threshold", a->threshold, "smoothed probability needed to emit")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--smoothing", a->smoothing, "exponential smoothing of the step probabilities")
      ->check(CLI::Range(0.0, 0.99));
  cmd->add_option("--refractory", a->refractory, "seconds after a command without another")
      ->check(CLI::Range(0.0, 60.0));
  cmd->add_option("--gap-at", a->gap_at,
                  "fault injection: drop 0.5 s of samples at this stream time");
  cmd->add_flag("--json", a->json, "print one JSON object");
  cmd->callback([a, &context] {
    const LoadedNet m = loadNet(a->model);
    const Recording rec = readOrFail(a->replay);
    DecoderOptions d;
    d.threshold = a->threshold;
    d.refractory_s = a->refractory;
    d.smoothing = a->smoothing;
    std::optional<OnlineDecoder> decoder;
    try {
      decoder.emplace(m.net, m.meta, rec.channels, rec.rate_hz, m.preprocess, d);
    } catch (const std::invalid_argument& e) {
      throw InputError(a->replay + ": " + e.what() + " (the model needs " +
                       std::to_string(m.meta.channels.size()) + " channels)");
    }
    const long block = std::lround(0.2 * rec.rate_hz);
    std::vector<DecodedCommand> commands;
    const auto wall0 = std::chrono::steady_clock::now();
    for (long at = 0; at + block <= rec.samples(); at += block) {
      const double t = static_cast<double>(at) / rec.rate_hz;
      if (a->gap_at >= 0 && t >= a->gap_at && t < a->gap_at + 0.5) continue;
      if (a->realtime) std::this_thread::sleep_until(wall0 + std::chrono::duration<double>(t));
      for (const auto& c : decoder->feed(rec.data.middleCols(at, block), t)) commands.push_back(c);
    }
    // a command is correct when it names the task cued at that time (lagging the cue's end by
    // one refractory period); outside every cue it is a false command (the user rests)
    int correct = 0;
    nlohmann::json list = nlohmann::json::array();
    int trials = 0, trials_ok = 0;
    for (const auto& c : commands) {
      int cued = static_cast<int>(MentalTask::Rest);
      for (const Annotation& an : rec.annotations) {
        const auto task = parseTask(an.text);
        if (task && c.time_s >= an.onset_s &&
            c.time_s < an.onset_s + std::max(0.0, an.duration_s) + 0.5)
          cued = static_cast<int>(*task);
      }
      correct += c.task == cued;
      list.push_back({{"time_s", c.time_s},
                      {"command", std::string(taskName(static_cast<MentalTask>(c.task)))},
                      {"cued", std::string(taskName(static_cast<MentalTask>(cued)))},
                      {"confidence", c.confidence}});
    }
    for (const Annotation& an : rec.annotations) {
      const auto task = parseTask(an.text);
      if (!task) continue;
      ++trials;
      int first = static_cast<int>(MentalTask::Rest);
      for (const auto& c : commands) {
        if (c.time_s >= an.onset_s && c.time_s < an.onset_s + std::max(0.0, an.duration_s) + 0.5) {
          first = c.task;
          break;
        }
      }
      trials_ok += first == static_cast<int>(*task);
    }
    std::vector<double> lat, cpu;
    for (const auto& s : decoder->steps()) {
      lat.push_back(s.latency_ms);
      cpu.push_back(s.cpu_ms);
    }
    const nlohmann::json out = {
        {"model", a->model},
        {"replay", a->replay},
        {"steps", lat.size()},
        {"commands", commands.size()},
        {"correct_commands", correct},
        {"command_accuracy",
         commands.empty() ? 0.0
                          : static_cast<double>(correct) / static_cast<double>(commands.size())},
        {"trials", trials},
        {"trial_accuracy", trials ? static_cast<double>(trials_ok) / trials : 0.0},
        {"latency_ms_p50", percentile(lat, 0.5)},
        {"latency_ms_p99", percentile(lat, 0.99)},
        {"latency_cpu_ms_p50", percentile(cpu, 0.5)},
        {"latency_cpu_ms_p99", percentile(cpu, 0.99)},
        {"gaps", decoder->gaps()},
        {"threshold", d.threshold},
        {"refractory_s", d.refractory_s},
        {"command_list", list}};
    if (a->json) {
      printJson(out);
    } else {
      std::cout << commands.size() << " commands, " << correct << " correct; trial accuracy "
                << out["trial_accuracy"].get<double>() * 100 << " %; step latency p50 "
                << percentile(lat, 0.5) << " ms, p99 " << percentile(lat, 0.99) << " ms\n";
    }
    context.exit_code = 0;
  });
}

void addBench(CLI::App& bci, Context& context) {
  auto* cmd = bci.add_subcommand("bench",
                                 "Latency of one 200-ms decoding step (64 ch, 250 Hz, one core): "
                                 "streaming vs recomputing the window");
  struct Args {
    int steps = 300, channels = 64;
    std::string net = "hybrid", model;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--steps", a->steps, "decoding steps measured")->check(CLI::Range(10, 100000));
  cmd->add_option("--net", a->net,
                  "hybrid | deep4 | shallow (randomly initialised, braindecode sizes)")
      ->check(CLI::IsMember({"hybrid", "deep4", "shallow"}));
  cmd->add_option("--model", a->model, "a trained model instead of a random net");
  cmd->add_flag("--json", a->json, "print one JSON object");
  cmd->callback([a, &context] {
    setTorchThreads(1);
    std::optional<ConvNet> torch_net;
    DenseNet net;
    ModelMeta meta;
    PreprocessOptions pre;
    if (!a->model.empty()) {
      try {
        torch_net.emplace(ConvNet::load(a->model, &meta));
      } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
      }
    } else {
      NetOptions no;
      no.kind = *parseNetKind(a->net);
      no.channels = a->channels;
      torch_net.emplace(no, 1);
      meta.channels = electrodeNames();
      meta.rate_hz = 250;
    }
    net = torch_net->exportDense();
    SynthOptions so;
    EegSynthesizer synth(so, 7);
    const int rf = net.receptiveField();
    const long step = 50;
    OnlineDecoder decoder(net, meta, electrodeNames(), 250.0, pre, {});
    // warm-up: fill the receptive field
    for (int k = 0; k < (rf / step) + 3; ++k)
      decoder.feed(synth.generate(MentalTask::Rest, step), k * 0.2);
    const std::size_t warm_steps = decoder.steps().size();
    Preprocessor window_pre(electrodeNames(), 250.0, [&] {
      PreprocessOptions p = pre;
      p.channels = meta.channels;
      return p;
    }());
    Eigen::MatrixXf window =
        Eigen::MatrixXf::Zero(static_cast<long>(meta.channels.size()), rf + step - 1);
    std::vector<double> eigen_ms, torch_ms;
    double t = static_cast<double>(warm_steps) * 0.2;
    for (int k = 0; k < a->steps; ++k, t += 0.2) {
      const Eigen::MatrixXf raw =
          synth.generate(k % 7 == 0 ? MentalTask::Feet : MentalTask::Rest, step);
      decoder.feed(raw, t);
      // peers: recompute the whole window (the outputs of its newest 50 samples) from scratch
      const Eigen::MatrixXf x = window_pre.process(raw);
      window.leftCols(window.cols() - step) = window.rightCols(window.cols() - step).eval();
      window.rightCols(step) = x;
      auto t0 = std::chrono::steady_clock::now();
      const Eigen::MatrixXf e = denseForward(net, window);
      eigen_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      t0 = std::chrono::steady_clock::now();
      const Eigen::MatrixXf tp = torch_net->denseLogProbs(window);
      torch_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      if (e.cols() != step || tp.cols() != step) throw std::logic_error("bench: window outputs");
    }
    std::vector<double> lat, cpu;
    for (std::size_t k = warm_steps; k < decoder.steps().size(); ++k) {
      lat.push_back(decoder.steps()[k].latency_ms);
      cpu.push_back(decoder.steps()[k].cpu_ms);
    }
    const nlohmann::json out = {{"channels", net.channels},
                                {"rate_hz", 250},
                                {"net", a->model.empty() ? a->net : a->model},
                                {"receptive_field", rf},
                                {"steps", lat.size()},
                                {"threads", 1},
                                {"step_ms_p50", percentile(lat, 0.5)},
                                {"step_ms_p99", percentile(lat, 0.99)},
                                {"step_ms_max", percentile(lat, 1.0)},
                                {"step_cpu_ms_p50", percentile(cpu, 0.5)},
                                {"step_cpu_ms_p99", percentile(cpu, 0.99)},
                                {"load_average",
                                 [] {
                                   double l[1] = {0};
                                   return getloadavg(l, 1) == 1 ? l[0] : -1.0;
                                 }()},
                                {"recompute_eigen_ms_p50", percentile(eigen_ms, 0.5)},
                                {"recompute_eigen_ms_p99", percentile(eigen_ms, 0.99)},
                                {"recompute_torch_ms_p50", percentile(torch_ms, 0.5)},
                                {"recompute_torch_ms_p99", percentile(torch_ms, 0.99)}};
    if (a->json) {
      printJson(out);
    } else {
      std::cout << "step p50 " << out["step_ms_p50"].get<double>() << " ms, p99 "
                << out["step_ms_p99"].get<double>() << " ms (recompute: Eigen p50 "
                << out["recompute_eigen_ms_p50"].get<double>() << " ms, libtorch p50 "
                << out["recompute_torch_ms_p50"].get<double>() << " ms)\n";
    }
    context.exit_code = 0;
  });
}

void addStudy(CLI::App& bci, Context& context) {
  auto* cmd = bci.add_subcommand("study",
                                 "Simulated BCI user study (Table 6.1): scripted intent -> "
                                 "synthetic EEG -> decoder -> goal menu");
  struct Args {
    std::string goal = "s1", model, scenes = "scenes/assist";
    int runs = 3;
    double separability = 1.0, threshold = 0.55, refractory = 1.0, reaction = 1.0;
    std::uint64_t subject = 1, seed = 1;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--goal", a->goal, "s1 .. s5 (docs/assist.md)")
      ->check(CLI::IsMember({"s1", "s2", "s3", "s4", "s5"}));
  cmd->add_option("--model", a->model, "ConvNet trained on this subject (bci train)")->required();
  cmd->add_option("--runs", a->runs, "runs")->check(CLI::Range(1, 100));
  cmd->add_option("--subject-seed", a->subject,
                  "the synthetic subject (as given to bci synth --seed)");
  cmd->add_option("--separability", a->separability, "as given to bci synth")
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--threshold", a->threshold, "decoder confidence threshold")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--refractory", a->refractory, "decoder refractory time [s]")
      ->check(CLI::Range(0.0, 60.0));
  cmd->add_option("--reaction", a->reaction, "user's rest after each menu change [s]")
      ->check(CLI::Range(0.0, 60.0));
  cmd->add_option("--scenes", a->scenes, "folder of domestic.pddl and domestic-sN.pddl");
  cmd->add_option("--seed", a->seed, "EEG noise seed");
  cmd->add_flag("--json", a->json, "print one JSON object");
  cmd->callback([a, &context] {
    const LoadedNet m = loadNet(a->model);
    StudyOptions o;
    o.scene_dir = a->scenes;
    o.goal = a->goal;
    o.runs = a->runs;
    o.subject.subject_seed = a->subject;
    o.subject.separability = a->separability;
    o.decoder.threshold = a->threshold;
    o.decoder.refractory_s = a->refractory;
    o.reaction_s = a->reaction;
    o.preprocess = m.preprocess;
    o.seed = a->seed;
    const StudyResult r = runStudy(m.net, m.meta, o);
    nlohmann::json j = r.toJson();
    j["model"] = a->model;
    if (a->json) {
      printJson(j);
    } else {
      std::cout << a->goal << ": reached " << j["reached"].get<int>() << "/" << a->runs
                << ", accuracy " << j["accuracy"]["mean"].get<double>() * 100 << " %, time "
                << j["time_s"]["mean"].get<double>() << " s, steps "
                << j["steps"]["mean"].get<double>() << ", path optimality "
                << j["path_optimality"]["mean"].get<double>() * 100 << " %, time/step "
                << j["time_per_step_s"]["mean"].get<double>() << " s\n";
    }
    context.exit_code = 0;
  });
}

}  // namespace

void addBciCommand(CLI::App& app, Context& context) {
  CLI::App* bci = app.add_subcommand(
      "bci",
      "EEG decoding (seed Section 6.2): EDF+/BDF+/GDF files, synthetic EEG, the hybrid ConvNet "
      "(and Deep4/Shallow) with FBCSP+LDA as peer, online decoding driving the goal menu");
  bci->require_subcommand(1);
  addInfo(*bci, context);
  addSynth(*bci, context);
  addTrain(*bci, context);
  addDecode(*bci, context);
  addBench(*bci, context);
  addStudy(*bci, context);
}

}  // namespace mobimo::cli
#endif
