// Support polygon, static stability and manipulability on hand-built cases with known answers.
#include <mobimo/core/chain.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/manipulability.hpp>
#include <mobimo/core/stability.hpp>

#include <gtest/gtest.h>

#include <random>

using namespace mobimo;

namespace {

// Two feet on a floating torso: the soles are 0.10 m apart in y, the CoM is moved by a
// prismatic "sway" joint carrying a heavy mass. Numbers are checkable by hand.
const char* kTwoFeet = R"(<robot name="two_feet">
  <link name="base"/>
  <link name="l_sole"/><link name="r_sole"/>
  <link name="mass_carrier"/>
  <link name="weight"><inertial><mass value="10"/><origin xyz="0 0 0.3"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="l_fix" type="fixed"><parent link="base"/><child link="l_sole"/>
    <origin xyz="0 0.05 0"/></joint>
  <joint name="r_fix" type="fixed"><parent link="base"/><child link="r_sole"/>
    <origin xyz="0 -0.05 0"/></joint>
  <joint name="sway_y" type="prismatic"><parent link="base"/><child link="mass_carrier"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="sway_x" type="prismatic"><parent link="mass_carrier"/><child link="weight"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>)";

std::vector<core::Sole> feet(const core::Model& model) {
  // soles 0.16 x 0.06 centred at x = 0.02: x in [-0.06, 0.10], y in [-0.03, 0.03]
  return core::resolveSoles(
      model, {{"l_sole", -0.06, 0.10, -0.03, 0.03}, {"r_sole", -0.06, 0.10, -0.03, 0.03}});
}

TEST(SupportPolygon, DoubleSupportIsTheHullOfBothRectangles) {
  const core::Model model = core::buildModelFromUrdfString(kTwoFeet);
  core::Data data(model);
  core::forwardKinematics(model, data, Eigen::Vector2d(0, 0));
  const auto soles = feet(model);
  const core::SupportPolygon polygon = core::supportPolygon(model, data, soles);
  ASSERT_EQ(polygon.size, 4);  // the two rectangles touch no interior corner: a 0.16 x 0.16 box
  double area = 0.0;
  for (int i = 0; i < polygon.size; ++i) {
    const auto& a = polygon.vertices[static_cast<size_t>(i)];
    const auto& b = polygon.vertices[static_cast<size_t>((i + 1) % polygon.size)];
    area += a.x() * b.y() - a.y() * b.x();
  }
  EXPECT_NEAR(0.5 * area, 0.16 * 0.16, 1e-12);  // positive: counter-clockwise
  // centre point (0.02, 0) is 0.08 from every edge
  EXPECT_NEAR(core::signedDistance(polygon, {0.02, 0.0}), 0.08, 1e-12);
  EXPECT_NEAR(core::signedDistance(polygon, {0.20, 0.0}), -0.10, 1e-12);
  EXPECT_NEAR(core::signedDistance(polygon, {0.20, 0.18}), -std::hypot(0.10, 0.10), 1e-12);
}

TEST(StaticStability, CoMInsideWithMarginOutsideOrNearTheEdge) {
  const core::Model model = core::buildModelFromUrdfString(kTwoFeet);
  core::Data data(model);
  const auto soles = feet(model);
  core::forwardKinematics(model, data, Eigen::Vector2d(0.0, 0.02));  // y = 0, x = 0.02: centre
  auto result = core::checkStaticStability(model, data, soles, 0.01);
  EXPECT_TRUE(result.stable);
  EXPECT_NEAR(result.margin_m, 0.08, 1e-12);
  EXPECT_NEAR(result.com.z(), 0.3, 1e-12);
  core::forwardKinematics(model, data, Eigen::Vector2d(0.075, 0.02));  // 5 mm from the edge
  result = core::checkStaticStability(model, data, soles, 0.01);
  EXPECT_FALSE(result.stable);
  EXPECT_NEAR(result.margin_m, 0.005, 1e-12);
  EXPECT_TRUE(core::checkStaticStability(model, data, soles, 0.0).stable);
  // single support on the left sole: CoM above the right foot falls
  core::forwardKinematics(model, data, Eigen::Vector2d(-0.05, 0.02));
  EXPECT_TRUE(core::checkStaticStability(model, data, soles, 0.01).stable);
  const std::array<core::Sole, 1> left{soles[0]};
  result = core::checkStaticStability(model, data, left, 0.01);
  EXPECT_FALSE(result.stable);
  EXPECT_NEAR(result.margin_m, -(0.05 + 0.05 - 0.03), 1e-12);
}

TEST(ConvexHull, DropsInteriorAndCollinearPointsAndIsCounterClockwise) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector2d> points = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}, {0, -1}, {1, 0}};
  for (int i = 0; i < 20; ++i) points.emplace_back(0.9 * u(rng), 0.9 * u(rng));
  const core::SupportPolygon hull = core::convexHull(points);
  ASSERT_EQ(hull.size, 4);
  for (const auto& p : points) EXPECT_GE(core::signedDistance(hull, p), -1e-12);
}

TEST(Manipulability, PlanarTwoLinkArmIsL1L2SinQ2) {
  const char* planar = R"(<robot name="planar">
    <link name="base"/><link name="upper"/><link name="lower"/><link name="tip"/>
    <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
      <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    <joint name="elbow" type="revolute"><parent link="upper"/><child link="lower"/>
      <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    <joint name="tool" type="fixed"><parent link="lower"/><child link="tip"/><origin xyz="0.3 0 0"/></joint>
  </robot>)";
  const core::Model model = core::buildModelFromUrdfString(planar);
  const core::Chain chain(model, "base", "tip");
  core::ChainData data(chain);
  for (const double q2 : {-2.0, -0.5, 0.0, 0.3, 1.57, 2.5}) {
    core::chainForwardKinematics(chain, data, Eigen::Vector2d(0.7, q2));
    const core::Matrix6Xd& j = core::chainJacobian(chain, data);
    const Eigen::Matrix2d planar_xy = j.topRows<2>();
    EXPECT_NEAR(core::yoshikawaManipulability(planar_xy), 0.4 * 0.3 * std::abs(std::sin(q2)),
                1e-12);
    // tall matrix (6 x 2): sqrt(det(J^T J)) is still defined
    EXPECT_GT(core::yoshikawaManipulability(j), 0.0);
  }
}

TEST(Manipulability, SixBySevenMatchesSingularValueProduct) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n;
  Eigen::MatrixXd j(6, 7);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 7; ++c) j(r, c) = n(rng);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j);
  EXPECT_NEAR(core::yoshikawaManipulability(j), svd.singularValues().prod(), 1e-9);
}

}  // namespace
