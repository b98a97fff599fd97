// mobimo motor learn | synth | study: joint-weight learning and group statistics (seed Ch. 3).
#ifdef MOBIMO_HAS_MOTOR
#include "cli.hpp"

#include <mobimo/motor/motor_benchmark.hpp>
#include <mobimo/motor/motor_report.hpp>

#include <unistd.h>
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

motor::LearningMethod parseLearner(const std::string& name) {
  const auto method = motor::learningMethodFromName(name);
  if (!method)
    throw InputError("--learner must be seed, refined or least-squares, not '" + name + "'");
  return *method;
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
      "the joint weights of the weighted DLS tracking controller.\n"
      "  --learner refined  Algorithms 1-2 of the seed with its parameters, then a pattern search\n"
      "                     on the log weights that lowers the mean joint residual directly\n"
      "                     (default; an improvement: the JSON also holds the result of\n"
      "                     Algorithms 1-2 alone under \"seed\")\n"
      "  --learner seed     Algorithms 1-2 only (the seed's method; what study uses by default)\n"
      "  --learner least-squares  Algorithms 1-2, then Levenberg-Marquardt on the whole joint\n"
      "                     trajectories (recovers planted weights on noiseless data, "
      "docs/motor.md)\n"
      "Residuals [rad]: joint_rmse_rad is the seed's mean residual (mean over the 19 joints of\n"
      "each joint's trajectory RMSE); joint_rmse_all_rad the RMS over all joints and frames.\n"
      "Example: mobimo motor learn take.mvnx --side left --json");
  auto file = std::make_shared<std::string>();
  auto side = std::make_shared<std::string>("left");
  auto learner = std::make_shared<std::string>("refined");
  auto json = std::make_shared<bool>(false);
  learn->add_option("FILE", *file, "MVNX recording")->required();
  learn->add_option("--side", *side, "arm: left (default, the seed's pouring hand) or right");
  learn->add_option("--learner", *learner, "refined (default), seed or least-squares");
  learn->add_flag("--json", *json, "print one JSON object");
  learn->callback([file, side, learner, json, &context] {
    motor::WeightLearningParams params;
    params.method = parseLearner(*learner);
    const motor::Side arm = parseSide(*side);
    if (!std::filesystem::is_regular_file(*file)) throw InputError(*file + ": no such file");
    const motor::TrialWeights t = motor::learnRecordingFile(*file, arm, params);
    if (*json) {
      printJson(motor::toJson(t, arm));
    } else {
      auto line = [](const char* name, const motor::WeightLearningResult& r) {
        std::cout << name << ": tracking error " << r.tracking_error_m * 100
                  << " cm, mean joint RMSE " << r.joint_rmse_rad << " rad (RMS over all "
                  << r.joint_rmse_all_rad << " rad), " << r.iterations << " iterations\n";
      };
      std::cout << *file << " (" << t.runtime_s << " s)\n";
      if (t.learned.seed) line("seed", *t.learned.seed);
      line(motor::learningMethodName(t.learned.method).data(), t.learned);
      for (int j = 0; j < motor::kUpperBodyDof; ++j)
        std::cout << "  " << motor::upperBodyJointNames()[static_cast<size_t>(j)] << " "
                  << t.weights[j] << "  (rmse " << t.learned.joint_rmse[j] << " rad)\n";
    }
    context.exit_code = 0;
  });

  // bench
  CLI::App* bench = motor->add_subcommand(
      "bench",
      "Time the weight learning on a synthetic pouring trial (proximal profile, motor noise)\n"
      "of the given length and rate: CPU time of this process per learning, median of the\n"
      "repetitions (the goal: 10 s at 120 Hz in <= 2 s on one core).\n"
      "Example: mobimo motor bench --duration 10 --rate 120 --repeat 3 --json");
  auto bench_options = std::make_shared<motor::MotorBenchmarkOptions>();
  auto bench_learner = std::make_shared<std::string>("refined");
  auto bench_json = std::make_shared<bool>(false);
  bench->add_option("--duration", bench_options->duration_s, "trial length [s] (default 10)");
  bench->add_option("--rate", bench_options->rate_hz, "frame rate [Hz] (default 120)");
  bench->add_option("--repeat", bench_options->repeat, "repetitions (default 3)");
  bench->add_option("--learner", *bench_learner,
                    "refined (default, as motor learn), seed or least-squares");
  bench->add_flag("--json", *bench_json, "print one JSON object");
  bench->callback([bench_options, bench_learner, bench_json, &context] {
    motor::MotorBenchmarkOptions options = *bench_options;
    options.method = parseLearner(*bench_learner);
    const motor::MotorBenchmark result = motor::benchmark(options);
    if (*bench_json)
      printJson(motor::toJson(result));
    else
      std::cout << result.frames << " frames, learner " << *bench_learner << ": "
                << result.cpu_s_median << " s CPU (median of " << options.repeat << "), "
                << result.result.controller_runs << " controller runs\n";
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
    if (*synth_json)
      printJson(motor::cohortJson(*p, *out_dir, trials));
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
  auto study_learner = std::make_shared<std::string>("seed");
  auto study_json = std::make_shared<bool>(false);
  study->add_option("--group", *group_specs, "NAME=DIR (repeat; at least one)")->required();
  study->add_option("--scores", *scores_file, "CSV subject,score");
  study->add_option("--out", *report, "HTML report to write");
  study->add_option("--side", *study_side, "arm (default left)");
  study->add_option("--learner", *study_learner,
                    "seed (default, Algorithms 1-2) or refined (see motor learn --help)");
  study->add_flag("--json", *study_json, "print one JSON object");
  study->callback([group_specs, scores_file, report, study_side, study_learner, study_json,
                   &context] {
    motor::StudyRunOptions options;
    options.side = parseSide(*study_side);
    options.learning.method = parseLearner(*study_learner);
    for (const std::string& spec : *group_specs)
      options.groups.push_back(motor::parseStudyGroupSpec(spec));
    options.scores_path = *scores_file;
    if (isatty(2))
      options.on_file = [](const std::string& f) { std::cerr << "\rlearning " << f << std::flush; };
    const motor::StudyRun run = motor::runStudy(options);
    if (isatty(2)) std::cerr << "\n";
    if (!report->empty()) {
      std::ofstream out(*report);
      if (!out) throw InputError(*report + ": cannot write");
      out << motor::studyReportHtml(run.result, run.groups);
    }
    if (*study_json) {
      printJson(motor::toJson(run, *study_learner, *report));
    } else {
      for (const auto& j : run.result.joints) {
        std::cout << j.name;
        for (const auto& g : run.result.groups) std::cout << "  " << g << " " << j.mean.at(g);
        std::cout << "  t " << j.t_test.t << " p " << j.t_test.p << "\n";
      }
    }
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli
#endif
