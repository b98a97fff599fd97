// TipSeedTable: seeds on a grid of the joint box with their tips; the nearest-tip lookup against
// a full sort; LM from the nearest seeds against the certified nearest reachable point.
#include <mobimo/core/nearest_reachable.hpp>
#include <mobimo/core/tip_seed_table.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <iostream>
#include <numeric>
#include <random>
#include <vector>

#include "test_ik_common.hpp"

namespace core = mobimo::core;

TEST(TipSeedTable, SeedsCoverTheLimitsAndCarryTheirTips) {
  const core::ik_test::TestArm arm = core::ik_test::loadLwr();
  const core::Chain& chain = *arm.chain;
  const core::TipSeedTable table(chain, 3);
  ASSERT_EQ(table.size(), static_cast<std::size_t>(std::pow(3, chain.dof())));
  core::ChainData data(chain);
  Eigen::VectorXd low = Eigen::VectorXd::Constant(chain.dof(), 1e9), high = -low;
  for (std::size_t i = 0; i < table.size(); ++i) {
    const Eigen::VectorXd q = table.configuration(i);
    EXPECT_TRUE(((q - chain.lowerLimits()).array() > 0).all());
    EXPECT_TRUE(((chain.upperLimits() - q).array() > 0).all());
    EXPECT_LT((core::chainForwardKinematics(chain, data, q).translation - table.tip(i)).norm(),
              1e-12);
    low = low.cwiseMin(q);
    high = high.cwiseMax(q);
  }
  // midpoints of 3 equal cells: 1/6 and 5/6 of each range
  const Eigen::VectorXd range = chain.upperLimits() - chain.lowerLimits();
  EXPECT_LT((low - (chain.lowerLimits() + range / 6)).norm(), 1e-12);
  EXPECT_LT((high - (chain.upperLimits() - range / 6)).norm(), 1e-12);
}

TEST(TipSeedTable, NearestMatchesAFullSort) {
  const core::ik_test::TestArm arm = core::ik_test::loadLwr();
  const core::TipSeedTable table(*arm.chain, 4);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> coordinate(-1.2, 1.2);
  std::vector<std::size_t> order(table.size());
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d target(coordinate(rng), coordinate(rng), coordinate(rng));
    std::array<std::size_t, 7> found{};
    table.nearest(target, found);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return (table.tip(a) - target).squaredNorm() < (table.tip(b) - target).squaredNorm();
    });
    for (std::size_t i = 0; i < found.size(); ++i)
      EXPECT_DOUBLE_EQ((table.tip(found[i]) - target).norm(), (table.tip(order[i]) - target).norm())
          << trial << " rank " << i;
  }
}

// The NAO right arm at its shoulder-pitch limit (the imitation pipeline's configuration in three
// frames of the CMU walk, 228 / 234 / 240, with their mapped hand targets beside the shoulder at
// its height, torso frame): LM from there (60 iterations) stops at a limit, in two of them
// 3-5 mm further than necessary; LM from the 3 seeds nearest to the target ends within 1 mm of
// the certified nearest reachable point in all three.
TEST(TipSeedTable, NearestSeedsFindTheBetterBranch) {
  auto nao = core::ik_test::loadNaoRightArm();
  ASSERT_TRUE(nao) << "models/nao.urdf is part of the repository";
  const core::Chain& chain = *nao->chain;
  core::ChainData data(chain);
  core::IkWorkspace ik(chain);
  core::NearestReachableWorkspace search(chain);
  const core::TipSeedTable table(chain, 6);
  core::ExactIkParams local;
  local.max_restarts = 0;
  local.max_iterations = 60;
  local.stall_ratio = 0.0;
  struct Case {
    std::array<double, 5> arm;  // RShoulderPitch, RShoulderRoll, RElbowYaw, RElbowRoll, RWristYaw
    Eigen::Vector3d target;
  };
  const std::array<Case, 3> cases{{
      {{2.08567, -1.32645, 1.38005, 1.49608, 1.57944}, {0.061892, -0.202159, 0.0540649}},
      {{2.08567, -1.31581, 1.60547, 1.38329, 1.59191}, {0.0493093, -0.237099, 0.0921706}},
      {{2.03599, -0.961467, 2.08567, 1.45976, 1.82387}, {0.0281768, -0.241852, 0.105267}},
  }};
  int stuck = 0;
  for (const Case& c : cases) {
    Eigen::VectorXd from_previous = Eigen::VectorXd::Zero(chain.dof());
    for (int k = 0; k < 5; ++k) from_previous[k] = c.arm[static_cast<std::size_t>(k)];
    const core::IkTask task = core::IkTask::position(c.target);
    core::solveExact(chain, data, ik, task, from_previous, local);
    const double previous_error =
        (core::chainForwardKinematics(chain, data, from_previous).translation - c.target).norm();
    std::array<std::size_t, 3> seeds{};
    table.nearest(c.target, seeds);
    double seeded_error = previous_error;
    for (const std::size_t seed : seeds) {
      Eigen::VectorXd q = table.configuration(seed);
      core::solveExact(chain, data, ik, task, q, local);
      seeded_error =
          std::min(seeded_error,
                   (core::chainForwardKinematics(chain, data, q).translation - c.target).norm());
    }
    const core::NearestReachableResult truth =
        core::nearestReachablePosition(chain, data, search, c.target);
    ASSERT_TRUE(truth.converged);
    std::cout << "from the previous configuration " << previous_error * 100 << " cm, seeded "
              << seeded_error * 100 << " cm, certified floor " << truth.lower_m * 100 << " cm\n";
    if (previous_error > truth.upper_m + 0.002) ++stuck;  // the local solve ends 2 mm short
    EXPECT_GE(seeded_error, truth.lower_m - 1e-12);
    EXPECT_LT(seeded_error, truth.upper_m + 1e-3);
  }
  EXPECT_GE(stuck, 2);  // frames 234 and 240: 4.7 / 6.4 cm against floors of 4.2 / 6.1 cm
}

TEST(TipSeedTable, BadInputIsAClearError) {
  const core::ik_test::TestArm arm = core::ik_test::loadLwr();
  EXPECT_THROW(core::TipSeedTable(*arm.chain, 0), std::invalid_argument);
  EXPECT_THROW(core::TipSeedTable(*arm.chain, 20), std::invalid_argument);  // 20^7 seeds
  const core::TipSeedTable table(*arm.chain, 2);
  std::vector<std::size_t> too_many(table.size() + 1);
  EXPECT_THROW(table.nearest(Eigen::Vector3d::Zero(), too_many), std::invalid_argument);
}
