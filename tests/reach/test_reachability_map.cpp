// Forward map (Alg. 3) on planar chains whose reachable set is known analytically, the step
// rules, determinism across thread counts and the collision filter.
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/core/chain.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/manipulability.hpp>
#include <mobimo/reach/reach_robot.hpp>
#include <mobimo/reach/reachability_map.hpp>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <set>

#include "reach_test_support.hpp"

namespace mobimo::reach {
namespace {

using testing::TempDir;

BuildParams planarParams(double step, double voxel) {
  BuildParams p;
  p.root = "base";
  p.tip = "tip";
  p.mode = ReachMode::Arm;
  p.steps = {{"default", step}};
  p.voxel_size = voxel;
  return p;
}

TEST(ReachGrid, MultiplesOfTheStepInsideTheLimits) {
  const auto g = jointGrid(-0.769, 0.398, 0.2);
  ASSERT_EQ(g.size(), 5u);
  EXPECT_NEAR(g.front(), -0.6, 1e-12);
  EXPECT_NEAR(g.back(), 0.2, 1e-12);
  EXPECT_EQ(jointGrid(0.05, 0.1, 0.3).size(), 1u);  // no multiple: the midpoint
  EXPECT_THROW(parseStepSpec("legs=abc"), std::invalid_argument);
  EXPECT_THROW(parseStepSpec("legs=-1"), std::invalid_argument);
  const auto rules = parseStepSpec("legs=0.2,arms=0.3");
  ASSERT_EQ(rules.size(), 2u);
  EXPECT_EQ(rules[1].name, "arms");
}

TEST(ReachGrid, StepsByGroupPrefixAndName) {
  const std::string nao = std::string(MOBIMO_SOURCE_DIR) + "/models/nao.urdf";
  const core::Model model = core::buildModelFromUrdfFile(nao);
  const std::string srdf = std::string(MOBIMO_SOURCE_DIR) + "/models/nao.srdf";
  const std::vector<std::string> joints = {"RAnkleRoll", "RKneePitch", "RShoulderPitch",
                                           "RWristYaw"};
  const auto steps = resolveSteps(model, srdf, joints, parseStepSpec("legs=0.2,arms=0.3"));
  EXPECT_DOUBLE_EQ(steps[0], 0.2);
  EXPECT_DOUBLE_EQ(steps[1], 0.2);
  EXPECT_DOUBLE_EQ(steps[2], 0.3);
  EXPECT_DOUBLE_EQ(steps[3], 0.3);
  const auto named =
      resolveSteps(model, srdf, joints, parseStepSpec("default=0.5,RWrist=0.1,RKneePitch=0.05"));
  EXPECT_DOUBLE_EQ(named[0], 0.5);
  EXPECT_DOUBLE_EQ(named[1], 0.05);
  EXPECT_DOUBLE_EQ(named[3], 0.1);
  EXPECT_THROW(resolveSteps(model, srdf, joints, parseStepSpec("legs=0.2")), std::invalid_argument);
}

TEST(ReachMap, TwoLinkAnnulus) {
  TempDir dir;
  const double l1 = 0.3, l2 = 0.2, voxel = 0.05;
  const std::string urdf =
      testing::writeFile(dir.file("planar.urdf"), testing::planarUrdf({l1, l2}));
  const ReachabilityMap map = buildReachabilityMap(urdf, planarParams(0.05, voxel));
  EXPECT_EQ(map.configs_sampled, map.grids[0].size() * map.grids[1].size());
  EXPECT_EQ(map.configs_valid, map.configs_sampled);  // no geometry: every sample is valid
  EXPECT_EQ(map.numEntries(), map.configs_valid);     // faithful: every configuration kept
  ReachRobot robot(map);
  core::ChainData cd(robot.chain());
  std::set<std::uint64_t> voxels;
  for (std::size_t e = 0; e < map.numEntries(); ++e) {
    const Eigen::VectorXd q = map.chainConfiguration(e);
    const core::Transform tip = core::chainForwardKinematics(robot.chain(), cd, q);
    const double r = tip.translation.head<2>().norm();
    EXPECT_GE(r, std::abs(l1 - l2) - 1e-9);
    EXPECT_LE(r, l1 + l2 + 1e-9);
    EXPECT_NEAR(r * r, l1 * l1 + l2 * l2 + 2 * l1 * l2 * std::cos(q[1]), 1e-9);
    EXPECT_EQ(map.entry_cell[e], cellKey(tip, voxel, 0.0));
    // manipulability of the stored configuration (Eq. 4.5 via the core function)
    const double w = core::yoshikawaManipulability(core::chainJacobian(robot.chain(), cd));
    EXPECT_NEAR(map.entry_w[e], w, 1e-5 * std::max(1.0, w));
    voxels.insert(voxelOfCell(map.entry_cell[e]));
    EXPECT_NEAR((robot.tipInRoot(e).translation - tip.translation).norm(), 0.0, 1e-12);
  }
  EXPECT_EQ(voxels.size(), map.numVoxels());
  // every voxel whose centre lies well inside the annulus is reached
  int inside = 0;
  for (double r = std::abs(l1 - l2) + voxel; r < l1 + l2 - voxel; r += 0.5 * voxel)
    for (double a = -3.0; a < 3.0; a += 0.25) {
      core::Transform t;
      t.translation = Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0);
      EXPECT_TRUE(voxels.count(voxelOfCell(cellKey(t, voxel, 0.0)))) << r << " " << a;
      ++inside;
    }
  EXPECT_GT(inside, 50);
  // nothing outside the annulus (voxel centres within half a diagonal)
  for (const std::uint64_t v : voxels) {
    const double r = voxelCenter(v, voxel).head<2>().norm();
    EXPECT_LE(r, l1 + l2 + voxel);
    EXPECT_GE(r, std::abs(l1 - l2) - voxel);
  }
}

TEST(ReachMap, OrientationCellsKeepTheBestConfiguration) {
  TempDir dir;
  const std::string urdf =
      testing::writeFile(dir.file("planar3.urdf"), testing::planarUrdf({0.2, 0.15, 0.1}));
  BuildParams p = planarParams(0.2, 0.05);
  const ReachabilityMap all = buildReachabilityMap(urdf, p);
  p.orientation_bin = 0.3;
  const ReachabilityMap best = buildReachabilityMap(urdf, p);
  EXPECT_EQ(best.configs_valid, all.configs_valid);
  EXPECT_LT(best.numEntries(), all.numEntries());
  std::set<std::uint64_t> cells(best.entry_cell.begin(), best.entry_cell.end());
  EXPECT_EQ(cells.size(), best.numEntries());  // one per cell
  // the kept one is the best of its cell among all configurations
  ReachRobot robot(all);
  std::map<std::uint64_t, float> max_w;
  for (std::size_t e = 0; e < all.numEntries(); ++e) {
    const std::uint64_t cell = cellKey(robot.tipInRoot(e), 0.05, 0.3);
    max_w[cell] = std::max(max_w[cell], all.entry_w[e]);
  }
  ASSERT_EQ(max_w.size(), best.numEntries());
  for (std::size_t e = 0; e < best.numEntries(); ++e)
    EXPECT_FLOAT_EQ(best.entry_w[e], max_w[best.entry_cell[e]]);
}

TEST(ReachMap, SameMapWhateverTheThreadCount) {
  TempDir dir;
  const std::string urdf =
      testing::writeFile(dir.file("planar3.urdf"), testing::planarUrdf({0.2, 0.15, 0.1}, true));
  BuildParams p = planarParams(0.15, 0.04);
  p.orientation_bin = 0.3;
  ReachabilityMap one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = buildReachabilityMap(urdf, p);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = buildReachabilityMap(urdf, p);
  }
  EXPECT_EQ(one.entry_cell, two.entry_cell);
  EXPECT_EQ(one.entry_a, two.entry_a);
  EXPECT_EQ(one.entry_b, two.entry_b);
  EXPECT_EQ(one.entry_w, two.entry_w);
  EXPECT_EQ(one.a_samples, two.a_samples);
}

TEST(ReachMap, SelfCollisionFilter) {
  TempDir dir;
  const std::string urdf =
      testing::writeFile(dir.file("planar.urdf"), testing::planarUrdf({0.3, 0.2}, true));
  const ReachabilityMap map = buildReachabilityMap(urdf, planarParams(0.1, 0.05));
  EXPECT_LT(map.configs_valid, map.configs_sampled);
  EXPECT_GT(map.configs_valid, map.configs_sampled / 2);
  // every stored configuration is collision-free by an independent check, every rejected one
  // collides
  const core::Model model = core::buildModelFromUrdfFile(urdf);
  core::Data data(model);
  auto world = collision::CollisionWorld::fromUrdfFile(model, urdf);
  std::set<std::pair<std::uint64_t, std::uint64_t>> stored;
  ReachRobot robot(map);
  for (std::size_t e = 0; e < map.numEntries(); ++e) {
    stored.insert({map.a_samples[map.entry_a[e]], map.entry_b[e]});
    core::forwardKinematics(model, data, robot.wholeBody(e));
    world.update(data);
    EXPECT_FALSE(world.inSelfCollision());
  }
  std::size_t rejected = 0;
  for (std::uint64_t a = 0; a < map.grids[0].size(); ++a)
    for (std::uint64_t b = 0; b < map.grids[1].size(); ++b) {
      if (stored.count({a, b})) continue;
      ++rejected;
      core::forwardKinematics(model, data,
                              robot.wholeBody(robot.chainValues(a, b), Eigen::VectorXd()));
      world.update(data);
      EXPECT_TRUE(world.inSelfCollision()) << a << " " << b;
    }
  EXPECT_EQ(rejected, map.configs_sampled - map.configs_valid);
}

}  // namespace
}  // namespace mobimo::reach
