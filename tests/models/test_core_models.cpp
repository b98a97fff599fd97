// models/*.urdf and *.srdf read through mobimo's own core (Model, SemanticDescription). The
// numbers come from the design facts; the independent checks live in the other test files.
#include <gtest/gtest.h>

#include <mobimo/core/model.hpp>
#include <mobimo/core/semantic.hpp>

#include <string>
#include <vector>

namespace {

std::string modelPath(const std::string& file) {
  return std::string(MOBIMO_SOURCE_DIR) + "/models/" + file;
}

TEST(CoreModels, NaoModel) {
  const auto model = mobimo::core::buildModelFromUrdfFile(modelPath("nao.urdf"));
  EXPECT_EQ(model.name, "nao");
  EXPECT_NEAR(model.total_mass, 5.19535, 1e-5);
  // 26 revolute joints, RHipYawPitch mimics LHipYawPitch: 25 variables
  EXPECT_EQ(model.nq, 25);
  ASSERT_EQ(model.mimic_joints.size(), 1u);
  EXPECT_EQ(model.mimic_joints[0], "RHipYawPitch");
  EXPECT_EQ(model.findVariable("RHipYawPitch"), model.findVariable("LHipYawPitch"));
  for (const char* frame :
       {"base_link", "torso", "l_sole", "r_sole", "l_gripper", "r_gripper", "gaze",
        "CameraTop_frame", "CameraBottom_frame", "ImuTorsoAccelerometer_frame"}) {
    EXPECT_TRUE(model.findFrame(frame)) << frame;
  }
  const int knee = model.variableIndex("LKneePitch");
  EXPECT_DOUBLE_EQ(model.lower_limits[knee], -0.0923279);
  EXPECT_DOUBLE_EQ(model.upper_limits[knee], 2.11255);
}

TEST(CoreModels, NaoSemantic) {
  const auto srdf = mobimo::core::loadSemanticDescriptionFor(modelPath("nao.urdf"));
  EXPECT_EQ(srdf.robot_name, "nao");
  EXPECT_EQ(srdf.groups.size(), 5u);
  ASSERT_EQ(srdf.soles.size(), 2u);
  EXPECT_EQ(srdf.soles[0].link, "l_sole");
  EXPECT_DOUBLE_EQ(srdf.soles[0].max_y, 0.0299);
  EXPECT_DOUBLE_EQ(srdf.soles[1].min_y, -0.0299);
  EXPECT_FALSE(srdf.disabled_collisions.empty());
}

TEST(CoreModels, OmnirobModel) {
  const auto model = mobimo::core::buildModelFromUrdfFile(modelPath("omnirob.urdf"));
  EXPECT_EQ(model.name, "omnirob");
  const std::vector<std::string> expected = {
      "base_x",      "base_y",      "base_theta",  "lwr_joint_1", "lwr_joint_2",
      "lwr_joint_3", "lwr_joint_4", "lwr_joint_5", "lwr_joint_6", "lwr_joint_7"};
  EXPECT_EQ(model.variable_names, expected);  // docs/scenes.md: config vectors use this order
  EXPECT_EQ(model.variable_types[0], mobimo::core::JointType::Prismatic);
  EXPECT_EQ(model.variable_types[2], mobimo::core::JointType::Revolute);
  EXPECT_NEAR(model.total_mass, 270.0 + 15.0 + 1.95, 1e-9);
  for (const char* frame : {"world", "base_link", "lwr_link_0", "lwr_flange", "tcp", "gripper"}) {
    EXPECT_TRUE(model.findFrame(frame)) << frame;
  }
}

TEST(CoreModels, OmnirobSemantic) {
  const auto srdf = mobimo::core::loadSemanticDescriptionFor(modelPath("omnirob.urdf"));
  EXPECT_EQ(srdf.robot_name, "omnirob");
  ASSERT_EQ(srdf.groups.size(), 3u);
  EXPECT_EQ(srdf.groups[0].name, "arm");
  EXPECT_EQ(srdf.groups[0].base_link, "lwr_link_0");
  EXPECT_EQ(srdf.groups[0].tip_link, "tcp");
  EXPECT_TRUE(srdf.soles.empty());
}

}  // namespace
