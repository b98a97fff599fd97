#pragma once
// Synthetic EEG for tests and demos (no recording ships): 64 electrodes of the 10-10 system, a
// source model with volume conduction (each source reaches the electrodes through a Gaussian of
// the scalp distance), 1/f background, posterior alpha, sensorimotor mu and beta, and for each of
// the seed's five mental tasks (Section 6.2: right hand fingers, feet toes, object rotation, word
// generation, rest) a class-specific change of those rhythms:
//   right hand: mu/beta desynchronisation (ERD) over the left sensorimotor cortex (C3)
//   feet:       ERD over the vertex (Cz)
//   rotation:   parietal alpha ERD (P3/Pz/P4) with right-parietal theta increase
//   words:      left frontal (F7/FC5) beta increase and frontal-midline theta (Fz)
//   rest:       no task change (posterior alpha slightly up)
// plus eye blinks on the frontal electrodes. `separability` scales every class change (0: none,
// 1: a strong textbook effect). Subjects differ in their rhythm frequencies and source positions,
// sessions in electrode gains and a small frequency drift, so held-out sessions are harder than
// held-out trials of the same session.
#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "mobimo/bci/signal.hpp"

namespace mobimo::bci {

/// The seed's five mental tasks, in the order the seed lists them (and their menu commands).
enum class MentalTask { RightHand = 0, Feet = 1, Rotation = 2, Words = 3, Rest = 4 };
inline constexpr int kTaskCount = 5;
/// "right_hand", "feet", "rotation", "words", "rest" (the EDF+ cue annotations).
std::string_view taskName(MentalTask task);
std::optional<MentalTask> parseTask(std::string_view name);

/// The 64 electrode names (10-10 system) and their positions on a unit disc (azimuthal
/// projection: Cz at the centre, the T7-Fpz-T8-Oz circle at radius 1; x right, y nose).
const std::vector<std::string>& electrodeNames();
Eigen::Vector2d electrodePosition(std::string_view name);

struct SynthOptions {
  double rate_hz = 250.0;
  double separability = 1.0;   ///< scale of every class effect
  double blink_rate_hz = 0.2;  ///< eye blinks per second
  std::uint64_t subject_seed = 1;
  int session = 0;  ///< sessions of one subject share its anatomy, not its electrode gains
};

/// A continuous generator (filters keep their state between calls), so trials and the online
/// study's free-running intent sequence come from the same process.
class EegSynthesizer {
 public:
  explicit EegSynthesizer(const SynthOptions& options, std::uint64_t noise_seed = 0);
  /// `samples` more samples (64 x samples, uV) while the user performs `task`; the class change
  /// fades in and out over 0.5 s (ERD onset), so short switches are realistic.
  Eigen::MatrixXf generate(MentalTask task, long samples);
  const SynthOptions& options() const { return options_; }

 private:
  // A cortical source: pink background or a narrow-band rhythm (a noise-driven damped
  // oscillator), with a per-task amplitude change.
  struct Source {
    bool pink = false;
    double amplitude = 1.0;            // uV (standard deviation at the source)
    double a1 = 0, a2 = 0, drive = 0;  // AR(2) resonator
    double y1 = 0, y2 = 0;
    std::array<double, 7> p{};                // pink filter state
    std::array<double, kTaskCount> change{};  // relative amplitude change per task
  };
  void step(MentalTask task, Eigen::Ref<Eigen::VectorXf> out);

  SynthOptions options_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  std::vector<Source> sources_;
  Eigen::MatrixXf mixing_;                  // 64 x sources
  Eigen::VectorXf gains_;                   // per electrode (session)
  Eigen::VectorXf blink_weights_;           // per electrode
  std::array<double, kTaskCount> level_{};  // current fade-in of each class effect, 0..1
  double blink_left_ = 0.0;                 // samples left of the current blink
  double blink_length_ = 0.0;
  double blink_amplitude_ = 0.0;
};

struct TrialSchedule {
  int trials = 100;          ///< per session, classes balanced and shuffled
  double task_s = 4.0;       ///< each mental task lasts this long after its cue
  double break_min_s = 1.5;  ///< rest between tasks (performed as `rest`, not a trial)
  double break_max_s = 2.5;
};

/// One session: trials in random order, each annotated at its cue with the task's name and
/// duration, as EDF+ annotations.
Recording synthesizeSession(const SynthOptions& options, const TrialSchedule& schedule,
                            std::uint64_t noise_seed);

}  // namespace mobimo::bci
