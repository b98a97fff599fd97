// The pour's liquid model against independent truths: the volume of a tilted cylinder below a
// plane (closed form upright and lying, a Monte Carlo count at other tilts), Torricelli draining
// time of an upside-down bottle (the ODE's closed-form solution), conservation of the liquid.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "mobimo/manip/pour_flow.hpp"

namespace {

using mobimo::manip::CylinderVessel;
using mobimo::manip::liquidSurface;
using mobimo::manip::liquidVolumeBelow;
using mobimo::manip::outflowRate;
using mobimo::manip::PourFlowParams;
using mobimo::manip::PourStream;
using mobimo::manip::tiltForHead;
constexpr double kPi = std::numbers::pi;

const CylinderVessel kBottle{0.04, 0.28};
const CylinderVessel kCup{0.04, 0.10};

TEST(PourFlow, UprightAndLyingCylindersMatchTheirClosedForms) {
  const double r = kBottle.radius, h = kBottle.height;
  for (const double z : {0.0, 0.05, 0.14, 0.28}) {
    EXPECT_NEAR(liquidVolumeBelow(kBottle, 0.0, z), kPi * r * r * z, 1e-12);
    EXPECT_NEAR(liquidVolumeBelow(kBottle, 1e-7, z), kPi * r * r * z, 1e-8);
  }
  // lying: H times the disk area below a chord d above the axis, written as the whole disk
  // minus the segment above the chord
  for (const double d : {-0.03, 0.0, 0.01, 0.035}) {
    const double above = r * r * std::acos(d / r) - d * std::sqrt(r * r - d * d);
    EXPECT_NEAR(liquidVolumeBelow(kBottle, kPi / 2, d), h * (kPi * r * r - above), 1e-10);
  }
  EXPECT_NEAR(liquidVolumeBelow(kBottle, kPi / 2, 0.0), kBottle.capacity() / 2, 1e-12);
  // upside down, the top disk at -H
  EXPECT_NEAR(liquidVolumeBelow(kBottle, kPi, -0.2), kPi * r * r * 0.08, 1e-12);
}

TEST(PourFlow, TiltedVolumeMatchesAMonteCarloCount) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double r = kBottle.radius, h = kBottle.height;
  for (const double tilt : {0.4, 1.2, 2.0}) {
    const double c = std::cos(tilt), s = std::sin(tilt);
    for (const double surface : {0.0, 0.5 * h * c, 0.02}) {
      int below = 0;
      const int n = 200000;
      for (int k = 0; k < n; ++k) {
        // uniform in the cylinder: along the axis, and across it by area
        const double along = h * u(rng);
        const double rho = r * std::sqrt(u(rng)), phi = 2 * kPi * u(rng);
        // the axis tilted towards +x: across-axis unit vectors (c, 0, -s) and (0, 1, 0)
        const double z = along * c - rho * std::cos(phi) * s;
        below += z < surface ? 1 : 0;
      }
      const double expected = kBottle.capacity() * below / n;
      EXPECT_NEAR(liquidVolumeBelow(kBottle, tilt, surface), expected, 0.01 * kBottle.capacity())
          << "tilt " << tilt << " surface " << surface;
    }
  }
}

TEST(PourFlow, SurfaceInvertsTheVolumeAndTheHeadGrowsWithTheTilt) {
  for (const double tilt : {0.0, 0.7, kPi / 2, 2.3, kPi}) {
    for (const double fill : {0.1, 0.5, 0.9}) {
      const double v = fill * kBottle.capacity();
      EXPECT_NEAR(liquidVolumeBelow(kBottle, tilt, liquidSurface(kBottle, tilt, v)), v,
                  1e-6 * kBottle.capacity());
    }
  }
  // a full bottle pours at a small tilt, an emptier one needs more
  const double full = tiltForHead(kBottle, 0.9 * kBottle.capacity(), 0.0);
  const double half = tiltForHead(kBottle, 0.5 * kBottle.capacity(), 0.0);
  EXPECT_LT(full, half);
  EXPECT_NEAR(half, kPi / 2, 1e-4);  // half full: lying, the surface through the axis
  EXPECT_EQ(outflowRate(kBottle, 0.0, 0.9 * kBottle.capacity(), {}, 0.6), 0.0);  // upright
}

TEST(PourFlow, UpsideDownBottleDrainsInTorricellisTime) {
  // dV/dt = -C a sqrt(2 g V / A): empty after T = (A / (C a)) sqrt(2 h0 / g)
  PourFlowParams p;
  p.discharge_spread = 0.0;
  p.occlusion_rate = 0.0;
  const CylinderVessel big{0.04, 1.0};  // the target takes it all
  const double h0 = 0.2, area = kPi * kBottle.radius * kBottle.radius;
  PourStream stream(kBottle, area * h0, big, 0.0, p, 3);
  const double dt = 1e-4;
  double t = 0.0;
  while (stream.sourceVolume() > 1e-12 && t < 100.0) {
    stream.step(kPi, dt);
    t += dt;
  }
  const double mouth = kPi * p.mouth_radius_m * p.mouth_radius_m;
  const double expected = area / (p.discharge * mouth) * std::sqrt(2 * h0 / p.gravity);
  EXPECT_NEAR(t, expected, 0.01 * expected);
  EXPECT_NEAR(stream.targetVolume(), area * h0, 1e-12);  // all of it arrived
}

TEST(PourFlow, LiquidIsConservedAndTheBrimSpills) {
  PourFlowParams p;
  PourStream stream(kBottle, 0.9 * kBottle.capacity(), kCup, 0.0, p, 11);
  const double total = stream.sourceVolume();
  for (int k = 0; k < 2000; ++k) stream.step(2.0, 0.01);  // 20 s tilted: more than the cup holds
  EXPECT_NEAR(stream.trueLevel(), kCup.height, 1e-12);
  EXPECT_GT(stream.spilled(), 0.0);
  EXPECT_NEAR(stream.sourceVolume() + stream.targetVolume() + stream.spilled(), total, 1e-12);
  // the true discharge coefficient lies within the stated spread
  EXPECT_NEAR(stream.trueDischarge(), p.discharge, p.discharge * p.discharge_spread + 1e-12);
}

TEST(PourFlow, TheEstimateFollowsTheTrueLevelThroughTheCameraNoise) {
  PourFlowParams p;
  p.occlusion_rate = 0.0;
  double worst = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    PourStream stream(kBottle, 0.9 * kBottle.capacity(), kCup, 0.0, p, seed);
    for (int k = 0; k < 250; ++k) stream.step(1.7, 0.01);
    worst = std::max(worst, std::abs(stream.estimatedLevel() - stream.trueLevel()));
  }
  // the camera's 4 mm noise filtered, the model's up to 20 % wrong stream corrected
  EXPECT_LT(worst, 0.012);
}

}  // namespace
