// The reach commands' library side (reach_report.hpp): map file descriptions against the map
// that was saved, the lock rule against the URDF's own joint table, stance reports checked by
// forward kinematics of the reported configuration, and scene objects in the query's world.
#include <mobimo/core/kinematics.hpp>
#include <mobimo/reach/map_io.hpp>
#include <mobimo/reach/reach_report.hpp>
#include <mobimo/reach/reach_robot.hpp>

#include <gtest/gtest.h>
#include <pugixml.hpp>

#include <filesystem>

#include "reach_test_support.hpp"

namespace mobimo::reach {
namespace {

using testing::TempDir;

const std::string kNao = std::string(MOBIMO_SOURCE_DIR) + "/models/nao.urdf";

TEST(ReachReport, ChecksumHexIsSixteenLowerCaseDigits) {
  EXPECT_EQ(checksumHex(0), "0000000000000000");
  EXPECT_EQ(checksumHex(0xABCDEF0123456789ULL), "abcdef0123456789");
  EXPECT_EQ(checksumHex(~0ULL), "ffffffffffffffff");
}

// The joint whose child link is `link`, read from the URDF text (not from core::Model).
std::string urdfJointWithChild(const std::string& urdf, const std::string& link,
                               std::string* type) {
  pugi::xml_document doc;
  EXPECT_TRUE(doc.load_file(urdf.c_str()));
  for (const pugi::xml_node joint : doc.child("robot").children("joint"))
    if (link == joint.child("child").attribute("link").value()) {
      *type = joint.attribute("type").value();
      return joint.attribute("name").value();
    }
  return "";
}

TEST(ReachReport, LocksTheJointThatMovesTheTipLinkItself) {
  std::string type;
  const std::string joint = urdfJointWithChild(kNao, "r_gripper", &type);
  ASSERT_EQ(type, "revolute");  // the NAO's hand joint carries the gripper link
  const core::Model nao = core::buildModelFromUrdfFile(kNao);
  EXPECT_EQ(tipJointToLock(nao, "r_gripper"), std::vector<std::string>{joint});
  // a tip behind a fixed joint (the planar chain's "tip") locks nothing; its last link does
  TempDir dir;
  const std::string urdf = testing::writeFile(dir.file("p.urdf"), testing::planarUrdf({0.3, 0.2}));
  const core::Model planar = core::buildModelFromUrdfFile(urdf);
  EXPECT_TRUE(tipJointToLock(planar, "tip").empty());
  EXPECT_EQ(tipJointToLock(planar, "link2"), std::vector<std::string>{"j2"});
  EXPECT_THROW(tipJointToLock(planar, "no_such_link"), std::invalid_argument);
}

class PlanarMap : public ::testing::Test {
 protected:
  void SetUp() override {
    urdf_ =
        testing::writeFile(dir_.file("planar.urdf"), testing::planarUrdf({0.3, 0.25, 0.2}, true));
    BuildParams p;
    p.root = "base";
    p.tip = "tip";
    p.mode = ReachMode::Arm;
    p.steps = parseStepSpec("default=0.4");
    p.voxel_size = 0.05;
    p.self_collision = false;
    map_ = buildReachabilityMap(urdf_, p);
    saveReachabilityMap(map_, dir_.file("rm.h5"));
  }
  TempDir dir_;
  std::string urdf_;
  ReachabilityMap map_;
};

TEST_F(PlanarMap, DescribesTheSavedForwardAndInverseMaps) {
  const MapFileInfo rm = describeMapFile(dir_.file("rm.h5"));
  EXPECT_EQ(rm.kind, "rm");
  EXPECT_EQ(rm.robot, "planar");
  EXPECT_EQ(rm.root, "base");
  EXPECT_EQ(rm.tip, "tip");
  EXPECT_EQ(rm.mode, "arm");
  EXPECT_EQ(rm.steps, "j1=0.4,j2=0.4,j3=0.4");  // the step rule given to the build
  EXPECT_EQ(rm.entries, map_.numEntries());
  EXPECT_EQ(rm.voxels, map_.numVoxels());
  EXPECT_EQ(rm.configs_sampled, map_.configs_sampled);
  EXPECT_EQ(rm.file_bytes, std::filesystem::file_size(dir_.file("rm.h5")));
  EXPECT_EQ(rm.checksum, mapFileChecksum(dir_.file("rm.h5")));
  // the joint grid of each joint: ceil(2 pi / 0.4) + 1 values over [-pi, pi]
  const std::uint64_t per_joint = jointGrid(-3.14159, 3.14159, 0.4).size();
  EXPECT_EQ(rm.configs_sampled, per_joint * per_joint * per_joint);
  const nlohmann::json built = buildJson(map_, dir_.file("rm.h5"), 1);
  EXPECT_EQ(built["checksum"], checksumHex(rm.checksum));
  EXPECT_EQ(built["cells"], map_.orientation_bin > 0 ? "voxel-orientation" : "voxel");
  EXPECT_EQ(built["entries"], rm.entries);

  const InverseReachabilityMap irm = invertReachabilityMap(map_);
  saveInverseReachabilityMap(irm, dir_.file("irm.h5"));
  const MapFileInfo inv = describeMapFile(dir_.file("irm.h5"));
  EXPECT_EQ(inv.kind, "irm");
  EXPECT_EQ(inv.entries, rm.entries);  // inversion keeps every configuration
  EXPECT_EQ(inv.memory_bytes, irm.memoryBytes());
  EXPECT_EQ(toJson(inv)["kind"], "irm");
  EXPECT_THROW(describeMapFile(dir_.file("missing.h5")), MapFileError);
}

TEST_F(PlanarMap, StanceReportConfigurationReachesTheGraspByForwardKinematics) {
  const InverseReachabilityMap irm = invertReachabilityMap(map_);
  StanceSelector selector(irm);
  const core::Transform stance = StanceSelector::stancePose(0.4, -0.2, 0.5);
  const core::Transform grasp = stance * ReachRobot(irm.map).tipInRoot(irm.map.numEntries() / 3);
  StanceParams p;
  const StanceReport with = queryStance(selector, grasp, p, true);
  ASSERT_TRUE(with.stance.found);
  ASSERT_TRUE(with.floor_candidates.has_value());
  EXPECT_FALSE(with.floor_candidates->empty());
  // the configuration by joint name, put through FK at the reported stance, reaches the grasp
  const core::Model model = core::buildModelFromUrdfFile(urdf_);
  ASSERT_EQ(with.configuration.size(), 3u);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq);
  for (const auto& [joint, value] : with.configuration) q[model.variableIndex(joint)] = value;
  core::Data data(model);
  core::forwardKinematics(model, data, q);
  const core::Transform tip =
      StanceSelector::stancePose(with.stance.x, with.stance.y, with.stance.yaw) *
      core::framePose(model, data, model.frameIndex("tip"));
  EXPECT_LT((tip.translation - grasp.translation).norm(), 1e-3 + with.stance.position_error_m);
  const nlohmann::json j = toJson(with, irm);
  EXPECT_EQ(j["floor_candidates"], with.floor_candidates->size());
  EXPECT_EQ(j["stance"][0].get<double>(), with.stance.x);
  // without the candidates: same stance, no candidate list, no key
  const StanceReport without = queryStance(selector, grasp, p, false);
  EXPECT_FALSE(without.floor_candidates.has_value());
  EXPECT_FALSE(toJson(without, irm).contains("floor_candidates"));
  // out of reach (the planar arm stays in the floor plane): not found, no configuration
  const StanceReport none =
      queryStance(selector, core::transformFromXyzRpy({0.3, 0, 2.0}, {0, 0, 0}), p, false);
  EXPECT_FALSE(none.stance.found);
  EXPECT_TRUE(none.configuration.empty());
  EXPECT_TRUE(toJson(none, irm)["stance"].is_null());
}

TEST_F(PlanarMap, SceneObjectsJoinTheQueryWorldAndBadLinksNameTheScene) {
  const InverseReachabilityMap irm = invertReachabilityMap(map_);
  StanceSelector selector(irm);
  const scene::Scene s =
      scene::loadSceneWorld(testing::writeFile(dir_.file("slab.yaml"),
                                               "name: t\nworld:\n  obstacles:\n"
                                               "    - {name: slab, type: box, size: [3, 3, 0.1], "
                                               "pose: {xyz: [0, 0, 0], rpy: [0, 0, 0]}}\n"));
  const core::Transform grasp =
      StanceSelector::stancePose(0, 0, 0) * ReachRobot(irm.map).tipInRoot(irm.map.numEntries() / 2);
  ASSERT_TRUE(selector.select(grasp).found);
  addSceneObjects(s, selector.robot().world());
  EXPECT_FALSE(selector.select(grasp).found);  // the slab covers the base at every stance
  const scene::Scene bad = scene::loadSceneWorld(
      testing::writeFile(dir_.file("cup.yaml"),
                         "name: t\nattached:\n  - {name: cup, link: no_link, type: sphere, "
                         "radius: 0.05, pose: {xyz: [0, 0, 0], rpy: [0, 0, 0]}}\n"));
  try {
    addSceneObjects(bad, selector.robot().world());
    FAIL() << "an object on a missing link was attached";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cup.yaml: attached object 'cup'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace mobimo::reach
