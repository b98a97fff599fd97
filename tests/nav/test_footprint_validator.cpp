// The independent validator: clipped areas against analytic values, collisions found on a path
// through a wall, contacts that are not overlaps.
#include <mobimo/nav/footprint_validator.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace mn = mobimo::nav;
namespace mw = mobimo::world;

TEST(FootprintValidator, ClippedAreaAnalytic) {
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  EXPECT_NEAR(mn::clippedArea(square, {1, 1}, {3, 3}), 1.0, 1e-12);
  EXPECT_NEAR(mn::clippedArea(square, {0.5, 0.5}, {1, 1}), 0.25, 1e-12);
  EXPECT_NEAR(mn::clippedArea(square, {2, 0}, {3, 1}), 0.0, 1e-12);  // shared edge only
  // a diamond |x| + |y| <= 1 in the unit square [0, 1]^2: a triangle of area 1/2
  const std::vector<Eigen::Vector2d> diamond = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  EXPECT_NEAR(mn::clippedArea(diamond, {0, 0}, {1, 1}), 0.5, 1e-12);
  EXPECT_NEAR(mn::clippedArea(diamond, {-2, -2}, {2, 2}), 2.0, 1e-12);
}

TEST(FootprintValidator, FindsTheWallOnAPath) {
  mw::OccupancyGrid g;
  g.resolution = 0.05;
  g.width = g.height = 100;  // 5 m x 5 m
  g.cells.assign(10000, mw::Cell::Free);
  for (int y = 0; y < 100; ++y) g.set(50, y, mw::Cell::Occupied);  // x in [2.5, 2.55)
  const std::vector<Eigen::Vector2d> box = {{0.3, 0.2}, {-0.3, 0.2}, {-0.3, -0.2}, {0.3, -0.2}};
  const mn::ValidationResult r = mn::validatePath(g, box, {{1, 2.5, 0}, {4, 2.5, 0}}, 0.01, 0.01);
  ASSERT_FALSE(r.valid);
  // the front edge x + 0.3 first overlaps the wall beyond 2.5: at x just above 2.2
  EXPECT_NEAR(r.first_collision->x(), 2.21, 0.011);
  EXPECT_EQ(r.cell.x(), 50);
  // touching the wall's face is allowed, and a path along it is valid
  EXPECT_FALSE(mn::footprintCollision(g, box, {2.2, 2.5, 0}).has_value());
  EXPECT_TRUE(mn::validatePath(g, box, {{2.2, 0.5, 0}, {2.2, 4.5, 0}}).valid);
  // rotating in place by 90 deg next to the wall hits it (half length 0.3 > 0.25 distance... )
  EXPECT_FALSE(mn::validatePath(g, box, {{2.2, 2.5, 0}, {2.2, 2.5, 1.5707963}}).valid);
  // leaving the map is a collision
  EXPECT_FALSE(mn::validatePath(g, box, {{1, 2.5, 0}, {0.1, 2.5, 0}}).valid);
}
