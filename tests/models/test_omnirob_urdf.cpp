// models/omnirob.urdf against the numbers of docs/robots.md and docs/scenes.md, read with urdfdom and KDL.
#include <gtest/gtest.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "model_test_support.hpp"

namespace {

using namespace mobimo_models_test;

constexpr double kHalfPi = 1.5707963267948966;

struct LwrJointFact {
  double x, y, z, roll;  // origin in the parent link; pitch = yaw = 0
  double lower, upper, velocity;
};

// the LWR 4 joint table (docs/robots.md)
const std::vector<LwrJointFact> kLwr = {
    {0, 0, 0.1105, 0, -2.9670, 2.9670, 1.9634},
    {0, 0, 0.1915, kHalfPi, -2.0943, 2.0943, 1.9634},
    {0, 0.2085, 0, -kHalfPi, -2.9670, 2.9670, 1.9634},
    {0, 0, 0.1915, -kHalfPi, -2.0943, 2.0943, 1.9634},
    {0, -0.2085, 0, kHalfPi, -2.9670, 2.9670, 3.1416},
    {0, 0, 0.1815, kHalfPi, -2.0944, 2.0944, 1.9634},
    {0, 0.057, 0, -kHalfPi, -2.9670, 2.9670, 1.9634},
};

TEST(OmnirobUrdf, NamesFromScenesMd) {
  const auto model = loadUrdf("omnirob.urdf");
  EXPECT_EQ(model->getName(), "omnirob");
  EXPECT_EQ(model->getRoot()->name, "world");
  // docs/scenes.md: the joint order of the URDF is the order of a scene's config vector
  const std::vector<std::string> expected = {
      "base_x",      "base_y",      "base_theta",  "lwr_joint_1", "lwr_joint_2",
      "lwr_joint_3", "lwr_joint_4", "lwr_joint_5", "lwr_joint_6", "lwr_joint_7"};
  EXPECT_EQ(movingJointsInFileOrder("omnirob.urdf"), expected);
  for (const char* link :
       {"base_link", "lwr_link_0", "lwr_link_1", "lwr_link_2", "lwr_link_3", "lwr_link_4",
        "lwr_link_5", "lwr_link_6", "lwr_link_7", "lwr_flange", "tcp", "gripper"}) {
    EXPECT_TRUE(model->getLink(link)) << link;
  }
}

TEST(OmnirobUrdf, BaseJoints) {
  const auto model = loadUrdf("omnirob.urdf");
  const auto x = model->getJoint("base_x");
  const auto y = model->getJoint("base_y");
  const auto theta = model->getJoint("base_theta");
  ASSERT_TRUE(x && y && theta);
  EXPECT_EQ(x->type, urdf::Joint::PRISMATIC);
  EXPECT_EQ(x->parent_link_name, "world");
  EXPECT_EQ(x->child_link_name, "base_x_link");
  EXPECT_EQ(x->axis.x, 1.0);
  EXPECT_EQ(y->type, urdf::Joint::PRISMATIC);
  EXPECT_EQ(y->parent_link_name, "base_x_link");
  EXPECT_EQ(y->child_link_name, "base_y_link");
  EXPECT_EQ(y->axis.y, 1.0);
  EXPECT_EQ(theta->type, urdf::Joint::REVOLUTE);
  EXPECT_EQ(theta->parent_link_name, "base_y_link");
  EXPECT_EQ(theta->child_link_name, "base_link");
  EXPECT_EQ(theta->axis.z, 1.0);
  for (const auto& j : {x, y}) {
    EXPECT_EQ(j->limits->lower, -10.0);
    EXPECT_EQ(j->limits->upper, 10.0);
    EXPECT_EQ(j->limits->velocity, 1.4);  // seed: max speed 1.4 m/s
  }
  EXPECT_NEAR(theta->limits->lower, -M_PI, 1e-8);
  EXPECT_NEAR(theta->limits->upper, M_PI, 1e-8);

  // base: 1.196 x 0.672 x 0.645 box standing on the floor, 270 kg
  const auto base = model->getLink("base_link");
  ASSERT_EQ(base->collision_array.size(), 1u);
  const auto& box = *base->collision_array[0];
  ASSERT_EQ(box.geometry->type, urdf::Geometry::BOX);
  const auto& dim = std::static_pointer_cast<urdf::Box>(box.geometry)->dim;
  EXPECT_EQ(dim.x, 1.196);
  EXPECT_EQ(dim.y, 0.672);
  EXPECT_EQ(dim.z, 0.645);
  EXPECT_DOUBLE_EQ(box.origin.position.z - dim.z / 2, 0.0);
  ASSERT_TRUE(base->inertial);
  EXPECT_EQ(base->inertial->mass, 270.0);
}

TEST(OmnirobUrdf, ArmJointsMatchFactsTable) {
  const auto model = loadUrdf("omnirob.urdf");
  const auto mount = model->getLink("lwr_link_0")->parent_joint;
  ASSERT_TRUE(mount);
  EXPECT_EQ(mount->type, urdf::Joint::FIXED);
  EXPECT_EQ(mount->parent_link_name, "base_link");
  for (std::size_t i = 0; i < kLwr.size(); ++i) {
    const std::string name = "lwr_joint_" + std::to_string(i + 1);
    SCOPED_TRACE(name);
    const auto j = model->getJoint(name);
    ASSERT_TRUE(j);
    EXPECT_EQ(j->type, urdf::Joint::REVOLUTE);
    EXPECT_EQ(j->parent_link_name, "lwr_link_" + std::to_string(i));
    EXPECT_EQ(j->child_link_name, "lwr_link_" + std::to_string(i + 1));
    const auto& p = j->parent_to_joint_origin_transform;
    EXPECT_DOUBLE_EQ(p.position.x, kLwr[i].x);
    EXPECT_DOUBLE_EQ(p.position.y, kLwr[i].y);
    EXPECT_DOUBLE_EQ(p.position.z, kLwr[i].z);
    double roll = 0, pitch = 0, yaw = 0;
    p.rotation.getRPY(roll, pitch, yaw);
    EXPECT_NEAR(roll, kLwr[i].roll, 1e-12);
    EXPECT_NEAR(pitch, 0.0, 1e-12);
    EXPECT_NEAR(yaw, 0.0, 1e-12);
    EXPECT_EQ(j->axis.x, 0.0);
    EXPECT_EQ(j->axis.y, 0.0);
    EXPECT_EQ(j->axis.z, 1.0);
    EXPECT_DOUBLE_EQ(j->limits->lower, kLwr[i].lower);
    EXPECT_DOUBLE_EQ(j->limits->upper, kLwr[i].upper);
    EXPECT_DOUBLE_EQ(j->limits->velocity, kLwr[i].velocity);
  }
}

TEST(OmnirobUrdf, MassesAndArmWeight) {
  const auto model = loadUrdf("omnirob.urdf");
  double arm = 0;
  for (int i = 0; i <= 7; ++i) {
    const auto link = model->getLink("lwr_link_" + std::to_string(i));
    ASSERT_TRUE(link->inertial);
    arm += link->inertial->mass;
  }
  EXPECT_NEAR(arm, 15.0, 1e-9);                                         // LWR 4: 15 kg
  EXPECT_NEAR(model->getLink("gripper")->inertial->mass, 1.95, 1e-12);  // Schunk SDH
}

TEST(OmnirobUrdf, TcpAtZeroFromFactsTable) {
  const auto tree = loadTree("omnirob.urdf");
  KDL::Chain chain;
  ASSERT_TRUE(tree.getChain("world", "tcp", chain));
  ASSERT_EQ(chain.getNrOfJoints(), 10u);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::JntArray q(10);
  KDL::Frame tcp;
  ASSERT_GE(fk.JntToCart(q, tcp), 0);

  // Hand computation at q = 0 (arm straight up). The joint rotations alternate so that the
  // offsets along "local y" of J3, J5, J7 point up as well:
  //   J2 rpy +pi/2: link 2 y axis = up, so J3's (0, 0.2085, 0) is +0.2085 up; J3 rpy -pi/2 undoes
  //   it. J4 rpy -pi/2: link 4 y axis = down, so J5's (0, -0.2085, 0) is +0.2085 up; J5 undoes it.
  //   J6 rpy +pi/2: link 6 y axis = up, so J7's (0, 0.057, 0) is +0.057 up; J7 undoes it.
  // Net rotation from the mount to the flange: identity; mount yaw -pi/2 in the base.
  const double mount_z = 0.655;
  const double z = mount_z + 0.1105 + 0.1915 + 0.2085 + 0.1915 + 0.2085 + 0.1815 + 0.057 +
                   0.0195 /* flange */ + 0.15 /* tcp */;
  EXPECT_NEAR(z, 1.9735, 1e-12);
  EXPECT_NEAR(tcp.p.x(), 0.42, 1e-9);
  EXPECT_NEAR(tcp.p.y(), 0.18, 1e-9);
  EXPECT_NEAR(tcp.p.z(), z, 1e-9);
  double roll = 0, pitch = 0, yaw = 0;
  tcp.M.GetRPY(roll, pitch, yaw);
  EXPECT_NEAR(roll, 0.0, 1e-9);
  EXPECT_NEAR(pitch, 0.0, 1e-9);
  EXPECT_NEAR(yaw, -kHalfPi, 1e-9);

  // derived link lengths of the facts: d3 = 0.40, d5 = 0.39, d7 ~ 0.077; the facts' d1 = 0.31 is
  // rounded: the table puts J2 at 0.1105 + 0.1915 = 0.302 above the arm base frame.
  const auto pose = [&](const char* link) { return linkPose(tree, KDL::JntArray(10), link); };
  EXPECT_NEAR(pose("lwr_link_2").p.z() - mount_z, 0.302, 1e-9);
  EXPECT_NEAR(pose("lwr_link_4").p.z() - pose("lwr_link_2").p.z(), 0.40, 1e-9);
  EXPECT_NEAR(pose("lwr_link_6").p.z() - pose("lwr_link_4").p.z(), 0.39, 1e-9);
  EXPECT_NEAR(pose("lwr_flange").p.z() - pose("lwr_link_6").p.z(), 0.0765, 1e-9);
  EXPECT_NEAR(pose("tcp").p.z() - pose("lwr_flange").p.z(), 0.15, 1e-12);
}

TEST(OmnirobUrdf, TcpFollowsTheBase) {
  // base (x, y, theta) = (1, 2, pi/2): the tcp of the straight arm is the mount point turned.
  const auto tree = loadTree("omnirob.urdf");
  const auto q = treeJoints(tree, {{"base_x", 1.0}, {"base_y", 2.0}, {"base_theta", kHalfPi}});
  const KDL::Frame tcp = linkPose(tree, q, "tcp");
  EXPECT_NEAR(tcp.p.x(), 1.0 - 0.18, 1e-9);
  EXPECT_NEAR(tcp.p.y(), 2.0 + 0.42, 1e-9);
  EXPECT_NEAR(tcp.p.z(), 1.9735, 1e-9);
}

}  // namespace
