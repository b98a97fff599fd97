// nearestReachablePosition: the certified nearest reachable tip position. Truths: the closed
// form of an unlimited planar two-link arm, a dense grid of a limited one (its own closed-form
// FK), the per-joint motion bound on random configuration pairs, and random LM restarts on the
// NAO arm (no restart may beat the certified lower bound).
#include <mobimo/core/nearest_reachable.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <string>

#include "test_ik_common.hpp"

namespace core = mobimo::core;

namespace {

// Planar arm in the xy plane: joint a at the base, link l1 along x, joint b, link l2 to the tip.
std::string planarArmUrdf(double l1, double l2, const std::string& joint_type, double a_lo,
                          double a_hi, double b_lo, double b_hi) {
  auto limit = [&](double lo, double hi) {
    return joint_type == "continuous" ? std::string()
                                      : "<limit lower=\"" + std::to_string(lo) + "\" upper=\"" +
                                            std::to_string(hi) + "\" effort=\"1\" velocity=\"1\"/>";
  };
  return R"(<robot name="planar"><link name="base"/><link name="upper"/><link name="fore"/>
<link name="tip"/>
<joint name="a" type=")" +
         joint_type + R"("><parent link="base"/><child link="upper"/>
<origin xyz="0 0 0"/><axis xyz="0 0 1"/>)" +
         limit(a_lo, a_hi) + R"(</joint>
<joint name="b" type=")" +
         joint_type + R"("><parent link="upper"/><child link="fore"/>
<origin xyz=")" +
         std::to_string(l1) + R"( 0 0"/><axis xyz="0 0 1"/>)" + limit(b_lo, b_hi) + R"(</joint>
<joint name="t" type="fixed"><parent link="fore"/><child link="tip"/>
<origin xyz=")" +
         std::to_string(l2) + R"( 0 0"/></joint></robot>)";
}

struct PlanarArm {
  PlanarArm(double l1_, double l2_, const std::string& type, double a_lo = 0, double a_hi = 0,
            double b_lo = 0, double b_hi = 0)
      : l1(l1_),
        l2(l2_),
        model(core::buildModelFromUrdfString(planarArmUrdf(l1_, l2_, type, a_lo, a_hi, b_lo, b_hi),
                                             "planar.urdf")),
        chain(model, "base", "tip"),
        data(chain),
        ws(chain) {}
  double l1, l2;
  core::Model model;
  core::Chain chain;
  core::ChainData data;
  core::NearestReachableWorkspace ws;
};

}  // namespace

TEST(NearestReachable, LipschitzConstantsOfAPlanarArm) {
  const PlanarArm arm(0.3, 0.2, "revolute", -1, 1, 0.2, 2.0);
  const Eigen::VectorXd lipschitz = core::tipLipschitzConstants(arm.chain);
  ASSERT_EQ(lipschitz.size(), 2);
  EXPECT_NEAR(lipschitz[0], 0.5, 1e-12);  // the stretched arm turns about the base
  EXPECT_NEAR(lipschitz[1], 0.2, 1e-12);
}

// |tip(q) - tip(q')| <= sum_k L_k |q_k - q'_k| on random pairs; for single-joint changes the
// bound is also nearly attained somewhere (it is not loose by a factor).
TEST(NearestReachable, LipschitzConstantsBoundTheTipMotion) {
  std::vector<core::ik_test::TestArm> arms;
  arms.push_back(core::ik_test::loadLwr());
  if (auto nao = core::ik_test::loadNaoRightArm()) arms.push_back(std::move(*nao));
  std::mt19937_64 rng(7);
  for (const core::ik_test::TestArm& arm : arms) {
    const core::Chain& chain = *arm.chain;
    core::ChainData data(chain);
    const Eigen::VectorXd lipschitz = core::tipLipschitzConstants(chain);
    std::vector<double> best_ratio(static_cast<std::size_t>(chain.dof()), 0.0);
    for (int trial = 0; trial < 4000; ++trial) {
      const Eigen::VectorXd q = core::ik_test::randomConfiguration(chain, rng);
      Eigen::VectorXd other = core::ik_test::randomConfiguration(chain, rng);
      const bool single = trial % 2 == 0;
      const int joint = trial / 2 % chain.dof();
      if (single) {
        const double value = other[joint];
        other = q;
        other[joint] = value;
      }
      const Eigen::Vector3d a = core::chainForwardKinematics(chain, data, q).translation;
      const Eigen::Vector3d b = core::chainForwardKinematics(chain, data, other).translation;
      const double bound = (lipschitz.array() * (q - other).array().abs()).sum();
      EXPECT_LE((a - b).norm(), bound + 1e-12) << arm.source;
      if (single && std::abs(q[joint] - other[joint]) > 1e-3 && lipschitz[joint] > 0.0)
        best_ratio[static_cast<std::size_t>(joint)] =
            std::max(best_ratio[static_cast<std::size_t>(joint)],
                     (a - b).norm() / (lipschitz[joint] * std::abs(q[joint] - other[joint])));
    }
    for (std::size_t k = 0; k < best_ratio.size(); ++k)
      if (lipschitz[static_cast<Eigen::Index>(k)] > 0.0) {  // 0: the tip is on the axis
        EXPECT_GT(best_ratio[k], 0.2) << arm.source << " joint " << chain.jointNames()[k];
      }
  }
}

// Unlimited joints: the reachable set is the annulus |l1 - l2| <= r <= l1 + l2 in the plane, so
// the nearest distance is max(0, r - (l1 + l2), |l1 - l2| - r) in-plane, with the height added.
TEST(NearestReachable, MatchesTheClosedFormOfAnUnlimitedPlanarArm) {
  PlanarArm arm(0.3, 0.2, "continuous");
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> coordinate(-0.8, 0.8);
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Vector3d target(coordinate(rng), coordinate(rng),
                                 trial % 3 == 0 ? coordinate(rng) : 0.0);
    const double r = target.head<2>().norm();
    const double planar = std::max({0.0, r - 0.5, 0.1 - r});
    const double truth = std::hypot(planar, target.z());
    core::NearestReachableParams params;
    params.tolerance = 1e-4;
    const core::NearestReachableResult result =
        core::nearestReachablePosition(arm.chain, arm.data, arm.ws, target, params);
    ASSERT_TRUE(result.converged) << trial;
    EXPECT_LE(result.lower_m, truth + 1e-9) << trial;
    EXPECT_GE(result.upper_m, truth - 1e-9) << trial;
    EXPECT_LE(result.upper_m - result.lower_m, params.tolerance + 1e-12);
    const Eigen::Vector3d tip =
        core::chainForwardKinematics(arm.chain, arm.data, result.q).translation;
    EXPECT_NEAR((tip - target).norm(), result.upper_m, 1e-12);
  }
}

// Limited joints, where the nearest point sits at a limit or on a limit arc: a 3000 x 3000 grid
// of the closed-form FK (grid error <= sum L_k h_k / 2) brackets the result.
TEST(NearestReachable, MatchesADenseGridOfALimitedPlanarArm) {
  const double a_lo = -1.0, a_hi = 1.0, b_lo = 0.2, b_hi = 2.0;
  PlanarArm arm(0.3, 0.2, "revolute", a_lo, a_hi, b_lo, b_hi);
  const int cells = 3000;
  const double ha = (a_hi - a_lo) / cells, hb = (b_hi - b_lo) / cells;
  const double grid_error = 0.5 * (0.5 * ha + 0.2 * hb);
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> coordinate(-0.7, 0.7);
  for (int trial = 0; trial < 12; ++trial) {
    const Eigen::Vector2d target(coordinate(rng), coordinate(rng));
    double grid_min = 1e9;
    for (int i = 0; i <= cells; ++i) {
      const double a = a_lo + ha * i;
      const Eigen::Vector2d elbow(0.3 * std::cos(a), 0.3 * std::sin(a));
      for (int j = 0; j <= cells; ++j) {
        const double ab = a + b_lo + hb * j;
        const Eigen::Vector2d tip = elbow + Eigen::Vector2d(0.2 * std::cos(ab), 0.2 * std::sin(ab));
        grid_min = std::min(grid_min, (tip - target).norm());
      }
    }
    core::NearestReachableParams params;
    params.tolerance = 1e-5;
    const core::NearestReachableResult result = core::nearestReachablePosition(
        arm.chain, arm.data, arm.ws, Eigen::Vector3d(target.x(), target.y(), 0.0), params);
    ASSERT_TRUE(result.converged);
    EXPECT_LE(result.lower_m, grid_min + 1e-12) << trial;  // the grid is reachable
    EXPECT_GE(result.lower_m, grid_min - grid_error - params.tolerance) << trial;
    EXPECT_LE(result.upper_m, grid_min + params.tolerance) << trial;
    for (int k = 0; k < 2; ++k) {
      EXPECT_GE(result.q[k], arm.chain.lowerLimits()[k] - 1e-12);
      EXPECT_LE(result.q[k], arm.chain.upperLimits()[k] + 1e-12);
    }
  }
}

// NAO right arm: reachable targets come back at distance 0; for targets outside the joint-limit
// workspace no LM restart from 300 random seeds gets closer than the certified lower bound, and
// the search's answer is at least as close as the best restart.
TEST(NearestReachable, NoRestartBeatsTheBoundOnTheNaoArm) {
  auto nao = core::ik_test::loadNaoRightArm();
  ASSERT_TRUE(nao) << "models/nao.urdf is part of the repository";
  const core::Chain& chain = *nao->chain;
  core::ChainData data(chain);
  core::NearestReachableWorkspace ws(chain);
  core::IkWorkspace ik(chain, 3);
  std::mt19937_64 rng(17);
  std::normal_distribution<double> offset(0.0, 0.06);
  const Eigen::Vector3d shoulder(0.0, -0.098, 0.1);
  core::ExactIkParams restarts;
  restarts.position_tolerance = 1e-7;
  restarts.max_restarts = 300;
  for (int trial = 0; trial < 16; ++trial) {
    const Eigen::VectorXd q = core::ik_test::randomConfiguration(chain, rng);
    const Eigen::Vector3d reachable = core::chainForwardKinematics(chain, data, q).translation;
    // even trials: a reachable tip; odd: around the shoulder, mostly outside the workspace
    const Eigen::Vector3d target =
        trial % 2 == 0
            ? reachable
            : Eigen::Vector3d(shoulder + Eigen::Vector3d(offset(rng), offset(rng), offset(rng)));
    core::NearestReachableParams params;
    params.tolerance = 5e-4;
    const core::NearestReachableResult result =
        core::nearestReachablePosition(chain, data, ws, target, params);
    EXPECT_TRUE(result.converged) << trial << " boxes " << result.boxes;
    Eigen::VectorXd seed = Eigen::VectorXd::Zero(chain.dof());
    core::solveExact(chain, data, ik, core::IkTask::position(target), seed, restarts);
    const double restart_distance =
        (core::chainForwardKinematics(chain, data, seed).translation - target).norm();
    EXPECT_GE(restart_distance, result.lower_m - 1e-12) << trial;
    EXPECT_LE(result.upper_m, restart_distance + params.tolerance) << trial;
    if (trial % 2 == 0) {
      EXPECT_LT(result.upper_m, 1e-6);
    }
    std::cout << "trial " << trial << ": lower " << result.lower_m * 100 << " upper "
              << result.upper_m * 100 << " restarts " << restart_distance * 100 << " cm, boxes "
              << result.boxes << ", refinements " << result.refinements << "\n";
  }
}

TEST(NearestReachable, BadInputIsAClearError) {
  PlanarArm arm(0.3, 0.2, "revolute", -1, 1, 0.2, 2.0);
  EXPECT_THROW(
      core::nearestReachablePosition(arm.chain, arm.data, arm.ws, Eigen::Vector3d(NAN, 0, 0)),
      std::invalid_argument);
  const Eigen::VectorXd wrong = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(core::nearestReachablePosition(arm.chain, arm.data, arm.ws, Eigen::Vector3d(1, 0, 0),
                                              {}, &wrong),
               std::invalid_argument);
  core::NearestReachableParams params;
  params.tolerance = -1.0;
  EXPECT_THROW(
      core::nearestReachablePosition(arm.chain, arm.data, arm.ws, Eigen::Vector3d(1, 0, 0), params),
      std::invalid_argument);
  // a budget too small still gives a valid lower bound (not converged)
  params.tolerance = 0.0;
  params.max_boxes = 8;
  const core::NearestReachableResult result = core::nearestReachablePosition(
      arm.chain, arm.data, arm.ws, Eigen::Vector3d(-0.05, 0.0, 0.0), params);
  EXPECT_LE(result.boxes, 8u);
  EXPECT_LE(result.lower_m, result.upper_m);
}
