// approach: the base pose comes from the omniRob inverse reachability map for the pose the next
// manipulation needs. Checked independently: with the robot where the tracker left it, forward
// kinematics of the stance's arm configuration puts the tcp at the grasp / hand-over pose.
#include <mobimo/core/kinematics.hpp>
#include <mobimo/nav/navigation.hpp>
#include <mobimo/reach/reachability_map.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace mn = mobimo::nav;
namespace mw = mobimo::world;
namespace mr = mobimo::reach;
namespace mc = mobimo::core;

namespace {
struct Approach : ::testing::Test {
  static void SetUpTestSuite() {
    world = std::make_shared<const mw::WorldDescription>(mw::loadWorld(
        std::string(MOBIMO_SOURCE_DIR) + "/worlds/apartment.yaml", MOBIMO_SOURCE_DIR));
    nav = std::make_unique<mn::Navigator>(mn::Navigator::fromWorld(mw::WorldState(world), 0.05));
    mr::BuildParams p;  // a coarse map, enough for a test (docs/reach.md: 0.5 rad steps)
    p.root = "lwr_link_0";
    p.tip = "tcp";
    p.mode = mr::ReachMode::Arm;
    p.steps = mr::parseStepSpec("0.6");
    p.voxel_size = 0.05;
    irm = std::make_unique<mr::InverseReachabilityMap>(
        mr::invertReachabilityMap(mr::buildReachabilityMap(world->robot.urdf, p)));
    model = std::make_unique<mc::Model>(mc::buildModelFromUrdfFile(world->robot.urdf));
  }
  static void TearDownTestSuite() {
    nav.reset();
    irm.reset();
    model.reset();
    world.reset();
  }
  // tcp pose error [m] of the stance configuration with the base at the robot's true pose
  static double tcpError(const mn::ApproachReport& rep, const Eigen::Vector3d& base) {
    Eigen::VectorXd q = rep.arm;
    q.head<3>() = base;
    mc::Data data(*model);
    mc::forwardKinematics(*model, data, q);
    mc::updateFramePoses(*model, data);
    const mc::Transform tcp = data.frame_poses[static_cast<std::size_t>(model->frameIndex("tcp"))];
    return (tcp.translation - rep.tcp_goal.translation).norm();
  }
  static void graspPoseOnTheCouchTable();
  static void handOverAndDrop();
  static void badTargets();
  static inline std::shared_ptr<const mw::WorldDescription> world;
  static inline std::unique_ptr<mn::Navigator> nav;
  static inline std::unique_ptr<mr::InverseReachabilityMap> irm;
  static inline std::unique_ptr<mc::Model> model;
};
}  // namespace

// One test: the map is built once per process (CTest runs each test in its own).
TEST_F(Approach, GraspHandOverDropAndBadTargets) {
  {
    SCOPED_TRACE("grasp");
    graspPoseOnTheCouchTable();
  }
  {
    SCOPED_TRACE("hand-over and drop");
    handOverAndDrop();
  }
  {
    SCOPED_TRACE("bad targets");
    badTargets();
  }
}

void Approach::graspPoseOnTheCouchTable() {
  mw::WorldState state(world);
  mn::StancePlanner stances(*irm);
  stances.setWorld(state);
  stances.setWorld(state);  // replacing the obstacles is allowed
  mn::ApproachReport rep;
  const mw::SkillResult r = mn::approach(state, "couch-table", *nav, stances, {}, "g5", &rep);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(rep.purpose, mn::ApproachPurpose::Grasp);
  EXPECT_EQ(state.at, "couch-table");
  EXPECT_LT((rep.tcp_goal.translation - state.object("g5").position).norm(), 1e-12);
  // the stance configuration reaches the grasp from the stance (refined IK) ...
  EXPECT_LT(tcpError(rep, rep.stance), 0.01);
  // ... and from where the robot really stopped, within the arrival tolerance times the lever
  EXPECT_LT(tcpError(rep, state.base_pose), 0.02 + 1.2 * 0.02);
  EXPECT_LT(rep.move.track.final_error_m, 0.02);
  // not a fixed offset: the stance depends on the object (g5 and g4 are 0.42 m apart on the table)
  mw::WorldState other(world);
  mn::ApproachReport rep_b5;
  const mw::SkillResult rb5 = mn::approach(other, "couch-table", *nav, stances, {}, "g4", &rep_b5);
  ASSERT_TRUE(rb5.ok()) << rb5.reason;
  EXPECT_GT((rep_b5.stance - rep.stance).head<2>().norm(), 0.2);
}

void Approach::handOverAndDrop() {
  mw::WorldState state(world);
  mn::StancePlanner stances(*irm);
  stances.setWorld(state);
  state.attach("c2");
  mn::ApproachReport rep;
  mw::SkillResult r = mn::approach(state, "me", *nav, stances, {}, "", &rep);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(rep.purpose, mn::ApproachPurpose::HandOver);
  const mw::Person& me = *world->findPerson("me");
  EXPECT_LT((rep.tcp_goal.translation - me.toWorld(me.hand)).norm(), 1e-12);
  EXPECT_LT(tcpError(rep, rep.stance), 0.01);
  // the drop pose: a free place on the dining table at the surface height
  r = mn::approach(state, "dining-table", *nav, stances, {}, "", &rep);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(rep.purpose, mn::ApproachPurpose::Drop);
  EXPECT_NEAR(rep.tcp_goal.translation.z(), 0.75 + 0.05 + 0.01, 1e-9);
  for (const char* other : {"b1", "b4", "c1", "g1", "g3", "v1"})
    EXPECT_GT((rep.tcp_goal.translation - state.object(other).position).head<2>().norm(), 0.08)
        << other;
}

void Approach::badTargets() {
  mw::WorldState state(world);
  mn::StancePlanner stances(*irm);
  EXPECT_EQ(mn::approach(state, "sofa", *nav, stances).status, mw::SkillStatus::kBadInput);
  EXPECT_EQ(mn::approach(state, "couch-table", *nav, stances, {}, "g99").status,
            mw::SkillStatus::kBadInput);
  EXPECT_EQ(mn::approach(state, "couch-table", *nav, stances, {}, "b1").status,
            mw::SkillStatus::kObjectLost);  // b1 is on the dining table
  EXPECT_EQ(state.base_pose, world->robot.pose);
}
