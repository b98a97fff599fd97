// Mutated robot descriptions (issue 13): each must end in a ModelError that names the line and
// the cause, never in a crash or in a model built from a non-finite number.
#include <mobimo/core/model.hpp>
#include <mobimo/core/semantic.hpp>
#include <mobimo/core/urdf_check.hpp>

#include <gtest/gtest.h>

#include <string>

using namespace mobimo;

namespace {

std::string messageOf(const std::string& xml) {
  try {
    core::buildModelFromUrdfString(xml, "mutated.urdf");
  } catch (const core::ModelError& e) {
    return e.what();
  }
  return "(accepted)";
}

// Two links joined by a revolute joint, with `inject` inside the child link.
std::string twoLinks(const std::string& joint_origin, const std::string& inject) {
  return "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\">" + inject +
         "</link>\n<joint name=\"j\" type=\"revolute\">\n<parent link=\"a\"/><child link=\"b\"/>"
         "\n<origin xyz=\"" +
         joint_origin +
         "\"/>\n<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" "
         "velocity=\"1\"/>\n</joint>\n</robot>\n";
}

TEST(MutatedUrdf, TheUnmutatedRobotIsAccepted) {
  const core::Model model = core::buildModelFromUrdfString(
      twoLinks("0 0 0.5", "<collision><geometry><sphere radius=\"0.1\"/></geometry></collision>"));
  EXPECT_EQ(model.nq, 1);
}

TEST(MutatedUrdf, HundredThousandNestedElementsGiveAMessageNotAStackOverflow) {
  std::string deep = "<robot name=\"r\"><link name=\"a\">";
  for (int i = 0; i < 100000; ++i) deep += "<x>";
  for (int i = 0; i < 100000; ++i) deep += "</x>";
  deep += "</link></robot>";
  const std::string message = messageOf(deep);
  EXPECT_NE(message.find("mutated.urdf:1: elements nested deeper than 64 levels"),
            std::string::npos)
      << message;
}

TEST(MutatedUrdf, NestingAtTheBoundIsAccepted) {
  // robot, link and 62 more levels: exactly kMaxUrdfElementDepth
  std::string deep = "<robot name=\"r\"><link name=\"a\">";
  for (int i = 0; i < core::kMaxUrdfElementDepth - 2; ++i) deep += "<x>";
  for (int i = 0; i < core::kMaxUrdfElementDepth - 2; ++i) deep += "</x>";
  deep += "</link></robot>";
  EXPECT_EQ(messageOf(deep).find("nested deeper"), std::string::npos);
  deep.insert(deep.find("<x>"), "<x>");
  deep.insert(deep.find("</link>"), "</x>");
  EXPECT_NE(messageOf(deep).find("nested deeper"), std::string::npos);
}

TEST(MutatedUrdf, AChainOfTenThousandJointsIsRefusedWithItsDepth) {
  std::string chain = "<robot name=\"r\">\n";
  for (int i = 0; i <= 10000; ++i) chain += "<link name=\"l" + std::to_string(i) + "\"/>\n";
  for (int i = 0; i < 10000; ++i)
    chain += "<joint name=\"j" + std::to_string(i) + "\" type=\"fixed\"><parent link=\"l" +
             std::to_string(i) + "\"/><child link=\"l" + std::to_string(i + 1) + "\"/></joint>\n";
  chain += "</robot>\n";
  const std::string message = messageOf(chain);
  EXPECT_NE(message.find("is more than 1000 joints from the root"), std::string::npos) << message;
}

TEST(MutatedUrdf, MinusOneE309InASphereRadiusNamesTheLine) {
  const std::string message = messageOf(twoLinks(
      "0 0 0.5", "<collision><geometry><sphere radius=\"-1e309\"/></geometry></collision>"));
  EXPECT_NE(message.find("mutated.urdf:3: <sphere radius=...>: '-1e309' is out of the range of a "
                         "double"),
            std::string::npos)
      << message;
}

TEST(MutatedUrdf, MinusOneE309InAnOriginNamesTheLine) {
  const std::string message = messageOf(twoLinks("0 -1e309 0.5", ""));
  EXPECT_NE(message.find("mutated.urdf:6: <origin xyz=...>: '-1e309' is out of the range"),
            std::string::npos)
      << message;
}

TEST(MutatedUrdf, InfAndNanAreNotNumbersOfARobot) {
  for (const std::string value : {"inf", "-inf", "nan", "1e400"}) {
    const std::string message = messageOf(twoLinks("0 0 " + value, ""));
    EXPECT_NE(message.find("mutated.urdf:6: <origin xyz=...>: '" + value + "'"), std::string::npos)
        << value << ": " << message;
  }
  const std::string limit = messageOf(
      "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" "
      "type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><limit lower=\"nan\" "
      "upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>");
  EXPECT_NE(limit.find("<limit lower=...>: 'nan' is not finite"), std::string::npos) << limit;
}

TEST(MutatedUrdf, NegativeSizesAndMassesAreRefused) {
  EXPECT_NE(messageOf(twoLinks("0 0 0",
                               "<visual><geometry><box size=\"1 -1 1\"/></geometry>"
                               "</visual>"))
                .find("<box size=...>: '-1' is negative"),
            std::string::npos);
  EXPECT_NE(messageOf(twoLinks("0 0 0", "<inertial><mass value=\"-2\"/></inertial>"))
                .find("<mass value=...>: '-2' is negative"),
            std::string::npos);
}

TEST(MutatedUrdf, ALinkWithTwoParentsIsRefused) {
  // found by fuzz_urdf: urdfdom leaked the links of such a file instead of refusing it
  const std::string message = messageOf(
      "<robot name=\"r\">\n<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>\n"
      "<joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"c\"/></joint>\n"
      "<joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>\n"
      "</robot>\n");
  EXPECT_NE(message.find("mutated.urdf:4: link 'c' is the child of joints 'j1' and 'j2'"),
            std::string::npos)
      << message;
}

TEST(MutatedUrdf, TextWhereANumberBelongsIsNamed) {
  const std::string message = messageOf(twoLinks("0 zero 0", ""));
  EXPECT_NE(message.find("'zero' is not a number"), std::string::npos) << message;
}

}  // namespace
