#pragma once
// The motor analyses as callable entry points with typed results, and their JSON (what
// `mobimo motor learn|synth|study` print; the Python bindings and the web server call the
// same functions):
//
//   StudyRunOptions o;
//   o.groups = {parseStudyGroupSpec("healthy=h/"), parseStudyGroupSpec("pd=p/")};
//   const StudyRun run = runStudy(o);   // learns every .mvnx file, then analyzeStudy
//   nlohmann::json j = toJson(run, "seed", "report.html");
//
// JSON keys are the joint names of upperBodyJointNames(); lengths in the JSON are in cm where the
// key says so (ee_tracking_error_cm), angles in rad.
#include <mobimo/motor/study.hpp>
#include <mobimo/motor/synthetic_cohort.hpp>

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace mobimo::motor {

/// {joint name: value} of a vector of dim 19 (model order).
nlohmann::json jointValuesJson(const Eigen::VectorXd& values);

/// learner, weights, ee_tracking_error_cm, joint_rmse_rad, joint_rmse_all_rad,
/// joint_mean_abs_rad, joint_rmse_per_joint_rad, iterations, controller_runs.
nlohmann::json toJson(const WeightLearningResult& result);

/// One learned file: toJson(trial.learned) plus file, side, runtime_s, cpu_s and, for the refined
/// learner, the seed learner's result under "seed".
nlohmann::json toJson(const TrialWeights& trial, Side side);

/// The files of a synthetic cohort: {profile, out, files: [{file, subject, trial, weights}],
/// true_profile}.
nlohmann::json cohortJson(WeightProfile profile, const std::string& directory,
                          const std::vector<SyntheticTrial>& trials);

/// One group of a study: a name and the folder of its recordings.
struct StudyGroupSpec {
  std::string name;
  std::string directory;
};

/// "NAME=DIR"; throws std::invalid_argument on an empty name or folder or a missing '='.
StudyGroupSpec parseStudyGroupSpec(const std::string& spec);

/// The .mvnx files (any letter case) of `directory`, sorted; throws std::invalid_argument when
/// it is no folder or holds fewer than 2 of them.
std::vector<std::string> studyRecordings(const std::string& directory);

struct StudyRunOptions {
  std::vector<StudyGroupSpec> groups;  ///< at least one
  Side side = Side::Left;
  WeightLearningParams learning;  ///< the seed's learner by default
  std::string scores_path;        ///< CSV subject,score; empty: none
  /// Called before each file is learned (progress on a terminal).
  std::function<void(const std::string& file)> on_file;
};

struct StudyRun {
  std::vector<StudyGroup> groups;  ///< every learned file, by group
  StudyResult result;              ///< analyzeStudy over them (with the scores)
};

/// Learns every recording of every group (in order: group by group, files sorted), reads the
/// scores and analyses the groups. Throws std::invalid_argument (bad folder, spec, score file or
/// recording; the message names the file) or imitation::MocapError.
StudyRun runStudy(const StudyRunOptions& options);

/// {groups, learner, joints: [{name, mean, sd, t, df, p, anova_F, anova_p,
/// score_correlation?}], trials: [{file, group, subject, ee_tracking_error_cm, joint_rmse_rad,
/// joint_rmse_all_rad, runtime_s}], report}. Infinite t or F (identical groups with zero spread)
/// become +-1e300 so that the JSON stays numeric.
nlohmann::json toJson(const StudyRun& run, std::string_view learner, const std::string& report);

}  // namespace mobimo::motor
