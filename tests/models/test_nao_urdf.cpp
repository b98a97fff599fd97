// models/nao.urdf against Aldebaran's NAO V4.0 numbers (docs/robots.md), read with urdfdom and KDL (not mobimo core).
#include <gtest/gtest.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "model_test_support.hpp"

namespace {

using namespace mobimo_models_test;

struct JointFact {
  const char* name;
  const char* parent;
  const char* child;
  double x, y, z;
  double ax, ay, az;
  double lower, upper, effort, velocity;
};

// Aldebaran's NAO V4.0 joint table (docs/robots.md), copied row by row.
const std::vector<JointFact> kJoints = {
    {"HeadYaw", "torso", "Neck", 0, 0, 0.1265, 0, 0, 1, -2.08567, 2.08567, 1.547, 8.26797},
    {"HeadPitch", "Neck", "Head", 0, 0, 0, 0, 1, 0, -0.671952, 0.514872, 1.532, 7.19407},
    {"LHipYawPitch", "torso", "LPelvis", 0, 0.05, -0.085, 0, 0.707106, -0.707106, -1.14529,
     0.740718, 3.348, 4.16174},
    {"LHipRoll", "LPelvis", "LHip", 0, 0, 0, 1, 0, 0, -0.379435, 0.79046, 3.348, 4.16174},
    {"LHipPitch", "LHip", "LThigh", 0, 0, 0, 0, 1, 0, -1.53589, 0.48398, 3.023, 6.40239},
    {"LKneePitch", "LThigh", "LTibia", 0, 0, -0.1, 0, 1, 0, -0.0923279, 2.11255, 3.023, 6.40239},
    {"LAnklePitch", "LTibia", "LAnklePitch", 0, 0, -0.1029, 0, 1, 0, -1.18944, 0.922581, 3.023,
     6.40239},
    {"LAnkleRoll", "LAnklePitch", "l_ankle", 0, 0, 0, 1, 0, 0, -0.397761, 0.768992, 3.348, 4.16174},
    {"RHipYawPitch", "torso", "RPelvis", 0, -0.05, -0.085, 0, 0.707106, 0.707106, -1.14529,
     0.740718, 3.348, 4.16174},
    {"RHipRoll", "RPelvis", "RHip", 0, 0, 0, 1, 0, 0, -0.79046, 0.379435, 3.348, 4.16174},
    {"RHipPitch", "RHip", "RThigh", 0, 0, 0, 0, 1, 0, -1.53589, 0.48398, 3.0226, 6.40239},
    {"RKneePitch", "RThigh", "RTibia", 0, 0, -0.1, 0, 1, 0, -0.0923279, 2.11255, 3.0226, 6.40239},
    {"RAnklePitch", "RTibia", "RAnklePitch", 0, 0, -0.1029, 0, 1, 0, -1.1863, 0.932006, 3.0226,
     6.40239},
    {"RAnkleRoll", "RAnklePitch", "r_ankle", 0, 0, 0, 1, 0, 0, -0.768992, 0.397761, 3.348, 4.16174},
    {"LShoulderPitch", "torso", "LShoulder", 0, 0.098, 0.1, 0, 1, 0, -2.08567, 2.08567, 1.329,
     8.26797},
    {"LShoulderRoll", "LShoulder", "LBicep", 0, 0, 0, 0, 0, 1, -0.314159, 1.32645, 1.7835, 7.19407},
    {"LElbowYaw", "LBicep", "LElbow", 0.105, 0.015, 0, 1, 0, 0, -2.08567, 2.08567, 1.547, 8.26797},
    {"LElbowRoll", "LElbow", "LForeArm", 0, 0, 0, 0, 0, 1, -1.54462, -0.0349066, 1.532, 7.19407},
    {"LWristYaw", "LForeArm", "l_wrist", 0.05595, 0, 0, 1, 0, 0, -1.82387, 1.82387, 0.4075,
     24.6229},
    {"LHand", "l_wrist", "l_gripper", 0.05775, 0, -0.01231, 1, 0, 0, 0, 1.0, 0.292, 8.33},
    {"RShoulderPitch", "torso", "RShoulder", 0, -0.098, 0.1, 0, 1, 0, -2.08567, 2.08567, 1.329,
     8.26797},
    {"RShoulderRoll", "RShoulder", "RBicep", 0, 0, 0, 0, 0, 1, -1.32645, 0.314159, 1.783, 7.19407},
    {"RElbowYaw", "RBicep", "RElbow", 0.105, -0.015, 0, 1, 0, 0, -2.08567, 2.08567, 1.547, 8.26797},
    {"RElbowRoll", "RElbow", "RForeArm", 0, 0, 0, 0, 0, 1, 0.0349066, 1.54462, 1.532, 7.19407},
    {"RWristYaw", "RForeArm", "r_wrist", 0.05595, 0, 0, 1, 0, 0, -1.82387, 1.82387, 0.4075,
     24.6229},
    {"RHand", "r_wrist", "r_gripper", 0.05775, 0, -0.01213, 1, 0, 0, 0, 1.0, 0.292, 8.33},
};

struct FixedFact {
  const char* parent;
  const char* child;
  double x, y, z, roll, pitch, yaw;
};

// facts section 2.
const std::vector<FixedFact> kFixed = {
    {"base_link", "torso", 0, 0, 0, 0, 0, 0},
    {"l_ankle", "l_sole", 0, 0, -0.04511, 0, 0, 0},
    {"r_ankle", "r_sole", 0, 0, -0.04511, 0, 0, 0},
    {"Head", "gaze", 0.05871, 0, 0.06364, 0, 0, 0},
    {"Head", "CameraTop_frame", 0.05871, 0, 0.06364, 0, 0.0209435, 0},
    {"Head", "CameraBottom_frame", 0.05071, 0, 0.01774, 0, 0.692896, 0},
    {"torso", "ImuTorsoAccelerometer_frame", -0.008, 0.00606, 0.027, 0, 0, 0},
};

KDL::Frame chainPoseAtZero(const KDL::Tree& tree, const std::string& base, const std::string& tip) {
  KDL::Chain chain;
  EXPECT_TRUE(tree.getChain(base, tip, chain)) << base << " -> " << tip;
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::JntArray q(chain.getNrOfJoints());
  KDL::Frame frame;
  EXPECT_GE(fk.JntToCart(q, frame), 0);
  return frame;
}

TEST(NaoUrdf, RobotNameAndRoot) {
  const auto model = loadUrdf("nao.urdf");
  EXPECT_EQ(model->getName(), "nao");
  EXPECT_EQ(model->getRoot()->name, "base_link");
}

TEST(NaoUrdf, JointsMatchFactsTable) {
  const auto model = loadUrdf("nao.urdf");
  for (const auto& f : kJoints) {
    SCOPED_TRACE(f.name);
    const auto joint = model->getJoint(f.name);
    ASSERT_TRUE(joint);
    EXPECT_EQ(joint->type, urdf::Joint::REVOLUTE);
    EXPECT_EQ(joint->parent_link_name, f.parent);
    EXPECT_EQ(joint->child_link_name, f.child);
    const auto& p = joint->parent_to_joint_origin_transform;
    EXPECT_DOUBLE_EQ(p.position.x, f.x);
    EXPECT_DOUBLE_EQ(p.position.y, f.y);
    EXPECT_DOUBLE_EQ(p.position.z, f.z);
    double roll = 0, pitch = 0, yaw = 0;
    p.rotation.getRPY(roll, pitch, yaw);
    EXPECT_EQ(roll, 0.0);
    EXPECT_EQ(pitch, 0.0);
    EXPECT_EQ(yaw, 0.0);
    EXPECT_DOUBLE_EQ(joint->axis.x, f.ax);
    EXPECT_DOUBLE_EQ(joint->axis.y, f.ay);
    EXPECT_DOUBLE_EQ(joint->axis.z, f.az);
    ASSERT_TRUE(joint->limits);
    EXPECT_DOUBLE_EQ(joint->limits->lower, f.lower);
    EXPECT_DOUBLE_EQ(joint->limits->upper, f.upper);
    EXPECT_DOUBLE_EQ(joint->limits->effort, f.effort);
    EXPECT_DOUBLE_EQ(joint->limits->velocity, f.velocity);
  }
  // exactly these moving joints, in the order of the facts table
  std::vector<std::string> expected;
  for (const auto& f : kJoints) expected.emplace_back(f.name);
  EXPECT_EQ(movingJointsInFileOrder("nao.urdf"), expected);
}

TEST(NaoUrdf, FixedFramesMatchFactsTable) {
  const auto model = loadUrdf("nao.urdf");
  for (const auto& f : kFixed) {
    SCOPED_TRACE(f.child);
    const auto link = model->getLink(f.child);
    ASSERT_TRUE(link);
    const auto joint = link->parent_joint;
    ASSERT_TRUE(joint);
    EXPECT_EQ(joint->type, urdf::Joint::FIXED);
    EXPECT_EQ(joint->parent_link_name, f.parent);
    const auto& p = joint->parent_to_joint_origin_transform;
    EXPECT_DOUBLE_EQ(p.position.x, f.x);
    EXPECT_DOUBLE_EQ(p.position.y, f.y);
    EXPECT_DOUBLE_EQ(p.position.z, f.z);
    double roll = 0, pitch = 0, yaw = 0;
    p.rotation.getRPY(roll, pitch, yaw);
    EXPECT_NEAR(roll, f.roll, 1e-12);
    EXPECT_NEAR(pitch, f.pitch, 1e-12);
    EXPECT_NEAR(yaw, f.yaw, 1e-12);
  }
}

TEST(NaoUrdf, HipYawPitchMimic) {
  const auto model = loadUrdf("nao.urdf");
  const auto joint = model->getJoint("RHipYawPitch");
  ASSERT_TRUE(joint);
  ASSERT_TRUE(joint->mimic);
  EXPECT_EQ(joint->mimic->joint_name, "LHipYawPitch");
  EXPECT_DOUBLE_EQ(joint->mimic->multiplier, 1.0);
  EXPECT_DOUBLE_EQ(joint->mimic->offset, 0.0);
  int mimics = 0;
  for (const auto& [name, j] : model->joints_) mimics += j->mimic ? 1 : 0;
  EXPECT_EQ(mimics, 1);
}

TEST(NaoUrdf, TotalMass) {
  const auto model = loadUrdf("nao.urdf");
  double urdf_mass = 0;
  int massive = 0;
  for (const auto& [name, link] : model->links_) {
    if (link->inertial) {
      urdf_mass += link->inertial->mass;
      ++massive;
    }
  }
  EXPECT_NEAR(urdf_mass, 5.19535, 1e-5);
  EXPECT_EQ(massive, 25);  // the 25 links of facts section 3, no finger links

  const auto tree = loadTree("nao.urdf");
  double kdl_mass = 0;
  for (const auto& [name, element] : tree.getSegments()) {
    kdl_mass += GetTreeElementSegment(element).getInertia().getMass();
  }
  EXPECT_NEAR(kdl_mass, 5.19535, 1e-5);
}

TEST(NaoUrdf, InertialSpotChecks) {
  // facts section 3: inertial origin is the CoM, inertia about the CoM in link axes.
  const auto model = loadUrdf("nao.urdf");
  const auto torso = model->getLink("torso")->inertial;
  ASSERT_TRUE(torso);
  EXPECT_DOUBLE_EQ(torso->mass, 1.04956);
  EXPECT_DOUBLE_EQ(torso->origin.position.x, -0.00413);
  EXPECT_DOUBLE_EQ(torso->origin.position.z, 0.04342);
  EXPECT_DOUBLE_EQ(torso->ixx, 0.00308361);
  EXPECT_DOUBLE_EQ(torso->izz, 0.0015924);
  const auto rthigh = model->getLink("RThigh")->inertial;
  ASSERT_TRUE(rthigh);
  EXPECT_DOUBLE_EQ(rthigh->mass, 0.38968);
  EXPECT_DOUBLE_EQ(rthigh->origin.position.y, -0.00221);
  EXPECT_DOUBLE_EQ(rthigh->ixy, -2.02799e-06);
  EXPECT_DOUBLE_EQ(rthigh->iyz, 7.09563e-06);
  const auto rwrist = model->getLink("r_wrist")->inertial;
  ASSERT_TRUE(rwrist);
  EXPECT_DOUBLE_EQ(rwrist->ixy, 1.13165e-05);
  EXPECT_DOUBLE_EQ(rwrist->iyz, 3.68003e-06);
}

TEST(NaoUrdf, ZeroConfigurationNumbersFromFacts) {
  const auto tree = loadTree("nao.urdf");
  // facts section 5
  const KDL::Frame r_hand = chainPoseAtZero(tree, "torso", "r_gripper");
  EXPECT_NEAR(r_hand.p.x(), 0.21870, 1e-9);
  EXPECT_NEAR(r_hand.p.y(), -0.11300, 1e-9);
  EXPECT_NEAR(r_hand.p.z(), 0.08787, 1e-9);
  const KDL::Frame l_hand = chainPoseAtZero(tree, "torso", "l_gripper");
  EXPECT_NEAR(l_hand.p.x(), 0.21870, 1e-9);
  EXPECT_NEAR(l_hand.p.y(), 0.11300, 1e-9);
  EXPECT_NEAR(l_hand.p.z(), 0.08769, 1e-9);
  // sole -> torso height with straight legs, reversed chain (sole as base)
  for (const char* sole : {"l_sole", "r_sole"}) {
    const KDL::Frame torso = chainPoseAtZero(tree, sole, "torso");
    EXPECT_NEAR(torso.p.z(), 0.33301, 1e-9) << sole;
    EXPECT_NEAR(torso.p.x(), 0.0, 1e-12) << sole;
  }
  // hip joints 0.1 apart laterally
  const KDL::Frame l_hip = chainPoseAtZero(tree, "torso", "LHip");
  const KDL::Frame r_hip = chainPoseAtZero(tree, "torso", "RHip");
  EXPECT_NEAR(l_hip.p.y() - r_hip.p.y(), 0.1, 1e-12);
  // feet: left sole at (0, 0.1, 0) in the right sole frame (Burget's double-support chain)
  const KDL::Frame feet = chainPoseAtZero(tree, "r_sole", "l_sole");
  EXPECT_NEAR(feet.p.x(), 0.0, 1e-12);
  EXPECT_NEAR(feet.p.y(), 0.1, 1e-12);
  EXPECT_NEAR(feet.p.z(), 0.0, 1e-12);
  // 5-DOF arms, 6-DOF legs, 2-DOF head (HipYawPitch counted on each leg chain)
  KDL::Chain chain;
  ASSERT_TRUE(tree.getChain("torso", "r_wrist", chain));
  EXPECT_EQ(chain.getNrOfJoints(), 5u);
  ASSERT_TRUE(tree.getChain("torso", "l_sole", chain));
  EXPECT_EQ(chain.getNrOfJoints(), 6u);
  ASSERT_TRUE(tree.getChain("torso", "gaze", chain));
  EXPECT_EQ(chain.getNrOfJoints(), 2u);
}

TEST(NaoUrdf, HipYawPitchAxesAreMirrored) {
  // LHipYawPitch axis (0, 0.707106, -0.707106), RHipYawPitch (0, 0.707106, 0.707106): with the
  // mimic (q_R = q_L) the two legs move symmetrically about the sagittal plane.
  const auto tree = loadTree("nao.urdf");
  const auto q = treeJoints(tree, {{"LHipYawPitch", -0.6}, {"RHipYawPitch", -0.6}});
  const KDL::Frame l = linkPose(tree, q, "l_sole");
  const KDL::Frame r = linkPose(tree, q, "r_sole");
  EXPECT_NEAR(l.p.x(), r.p.x(), 1e-9);
  EXPECT_NEAR(l.p.y(), -r.p.y(), 1e-9);
  EXPECT_NEAR(l.p.z(), r.p.z(), 1e-9);
}

}  // namespace
