// Stage 4, limb IK on the NAO: targets that are tips of known arm configurations are reached
// (the LM finish closes what 30 DLS iterations leave), and with the joint speed limit no arm
// joint moves faster than its URDF velocity limit.
#include <mobimo/core/chain.hpp>
#include <mobimo/imitation/limb_ik.hpp>

#include <gtest/gtest.h>

#include <iostream>
#include <random>
#include <string>

#include "nao_test_robot.hpp"

namespace im = mobimo::imitation;
namespace core = mobimo::core;

namespace {

// The NAO's limbs at the config's reference (T-pose).
struct NaoLimbs : im::RobotLimbs {
  NaoLimbs()
      : im::RobotLimbs(im::test::naoTestRobot().model, im::test::naoTestRobot().semantic,
                       im::test::naoTestRobot().config) {
    q() = configReference();
    forward();
  }
};

// Tips of random arm configurations within 0.4 rad of the reference, in the chain root frame.
std::array<Eigen::Vector3d, im::kLimbCount> reachableTargets(im::RobotLimbs& limbs,
                                                             std::mt19937_64& rng) {
  std::uniform_real_distribution<double> offset(-0.4, 0.4);
  const Eigen::VectorXd start = limbs.q();
  for (std::size_t l = 0; l < im::kLimbCount; ++l)
    for (const int v : limbs.chain(l).variables()) limbs.q()[v] += offset(rng);
  limbs.q() = limbs.model().clampToLimits(limbs.q());
  limbs.forward();
  std::array<Eigen::Vector3d, im::kLimbCount> targets;
  for (std::size_t l = 0; l < im::kLimbCount; ++l) targets[l] = limbs.tipPose(l).translation;
  limbs.q() = start;
  limbs.forward();
  return targets;
}

// Of 40 arm targets (tips of configurations within 0.4 rad of the T-pose, solved from the
// T-pose), how many the stage reaches to 0.2 mm.
int reachedArms(const im::LimbIkParams& params) {
  NaoLimbs limbs;
  im::LimbIk ik(limbs, params);
  std::mt19937_64 rng(11);
  int reached = 0;
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd start = limbs.q();
    const auto targets = reachableTargets(limbs, rng);
    ik.solve(limbs, targets, start, 1.0 / 30.0, true);
    limbs.forward();
    for (const im::Limb arm : {im::Limb::LeftArm, im::Limb::RightArm}) {
      const auto l = static_cast<std::size_t>(arm);
      reached += (limbs.tipPose(l).translation - targets[l]).norm() < 2e-4 ? 1 : 0;
    }
    limbs.q() = start;
  }
  return reached;
}

}  // namespace

// 30 DLS iterations (lambda 0.3) stop short of most targets; the LM finish reaches most of
// them (the rest: a local minimum at a joint limit on the way).
TEST(LimbIk, TheLmFinishReachesTipsOfKnownConfigurations) {
  im::LimbIkParams faithful;
  faithful.exact_arm_ik = false;
  const int dls = reachedArms(faithful);
  const int finished = reachedArms({});
  std::cout << "arm targets reached to 0.2 mm of 40: DLS " << dls << ", with the LM finish "
            << finished << "\n";
  EXPECT_GE(finished, 30);
  EXPECT_GT(finished, dls);
}

TEST(LimbIk, ArmJointsStayWithinTheirVelocityLimits) {
  NaoLimbs limbs;
  im::LimbIkParams params;
  params.limit_arm_joint_speed = true;
  im::LimbIk ik(limbs, params);
  std::mt19937_64 rng(5);
  const double dt = 1.0 / 30.0;
  const Eigen::VectorXd& limits = limbs.model().velocity_limits;
  bool some_arm_joint_saturated = false;
  for (int k = 0; k < 10; ++k) {
    const Eigen::VectorXd previous = limbs.q();
    std::array<Eigen::Vector3d, im::kLimbCount> targets = reachableTargets(limbs, rng);
    for (std::size_t l = 0; l < 2; ++l) targets[l].z() += 0.1;  // far from the hands: big steps
    ik.solve(limbs, targets, previous, dt, false);
    for (const im::Limb arm : {im::Limb::LeftArm, im::Limb::RightArm})
      for (const int v : limbs.chain(static_cast<std::size_t>(arm)).variables()) {
        const double step = std::abs(limbs.q()[v] - previous[v]);
        EXPECT_LE(step, limits[v] * dt + 1e-12) << limbs.model().variable_names[v];
        some_arm_joint_saturated = some_arm_joint_saturated || step > 0.99 * limits[v] * dt;
      }
  }
  EXPECT_TRUE(some_arm_joint_saturated);  // the limit was active, not merely satisfied
}

TEST(LimbIk, SeedCountOutsideItsRangeIsAnErrorNamingTheConfig) {
  const NaoLimbs limbs;
  im::LimbIkParams params;
  params.arm_branch_seeds = true;
  params.branch_seed_count = 65;
  try {
    im::LimbIk ik(limbs, params);
    FAIL() << "no error";
  } catch (const im::ImitationError& e) {
    EXPECT_NE(std::string(e.what()).find("nao_imitation.yaml"), std::string::npos) << e.what();
  }
}
