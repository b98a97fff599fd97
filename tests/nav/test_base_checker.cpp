// The planner's checker against independent truths: its distance transform against brute force,
// and its verdicts against the exact footprint overlap (never valid where the footprint touches a
// blocked cell) and against FCL with the 3-D robot on the extruded OctoMap.
#include <mobimo/nav/base_checker.hpp>
#include <mobimo/nav/footprint_validator.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace mn = mobimo::nav;
namespace mw = mobimo::world;

namespace {
mw::OccupancyGrid randomGrid(int w, int h, double fill, std::uint64_t seed) {
  mw::OccupancyGrid g;
  g.resolution = 0.05;
  g.width = w;
  g.height = h;
  g.cells.assign(static_cast<std::size_t>(w) * h, mw::Cell::Free);
  std::mt19937_64 rng(seed);
  std::bernoulli_distribution b(fill);
  for (auto& c : g.cells) c = b(rng) ? mw::Cell::Occupied : mw::Cell::Free;
  return g;
}
}  // namespace

TEST(DistanceTransform, MatchesBruteForce) {
  const mw::OccupancyGrid g = randomGrid(37, 23, 0.03, 5);
  const std::vector<float> d = mn::distanceTransform(g);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      double best = 1e300;
      for (int yy = 0; yy < g.height; ++yy)
        for (int xx = 0; xx < g.width; ++xx)
          if (g.at(xx, yy) != mw::Cell::Free) best = std::min(best, std::hypot(x - xx, y - yy));
      EXPECT_NEAR(d[static_cast<std::size_t>(y) * g.width + x], best * g.resolution, 1e-5)
          << x << " " << y;
    }
}

TEST(GridChecker, NeverValidWhereTheExactFootprintCollides) {
  const mw::OccupancyGrid g = randomGrid(120, 120, 0.002, 9);
  const mn::Footprint f =
      mn::footprintFromPolygon({{0.6, 0.34}, {-0.6, 0.34}, {-0.6, -0.34}, {0.6, -0.34}});
  const mn::GridChecker checker(g, f, 0.0);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 6.0), a(-3.14159, 3.14159);
  int valid = 0, blocked = 0;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d pose(u(rng), u(rng), a(rng));
    const bool collides = mn::footprintCollision(g, f.polygon, pose).has_value();
    if (checker.isValid(pose)) {
      ++valid;
      EXPECT_FALSE(collides) << pose.transpose();
    }
    blocked += collides;
  }
  EXPECT_GT(valid, 100);  // the check is conservative, not useless
  EXPECT_GT(blocked, 100);
}

TEST(OctoMapChecker, AgreesWithTheGridWhereTheGridSaysFree) {
  const std::string urdf = std::string(MOBIMO_SOURCE_DIR) + "/models/omnirob.urdf";
  const mobimo::core::Model model = mobimo::core::buildModelFromUrdfFile(urdf);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq);
  q.tail(7) << 0, -0.3, 0, 1.9, 0, -1.2, 0;
  mw::OccupancyGrid g = randomGrid(80, 80, 0.0, 1);
  for (int x = 20; x < 60; ++x) g.set(x, 40, mw::Cell::Occupied);  // a wall at y = 2.0 .. 2.05
  const mn::Footprint f = mn::robotFootprint(model, urdf, q);
  const mn::GridChecker grid_checker(g, f, 0.0);
  mn::OctoMapChecker octo(model, urdf, g, q, 2.0);
  int agree_free = 0, octo_blocked = 0;
  for (double y = 0.9; y <= 3.1; y += 0.1) {
    const Eigen::Vector3d pose(2.0, y, 0.0);
    const bool grid_ok = grid_checker.isValid(pose);
    const bool octo_ok = octo.isValid(pose);
    if (grid_ok) {
      EXPECT_TRUE(octo_ok) << y;
      ++agree_free;
    }
    octo_blocked += !octo_ok;
    // the base (half width 0.336) overlaps the wall cells [2.0, 2.05] exactly when FCL says so
    const bool overlaps = y + 0.336 > 2.0 && y - 0.336 < 2.05;
    EXPECT_EQ(!octo_ok, overlaps) << y;
  }
  EXPECT_GT(agree_free, 5);
  EXPECT_GT(octo_blocked, 3);
}
