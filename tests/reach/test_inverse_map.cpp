// Inverse map (Alg. 4), stance selection (Alg. 5) verified by independent FK (KDL), stability
// filter on constructed poses, and HDF5 storage (round trip, corrupt and mismatched files).
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/stability.hpp>
#include <mobimo/reach/inverse_reachability_map.hpp>
#include <mobimo/reach/map_io.hpp>

#include <gtest/gtest.h>
#include <kdl/treefksolverpos_recursive.hpp>

#include <cmath>
#include <fstream>
#include <random>

#include "kdl_peer.hpp"
#include "reach_test_support.hpp"

namespace mobimo::reach {
namespace {

using testing::TempDir;

const std::string kNao = std::string(MOBIMO_SOURCE_DIR) + "/models/nao.urdf";

// A small NAO double-support map (coarse steps; the full map belongs to the CLI).
const ReachabilityMap& naoMap() {
  static const ReachabilityMap map = [] {
    BuildParams p;
    p.root = "r_sole";
    p.tip = "r_gripper";
    p.mode = ReachMode::DoubleSupport;
    p.locked = {"RHand"};
    p.steps = parseStepSpec("legs=0.4,arms=0.6");
    p.voxel_size = 0.02;
    p.orientation_bin = 0.3;
    return buildReachabilityMap(kNao, p);
  }();
  return map;
}

const InverseReachabilityMap& naoIrm() {
  static const InverseReachabilityMap irm = invertReachabilityMap(naoMap());
  return irm;
}

TEST(ReachNao, DoubleSupportMapIsStableParallelAndCollisionFree) {
  const ReachabilityMap& map = naoMap();
  ASSERT_GT(map.numEntries(), 100u);
  EXPECT_EQ(map.joint_names.size(), 10u);  // RHipYawPitch (shared with the swing leg) frozen
  EXPECT_EQ(map.split, 5);
  EXPECT_EQ(map.swing_sole, "l_sole");
  const core::Model model = core::buildModelFromUrdfFile(kNao);
  core::Data data(model);
  const auto semantic = core::loadSemanticDescriptionFor(kNao);
  const auto soles = core::resolveSoles(model, semantic.soles);
  auto world = collision::CollisionWorld::fromUrdfFile(model, kNao);
  ReachRobot robot(map);
  const int r = model.frameIndex("r_sole"), l = model.frameIndex("l_sole");
  for (std::size_t e = 0; e < map.numEntries(); e += 37) {
    const Eigen::VectorXd q = robot.wholeBody(e);
    core::forwardKinematics(model, data, q);
    // feet parallel at (0, 0.1, 0)
    const core::Transform rel =
        core::framePose(model, data, r).inverse() * core::framePose(model, data, l);
    EXPECT_LT((rel.translation - Eigen::Vector3d(0, 0.1, 0)).norm(), 2e-4);
    EXPECT_LT((rel.rotation - Eigen::Matrix3d::Identity()).norm(), 3e-3);
    // statically stable by the core check in the sole frame (sole flat: its frame is the world)
    const core::Transform world_in_sole = core::framePose(model, data, r).inverse();
    for (auto& pose : data.body_poses) pose = world_in_sole * pose;
    EXPECT_TRUE(core::checkStaticStability(model, data, soles, map.stability_margin).stable);
    world.update(data);
    EXPECT_FALSE(world.inSelfCollision());
  }
}

TEST(ReachNao, StabilityFilterOnConstructedPoses) {
  ReachRobot robot(naoMap());
  auto ws = robot.makeWorkspace();
  const core::Model& model = robot.model();
  Eigen::VectorXd q = robot.restConfiguration();
  q[model.variableIndex("RKneePitch")] = 0.0;
  EXPECT_TRUE(robot.closeSwingLeg(*ws, q, 4, 1));
  EXPECT_TRUE(robot.isStable(*ws, q));  // upright
  Eigen::VectorXd lean = q;
  lean[model.variableIndex("RAnklePitch")] = 0.6;  // whole body tipped forward
  ASSERT_TRUE(robot.closeSwingLeg(*ws, lean, 8, 1));
  EXPECT_FALSE(robot.isStable(*ws, lean));
}

TEST(ReachNao, InversionRoundTrip) {
  const ReachabilityMap& rm = naoMap();
  const InverseReachabilityMap& irm = naoIrm();
  ASSERT_EQ(irm.map.numEntries(), rm.numEntries());
  ReachRobot forward(rm), inverse(irm.map);
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> by_config;
  for (std::size_t e = 0; e < irm.map.numEntries(); ++e)
    by_config[{irm.map.entry_a[e], irm.map.entry_b[e]}] = e;
  for (std::size_t e = 0; e < rm.numEntries(); e += 11) {
    const auto it = by_config.find({rm.entry_a[e], rm.entry_b[e]});
    ASSERT_NE(it, by_config.end());
    const std::size_t i = it->second;
    EXPECT_EQ(irm.map.entry_w[i], rm.entry_w[e]);
    // the IRM voxel holds the stance frame relative to the TCP of that same configuration
    const core::Transform stance_in_tcp = forward.tipInRoot(e).inverse() * rm.stance_in_root;
    EXPECT_EQ(voxelOfCell(irm.map.entry_cell[i]),
              voxelOfCell(cellKey(stance_in_tcp, rm.voxel_size, 0.0)));
    EXPECT_TRUE((inverse.wholeBody(i) - forward.wholeBody(e)).isZero(0.0));
  }
}

// Grasps made from stored configurations at a random stance; the answer is checked with KDL's FK
// (kdl_parser on the same URDF, an implementation independent of mobimo's) of the returned
// whole-body configuration: tip = stance * r_sole^-1 * r_gripper.
TEST(ReachNao, StanceReachesTheGraspByIndependentFk) {
  const InverseReachabilityMap& irm = naoIrm();
  StanceSelector selector(irm);
  ReachRobot& robot = selector.robot();
  const core::Model model = core::buildModelFromUrdfFile(kNao);
  core::Data data(model);
  const int r = model.frameIndex("r_sole"), g = model.frameIndex("r_gripper");
  const peers::KdlTree kdl(kNao, model);
  KDL::TreeFkSolverPos_recursive kdl_fk(kdl.tree());
  const auto kdlFrame = [&](const KDL::JntArray& q, const char* link) {
    KDL::Frame f;
    EXPECT_GE(kdl_fk.JntToCart(q, f, link), 0) << link;
    return peers::toTransform(f);
  };
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int found = 0, faithful_found = 0;
  const int trials = 20;
  for (int t = 0; t < trials; ++t) {
    const std::size_t e = static_cast<std::size_t>(rng() % irm.map.numEntries());
    const core::Transform stance0 = StanceSelector::stancePose(u(rng), u(rng), 3.0 * u(rng));
    core::forwardKinematics(model, data, robot.wholeBody(e));
    const core::Transform grasp =
        stance0 * core::framePose(model, data, r).inverse() * core::framePose(model, data, g);
    for (const StanceMethod method : {StanceMethod::Indexed, StanceMethod::Faithful}) {
      StanceParams p;
      p.method = method;
      const StanceResult s = selector.select(grasp, p);
      if (!s.found) continue;
      (method == StanceMethod::Indexed ? found : faithful_found)++;
      ASSERT_EQ(s.q.size(), model.nq);
      const KDL::JntArray kq = kdl.toKdl(s.q);
      const core::Transform tip = StanceSelector::stancePose(s.x, s.y, s.yaw) *
                                  kdlFrame(kq, "r_sole").inverse() * kdlFrame(kq, "r_gripper");
      EXPECT_LT((tip.translation - grasp.translation).norm(), irm.map.voxel_size);
      EXPECT_LT(core::rotationError(grasp.rotation, tip.rotation).norm(), 0.01);
      EXPECT_LE(
          std::abs(std::remainder(s.yaw - core::rpyFromRotation(grasp.rotation).z(), 2 * M_PI)),
          M_PI / 2 + 1e-9);
    }
  }
  EXPECT_GE(found, trials * 8 / 10);
  EXPECT_GE(faithful_found, trials * 8 / 10);
}

TEST(ReachNao, UnreachableGraspAndSceneObstacles) {
  StanceSelector selector(naoIrm());
  // 2 m above the floor: nothing reaches it
  EXPECT_FALSE(selector.select(core::transformFromXyzRpy({0.5, 0, 2.0}, {0, 0, 0})).found);
  // a grasp that is found, then a wall through every stance near it
  const ReachabilityMap& map = naoIrm().map;
  const core::Transform grasp =
      StanceSelector::stancePose(0, 0, 0) * ReachRobot(map).tipInRoot(map.numEntries() / 2);
  const StanceResult free = selector.select(grasp);
  ASSERT_TRUE(free.found);
  selector.robot().world().addObject("slab", collision::Box{Eigen::Vector3d(3.0, 3.0, 0.2)},
                                     core::transformFromXyzRpy({0, 0, 0.15}, {0, 0, 0}));
  EXPECT_FALSE(selector.select(grasp).found);
  StanceParams ignore;
  ignore.scene = false;
  EXPECT_TRUE(selector.select(grasp, ignore).found);
}

TEST(ReachStorage, RoundTripAndErrors) {
  TempDir dir;
  const std::string rm_path = dir.file("rm.h5"), irm_path = dir.file("irm.h5");
  saveReachabilityMap(naoMap(), rm_path);
  const ReachabilityMap back = loadReachabilityMap(rm_path);
  EXPECT_EQ(back.entry_cell, naoMap().entry_cell);
  EXPECT_EQ(back.entry_w, naoMap().entry_w);
  EXPECT_EQ(back.a_swing, naoMap().a_swing);
  EXPECT_EQ(back.joint_names, naoMap().joint_names);
  EXPECT_EQ(back.grids, naoMap().grids);
  EXPECT_EQ(back.robot_name, naoMap().robot_name);
  EXPECT_DOUBLE_EQ(back.voxel_size, naoMap().voxel_size);
  EXPECT_EQ(mapFileKind(rm_path), "rm");
  saveInverseReachabilityMap(naoIrm(), irm_path);
  const InverseReachabilityMap irm = loadInverseReachabilityMap(irm_path);
  EXPECT_EQ(irm.bin_entries, naoIrm().bin_entries);
  EXPECT_EQ(irm.voxel_keys, naoIrm().voxel_keys);
  // mismatched kind
  EXPECT_THROW(loadInverseReachabilityMap(rm_path), MapFileError);
  EXPECT_THROW(loadReachabilityMap(irm_path), MapFileError);
  // not HDF5 at all
  testing::writeFile(dir.file("junk.h5"), "not a map");
  EXPECT_THROW(loadReachabilityMap(dir.file("junk.h5")), MapFileError);
  EXPECT_THROW(loadReachabilityMap(dir.file("missing.h5")), MapFileError);
  // corrupt: flip bytes inside the entry data
  {
    std::fstream f(rm_path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(0, std::ios::end);
    const auto size = static_cast<long>(f.tellg());
    for (long at = size / 3; at < size / 3 + 64; ++at) {
      f.seekp(at);
      f.put('\x5a');
    }
  }
  try {
    loadReachabilityMap(rm_path);
    ADD_FAILURE() << "corrupt file was read";
  } catch (const MapFileError& e) {
    EXPECT_NE(std::string(e.what()).find(rm_path), std::string::npos);
  }
}

}  // namespace
}  // namespace mobimo::reach
