// End to end on synthetic data with known answers: MVNX writer output re-read by the shared
// reader, learning on a synthetic cohort separating the proximal from the distributed profile,
// and learning a 10 s recording at 120 Hz (its speed is measured by `mobimo motor bench`).
#include <mobimo/motor/study.hpp>
#include <mobimo/motor/synthetic_cohort.hpp>

#include <gtest/gtest.h>

#include <ctime>
#include <filesystem>
#include <iostream>

namespace mobimo::motor {
namespace {

std::string tempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("mobimo_motor_" + name);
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
