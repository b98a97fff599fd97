// mobimo bci info | synth | train: EEG files and offline decoder training (seed Section 6.2);
// the online commands (decode, bench, study) are in bci_online_command.cpp. Thin over
// mobimo::bci (experiments.hpp).
#ifdef MOBIMO_HAS_BCI
#include "cli.hpp"
#include "cli_options.hpp"

#include <mobimo/bci/experiments.hpp>

#include <filesystem>
#include <memory>

namespace mobimo::cli {
namespace {

void addInfo(CLI::App& bci, Context& context) {
  auto* cmd = bci.add_subcommand(
      "info", "Header, channels (names, rates) and annotations of an EDF/EDF+/BDF/BDF+/GDF file");
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("FILE", *file, "EEG file")->required();
  cmd->add_flag("--json", *json, "print one JSON object");
  cmd->callback([file, json, &context] {
    if (!std::filesystem::is_regular_file(*file)) throw InputError(*file + ": no such file");
    const bci::RecordingInfo info = bci::readInfo(*file);
    if (*json) {
      printJson(bci::toJson(info, *file));
    } else {
      std::cout << *file << ": " << info.format << ", " << info.channels.size() << " channels, "
                << info.duration_s << " s, " << info.annotations.size() << " annotations\n";
      for (const bci::ChannelInfo& c : info.channels)
        std::cout << "  " << c.name << "  " << c.rate_hz << " Hz  " << c.unit << "\n";
    }
    context.exit_code = 0;
  });
}

void addSynth(CLI::App& bci, Context& context) {
  auto* cmd = bci.add_subcommand(
      "synth", "Synthetic 64-channel EEG of the five mental tasks as EDF+ with cue annotations");
  auto a = std::make_shared<bci::SynthCohortOptions>();
  auto json = std::make_shared<bool>(false);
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
  cmd->add_flag("--json", *json, "print one JSON object");
  cmd->callback([a, json, &context] {
    const auto files = bci::writeSynthCohort(*a, [](const bci::SynthFile& f) {
      std::cerr << "mobimo bci synth: " << f.file << " (" << f.duration_s << " s)\n";
    });
    if (*json) printJson(bci::toJson(files, a->separability));
    context.exit_code = 0;
  });
}

void addTrain(CLI::App& bci, Context& context) {
  auto* cmd = bci.add_subcommand("train",
                                 "Train a decoder (held-out accuracy; FBCSP + shrinkage LDA on the "
                                 "same split in the same run)");
  auto a = std::make_shared<bci::DecoderTrainingOptions>();
  auto no_fbcsp = std::make_shared<bool>(false);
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
  cmd->add_option("--lr", a->lr, "AdamW learning rate (cosine-annealed to 0)");
  cmd->add_option("--weight-decay", a->weight_decay, "AdamW weight decay");
  cmd->add_option("--crop", a->crop,
                  "0: whole 3.5-s trial windows, every dense output a crop (braindecode); N: "
                  "randomly shifted N-sample windows (the seed's)")
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--threads", a->threads, "libtorch threads")->check(CLI::Range(1, 64));
  cmd->add_option("--max-seconds", a->max_seconds,
                  "stop after the epoch that crosses this training time");
  cmd->add_option("--width", a->width, "filter-count multiplier (1: braindecode's sizes)")
      ->check(CLI::Range(0.05, 4.0));
  cmd->add_flag("--branch-elu", a->branch_elu,
                "hybrid: ELU after each branch's final conv (the seed's text)");
  cmd->add_flag("--no-fbcsp", *no_fbcsp, "skip the FBCSP peer");
  cmd->add_option("--seed", a->seed, "initialisation and crop sampling seed");
  addJsonRun(
      cmd, context,
      [a, no_fbcsp] {
        bci::DecoderTrainingOptions options = *a;
        options.fbcsp_peer = !*no_fbcsp;
        options.log = [](const std::string& line) { std::cerr << line << "\n"; };
        return bci::trainDecoder(options);
      },
      [](const bci::DecoderTrainingResult& r) {
        std::cout << r.net << ": held-out accuracy " << r.accuracy * 100 << " %";
        if (r.fbcsp_accuracy) std::cout << " (FBCSP+LDA " << *r.fbcsp_accuracy * 100 << " %)";
        std::cout << "\n";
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
  addBciOnlineCommands(*bci, context);  // decode, bench, study (bci_online_command.cpp)
}

}  // namespace mobimo::cli
#endif
