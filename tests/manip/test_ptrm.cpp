// PTRM build, storage and queries against independent truths: whole-model FK of each node's
// IK solution, brute-force neighbour pairs, a brute-force Dijkstra, the plan module's dense
// path validator (collision and the fixed orientation at every interpolated state).
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/manip/ompl_arm_peer.hpp>
#include <mobimo/manip/ptrm.hpp>
#include <mobimo/manip/ptrm_io.hpp>
#include <mobimo/manip/ptrm_planner.hpp>
#include <mobimo/plan/path_validator.hpp>

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

using namespace mobimo;

namespace {

const std::string kUrdf = std::string(MOBIMO_SOURCE_DIR) + "/models/omnirob.urdf";

struct Robot {
  core::Model model = core::buildModelFromUrdfFile(kUrdf);
  core::Chain chain{model, "lwr_link_0", "tcp"};
  collision::CollisionWorld world = collision::CollisionWorld::fromUrdfFile(model, kUrdf);
};

Robot& robot() {
  static Robot r;  // read-only after construction: one parse for every test of the file
  return r;
}

manip::PtrmBuildOptions smallOptions(int nodes = 500) {
  manip::PtrmBuildOptions o;
  o.orientation = manip::presetOrientation(robot().model, robot().chain, "upright", "base_link");
  o.nodes = nodes;
  o.edge_radius = 0.25;
  o.seed = 7;
  return o;
}

const manip::PtrmMap& smallMap() {
  static const manip::PtrmMap map =
      manip::buildPtrm(robot().model, robot().chain, robot().world, smallOptions());
  return map;
}

// the same nodes, every pair within the radius joined (no edge pruning)
const manip::PtrmMap& unprunedMap() {
  static const manip::PtrmMap map = [] {
    auto o = smallOptions();
    o.prune_edges = false;
    return manip::buildPtrm(robot().model, robot().chain, robot().world, o);
  }();
  return map;
}

// denser, for the improved query around an obstacle (pruning thins a sparse map's long edges)
const manip::PtrmMap& denseMap() {
  static const manip::PtrmMap map = [] {
    auto o = smallOptions(1200);
    o.edge_radius = 0.15;
    return manip::buildPtrm(robot().model, robot().chain, robot().world, o);
  }();
  return map;
}

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          (name + "_" + std::to_string(::getpid()) + ".h5"))
      .string();
}

}  // namespace

TEST(Ptrm, NodesAreReachedByTheirConfigurationWithTheMapOrientation) {
  const auto& map = smallMap();
  const auto& model = robot().model;
  ASSERT_EQ(map.size(), 500u);
  // upright: tip z along base x (forward), tip x up, seen in the world at the neutral base
  core::Data data(model);
  collision::CollisionWorld world = robot().world;
  const int root = model.frameIndex("lwr_link_0"), tip = model.frameIndex("tcp");
  Eigen::VectorXd q = model.clampToLimits(Eigen::VectorXd::Zero(model.nq));
  for (std::size_t i = 0; i < map.size(); ++i) {
    robot().chain.scatter(map.configuration(i), q);
    core::forwardKinematics(model, data, q);
    const core::Transform tip_in_root =
        core::framePose(model, data, root).inverse() * core::framePose(model, data, tip);
    ASSERT_LT((tip_in_root.translation - map.positions[i]).norm(), 1e-4) << "node " << i;
    ASSERT_LT(core::rotationError(map.orientation, tip_in_root.rotation).norm(), 1e-3);
    const core::Transform tip_world = core::framePose(model, data, tip);
    ASSERT_GT(tip_world.rotation.col(2).dot(Eigen::Vector3d::UnitX()), 1 - 1e-3);
    ASSERT_GT(tip_world.rotation.col(0).dot(Eigen::Vector3d::UnitZ()), 1 - 1e-3);
    world.update(data);
    ASSERT_FALSE(world.inCollision()) << "node " << i;
    ASSERT_LE((map.positions[i] - map.hull_center).norm(), map.hull_radius + 1e-9);
    ASSERT_GE(map.positions[i].z(), map.min_height);
  }
}

TEST(Ptrm, EdgesAreExactlyThePairsWithinTheRadius) {
  const auto& map = unprunedMap();
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < map.size(); ++i) {
    std::vector<std::uint32_t> expected;
    for (std::size_t j = 0; j < map.size(); ++j)
      if (j != i && (map.positions[i] - map.positions[j]).norm() < map.edge_radius)
        expected.push_back(static_cast<std::uint32_t>(j));
    pairs += expected.size();
    const std::vector<std::uint32_t> got(map.targets.begin() + map.offsets[i],
                                         map.targets.begin() + map.offsets[i + 1]);
    ASSERT_EQ(got, expected) << "node " << i;
  }
  EXPECT_EQ(map.edgeCount() * 2, pairs);
  EXPECT_GT(map.edgeCount(), map.size());
}

TEST(Ptrm, PrunedEdgesAreTheStepsThatPassWithoutTheWorld) {
  const auto& pruned = smallMap();
  const auto& all = unprunedMap();
  ASSERT_EQ(pruned.positions, all.positions);
  EXPECT_LT(pruned.edgeCount(), all.edgeCount());
  EXPECT_GT(pruned.edgeCount(), all.edgeCount() / 2);
  const auto& model = robot().model;
  manip::ArmChecker checker(model, robot().chain, robot().world);
  manip::LineStepper stepper(robot().chain);
  int kept_checked = 0;
  for (std::size_t u = 0; u < pruned.size(); u += 7)
    for (std::uint32_t e = pruned.offsets[u]; e < pruned.offsets[u + 1]; ++e) {
      const std::uint32_t v = pruned.targets[e];
      if (v < u) continue;
      // a kept edge: its IK steps, re-checked densely by the plan module's validator
      Eigen::VectorXd q = pruned.configuration(u);
      const Eigen::VectorXd qv = pruned.configuration(v);
      std::vector<Eigen::VectorXd> steps{q};
      ASSERT_EQ(manip::stepLine(checker, stepper, q, pruned.pose(v), {}, &steps, &qv),
                manip::LineFailure::None);
      std::vector<Eigen::VectorXd> full;
      for (const auto& s : steps) full.push_back(checker.fullConfiguration(s));
      plan::PathValidationOptions dense;
      dense.resolution = 0.005;
      ASSERT_TRUE(
          plan::validatePath(model, checker.world(), "tcp", std::nullopt, full, dense).valid);
      EXPECT_LT((q - qv).cwiseAbs().maxCoeff(), 1e-9);  // arrives in the node's configuration
      ++kept_checked;
    }
  EXPECT_GT(kept_checked, 50);
}

TEST(Ptrm, BuildDoesNotDependOnTheThreadCount) {
  auto options = smallOptions(80);
  options.threads = 1;
  const auto one = manip::buildPtrm(robot().model, robot().chain, robot().world, options);
  options.threads = 2;
  const auto two = manip::buildPtrm(robot().model, robot().chain, robot().world, options);
  ASSERT_EQ(one.positions.size(), two.positions.size());
  for (std::size_t i = 0; i < one.size(); ++i) EXPECT_EQ(one.positions[i], two.positions[i]);
  EXPECT_EQ(one.configurations, two.configurations);
  EXPECT_EQ(one.targets, two.targets);
  EXPECT_EQ(one.candidates, two.candidates);
}

TEST(PtrmIo, RoundTripAndCorruptFiles) {
  const auto& map = smallMap();
  const std::string path = tempPath("ptrm_roundtrip");
  manip::savePtrm(map, path);
  const manip::PtrmMap back = manip::loadPtrm(path);
  EXPECT_EQ(back.robot, map.robot);
  EXPECT_EQ(back.joint_names, map.joint_names);
  EXPECT_EQ(back.orientation, map.orientation);
  EXPECT_EQ(back.configurations, map.configurations);
  EXPECT_EQ(back.offsets, map.offsets);
  EXPECT_EQ(back.targets, map.targets);
  ASSERT_EQ(back.positions.size(), map.positions.size());
  for (std::size_t i = 0; i < map.size(); ++i) EXPECT_EQ(back.positions[i], map.positions[i]);
  // flip bytes in the middle of the file (inside a dataset): checksum or HDF5 read fails
  const auto size = std::filesystem::file_size(path);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    for (std::uintmax_t off = size / 2; off < size / 2 + 64; ++off) {
      f.seekg(static_cast<std::streamoff>(off));
      const char c = static_cast<char>(f.get());
      f.seekp(static_cast<std::streamoff>(off));
      f.put(static_cast<char>(c ^ 0x5a));
    }
  }
  EXPECT_THROW(manip::loadPtrm(path), manip::PtrmFileError);
  std::filesystem::resize_file(path, size / 3);
  EXPECT_THROW(manip::loadPtrm(path), manip::PtrmFileError);
  {
    std::ofstream f(path, std::ios::trunc);
    f << "not a map\n";
  }
  try {
    manip::loadPtrm(path);
    FAIL() << "no error";
  } catch (const manip::PtrmFileError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  std::filesystem::remove(path);
  EXPECT_THROW(manip::loadPtrm(path), manip::PtrmFileError);
}

TEST(PtrmPlanner, AStarCostEqualsBruteForceDijkstra) {
  const auto& map = unprunedMap();  // its edges are exactly the pairs within the radius
  manip::PtrmPlanner planner(map);
  const std::size_t n = map.size();
  const auto cost = [&](const std::vector<int>& path) {
    double c = 0;
    for (std::size_t i = 1; i < path.size(); ++i)
      c += (map.positions[static_cast<std::size_t>(path[i])] -
            map.positions[static_cast<std::size_t>(path[i - 1])])
               .norm();
    return c;
  };
  for (int source : {0, 17, 123, 402}) {
    // O(n^2) Dijkstra over the brute-force neighbour relation (no heap, no k-d tree, no CSR)
    std::vector<double> dist(n, std::numeric_limits<double>::infinity());
    std::vector<bool> done(n, false);
    dist[static_cast<std::size_t>(source)] = 0;
    for (std::size_t round = 0; round < n; ++round) {
      std::size_t u = n;
      for (std::size_t i = 0; i < n; ++i)
        if (!done[i] && (u == n || dist[i] < dist[u])) u = i;
      if (u == n || !std::isfinite(dist[u])) break;
      done[u] = true;
      for (std::size_t v = 0; v < n; ++v) {
        const double d = (map.positions[u] - map.positions[v]).norm();
        if (v != u && d < map.edge_radius) dist[v] = std::min(dist[v], dist[u] + d);
      }
    }
    for (int target : {5, 42, 77, 250, 299, 499}) {
      const auto path = planner.shortestPath(source, target);
      if (!std::isfinite(dist[static_cast<std::size_t>(target)])) {
        EXPECT_TRUE(path.empty());
        continue;
      }
      ASSERT_FALSE(path.empty());
      EXPECT_EQ(path.front(), source);
      EXPECT_EQ(path.back(), target);
      EXPECT_NEAR(cost(path), dist[static_cast<std::size_t>(target)], 1e-9);
    }
  }
}

namespace {

// The robot at the origin with a block in front of the arm; start and goal on either side.
struct WallQuery {
  collision::CollisionWorld world = robot().world;
  manip::ArmChecker checker{robot().model, robot().chain, world};
  Eigen::VectorXd q_start;
  core::Transform goal;
  WallQuery() {
    // block: 30 x 8 x 30 cm around (0.9, 0.18, 0.9), between the left and the right side
    const core::Transform wall{Eigen::Matrix3d::Identity(), {0.9, 0.18, 0.9}};
    checker.world().addObject("wall", collision::Box{{0.3, 0.08, 0.3}}, wall);
  }
  // node whose pose is closest to p (root frame) and whose configuration is valid
  int validNodeNear(const Eigen::Vector3d& p_root, const manip::PtrmMap& map = smallMap()) {
    int best = -1;
    double best_d = 1e9;
    for (std::size_t i = 0; i < map.size(); ++i) {
      const double d = (map.positions[i] - p_root).norm();
      if (d < best_d && checker.isValid(map.configuration(i)))
        best = static_cast<int>(i), best_d = d;
    }
    return best;
  }
  Eigen::Vector3d toRoot(const Eigen::Vector3d& p_world) const {
    return checker.rootInWorld().inverse() * p_world;
  }
};

void expectValidPath(const manip::PtrmPath& path, manip::ArmChecker& checker,
                     const core::Transform& goal_root) {
  ASSERT_TRUE(path.solved()) << path.reason;
  ASSERT_GE(path.configurations.size(), 2u);
  const auto& model = robot().model;
  std::vector<Eigen::VectorXd> joint_path;
  for (const auto& q : path.configurations) joint_path.push_back(checker.fullConfiguration(q));
  // the fixed orientation at every interpolated state, and collision, by the dense validator
  plan::TaskConstraint upright;
  upright.frame = checker.rootInWorld() * goal_root;
  upright.t_cc = {false, false, false, true, true, true};
  upright.lower.tail<3>().setConstant(-0.02);
  upright.upper.tail<3>().setConstant(0.02);
  plan::PathValidationOptions options;
  options.resolution = 0.005;
  options.constraint_tolerance = 0;
  const auto validation =
      plan::validatePath(model, checker.world(), "tcp", upright, joint_path, options);
  EXPECT_TRUE(validation.valid) << validation.reason << " at segment "
                                << validation.first_invalid_segment;
  // the last state reaches the goal (whole-model FK, not the chain)
  core::Data data(model);
  core::forwardKinematics(model, data, joint_path.back());
  const core::Transform tip = core::framePose(model, data, model.frameIndex("tcp"));
  EXPECT_LT((tip.translation - (checker.rootInWorld() * goal_root).translation).norm(), 1e-4);
}

}  // namespace

TEST(PtrmPlanner, GoesAroundAWallThatBlocksTheStraightLine) {
  WallQuery query;
  // faithful (any map, path-dependent edge steps) on the unpruned map, lazy and eager; the
  // improved defaults on the pruned map
  struct Variant {
    const manip::PtrmMap* map;
    manip::PtrmSearch search;
    bool node_configurations;
  };
  for (const Variant& variant : {Variant{&unprunedMap(), manip::PtrmSearch::Lazy, false},
                                 Variant{&unprunedMap(), manip::PtrmSearch::Eager, false},
                                 Variant{&denseMap(), manip::PtrmSearch::Lazy, true}}) {
    const auto& map = *variant.map;
    const int start = query.validNodeNear(query.toRoot({0.9, -0.05, 0.9}), map);
    const int goal = query.validNodeNear(query.toRoot({0.9, 0.41, 0.9}), map);
    ASSERT_GE(start, 0);
    ASSERT_GE(goal, 0);
    const Eigen::VectorXd q_start = map.configuration(static_cast<std::size_t>(start));
    const core::Transform goal_pose = map.pose(static_cast<std::size_t>(goal));
    manip::PtrmPlanner planner(map);
    manip::PtrmQueryOptions options;
    options.search = variant.search;
    options.node_configurations = variant.node_configurations;
    const manip::PtrmPath path = planner.plan(query.checker, q_start, {goal_pose}, options);
    expectValidPath(path, query.checker, goal_pose);
    EXPECT_FALSE(path.straight_line);
    EXPECT_GT(path.nodes.size(), 0u);
  }
}

TEST(PtrmPlanner, StraightLineWhenFreeAndNoPathIntoTheWall) {
  WallQuery query;
  const auto& map = smallMap();
  const int start = query.validNodeNear(query.toRoot({0.9, -0.05, 0.9}));
  ASSERT_GE(start, 0);
  const Eigen::VectorXd q_start = map.configuration(static_cast<std::size_t>(start));
  manip::PtrmPlanner planner(map);
  // a goal 10 cm away on the free side: the straight line
  core::Transform near = map.pose(static_cast<std::size_t>(start));
  near.translation.z() += 0.1;
  const auto line = planner.plan(query.checker, q_start, {near});
  expectValidPath(line, query.checker, near);
  EXPECT_TRUE(line.straight_line);
  // goals inside the wall, and one beyond reach, are not reached; the reachable one is
  core::Transform inside{map.orientation, query.toRoot({0.9, 0.18, 0.9})};
  core::Transform beyond{map.orientation, {3.0, 0.0, 0.0}};
  const auto none = planner.plan(query.checker, q_start, {inside, beyond});
  EXPECT_EQ(none.status, manip::PtrmStatus::NoPath);
  const auto some = planner.plan(query.checker, q_start, {inside, beyond, near});
  EXPECT_TRUE(some.solved());
  EXPECT_EQ(some.goal, 2);
}

TEST(PtrmPlanner, ConstrainedConnectKeepsTheOrientationIntoAnotherIkSolution) {
  WallQuery query;
  const auto& map = denseMap();
  const int start = query.validNodeNear(query.toRoot({0.9, -0.05, 0.9}), map);
  ASSERT_GE(start, 0);
  const Eigen::VectorXd q_start = map.configuration(static_cast<std::size_t>(start));
  // a goal 12 cm lower, solved from random restarts: configurations far from the start's in
  // joint space (other elbow positions and branches), not the IK continuation of the start
  core::Transform goal = map.pose(static_cast<std::size_t>(start));
  goal.translation.z() -= 0.12;
  const auto solutions = manip::goalConfigurations(query.checker, {goal}, q_start, 12, 200, 3);
  ASSERT_FALSE(solutions.empty());
  manip::LineStepper stepper(query.checker.chain());
  int connected = 0;
  for (const Eigen::VectorXd& target : solutions) {
    if ((target - q_start).cwiseAbs().maxCoeff() < 0.5) continue;  // the near continuation
    Eigen::VectorXd q = q_start;
    manip::PtrmPath path;
    path.status = manip::PtrmStatus::Solved;
    path.configurations = {q_start};
    if (manip::connectKeepingOrientation(query.checker, stepper, q, target, map.orientation, {},
                                         &path.configurations) != manip::LineFailure::None)
      continue;
    ++connected;
    EXPECT_LT((q - target).cwiseAbs().maxCoeff(), 1e-12);  // arrives in that configuration
    expectValidPath(path, query.checker, goal);            // orientation and collision, densely
  }
  EXPECT_GE(connected, 1);
  // into a configuration whose tip is in the wall: refused
  const core::Transform inside{map.orientation, query.toRoot({0.9, 0.18, 0.9})};
  const auto blocked = manip::goalConfigurations(query.checker, {inside}, q_start, 1, 20, 3);
  EXPECT_TRUE(blocked.empty());  // the IK solutions collide: nothing to connect to
}

TEST(PtrmPlanner, GoalIkFallbackReachesAGoalTheMapCannotLink) {
  WallQuery query;
  const auto& map = denseMap();
  const int start = query.validNodeNear(query.toRoot({0.9, -0.05, 0.9}), map);
  ASSERT_GE(start, 0);
  const Eigen::VectorXd q_start = map.configuration(static_cast<std::size_t>(start));
  core::Transform goal = map.pose(static_cast<std::size_t>(start));
  goal.translation.z() -= 0.08;
  manip::PtrmPlanner planner(map);
  manip::PtrmQueryOptions options;
  options.straight_line_first = false;
  options.connect_radius = 1e-6;  // no node links to start or goal: the map alone cannot solve
  options.goal_ik_fallback = false;
  const auto without = planner.plan(query.checker, q_start, {goal}, options);
  EXPECT_EQ(without.status, manip::PtrmStatus::NoPath);
  EXPECT_FALSE(without.fallback);
  options.goal_ik_fallback = true;
  const auto with = planner.plan(query.checker, q_start, {goal}, options);
  EXPECT_TRUE(with.fallback);
  expectValidPath(with, query.checker, goal);
  EXPECT_TRUE(with.nodes.empty());
}
