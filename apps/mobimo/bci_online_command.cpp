// mobimo bci decode | stream | bench | study: the online decoder on a replayed recording, its step
// latency, and the simulated user study on the goal menu (seed Section 6.2, Table 6.1). Added to
// the `bci` group by addBciCommand (bci_command.cpp). Thin over mobimo::bci.
#ifdef MOBIMO_HAS_BCI
#include "cli.hpp"
#include "cli_options.hpp"

#include <mobimo/bci/experiments.hpp>
#include <mobimo/bci/sample_stream.hpp>
#include <mobimo/bci/study.hpp>

#include <memory>

namespace mobimo::cli {
namespace {

// The online decoder's options, shared by `decode` and `study` (one block, one meaning).
void addDecoderOptions(CLI::App& cmd, bci::DecoderOptions& d, bool smoothing) {
  cmd.add_option("--threshold", d.threshold, "smoothed probability needed to emit a command")
      ->check(CLI::Range(0.0, 1.0));
  if (smoothing)
    cmd.add_option("--smoothing", d.smoothing, "exponential smoothing of the step probabilities")
        ->check(CLI::Range(0.0, 0.99));
  cmd.add_option("--refractory", d.refractory_s, "seconds after a command without another")
      ->check(CLI::Range(0.0, 60.0));
}

void printDecoding(const bci::ReplayResult& r) {
  std::cout << r.commands.size() << " commands, " << r.correct_commands
            << " correct; trial accuracy "
            << (r.trials ? static_cast<double>(r.trials_correct) / r.trials : 0.0) * 100
            << " %; step latency p50 " << bci::nearestRankPercentile(r.latency_ms, 0.5)
            << " ms, p99 " << bci::nearestRankPercentile(r.latency_ms, 0.99) << " ms\n";
}

void addDecode(CLI::App& bci, Context& context) {
  auto* cmd = bci.add_subcommand(
      "decode",
      "Online decoding of a replayed recording (--replay) or of samples over a local socket "
      "(--socket PORT, framing in docs/bci.md; send with `bci stream`): a prediction every 200 "
      "ms, commands above a threshold");
  auto model = std::make_shared<std::string>(), replay = std::make_shared<std::string>();
  auto o = std::make_shared<bci::ReplayOptions>();
  auto socket = std::make_shared<bci::SocketDecodeOptions>();
  auto port = std::make_shared<int>(-1);
  o->decoder.threshold = 0.55;
  o->decoder.refractory_s = 1.0;
  o->decoder.smoothing = 0.6;
  cmd->add_option("MODEL", *model, "ConvNet model file (bci train)")->required();
  auto* from_file = cmd->add_option("--replay", *replay, "EEG file replayed block by block");
  auto* from_socket =
      cmd->add_option("--socket", *port, "listen on 127.0.0.1:PORT for one sender (0: any port)")
          ->check(CLI::Range(0, 65535));
  from_file->excludes(from_socket);
  cmd->add_option("--cues", socket->cues, "--socket: recording whose cue annotations score it");
  cmd->add_option("--accept-timeout", socket->accept_timeout_s, "--socket: seconds to wait");
  cmd->add_flag("--realtime", o->realtime,
                "pace the replay at real-time speed (default: as fast as possible)");
  addDecoderOptions(*cmd, o->decoder, true);
  cmd->add_option("--gap-at", o->gap_at,
                  "fault injection: drop 0.5 s of samples at this stream time");
  addJsonRun(
      cmd, context,
      [model, replay, o, socket, port] {
        const bci::DecoderModel m = bci::loadDecoderModel(*model);
        if (*port < 0) {
          if (replay->empty()) throw InputError("bci decode: give --replay FILE or --socket PORT");
          return bci::replayDecoding(m, *model, *replay, *o);
        }
        bci::SocketDecodeOptions s = *socket;
        s.decoder = o->decoder;
        s.port = *port;
        s.on_listening = [](int p) {
          std::cerr << "mobimo bci decode: listening on 127.0.0.1:" << p << std::endl;
        };
        return bci::decodeSocketStream(m, *model, s);
      },
      printDecoding);
}

void addStream(CLI::App& bci, Context& context) {
  auto* cmd = bci.add_subcommand(
      "stream",
      "Send a recording's samples to `bci decode --socket PORT` (framing in docs/bci.md)");
  auto file = std::make_shared<std::string>();
  auto port = std::make_shared<int>(0);
  auto o = std::make_shared<bci::StreamSendOptions>();
  cmd->add_option("FILE", *file, "EEG file")->required();
  cmd->add_option("--port", *port, "the decoder's port on 127.0.0.1")
      ->required()
      ->check(CLI::Range(1, 65535));
  cmd->add_option("--block", o->block, "samples per frame")->check(CLI::Range(1, 65536));
  cmd->add_flag("--realtime", o->realtime, "pace the frames at the recording's rate");
  cmd->add_option("--gap-at", o->gap_at, "fault injection: skip 0.5 s of frames from this time");
  cmd->add_option("--connect-timeout", o->connect_timeout_s, "seconds to retry connecting");
  cmd->callback([file, port, o, &context] {
    const int frames = bci::sendRecording(bci::readRecordingFile(*file), *port, *o);
    std::cerr << "mobimo bci stream: " << frames << " frames sent\n";
    context.exit_code = 0;
  });
}

void addBench(CLI::App& bci, Context& context) {
  auto* cmd = bci.add_subcommand("bench",
                                 "Latency of one 200-ms decoding step (64 ch, 250 Hz, one core): "
                                 "streaming vs recomputing the window");
  auto o = std::make_shared<bci::StepBenchmarkOptions>();
  cmd->add_option("--steps", o->steps, "decoding steps measured")->check(CLI::Range(10, 100000));
  cmd->add_option("--net", o->net,
                  "hybrid | deep4 | shallow (randomly initialised, braindecode sizes)")
      ->check(CLI::IsMember({"hybrid", "deep4", "shallow"}));
  cmd->add_option("--model", o->model, "a trained model instead of a random net");
  addJsonRun(
      cmd, context, [o] { return bci::benchmarkDecodingStep(*o); },
      [](const bci::StepBenchmarkResult& r) {
        const auto p50 = [](const std::vector<double>& v) {
          return bci::nearestRankPercentile(v, 0.5);
        };
        std::cout << "step p50 " << p50(r.step_ms) << " ms, p99 "
                  << bci::nearestRankPercentile(r.step_ms, 0.99) << " ms (recompute: Eigen p50 "
                  << p50(r.recompute_eigen_ms) << " ms, libtorch p50 " << p50(r.recompute_torch_ms)
                  << " ms)\n";
      });
}
void addStudy(CLI::App& bci, Context& context) {
  auto* cmd = bci.add_subcommand("study",
                                 "Simulated BCI user study (Table 6.1): scripted intent -> "
                                 "synthetic EEG -> decoder -> goal menu");
  auto model = std::make_shared<std::string>();
  auto o = std::make_shared<bci::StudyOptions>();
  cmd->add_option("--goal", o->goal, "s1 .. s5 (docs/assist.md)")
      ->check(CLI::IsMember({"s1", "s2", "s3", "s4", "s5"}));
  cmd->add_option("--model", *model, "ConvNet trained on this subject (bci train)")->required();
  cmd->add_option("--runs", o->runs, "runs")->check(CLI::Range(1, 100));
  cmd->add_option("--subject-seed", o->subject.subject_seed,
                  "the synthetic subject (as given to bci synth --seed)");
  cmd->add_option("--separability", o->subject.separability, "as given to bci synth")
      ->check(CLI::Range(0.0, 10.0));
  addDecoderOptions(*cmd, o->decoder, false);
  cmd->add_option("--reaction", o->reaction_s, "user's rest after each menu change [s]")
      ->check(CLI::Range(0.0, 60.0));
  cmd->add_option("--scenes", o->scene_dir, "folder of domestic.pddl and domestic-sN.pddl");
  cmd->add_option("--seed", o->seed, "EEG noise seed");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "print one JSON object");
  cmd->callback([model, o, json, &context] {
    const bci::DecoderModel m = bci::loadDecoderModel(*model);
    bci::StudyOptions options = *o;
    options.preprocess = m.preprocess;
    nlohmann::json j = bci::runStudy(m.net, m.meta, options).toJson();
    j["model"] = *model;
    if (*json) {
      printJson(j);
    } else {
      std::cout << o->goal << ": reached " << j["reached"].get<int>() << "/" << o->runs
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

void addBciOnlineCommands(CLI::App& bci, Context& context) {
  addDecode(bci, context);
  addStream(bci, context);
  addBench(bci, context);
  addStudy(bci, context);
}

}  // namespace mobimo::cli
#endif
