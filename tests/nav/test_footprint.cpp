// The omniRob footprint: it contains the base box, the arm in its travel pose stays inside the
// hull, the hull is convex, and the disc cover covers it.
#include <mobimo/nav/footprint.hpp>
#include <mobimo/world/world.hpp>

#include <gtest/gtest.h>

#include <random>

namespace mn = mobimo::nav;

namespace {
bool insideConvex(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d e = poly[(i + 1) % poly.size()] - poly[i];
    const Eigen::Vector2d d = p - poly[i];
    if (e.x() * d.y() - e.y() * d.x() < -1e-12) return false;
  }
  return true;
}
}  // namespace

TEST(Footprint, HullOfSquarePointsIsTheSquare) {
  const auto h = mn::convexHull({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.5, 0}});
  ASSERT_EQ(h.size(), 4u);
  double area = 0;
  for (std::size_t i = 0; i < h.size(); ++i)
    area += h[i].x() * h[(i + 1) % 4].y() - h[(i + 1) % 4].x() * h[i].y();
  EXPECT_NEAR(area / 2, 1.0, 1e-12);  // counter-clockwise: positive
}

TEST(Footprint, OmniRobInTravelPose) {
  const auto w = mobimo::world::loadWorld(std::string(MOBIMO_SOURCE_DIR) + "/worlds/apartment.yaml",
                                          MOBIMO_SOURCE_DIR);
  const mobimo::core::Model model = mobimo::core::buildModelFromUrdfFile(w.robot.urdf);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq);
  q.tail(7) = w.robot.travel_pose;
  q.head(3) << 3.0, -2.0, 1.0;  // the base joints do not matter: footprint in the base frame
  const mn::Footprint f = mn::robotFootprint(model, w.robot.urdf, q);
  // the base box 1.196 x 0.672 (facts/omnirob.md) is inside
  for (const auto& c : {Eigen::Vector2d(0.598, 0.336), Eigen::Vector2d(-0.598, 0.336),
                        Eigen::Vector2d(0.598, -0.336), Eigen::Vector2d(-0.598, -0.336)})
    EXPECT_TRUE(insideConvex(f.polygon, c * (1 - 1e-9))) << c.transpose();
  // the travel pose keeps the arm above the base: the hull is the base box (within 1 cm)
  for (const auto& v : f.polygon) {
    EXPECT_LE(std::abs(v.x()), 0.598 + 0.01) << v.transpose();
    EXPECT_LE(std::abs(v.y()), 0.336 + 0.01) << v.transpose();
  }
  // the discs cover the hull (random points), sticking out by at most the overshoot
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ux(-0.7, 0.7), uy(-0.4, 0.4);
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    if (!insideConvex(f.polygon, p)) continue;
    bool covered = false;
    for (const auto& c : f.disc_centers) covered |= (p - c).norm() <= f.disc_radius;
    EXPECT_TRUE(covered) << p.transpose();
  }
  const double half_width = (f.disc_radius * f.disc_radius -
                             std::pow((f.disc_centers[1] - f.disc_centers[0]).norm() / 2, 2));
  EXPECT_LE(std::sqrt(half_width) + 0.0, 0.35);
  EXPECT_LE(f.disc_radius - 0.336, 0.015 + 0.011);
}
