// Stage 3, target post-processing (seed section 2.5), on hand-made targets: separation,
// lateral foot separation against crossed feet, the speed limits, the double-support height
// difference and the catch-up after a stall. Geometry checked against closed forms.
#include <mobimo/imitation/target_postprocessing.hpp>

#include <gtest/gtest.h>

namespace im = mobimo::imitation;

namespace {

constexpr auto kLA = static_cast<std::size_t>(im::Limb::LeftArm);
constexpr auto kRA = static_cast<std::size_t>(im::Limb::RightArm);
constexpr auto kLL = static_cast<std::size_t>(im::Limb::LeftLeg);
constexpr auto kRL = static_cast<std::size_t>(im::Limb::RightLeg);
constexpr double kDt = 1.0 / 30.0;

// hands in front of the trunk, feet below the hips 10 cm apart (chain root frame)
im::LimbPoints standing() {
  return {Eigen::Vector3d(0.15, 0.10, 0.0), Eigen::Vector3d(0.15, -0.10, 0.0),
          Eigen::Vector3d(0.0, 0.05, -0.30), Eigen::Vector3d(0.0, -0.05, -0.30)};
}

im::TargetContext doubleSupport() {
  return {};
}

}  // namespace

TEST(TargetPostprocessing, HandsArePushedApartSymmetrically) {
  im::LimbPoints targets = standing();
  targets[kLA] = Eigen::Vector3d(0.20, 0.01, 0.05);
  targets[kRA] = Eigen::Vector3d(0.18, 0.01, 0.05);  // 2 cm apart along x
  const Eigen::Vector3d mid = 0.5 * (targets[kLA] + targets[kRA]);
  im::postprocessTargets(targets, targets, doubleSupport(), kDt, {});
  EXPECT_NEAR((targets[kLA] - targets[kRA]).norm(), im::TargetParams{}.hand_separation, 1e-12);
  EXPECT_NEAR((0.5 * (targets[kLA] + targets[kRA]) - mid).norm(), 0.0, 1e-12);
  EXPECT_NEAR(targets[kLA].y(), 0.01, 1e-12);  // along their difference (x)
}

TEST(TargetPostprocessing, CrossedFeetSeparateLaterallyUnlessFaithful) {
  im::LimbPoints crossed = standing();
  crossed[kLL].y() = -0.02;  // the left sole 4 cm right of the right one
  crossed[kRL].y() = 0.02;
  im::LimbPoints lateral = crossed;
  im::postprocessTargets(lateral, crossed, doubleSupport(), kDt, {});
  EXPECT_NEAR(lateral[kLL].y() - lateral[kRL].y(), im::TargetParams{}.foot_separation, 1e-12);
  EXPECT_EQ(lateral[kLL].x(), crossed[kLL].x());
  im::TargetParams faithful;
  faithful.separate_feet_laterally = false;
  im::LimbPoints along = crossed;
  im::postprocessTargets(along, crossed, doubleSupport(), kDt, faithful);
  EXPECT_NEAR((along[kLL] - along[kRL]).norm(), faithful.foot_separation, 1e-12);
  EXPECT_LT(along[kLL].y(), along[kRL].y());  // pushed further across
}

TEST(TargetPostprocessing, NonSupportEndEffectorsAreSpeedLimitedInSingleSupport) {
  const im::LimbPoints previous = standing();
  im::LimbPoints targets = previous;
  const Eigen::Vector3d jump(0.0, 0.0, 0.2);  // 20 cm in one frame: 6 m/s
  for (auto& t : targets) t += jump;
  const im::TargetParams params;
  im::TargetContext left_support;
  left_support.robot_support = im::SupportMode::Left;
  left_support.human_support = im::SupportMode::Left;
  im::LimbPoints limited = targets;
  im::postprocessTargets(limited, previous, left_support, kDt, params);
  EXPECT_NEAR((limited[kLA] - previous[kLA]).norm(), params.hand_speed_limit * kDt, 1e-12);
  EXPECT_NEAR((limited[kRA] - previous[kRA]).norm(), params.hand_speed_limit * kDt, 1e-12);
  EXPECT_NEAR((limited[kRL] - previous[kRL]).norm(), params.foot_speed_limit * kDt, 1e-12);
  EXPECT_EQ(limited[kLL], targets[kLL]);  // the support foot is not limited
  // robot double support: hands free (hand_limit_in_single_support_only), common height kept
  im::LimbPoints free = targets;
  im::postprocessTargets(free, previous, doubleSupport(), kDt, params);
  EXPECT_EQ(free[kLA], targets[kLA]);
}

TEST(TargetPostprocessing, DoubleSupportHeightDifferenceChangesAtTheFootSpeedLimit) {
  const im::LimbPoints previous = standing();
  im::LimbPoints targets = previous;
  targets[kRL].z() += 0.05;  // the human lifts the right foot by 5 cm
  const im::TargetParams params;
  im::LimbPoints human_double = targets;
  im::postprocessTargets(human_double, previous, doubleSupport(), kDt, params);
  const double difference = human_double[kRL].z() - human_double[kLL].z();
  EXPECT_NEAR(difference, params.foot_speed_limit * kDt, 1e-12);
  // shared by both feet: the mean height moves by half the lifted foot's
  EXPECT_NEAR(0.5 * (human_double[kRL].z() + human_double[kLL].z()), -0.30 + 0.025, 1e-12);
  // the human stands on the left foot while the robot waits in double support: the lifted foot
  // comes down onto the ground (no change of the difference)
  im::TargetContext waiting;
  waiting.human_support = im::SupportMode::Left;
  im::LimbPoints lowered = targets;
  im::postprocessTargets(lowered, previous, waiting, kDt, params);
  EXPECT_NEAR(lowered[kRL].z(), -0.30, 1e-12);
  EXPECT_NEAR(lowered[kLL].z(), -0.30, 1e-12);
}

TEST(TargetPostprocessing, CatchUpEndsOnceEveryTargetIsWithinOneStep) {
  const im::LimbPoints previous = standing();
  im::LimbPoints far = previous;
  for (auto& t : far) t.x() += 0.1;
  const im::TargetParams params;
  im::LimbPoints step = far;
  EXPECT_FALSE(im::limitCatchUpSteps(step, previous, kDt, params, true));
  EXPECT_NEAR((step[kLA] - previous[kLA]).norm(), params.hand_speed_limit * kDt, 1e-12);
  EXPECT_NEAR((step[kLL] - previous[kLL]).norm(), params.foot_speed_limit * kDt, 1e-12);
  // only the feet far: planted feet do not decide
  im::LimbPoints feet_far = previous;
  feet_far[kLL].x() += 0.1;
  feet_far[kRL].x() += 0.1;
  im::LimbPoints planted = feet_far;
  EXPECT_TRUE(im::limitCatchUpSteps(planted, previous, kDt, params, false));
  im::LimbPoints deciding = feet_far;
  EXPECT_FALSE(im::limitCatchUpSteps(deciding, previous, kDt, params, true));
  im::LimbPoints near = previous;
  for (auto& t : near) t.x() += 0.001;
  EXPECT_TRUE(im::limitCatchUpSteps(near, previous, kDt, params, true));
}
