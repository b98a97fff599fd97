// Bad robot descriptions give a ModelError whose message names the file and the problem.
#include <mobimo/core/model.hpp>
#include <mobimo/core/semantic.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace mobimo;

namespace {

std::string messageOf(const std::string& xml) {
  try {
    core::buildModelFromUrdfString(xml, "broken.urdf");
  } catch (const core::ModelError& e) {
    return e.what();
  }
  return "";
}

TEST(ModelErrors, MissingFile) {
  EXPECT_THROW(core::buildModelFromUrdfFile("/nonexistent/robot.urdf"), core::ModelError);
}

TEST(ModelErrors, MalformedXmlNamesTheLine) {
  const std::string message = messageOf("<robot name=\"r\">\n<link name=\"a\">\n</robot>\n");
  EXPECT_NE(message.find("broken.urdf:"), std::string::npos) << message;
  EXPECT_NE(message.find("malformed XML"), std::string::npos) << message;
}

TEST(ModelErrors, JointWithoutChildNamesJointAndLine) {
  const std::string message = messageOf(
      "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n"
      "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/></joint>\n</robot>");
  EXPECT_NE(message.find("broken.urdf:4"), std::string::npos) << message;
  EXPECT_NE(message.find("'j'"), std::string::npos) << message;
}

TEST(ModelErrors, UnknownChildLinkIsReported) {
  const std::string message = messageOf(
      "<robot name=\"r\"><link name=\"a\"/>"
      "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child "
      "link=\"ghost\"/></joint></robot>");
  EXPECT_NE(message.find("ghost"), std::string::npos) << message;
}

TEST(ModelErrors, RevoluteWithoutLimitAndFloatingJointsAreRejected) {
  const std::string no_limit = messageOf(
      "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>"
      "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child "
      "link=\"b\"/></joint></robot>");
  EXPECT_NE(no_limit.find("<limit>"), std::string::npos) << no_limit;
  const std::string floating = messageOf(
      "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>"
      "<joint name=\"j\" type=\"floating\"><parent link=\"a\"/><child "
      "link=\"b\"/></joint></robot>");
  EXPECT_NE(floating.find("floating"), std::string::npos) << floating;
}

TEST(ModelErrors, MimicOfUnknownJoint) {
  const std::string message = messageOf(
      "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>"
      "<joint name=\"j\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/>"
      "<mimic joint=\"nobody\"/></joint></robot>");
  EXPECT_NE(message.find("nobody"), std::string::npos) << message;
}

TEST(ModelErrors, NotAUrdf) {
  EXPECT_NE(messageOf("<sdf/>").find("no <robot>"), std::string::npos);
}

TEST(SemanticErrors, BadSoleNumberNamesFileAndLine) {
  const auto path = std::filesystem::temp_directory_path() / "mobimo_bad.srdf";
  std::ofstream(path) << "<robot name=\"r\">\n<sole link=\"l_sole\" min_x=\"a\" max_x=\"1\" "
                         "min_y=\"0\" max_y=\"1\"/>\n</robot>\n";
  try {
    core::loadSemanticDescription(path.string());
    FAIL() << "no error";
  } catch (const core::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("mobimo_bad.srdf:2"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(Model, MimicMultiplierAndOffsetAreApplied) {
  const core::Model model = core::buildModelFromUrdfString(
      "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>"
      "<joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>"
      "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>"
      "<joint name=\"j2\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/>"
      "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"
      "<mimic joint=\"j1\" multiplier=\"2\" offset=\"0.5\"/></joint></robot>");
  EXPECT_EQ(model.nq, 1);
  ASSERT_EQ(model.bodies.size(), 3u);
  EXPECT_DOUBLE_EQ(model.bodies[2].multiplier, 2.0);
  EXPECT_DOUBLE_EQ(model.bodies[2].offset, 0.5);
}

}  // namespace

namespace {

TEST(Semantic, ParsesGroupsSolesAndDisabledPairsFromText) {
  const core::SemanticDescription srdf = core::parseSemanticDescription(
      "<robot name=\"r\"><group name=\"arm\"><chain base_link=\"a\" tip_link=\"b\"/></group>"
      "<disable_collisions link1=\"a\" link2=\"b\" reason=\"Adjacent\"/>"
      "<sole link=\"s\" min_x=\"-0.1\" max_x=\"0.1\" min_y=\"-0.05\" max_y=\"0.05\"/></robot>",
      "inline.srdf");
  EXPECT_EQ(srdf.robot_name, "r");
  ASSERT_EQ(srdf.groups.size(), 1u);
  EXPECT_EQ(srdf.groups[0].tip_link, "b");
  ASSERT_EQ(srdf.disabled_collisions.size(), 1u);
  ASSERT_EQ(srdf.soles.size(), 1u);
  EXPECT_DOUBLE_EQ(srdf.soles[0].max_y, 0.05);
  EXPECT_THROW(core::parseSemanticDescription("<robot><sole link=\"s\"/></robot>", "x.srdf"),
               core::ModelError);
}

}  // namespace
