#pragma once
// The seed's BCI control experiment (Section 6.2, Table 6.1) with a simulated user: the user is
// instructed a goal (the study scenes S1-S5), follows the shortest command sequence to it in the
// goal menu (GoalMenu::shortestCommands on the menu the user sees, so a wrong command is
// corrected from wherever it led), performs the mental task of each intended command
// (right hand = up, feet = down, rotation = select, words = back, the seed's order), and the
// synthetic EEG of that task goes through the online decoder; every decoded command goes to the
// knowledge base's goal menu (MenuService::command, the function behind `POST /menu/command`).
// S5 needs two goals, as in the seed: fill the balloon glass with red wine, then give it; the
// first goal's effect is written to the knowledge base, whose change record updates the menu.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mobimo/bci/nets.hpp"
#include "mobimo/bci/streaming.hpp"
#include "mobimo/bci/synth.hpp"

namespace mobimo::bci {

struct StudyOptions {
  std::string scene_dir = "scenes/assist";  ///< domestic.pddl, domestic-s1..s5.pddl
  std::string goal = "s1";                  ///< s1 .. s5
  int runs = 3;
  SynthOptions subject;      ///< the user's EEG (must be the subject the model was trained on)
  double reaction_s = 1.0;   ///< rest after each menu change before the next intention
  double max_run_s = 900.0;  ///< a run that has not reached the goal by then fails
  DecoderOptions decoder;
  PreprocessOptions preprocess;
  std::uint64_t seed = 1;
  /// A perfect decoder (every command as intended, one step after the intention): checks the
  /// user model and the menu plumbing without EEG.
  bool oracle = false;
};

struct StudyRun {
  bool reached = false;
  double time_s = 0.0;
  int steps = 0;          ///< menu commands executed
  int minimal_steps = 0;  ///< shortestCommands from the start (both goals for S5)
  int correct = 0;        ///< commands equal to the user's intention
  double accuracy() const { return steps > 0 ? static_cast<double>(correct) / steps : 0.0; }
  double pathOptimality() const {
    return steps > 0 ? static_cast<double>(minimal_steps) / steps : 0.0;
  }
  double timePerStep() const { return steps > 0 ? time_s / steps : 0.0; }
};

struct StudyResult {
  std::string goal;
  std::vector<StudyRun> runs;
  nlohmann::json toJson() const;  ///< per run and mean/std of Table 6.1's five metrics
};

/// Runs the study with the trained network (`meta` from its model file).
StudyResult runStudy(const DenseNet& net, const ModelMeta& meta, const StudyOptions& options);

}  // namespace mobimo::bci
