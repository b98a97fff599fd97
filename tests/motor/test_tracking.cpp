// The 19-DOF model, the mapping round trip and the tracking controller on known trajectories.
#include <mobimo/motor/synthetic_cohort.hpp>
#include <mobimo/motor/weight_learning.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace mobimo::motor {
namespace {

TEST(MotorModel, NineteenJointsInSeedOrderWithLimits) {
  for (Side side : {Side::Left, Side::Right}) {
    const UpperBodyModel model = buildUpperBodyModel(BodyDimensions::standard(side), side);
    ASSERT_EQ(model.chain.dof(), kUpperBodyDof);
    for (int j = 0; j < kUpperBodyDof; ++j) {
      EXPECT_EQ(model.chain.jointNames()[static_cast<size_t>(j)],
                upperBodyJointNames()[static_cast<size_t>(j)]);
      EXPECT_LT(model.chain.lowerLimits()[j], model.chain.upperLimits()[j]);
    }
    // q = 0: arm horizontal along +-y from the shoulder, hand tip at the summed lengths
    core::ChainData data(model.chain);
    const core::Transform tip =
        core::chainForwardKinematics(model.chain, data, Eigen::VectorXd::Zero(kUpperBodyDof));
    Eigen::Vector3d expected = Eigen::Vector3d::Zero();
    for (const auto& offset : model.dimensions.offsets) expected += offset;
    expected.y() += (side == Side::Left ? 1 : -1) * model.dimensions.hand_length;
    EXPECT_LT((tip.translation - expected).norm(), 1e-12);
    EXPECT_LT((tip.rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  }
  EXPECT_THROW(buildUpperBodyModel(BodyDimensions::standard(Side::Left).scaled(0.0), Side::Left),
               std::invalid_argument);
}

TEST(MotorModel, MappingInvertsSegmentPoses) {
  // random configurations in the limits -> segment frames -> mapping -> the same angles
  for (Side side : {Side::Left, Side::Right}) {
    const UpperBodyModel model = buildUpperBodyModel(BodyDimensions::standard(side), side);
    core::ChainData data(model.chain);
    std::mt19937_64 rng(11);
    UpperBodyRecording recording;
    recording.frame_rate = 100.0;
    recording.side = side;
    recording.tpose = segmentPoses(model, data, {}, Eigen::VectorXd::Zero(kUpperBodyDof));
    Eigen::MatrixXd q(kUpperBodyDof, 50);
    Eigen::VectorXd x(kUpperBodyDof);
    for (int j = 0; j < kUpperBodyDof; ++j) {  // a smooth random path inside 70 % of the limits
      const double lo = upperBodyLowerLimits()[static_cast<size_t>(j)];
      const double hi = upperBodyUpperLimits()[static_cast<size_t>(j)];
      const double c = 0.5 * (lo + hi), h = 0.35 * (hi - lo);
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      const double a = u(rng), b = u(rng);
      for (int t = 0; t < q.cols(); ++t) q(j, t) = c + h * std::sin(a * 3 + b * t * 0.05);
    }
    core::Transform hip;
    hip.translation = {0.3, -0.2, 0.9};
    hip.rotation = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (int t = 0; t < q.cols(); ++t)
      recording.frames.push_back(segmentPoses(model, data, hip, q.col(t)));
    const BodyDimensions dims = dimensionsFromTpose(recording);
    for (int s = 1; s < kBodySegmentCount; ++s)
      EXPECT_LT(
          (dims.offsets[static_cast<size_t>(s)] - model.dimensions.offsets[static_cast<size_t>(s)])
              .norm(),
          1e-12);
    const MappedMotion motion = mapRecording(model, recording);
    EXPECT_LT((motion.q - q).cwiseAbs().maxCoeff(), 1e-9) << sideName(side);
    EXPECT_THROW(mapRecording(model, UpperBodyRecording{}), std::invalid_argument);
  }
}

TEST(MotorTracking, ControllerReproducesATrajectoryItGenerated) {
  // a known joint trajectory made by the controller itself with known weights (no noise):
  // tracking FK(q^h) with the same weights gives back q^h and the hand path
  const UpperBodyModel model =
      buildUpperBodyModel(BodyDimensions::standard(Side::Left), Side::Left);
  const Eigen::VectorXd weights = profileWeights(WeightProfile::Proximal);
  MappedMotion motion;
  motion.dt = 1.0 / 120.0;
  motion.q = synthesizeTrial(model, weights, 3.0, 120.0, 0.0, 5);
  computeHandTrajectory(model, motion);
  double travel = 0.0;
  for (const auto& h : motion.hand)
    travel = std::max(travel, (h.translation - motion.hand.front().translation).norm());
  EXPECT_GT(travel, 0.1);  // the hand really moves
  TrackingController controller(model, motion);
  controller.run(weights);
  EXPECT_LT(controller.meanTrackingError(), 5e-4);
  EXPECT_LT(controller.totalJointRmse(), 5e-3);
  // a different strategy tracks the same hand path with other joint motions
  controller.run(profileWeights(WeightProfile::Distributed));
  EXPECT_LT(controller.meanTrackingError(), 2e-3);
  EXPECT_GT(controller.totalJointRmse(), 0.02);
  // W_q as given (the seed): a common scale c of the weights changes the null-space motion
  // (~ c) but not the task term while the damping is off; with normalization, nothing
  const Eigen::MatrixXd a = controller.run(weights);
  const Eigen::MatrixXd b = controller.run(7.0 * weights);
  EXPECT_GT((a - b).cwiseAbs().maxCoeff(), 1e-6);
  controller.setNormalizeWeights(true);
  const Eigen::MatrixXd normalized = controller.run(weights);  // a copy: run reuses its buffer
  EXPECT_LT((normalized - controller.run(7.0 * weights)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT((normalized - a).cwiseAbs().maxCoeff(), 1e-9);  // the profile's scale is not 1
  core::WeightedDlsParams no_nullspace;
  no_nullspace.nullspace_gain = 0.0;
  TrackingController task_only(model, motion, no_nullspace);
  const Eigen::MatrixXd c = task_only.run(weights);
  EXPECT_LT((c - task_only.run(7.0 * weights)).cwiseAbs().maxCoeff(), 1e-9);
  // the residual measures of the last run against a direct computation
  const Eigen::MatrixXd diff = task_only.jointTrajectory() - motion.q;
  double mean_rmse = 0.0;
  for (int j = 0; j < kUpperBodyDof; ++j)
    mean_rmse += std::sqrt(diff.row(j).squaredNorm() / static_cast<double>(diff.cols()));
  EXPECT_NEAR(task_only.meanJointRmse(), mean_rmse / kUpperBodyDof, 1e-12);
  EXPECT_NEAR(task_only.meanAbsoluteJointError(), diff.cwiseAbs().mean(), 1e-12);
  EXPECT_NEAR(task_only.totalJointRmse(), std::sqrt(diff.squaredNorm() / diff.size()), 1e-12);
  // RMS over everything >= mean of per-joint RMS >= mean absolute (power-mean inequalities)
  EXPECT_GE(task_only.totalJointRmse(), task_only.meanJointRmse());
  EXPECT_GE(task_only.meanJointRmse(), task_only.meanAbsoluteJointError());
  EXPECT_THROW(controller.run(Eigen::VectorXd::Ones(3)), std::invalid_argument);
  EXPECT_THROW(controller.run(Eigen::VectorXd::Zero(kUpperBodyDof)), std::invalid_argument);
  EXPECT_THROW(controller.run(-Eigen::VectorXd::Ones(kUpperBodyDof)), std::invalid_argument);
}

TEST(MotorLearning, LearningReducesTheJointResidualOfAKnownStrategy) {
  const UpperBodyModel model =
      buildUpperBodyModel(BodyDimensions::standard(Side::Left), Side::Left);
  const Eigen::VectorXd truth = profileWeights(WeightProfile::Proximal);
  MappedMotion motion;
  motion.dt = 1.0 / 60.0;
  motion.q = synthesizeTrial(model, truth, 3.0, 60.0, 0.0, 9);
  computeHandTrajectory(model, motion);
  TrackingController controller(model, motion);
  controller.run(Eigen::VectorXd::Ones(kUpperBodyDof));
  const double unit = controller.totalJointRmse();
  const WeightLearningResult result = learnJointWeights(controller);
  EXPECT_LT(result.joint_rmse_rad, 0.5 * unit);
  EXPECT_LE(result.iterations, 10);
  EXPECT_LT(result.tracking_error_m, 0.0064);
  // the proximal arm joints end above the distal ones, as in the true profile
  const double proximal = result.weights.segment(10, 3).mean();
  const double distal = result.weights.segment(16, 3).mean();
  EXPECT_GT(proximal, distal);
  EXPECT_EQ(result.method, LearningMethod::Seed);
  EXPECT_EQ(result.seed, nullptr);
  EXPECT_GE(result.weights.minCoeff(), 0.0);
  // the refinement starts from this result and only accepts steps that lower the mean joint
  // residual within the tracking slack
  WeightLearningParams refined_params;
  refined_params.method = LearningMethod::Refined;
  const WeightLearningResult refined = learnJointWeights(controller, refined_params);
  ASSERT_NE(refined.seed, nullptr);
  EXPECT_DOUBLE_EQ(refined.seed->joint_rmse_rad, result.joint_rmse_rad);
  EXPECT_LE(refined.joint_rmse_rad, result.joint_rmse_rad);
  EXPECT_LE(refined.tracking_error_m,
            (1.0 + refined_params.refine_tracking_slack) * result.tracking_error_m + 1e-12);
  EXPECT_GT(refined.controller_runs, result.controller_runs);
  // the controller holds the run with the returned weights
  const double reported = refined.joint_rmse_rad;
  controller.run(refined.weights);
  EXPECT_DOUBLE_EQ(controller.meanJointRmse(), reported);
}

}  // namespace
}  // namespace mobimo::motor
