// End to end on synthetic data with known answers: MVNX writer output re-read by the shared
// reader, learning on a synthetic cohort separating the proximal from the distributed profile,
// and learning a 10 s recording at 120 Hz (its speed is measured by `mobimo motor bench`).
#include <mobimo/motor/motion_mapping.hpp>
#include <mobimo/motor/study.hpp>
#include <mobimo/motor/synthetic_cohort.hpp>
#include <mobimo/motor/tracking_controller.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace mobimo::motor {
namespace {

// One folder per process: test runs of several checkouts share /tmp.
std::string tempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("mobimo_motor_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

#ifdef MOBIMO_MOTOR_HAS_MVNX_READER
TEST(MotorSynthetic, WrittenMvnxIsReadBackAndMapsToTheSameJoints) {
  const std::string dir = tempDir("reread");
  SyntheticCohortParams params;
  params.subjects = 1;
  params.trials = 1;
  params.duration_s = 1.0;
  params.frame_rate = 60.0;
  const std::vector<SyntheticTrial> trials = writeSyntheticCohort(params, dir);
  ASSERT_EQ(trials.size(), 1u);
  const UpperBodyRecording recording = loadUpperBodyRecording(trials[0].path, Side::Left);
  EXPECT_DOUBLE_EQ(recording.frame_rate, 60.0);
  ASSERT_EQ(static_cast<int>(recording.frames.size()), trials[0].q.cols());
  // the T-pose gives back the subject's dimensions, the mapping the written joint angles
  const BodyDimensions dims = dimensionsFromTpose(recording);
  for (int s = 1; s < kBodySegmentCount; ++s)
    EXPECT_LT((dims.offsets[static_cast<size_t>(s)] -
               trials[0].dimensions.offsets[static_cast<size_t>(s)])
                  .norm(),
              1e-5);
  EXPECT_NEAR(dims.hand_length, trials[0].dimensions.hand_length, 1e-5);
  const UpperBodyModel model = buildUpperBodyModel(dims, Side::Left);
  const MappedMotion motion = mapRecording(model, recording);
  EXPECT_LT((motion.q - trials[0].q).cwiseAbs().maxCoeff(), 1e-4);
  std::filesystem::remove_all(dir);
}

TEST(MotorSynthetic, LearnedGroupMeansSeparateTheProfiles) {
  const std::string dir = tempDir("cohort");
  std::vector<StudyGroup> groups;
  for (WeightProfile profile : {WeightProfile::Proximal, WeightProfile::Distributed}) {
    SyntheticCohortParams params;
    params.profile = profile;
    params.subjects = 4;
    params.trials = 3;
    params.duration_s = 3.0;
    params.frame_rate = 60.0;
    params.seed = 7;
    const std::string group_dir = dir + "/" + std::string(profileName(profile));
    StudyGroup group{std::string(profileName(profile)), {}};
    for (const SyntheticTrial& t : writeSyntheticCohort(params, group_dir))
      group.trials.push_back(learnRecordingFile(t.path, Side::Left));
    groups.push_back(std::move(group));
  }
  const StudyResult study = analyzeStudy(groups);
  for (const JointStatistics& j : study.joints)
    std::cout << j.name << " proximal " << j.mean.at("proximal") << " distributed "
              << j.mean.at("distributed") << " t " << j.t_test.t << " p " << j.t_test.p << "\n";
  for (const StudyGroup& g : groups)
    for (const TrialWeights& t : g.trials) EXPECT_LT(t.tracking_error_m, 0.0064) << t.file;
  // the proximal joints: shoulder pitch and upper-arm roll (seed Section 3.5.3)
  for (const char* name : {"shoulder_pitch", "upperarm_roll"}) {
    const auto& j = *std::find_if(study.joints.begin(), study.joints.end(),
                                  [&](const JointStatistics& s) { return s.name == name; });
    EXPECT_GT(j.mean.at("proximal"), j.mean.at("distributed")) << name;
    EXPECT_LT(j.t_test.p, 0.05) << name;
  }
  const std::string html = studyReportHtml(study, groups);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  std::filesystem::remove_all(dir);
}

// truth.csv row of `file`: the planted weights, dim 19 (read back from the file, not taken from
// the generator's return value).
Eigen::VectorXd plantedWeights(const std::string& dir, const std::string& file) {
  std::ifstream in(dir + "/truth.csv");
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string cell;
    std::getline(row, cell, ',');
    if (cell != file &&
        std::filesystem::path(cell).filename() != std::filesystem::path(file).filename())
      continue;
    std::getline(row, cell, ',');  // subject
    std::getline(row, cell, ',');  // trial
    Eigen::VectorXd w(kUpperBodyDof);
    for (int j = 0; j < kUpperBodyDof; ++j) {
      std::getline(row, cell, ',');
      w[j] = std::stod(cell);
    }
    return w;
  }
  ADD_FAILURE() << file << " not in truth.csv";
  return Eigen::VectorXd::Zero(kUpperBodyDof);
}

// A noiseless synthetic trial (no motor noise: the human motion is the controller's answer with
// the planted weights), written to MVNX with truth.csv.
struct NoiselessTrial {
  std::string dir, path;
  Eigen::VectorXd planted;  ///< from truth.csv
};
NoiselessTrial writeNoiselessTrial() {
  NoiselessTrial t;
  t.dir = tempDir("noiseless");
  SyntheticCohortParams params;
  params.subjects = 1;
  params.trials = 1;
  params.duration_s = 3.0;
  params.frame_rate = 60.0;
  params.motor_noise_rad = 0.0;
  params.seed = 11;
  const std::vector<SyntheticTrial> trials = writeSyntheticCohort(params, t.dir);
  t.path = trials.at(0).path;
  t.planted = plantedWeights(t.dir, t.path);
  return t;
}

// The data are consistent: read back from the MVNX file (T-pose dimensions, mapping), the
// controller with the planted weights of truth.csv reproduces the recording to 2 mrad (the MVNX
// round trip and the mapping leave 1.1 mrad), and unit weights do not (the weights matter).
TEST(MotorSynthetic, NoiselessTrialIsReproducedByThePlantedWeights) {
  const NoiselessTrial trial = writeNoiselessTrial();
  const UpperBodyRecording recording = loadUpperBodyRecording(trial.path, Side::Left);
  const UpperBodyModel model = buildUpperBodyModel(dimensionsFromTpose(recording), Side::Left);
  const MappedMotion motion = mapRecording(model, recording);
  TrackingController controller(model, motion);
  controller.run(trial.planted);
  const double planted = controller.meanJointRmse();
  controller.run(Eigen::VectorXd::Ones(kUpperBodyDof));
  const double unit = controller.meanJointRmse();
  std::cout << "residual: planted weights " << planted << " rad, unit weights " << unit << "\n";
  EXPECT_LT(planted, 2e-3);
  EXPECT_GT(unit, 5 * planted);
  std::filesystem::remove_all(trial.dir);
}

// The goal of issue 13: learning on noiseless data must recover the planted weights (every ratio
// learned / planted within 10 % of their common value) with a residual near zero. The seed's
// coordinate search and the refined pattern search stop short of it (docs/motor.md, "Noiseless
// recovery"); Levenberg-Marquardt on the whole joint trajectories reaches it.
TEST(MotorSynthetic, NoiselessTrialRecoversThePlantedWeights) {
  const NoiselessTrial trial = writeNoiselessTrial();
  WeightLearningParams learning;
  learning.method = LearningMethod::LeastSquares;
  const TrialWeights learned = learnRecordingFile(trial.path, Side::Left, learning);
  const Eigen::ArrayXd ratio = learned.weights.array() / trial.planted.array();
  std::vector<double> sorted(ratio.data(), ratio.data() + ratio.size());
  std::sort(sorted.begin(), sorted.end());
  const double common = sorted[sorted.size() / 2];
  for (int j = 0; j < kUpperBodyDof; ++j)
    EXPECT_NEAR(ratio[j] / common, 1.0, 0.10)
        << upperBodyJointNames()[static_cast<std::size_t>(j)] << ": planted " << trial.planted[j]
        << ", learned " << learned.weights[j];
  std::cout << "least squares: residual " << learned.joint_rmse_rad << " rad, ratios / common in ["
            << sorted.front() / common << ", " << sorted.back() / common << "], "
            << learned.learned.controller_runs << " controller runs\n";
  EXPECT_LT(learned.joint_rmse_rad, 2e-3);
  std::filesystem::remove_all(trial.dir);
}
#endif

TEST(MotorSynthetic, LearnsA10SecondRecordingAt120Hz) {
  BodyDimensions dims = BodyDimensions::standard(Side::Left);
  const UpperBodyModel model = buildUpperBodyModel(dims, Side::Left);
  MappedMotion motion;
  motion.dt = 1.0 / 120.0;
  motion.q = synthesizeTrial(model, profileWeights(WeightProfile::Proximal), 10.0, 120.0, 0.004, 3);
  computeHandTrajectory(model, motion);
  ASSERT_EQ(motion.frames(), 1201);
  TrackingController controller(model, motion);
  controller.run(Eigen::VectorXd::Ones(kUpperBodyDof));
  const double unit = controller.meanJointRmse();
  const std::clock_t cpu_start = std::clock();
  const WeightLearningResult result = learnJointWeights(controller);
  const double seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  std::cout << "learning 10 s at 120 Hz: " << seconds << " s CPU (not asserted), "
            << result.controller_runs << " controller runs, " << result.iterations
            << " sweeps, tracking " << result.tracking_error_m * 100 << " cm, joints "
            << result.joint_rmse_rad << " rad (unit weights " << unit << ")\n";
  // the human motion was made by the controller with the proximal weights plus smooth noise
  EXPECT_LT(result.tracking_error_m, 0.0064);
  EXPECT_LT(result.joint_rmse_rad, 0.5 * unit);
  EXPECT_LE(result.iterations, 10);
}

}  // namespace
}  // namespace mobimo::motor
