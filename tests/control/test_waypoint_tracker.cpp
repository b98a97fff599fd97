// The tracker and the simulated base: exact SE(2) integration, noise-free convergence, arrival
// accuracy under the default noise, determinism for a seed, and the threshold logic.
#include <mobimo/control/waypoint_tracker.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace mc = mobimo::control;
namespace mw = mobimo::world;

namespace {
mw::NoiseParams noNoise() {
  mw::NoiseParams n;
  n.velocity = n.slip = n.localisation_xy = n.localisation_theta = 0.0;
  return n;
}
std::vector<Eigen::Vector3d> lShape() {
  return mc::densifyPath({{0, 0, 0}, {3, 0, 0}, {3, 2, std::numbers::pi / 2}}, 0.1, 0.1);
}
}  // namespace

TEST(SimulatedBase, ConstantTwistDrivesACircle) {
  // v = 1 m/s forward, w = 0.5 rad/s: a circle of radius 2 about (0, 2); after 2 pi s, a half turn
  const Eigen::Vector3d p = mc::integrateTwist({0, 0, 0}, {1, 0, 0.5}, 2 * std::numbers::pi);
  EXPECT_NEAR(p.x(), 0.0, 1e-12);
  EXPECT_NEAR(p.y(), 4.0, 1e-12);
  EXPECT_NEAR(std::abs(p.z()), std::numbers::pi, 1e-12);
  // many small steps give the same pose as one
  Eigen::Vector3d q(0, 0, 0);
  for (int i = 0; i < 100; ++i) q = mc::integrateTwist(q, {1, 0, 0.5}, 2 * std::numbers::pi / 100);
  EXPECT_LT((q.head<2>() - p.head<2>()).norm(), 1e-9);
}

TEST(SimulatedBase, WithoutNoiseExecutesTheCommand) {
  mc::SimulatedBase base(noNoise(), {}, {1, 2, 0.3});
  const Eigen::Vector3d executed = base.step({0.4, -0.1, 0.2}, 0.05);
  EXPECT_LT((executed - Eigen::Vector3d(0.4, -0.1, 0.2)).norm(), 1e-12);
  EXPECT_LT((base.estimate() - base.pose()).norm(), 1e-15);
}

TEST(SimulatedBase, WheelLimitCapsTheExecutedSpeed) {
  mc::SimulatedBase base(noNoise(), {}, {0, 0, 0});
  const Eigen::Vector3d executed = base.step({5.0, 0, 0}, 0.05);
  EXPECT_NEAR(executed.x(), 1.4, 1e-12);
}

TEST(SimulatedBase, LocalisationErrorHasTheConfiguredSpread) {
  mw::NoiseParams n = noNoise();
  n.localisation_xy = 0.01;
  n.localisation_theta = 0.02;
  n.localisation_tau = 0.1;
  mc::SimulatedBase base(n, {}, {0, 0, 0});
  double sx = 0, st = 0;
  const int steps = 20000;
  for (int i = 0; i < steps; ++i) {
    base.step({0, 0, 0}, 0.05);
    const Eigen::Vector3d e = base.estimate() - base.pose();
    sx += e.x() * e.x();
    st += e.z() * e.z();
  }
  EXPECT_NEAR(std::sqrt(sx / steps), 0.01, 0.001);
  EXPECT_NEAR(std::sqrt(st / steps), 0.02, 0.002);
}

TEST(WaypointTracker, NoiseFreeConvergesToTheGoal) {
  for (const bool carrot : {false, true}) {
    mc::TrackerParams params;
    params.carrot = carrot;
    mc::SimulatedBase base(noNoise(), {}, {0, 0, 0});
    const auto path = lShape();
    const mc::TrackResult r = mc::trackPath(path, base, params);
    ASSERT_TRUE(r.arrived) << carrot;
    EXPECT_LT(r.final_error_m, params.goal_lin * std::sqrt(2.0));
    EXPECT_LT(r.final_error_rad, params.goal_rot);
    // targets on the path, never beyond its corner: the robot stays on the straight pieces
    EXPECT_LT(r.max_tracking_error_m, 0.015) << carrot;
    EXPECT_LE(r.max_wheel_rim_speed, 1.4 + 1e-9);
    EXPECT_GT(r.duration_s, 5.0 / params.max_speed);  // cannot beat the speed cap
  }
}

TEST(WaypointTracker, ArrivesWithinTwoCentimetresUnderDefaultNoise) {
  double worst_m = 0, worst_rad = 0;
  for (unsigned long long seed = 1; seed <= 30; ++seed) {
    mw::NoiseParams n;  // defaults: those of the world files
    n.seed = seed;
    mc::SimulatedBase base(n, {}, {0, 0, 0});
    const mc::TrackResult r = mc::trackPath(lShape(), base, {});
    ASSERT_TRUE(r.arrived) << seed;
    worst_m = std::max(worst_m, r.final_error_m);
    worst_rad = std::max(worst_rad, r.final_error_rad);
  }
  EXPECT_LT(worst_m, 0.02);
  EXPECT_LT(worst_rad, 0.02);
}

TEST(WaypointTracker, DeterministicForASeed) {
  mw::NoiseParams n;
  n.seed = 42;
  mc::SimulatedBase a(n, {}, {0, 0, 0}), b(n, {}, {0, 0, 0});
  const auto ra = mc::trackPath(lShape(), a, {});
  const auto rb = mc::trackPath(lShape(), b, {});
  ASSERT_EQ(ra.trajectory.size(), rb.trajectory.size());
  EXPECT_EQ(ra.final_pose, rb.final_pose);
  n.seed = 43;
  mc::SimulatedBase c(n, {}, {0, 0, 0});
  EXPECT_NE(mc::trackPath(lShape(), c, {}).final_pose, ra.final_pose);
}

TEST(WaypointTracker, UpperThresholdSelectsTheTarget) {
  const std::vector<Eigen::Vector3d> wps = {{0.1, 0, 0}, {0.2, 0, 0}, {0.4, 0, 0}, {1.0, 0, 0}};
  mc::TrackerParams params;            // lin_max 0.3
  mc::WaypointTracker t(wps, params);  // a straight path: no corners
  const Eigen::Vector3d v = t.update({0, 0, 0});
  EXPECT_EQ(t.target(), 2u);  // the first with |dx| > 0.3
  EXPECT_NEAR(v.x(), params.gain_lin * 0.4, 1e-12);
  EXPECT_NEAR(v.y(), 0.0, 1e-12);
  // within the lower threshold of the target: the next target is the goal
  t.update({0.37, 0.0, 0.0});
  EXPECT_EQ(t.target(), 3u);
  // the goal needs the tight thresholds
  EXPECT_NE(t.update({0.99, 0, 0}).norm(), 0.0);
  EXPECT_FALSE(t.arrived());
  EXPECT_EQ(t.update({0.999, 0.001, 0.001}).norm(), 0.0);
  EXPECT_TRUE(t.arrived());
}

TEST(WaypointTracker, StopHookBrakes) {
  mc::SimulatedBase base(noNoise(), {}, {0, 0, 0});
  int calls = 0;
  mw::SkillHooks hooks;
  hooks.stop_requested = [&] { return ++calls > 10; };
  const mc::TrackResult r = mc::trackPath(lShape(), base, {}, hooks);
  EXPECT_TRUE(r.interrupted);
  EXPECT_FALSE(r.arrived);
  EXPECT_EQ(r.trajectory.size(), 11u);
  EXPECT_TRUE(base.wheelSpeeds().isZero());
}

TEST(WaypointTracker, CornersAreNotCut) {
  mc::TrackerParams params;
  params.stop_at_corners = false;
  mc::SimulatedBase a(noNoise(), {}, {0, 0, 0});
  const double cut = mc::trackPath(lShape(), a, params).max_tracking_error_m;
  params.stop_at_corners = true;
  mc::SimulatedBase b(noNoise(), {}, {0, 0, 0});
  const double kept = mc::trackPath(lShape(), b, params).max_tracking_error_m;
  EXPECT_GT(cut, 0.03);  // the corner counts as reached 5 cm early, then the robot turns off
  EXPECT_LT(kept, 0.015);
}
