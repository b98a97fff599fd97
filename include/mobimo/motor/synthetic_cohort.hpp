#pragma once
// Synthetic cohorts for checking the whole pipeline on data with known answers.
//
// A subject is the 19-DOF model scaled by a random body size. A trial is a pouring-like hand
// task (seed Section 3.1.2): a minimum-jerk transfer of the hand towards the body midline, a
// pouring tilt of the hand about the forward axis and the tilt back, with random amplitudes.
// The human joint trajectory is the tracking controller's answer with the subject's true joint
// weights (the group profile times log-normal subject and trial noise) plus smooth "motor
// noise" (a few low-frequency sinusoids per joint). Trials are written as MVNX v4 files with all
// 23 MVN segments (the other arm rests, the legs copy the pelvis), readable by the shared reader.
#include <mobimo/motor/mvnx_writer.hpp>
#include <mobimo/motor/upper_body_model.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mobimo::motor {

enum class WeightProfile {
  Proximal,     ///< weights falling along the arm (the seed's healthy strategy)
  Distributed,  ///< even arm weights (the seed's PD strategy)
};
std::string_view profileName(WeightProfile profile);  ///< "proximal" or "distributed"
std::optional<WeightProfile> profileFromName(std::string_view name);
/// True joint weights of a profile, dim 19 (spine 0.4 in both; arm as described above).
Eigen::VectorXd profileWeights(WeightProfile profile);

struct SyntheticCohortParams {
  WeightProfile profile = WeightProfile::Proximal;
  Side side = Side::Left;
  int subjects = 6;
  int trials = 6;  ///< per subject
  std::uint64_t seed = 1;
  double duration_s = 6.0;
  double frame_rate = 120.0;        ///< [Hz]
  double body_size_sd = 0.05;       ///< relative SD of the subject's size
  double subject_weight_sd = 0.08;  ///< SD of log weight between subjects
  double trial_weight_sd = 0.04;    ///< SD of log weight between trials
  double motor_noise_rad = 0.004;   ///< amplitude of the smooth joint noise [rad]
  bool write_joint_angles = true;   ///< add MVN-style jointAngle (ZXY Euler, deg)
  std::string prefix;               ///< file prefix; empty: the profile name
};

struct SyntheticTrial {
  std::string subject;      ///< "<prefix>-S01"
  int trial = 0;            ///< 1-based
  std::string path;         ///< written file ("" when not written)
  Eigen::VectorXd weights;  ///< true weights, dim 19
  BodyDimensions dimensions;
  Eigen::MatrixXd q;  ///< human joint trajectory written [rad], 19 x frames
};

/// One trial in memory for `model` (its side) with true `weights` (dim 19): returns the joint
/// trajectory, 19 x round(duration * rate) + 1. `seed` fixes the task amplitudes and the noise.
Eigen::MatrixXd synthesizeTrial(const UpperBodyModel& model, const Eigen::VectorXd& weights,
                                double duration_s, double frame_rate, double motor_noise_rad,
                                std::uint64_t seed);

/// MVNX document (23 segments) of a joint trajectory q (19 x frames) of `model`.
MvnxDocument recordingDocument(const UpperBodyModel& model, const Eigen::MatrixXd& q,
                               double frame_rate, bool joint_angles);

/// Writes subjects x trials files "<prefix>-Sxx_Tyy.mvnx" and "truth.csv" (file, subject, true
/// weights) into `directory` (created if needed). Deterministic for a given seed.
std::vector<SyntheticTrial> writeSyntheticCohort(const SyntheticCohortParams& params,
                                                 const std::string& directory);

}  // namespace mobimo::motor
