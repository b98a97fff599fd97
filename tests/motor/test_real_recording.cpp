// The seed's goals on a real MVNX recording: tracking error <= 0.64 cm and joint residual
// <= 0.029 rad with the learned weights (Section 3.5.2).
#include <mobimo/motor/weight_learning.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>

namespace mobimo::motor {
namespace {

const std::string kRecording = std::string(MOBIMO_SHARED_DIR) + "/data/mocap/test_mocap.mvnx";

#ifdef MOBIMO_MOTOR_HAS_MVNX_READER
TEST(MotorRealRecording, MappingReproducesTheRecordedHandMotion) {
  if (!std::filesystem::exists(kRecording)) GTEST_SKIP() << kRecording << " not present";
  const UpperBodyRecording recording = loadUpperBodyRecording(kRecording, Side::Left);
  EXPECT_DOUBLE_EQ(recording.frame_rate, 60.0);
  const UpperBodyModel model = buildUpperBodyModel(dimensionsFromTpose(recording), Side::Left);
  const MappedMotion motion = mapRecording(model, recording);
  ASSERT_EQ(motion.frames(), static_cast<int>(recording.frames.size()));
  // the mapped wrist (hand segment origin) follows the recorded one relative to the pelvis
  core::ChainData data(model.chain);
  double worst = 0.0, travel = 0.0;
  const Eigen::Vector3d start = motion.hand.front().translation;
  for (int t = 0; t < motion.frames(); ++t) {
    const BodySegmentPoses& rec = recording.frames[static_cast<size_t>(t)];
    const core::Transform hip{rec[0].orientation.toRotationMatrix(), rec[0].position};
    const BodySegmentPoses mapped = segmentPoses(model, data, hip, motion.q.col(t));
    worst = std::max(worst, (mapped[8].position - rec[8].position).norm());
    travel = std::max(travel, (motion.hand[static_cast<size_t>(t)].translation - start).norm());
  }
  std::cout << "wrist position error of the mapping (max) " << worst * 100 << " cm, hand travel "
            << travel * 100 << " cm\n";
  EXPECT_LT(worst, 0.03);
  EXPECT_GT(travel, 0.10);
  // every mapped angle inside the human limits
  for (int j = 0; j < kUpperBodyDof; ++j) {
    std::cout << upperBodyJointNames()[static_cast<size_t>(j)] << " [" << motion.q.row(j).minCoeff()
              << ", " << motion.q.row(j).maxCoeff() << "]\n";
  }
}

void printResult(const char* name, const WeightLearningResult& r) {
  std::cout << name << ": tracking " << r.tracking_error_m * 100 << " cm, mean joint RMSE "
            << r.joint_rmse_rad << " rad, RMS over all " << r.joint_rmse_all_rad
            << " rad, mean |error| " << r.joint_mean_abs_rad << " rad, " << r.iterations
            << " sweeps, " << r.controller_runs << " runs\nweights";
  for (int j = 0; j < kUpperBodyDof; ++j) std::cout << " " << r.weights[j];
  std::cout << "\nper-joint rmse";
  for (int j = 0; j < kUpperBodyDof; ++j) std::cout << " " << r.joint_rmse[j];
  std::cout << "\n";
}

TEST(MotorRealRecording, LearnedWeightsMeetTheSeedsTrackingFigures) {
  if (!std::filesystem::exists(kRecording)) GTEST_SKIP() << kRecording << " not present";
  const UpperBodyRecording recording = loadUpperBodyRecording(kRecording, Side::Left);
  const UpperBodyModel model = buildUpperBodyModel(dimensionsFromTpose(recording), Side::Left);
  const MappedMotion motion = mapRecording(model, recording);
  TrackingController controller(model, motion);
  controller.run(Eigen::VectorXd::Ones(kUpperBodyDof));
  const double unit_rmse = controller.meanJointRmse();
  std::cout << "unit weights: tracking " << controller.meanTrackingError() * 100
            << " cm, mean joint RMSE " << unit_rmse << " rad\n";
  WeightLearningParams params;
  params.method = LearningMethod::Refined;
  const WeightLearningResult refined = learnJointWeights(controller, params);
  ASSERT_NE(refined.seed, nullptr);
  const WeightLearningResult& seed = *refined.seed;
  printResult("seed (Algorithms 1-2)", seed);
  printResult("refined", refined);
  // the seed's Section 3.5.2: mean tracking error 0.64 cm, mean joint residual 0.029 rad (the
  // mean over joints of the per-joint trajectory RMSE, see docs/motor.md)
  EXPECT_LE(seed.tracking_error_m * 100, 0.64);
  EXPECT_LE(refined.tracking_error_m * 100, 0.64);
  EXPECT_LE(refined.joint_rmse_rad, 0.029);
  // Algorithms 1-2 alone reach about 0.038 rad on this take (docs/motor.md): guard regressions
  EXPECT_LE(seed.joint_rmse_rad, 0.045);
  EXPECT_LT(seed.joint_rmse_rad, 0.5 * unit_rmse);
}
#endif

}  // namespace
}  // namespace mobimo::motor
