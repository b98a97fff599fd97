// The motor analyses' entry points and JSON (include/mobimo/motor/motor_report.hpp).
#include <mobimo/motor/motor_report.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace mobimo::motor {

nlohmann::json jointValuesJson(const Eigen::VectorXd& values) {
  nlohmann::json out = nlohmann::json::object();
  for (int j = 0; j < kUpperBodyDof; ++j)
    out[upperBodyJointNames()[static_cast<std::size_t>(j)]] = values[j];
  return out;
}

nlohmann::json toJson(const WeightLearningResult& r) {
  return {{"learner", std::string(learningMethodName(r.method))},
          {"weights", jointValuesJson(r.weights)},
          {"ee_tracking_error_cm", r.tracking_error_m * 100.0},
          {"joint_rmse_rad", r.joint_rmse_rad},
          {"joint_rmse_all_rad", r.joint_rmse_all_rad},
          {"joint_mean_abs_rad", r.joint_mean_abs_rad},
          {"joint_rmse_per_joint_rad", jointValuesJson(r.joint_rmse)},
          {"iterations", r.iterations},
          {"controller_runs", r.controller_runs}};
}

nlohmann::json toJson(const TrialWeights& trial, Side side) {
  nlohmann::json out = toJson(trial.learned);
  out["file"] = trial.file;
  out["side"] = side == Side::Left ? "left" : "right";
  out["runtime_s"] = trial.runtime_s;
  out["cpu_s"] = trial.cpu_s;
  if (trial.learned.seed) out["seed"] = toJson(*trial.learned.seed);
  return out;
}

nlohmann::json cohortJson(WeightProfile profile, const std::string& directory,
                          const std::vector<SyntheticTrial>& trials) {
  nlohmann::json files = nlohmann::json::array();
  for (const SyntheticTrial& t : trials)
    files.push_back({{"file", t.path},
                     {"subject", t.subject},
                     {"trial", t.trial},
                     {"weights", jointValuesJson(t.weights)}});
  return {{"profile", std::string(profileName(profile))},
          {"out", directory},
          {"files", files},
          {"true_profile", jointValuesJson(profileWeights(profile))}};
}

StudyGroupSpec parseStudyGroupSpec(const std::string& spec) {
  const std::size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw std::invalid_argument("--group must be NAME=DIR, not '" + spec + "'");
  return {spec.substr(0, eq), spec.substr(eq + 1)};
}

std::vector<std::string> studyRecordings(const std::string& directory) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(directory)) throw std::invalid_argument(directory + ": no such directory");
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(directory)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (entry.is_regular_file() && ext == ".mvnx") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.size() < 2) throw std::invalid_argument(directory + ": needs at least 2 .mvnx files");
  return files;
}

StudyRun runStudy(const StudyRunOptions& options) {
  if (options.groups.empty()) throw std::invalid_argument("a study needs at least one group");
  StudyRun run;
  for (const StudyGroupSpec& spec : options.groups) {
    StudyGroup group{spec.name, {}};
    for (const std::string& file : studyRecordings(spec.directory)) {
      if (options.on_file) options.on_file(file);
      group.trials.push_back(learnRecordingFile(file, options.side, options.learning));
    }
    run.groups.push_back(std::move(group));
  }
  std::map<std::string, double> scores;
  if (!options.scores_path.empty()) scores = readScores(options.scores_path);
  run.result = analyzeStudy(run.groups, scores);
  return run;
}

namespace {
// JSON has no infinity: a statistic of two groups without spread becomes a huge finite number.
double finiteOrHuge(double v) {
  return std::isfinite(v) ? v : (v > 0 ? 1e300 : -1e300);
}
}  // namespace

nlohmann::json toJson(const StudyRun& run, std::string_view learner, const std::string& report) {
  nlohmann::json joints = nlohmann::json::array();
  for (const JointStatistics& j : run.result.joints) {
    nlohmann::json entry = {{"name", j.name},
                            {"mean", j.mean},
                            {"sd", j.sd},
                            {"t", finiteOrHuge(j.t_test.t)},
                            {"df", j.t_test.df},
                            {"p", j.t_test.p},
                            {"anova_F", finiteOrHuge(j.anova.f)},
                            {"anova_p", j.anova.p}};
    if (j.score_correlation.n > 0)
      entry["score_correlation"] = {
          {"r", j.score_correlation.r}, {"p", j.score_correlation.p}, {"n", j.score_correlation.n}};
    joints.push_back(entry);
  }
  nlohmann::json trials = nlohmann::json::array();
  for (const StudyGroup& g : run.groups)
    for (const TrialWeights& t : g.trials)
      trials.push_back({{"file", t.file},
                        {"group", g.name},
                        {"subject", t.subject},
                        {"ee_tracking_error_cm", t.tracking_error_m * 100.0},
                        {"joint_rmse_rad", t.joint_rmse_rad},
                        {"joint_rmse_all_rad", t.learned.joint_rmse_all_rad},
                        {"runtime_s", t.runtime_s}});
  return {{"groups", run.result.groups},
          {"learner", std::string(learner)},
          {"joints", joints},
          {"trials", trials},
          {"report", report}};
}

}  // namespace mobimo::motor
