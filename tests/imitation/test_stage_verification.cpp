// Stage 6, the independent static-stability check on the NAO's stance: stable on both feet,
// not on one (the CoM is between the feet), the margin threshold, and inconsistent contacts
// when a support sole is lifted.
#include <mobimo/core/kinematics.hpp>
#include <mobimo/imitation/robot_limbs.hpp>
#include <mobimo/imitation/verification.hpp>

#include <gtest/gtest.h>

#include "nao_test_robot.hpp"

namespace im = mobimo::imitation;
namespace core = mobimo::core;

namespace {

struct Stance {
  const im::test::NaoTestRobot& robot = im::test::naoTestRobot();
  im::RobotLimbs limbs{robot.model, robot.semantic, robot.config};
  core::Data data{robot.model};
  Eigen::VectorXd q = limbs.configStance();
  im::SupportStability check(im::SupportMode support, const im::VerificationParams& p = {}) {
    core::forwardKinematics(robot.model, data, q);
    return im::checkSupportStability(robot.model, data, limbs.soles(), support, p);
  }
};

}  // namespace

TEST(Verification, TheStanceStandsOnBothFeetButNotOnOne) {
  Stance stance;
  const im::SupportStability both = stance.check(im::SupportMode::Double);
  EXPECT_TRUE(both.stable);
  EXPECT_TRUE(both.contacts_ok);
  EXPECT_GT(both.margin_m, 0.01);
  for (const im::SupportMode one : {im::SupportMode::Left, im::SupportMode::Right}) {
    const im::SupportStability single = stance.check(one);
    EXPECT_TRUE(single.contacts_ok);  // the other sole is on the ground, not below it
    EXPECT_LT(single.margin_m, 0.0);  // the CoM between the feet is outside one sole
    EXPECT_FALSE(single.stable);
  }
  im::VerificationParams strict;
  strict.stability_margin = both.margin_m + 1e-6;
  EXPECT_FALSE(stance.check(im::SupportMode::Double, strict).stable);
  strict.stability_margin = both.margin_m - 1e-6;
  EXPECT_TRUE(stance.check(im::SupportMode::Double, strict).stable);
}

TEST(Verification, ALiftedSupportSoleIsAContactError) {
  Stance stance;
  const std::optional<int> knee = stance.robot.model.findVariable("RKneePitch");
  const std::optional<int> hip = stance.robot.model.findVariable("RHipPitch");
  ASSERT_TRUE(knee && hip);
  stance.q[*knee] += 0.4;  // the right foot swings back and up
  stance.q[*hip] -= 0.1;
  const im::SupportStability both = stance.check(im::SupportMode::Double);
  EXPECT_FALSE(both.contacts_ok);
  EXPECT_FALSE(both.stable);
  EXPECT_TRUE(stance.check(im::SupportMode::Left).contacts_ok);  // a swing foot above ground
}
