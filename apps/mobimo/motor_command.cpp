// mobimo motor learn | synth | study: joint-weight learning and group statistics (seed Ch. 3).
#ifdef MOBIMO_HAS_MOTOR
#include "cli.hpp"

#include <mobimo/imitation/mocap_frame.hpp>
#include <mobimo/motor/study.hpp>
#include <mobimo/motor/synthetic_cohort.hpp>

#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>

namespace mobimo::cli {

namespace {

motor::Side parseSide(const std::string& name) {
  const auto side = motor::sideFromName(name);
  if (!side) throw InputError("--side must be left or right, not '" + name + "'");
  return *side;
}

nlohmann::json weightsJson(const Eigen::VectorXd& weights) {
  nlohmann::json out = nlohmann::json::object();
  for (int j = 0; j < motor::kUpperBodyDof; ++j)
    out[motor::upperBodyJointNames()[static_cast<size_t>(j)]] = weights[j];
  return out;
}

motor::TrialWeights learnFile(const std::string& path, motor::Side side) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path + ": no such file");
  try {
    return motor::learnRecordingFile(path, side);
  } catch (const imitation::MocapError& e) {
    throw InputError(e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
}

double finiteOrZero(double v) {
  return std::isfinite(v) ? v : (v > 0 ? 1e300 : -1e300);
}

}  // namespace

void addMotorCommand(CLI::App& app, Context& context) {
  CLI::App* motor = app.add_subcommand(
      "motor", "Motor control analysis: joint weights of recorded arm motions (seed Chapter 3)");
  motor->require_subcommand(1);

  // learn
  CLI::App* learn = motor->add_subcommand(
      "learn",
      "Map an MVNX recording onto the 19-DOF upper-body model (scaled from its T-pose) and learn\n"
      "the joint weights of the weighted DLS tracking controller (Algorithms 1-2).\n"
      "Example: mobimo motor learn take.mvnx --side left --json");
  auto file = std::make_shared<std::string>();
  auto side = std::make_shared<std::string>("left");
  auto json = std::make_shared<bool>(false);
  learn->add_option("FILE", *file, "MVNX recording")->required();
  learn->add_option("--side", *side, "arm: left (default, the seed's pouring hand) or right");
  learn->add_flag("--json", *json, "print one JSON object");
  learn->callback([file, side, json, &context] {
    const motor::TrialWeights t = learnFile(*file, parseSide(*side));
    const nlohmann::json out = {{"file", *file},
                                {"side", *side},
                                {"weights", weightsJson(t.weights)},
                                {"ee_tracking_error_cm", t.tracking_error_m * 100.0},
                                {"joint_rmse_rad", t.joint_rmse_rad},
                                {"iterations", t.iterations},
                                {"runtime_s", t.runtime_s}};
    if (*json) {
      printJson(out);
    } else {
      std::cout << *file << ": tracking error " << t.tracking_error_m * 100 << " cm, joint RMSE "
                << t.joint_rmse_rad << " rad, " << t.iterations << " iterations, " << t.runtime_s
                << " s\n";
      for (int j = 0; j < motor::kUpperBodyDof; ++j)
        std::cout << "  " << motor::upperBodyJointNames()[static_cast<size_t>(j)] << " "
                  << t.weights[j] << "\n";
    }
    context.exit_code = 0;
  });

  // synth
  CLI::App* synth = motor->add_subcommand(
      "synth",
      "Write a synthetic cohort of pouring-task MVNX files made by the controller with a known\n"
      "weight profile plus noise (and truth.csv with the true weights).\n"
      "Example: mobimo motor synth --profile proximal --subjects 6 --trials 6 --seed 1 --out "
      "healthy");
  auto profile = std::make_shared<std::string>("proximal");
  auto params = std::make_shared<motor::SyntheticCohortParams>();
  auto out_dir = std::make_shared<std::string>();
  auto synth_side = std::make_shared<std::string>("left");
  auto synth_json = std::make_shared<bool>(false);
  synth->add_option("--profile", *profile, "proximal or distributed")->required();
  synth->add_option("--subjects", params->subjects, "subjects (default 6)");
  synth->add_option("--trials", params->trials, "trials per subject (default 6)");
  synth->add_option("--seed", params->seed, "random seed (default 1)");
  synth->add_option("--duration", params->duration_s, "trial length [s] (default 6)");
  synth->add_option("--rate", params->frame_rate, "frame rate [Hz] (default 120)");
  synth->add_option("--side", *synth_side, "arm performing the task (default left)");
  synth->add_option("--prefix", params->prefix, "file/subject prefix (default: the profile)");
  synth->add_option("--out", *out_dir, "output directory")->required();
  synth->add_flag("--json", *synth_json, "print one JSON object");
  synth->callback([profile, params, out_dir, synth_side, synth_json, &context] {
    const auto p = motor::profileFromName(*profile);
    if (!p) throw InputError("--profile must be proximal or distributed, not '" + *profile + "'");
    if (params->subjects < 1 || params->trials < 1 || !(params->duration_s > 0.05) ||
        !(params->frame_rate > 0.0))
      throw InputError("--subjects, --trials, --duration and --rate must be positive");
    params->profile = *p;
    params->side = parseSide(*synth_side);
    const auto trials = motor::writeSyntheticCohort(*params, *out_dir);
    nlohmann::json files = nlohmann::json::array();
    for (const auto& t : trials)
      files.push_back({{"file", t.path},
                       {"subject", t.subject},
                       {"trial", t.trial},
                       {"weights", weightsJson(t.weights)}});
    if (*synth_json)
      printJson({{"profile", *profile},
                 {"out", *out_dir},
                 {"files", files},
                 {"true_profile", weightsJson(motor::profileWeights(*p))}});
    else
      std::cout << "wrote " << trials.size() << " recordings to " << *out_dir << "\n";
    context.exit_code = 0;
  });

  // study
  CLI::App* study = motor->add_subcommand(
      "study",
      "Learn the joint weights of every MVNX file of each group and compare the groups:\n"
      "Welch t-test (first two groups), one-way ANOVA, optional correlation with a clinical\n"
      "score per subject (CSV: subject,score; subject = file name up to the first '_').\n"
      "Example: mobimo motor study --group healthy=h/ --group pd=p/ --out report.html --json");
  auto group_specs = std::make_shared<std::vector<std::string>>();
  auto scores_file = std::make_shared<std::string>();
  auto report = std::make_shared<std::string>();
  auto study_side = std::make_shared<std::string>("left");
  auto study_json = std::make_shared<bool>(false);
  study->add_option("--group", *group_specs, "NAME=DIR (repeat; at least one)")->required();
  study->add_option("--scores", *scores_file, "CSV subject,score");
  study->add_option("--out", *report, "HTML report to write");
  study->add_option("--side", *study_side, "arm (default left)");
  study->add_flag("--json", *study_json, "print one JSON object");
  study->callback([group_specs, scores_file, report, study_side, study_json, &context] {
    const motor::Side s = parseSide(*study_side);
    std::vector<motor::StudyGroup> groups;
    for (const std::string& spec : *group_specs) {
      const size_t eq = spec.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
        throw InputError("--group must be NAME=DIR, not '" + spec + "'");
      motor::StudyGroup g{spec.substr(0, eq), {}};
      const std::string dir = spec.substr(eq + 1);
      if (!std::filesystem::is_directory(dir)) throw InputError(dir + ": no such directory");
      std::vector<std::string> files;
      for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        std::string ext = entry.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
        if (entry.is_regular_file() && ext == ".mvnx") files.push_back(entry.path().string());
      }
      std::sort(files.begin(), files.end());
      if (files.size() < 2) throw InputError(dir + ": needs at least 2 .mvnx files");
      for (const std::string& f : files) {
        if (isatty(2)) std::cerr << "\rlearning " << f << std::flush;
        g.trials.push_back(learnFile(f, s));
      }
      if (isatty(2)) std::cerr << "\n";
      groups.push_back(std::move(g));
    }
    std::map<std::string, double> scores;
    if (!scores_file->empty()) {
      try {
        scores = motor::readScores(*scores_file);
      } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
      }
    }
    const motor::StudyResult result = motor::analyzeStudy(groups, scores);
    if (!report->empty()) {
      std::ofstream out(*report);
      if (!out) throw InputError(*report + ": cannot write");
      out << motor::studyReportHtml(result, groups);
    }
    nlohmann::json joints = nlohmann::json::array();
    for (const auto& j : result.joints) {
      nlohmann::json entry = {{"name", j.name},
                              {"mean", j.mean},
                              {"sd", j.sd},
                              {"t", finiteOrZero(j.t_test.t)},
                              {"df", j.t_test.df},
                              {"p", j.t_test.p},
                              {"anova_F", finiteOrZero(j.anova.f)},
                              {"anova_p", j.anova.p}};
      if (j.score_correlation.n > 0)
        entry["score_correlation"] = {{"r", j.score_correlation.r},
                                      {"p", j.score_correlation.p},
                                      {"n", j.score_correlation.n}};
      joints.push_back(entry);
    }
    nlohmann::json trials = nlohmann::json::array();
    for (const auto& g : groups)
      for (const auto& t : g.trials)
        trials.push_back({{"file", t.file},
                          {"group", g.name},
                          {"subject", t.subject},
                          {"ee_tracking_error_cm", t.tracking_error_m * 100.0},
                          {"joint_rmse_rad", t.joint_rmse_rad},
                          {"runtime_s", t.runtime_s}});
    const nlohmann::json out = {
        {"groups", result.groups}, {"joints", joints}, {"trials", trials}, {"report", *report}};
    if (*study_json) {
      printJson(out);
    } else {
      for (const auto& j : result.joints) {
        std::cout << j.name;
        for (const auto& g : result.groups) std::cout << "  " << g << " " << j.mean.at(g);
        std::cout << "  t " << j.t_test.t << " p " << j.t_test.p << "\n";
      }
    }
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli
#endif
