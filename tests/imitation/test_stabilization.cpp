// Offset control (Eq. 2.11, Fig. 2.4), the support-mode FSM (Fig. 2.5) and foot retargeting
// (section 2.4.3, Eq. 2.12) on constructed inputs with known answers.
#include <mobimo/imitation/stabilization.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace im = mobimo::imitation;
using im::SupportMode;

TEST(Stabilization, ComOffsetIsTheNormalizedProjection) {
  const Eigen::Vector3d left(0, 0.05, 0), right(0, -0.05, 0);
  EXPECT_DOUBLE_EQ(im::comOffset(Eigen::Vector3d(0.02, 0.05, 0.3), left, right), 0.0);
  EXPECT_DOUBLE_EQ(im::comOffset(Eigen::Vector3d(-0.1, -0.05, 0.3), left, right), 1.0);
  EXPECT_NEAR(im::comOffset(Eigen::Vector3d(0.0, 0.0, 0.25), left, right), 0.5, 1e-15);
  EXPECT_NEAR(im::comOffset(Eigen::Vector3d(0.0, 0.025, 0.25), left, right), 0.25, 1e-15);
  EXPECT_DOUBLE_EQ(im::comOffset(Eigen::Vector3d(1, 2, 3), left, left), 0.5);  // degenerate
}

TEST(Stabilization, VelocityLimitIsANegativeQuadratic) {
  const im::OffsetControlParams p;
  EXPECT_DOUBLE_EQ(im::offsetVelocityLimit(0.5, p), p.max_velocity);
  EXPECT_DOUBLE_EQ(im::offsetVelocityLimit(0.0, p), p.min_velocity);
  EXPECT_DOUBLE_EQ(im::offsetVelocityLimit(1.0, p), p.min_velocity);
  EXPECT_LT(p.min_velocity, 0.05 * p.max_velocity);  // ~0 at the borders
  // symmetric, increasing towards 0.5, quadratic: second differences constant
  double previous = 0.0;
  for (int i = 0; i <= 50; ++i) {
    const double o = i / 100.0;
    const double v = im::offsetVelocityLimit(o, p);
    EXPECT_NEAR(v, im::offsetVelocityLimit(1.0 - o, p), 1e-12);
    if (i > 0) {
      EXPECT_GT(v, previous);
    }
    previous = v;
  }
  const double h = 0.1;
  const double d2a = im::offsetVelocityLimit(0.1, p) - 2 * im::offsetVelocityLimit(0.2, p) +
                     im::offsetVelocityLimit(0.3, p);
  const double d2b = im::offsetVelocityLimit(0.6, p) - 2 * im::offsetVelocityLimit(0.7, p) +
                     im::offsetVelocityLimit(0.8, p);
  EXPECT_NEAR(d2a, d2b, 1e-12);
  EXPECT_NEAR(d2a, -8 * (p.max_velocity - p.min_velocity) * h * h, 1e-12);
}

TEST(Stabilization, StepOffsetReachesTheBorderExactlyAndNeverOvershoots) {
  const double dt = 1.0 / 30.0;
  double o = 0.5;
  int frames = 0;
  while (o != 0.0 && frames < 1000) {
    const double next = im::stepOffset(o, 0.0, dt);
    EXPECT_LE(next, o);
    EXPECT_LE(o - next, im::offsetVelocityLimit(o) * dt + 1e-15);
    o = next;
    ++frames;
  }
  EXPECT_EQ(o, 0.0);      // exactly, so the FSM can switch
  EXPECT_GT(frames, 5);   // a smooth shift, not a jump
  EXPECT_LT(frames, 60);  // within two seconds at 30 Hz
  EXPECT_EQ(im::stepOffset(0.3, 0.3, dt), 0.3);
  EXPECT_EQ(im::stepOffset(0.3, 5.0, 100.0), 1.0);  // target clamped to [0, 1]
}

TEST(Stabilization, FsmEntersSingleSupportOnlyAtOffsetZeroOrOne) {
  using im::nextRobotSupport;
  EXPECT_EQ(nextRobotSupport(SupportMode::Double, SupportMode::Left, 0.01), SupportMode::Double);
  EXPECT_EQ(nextRobotSupport(SupportMode::Double, SupportMode::Left, 0.0), SupportMode::Left);
  EXPECT_EQ(nextRobotSupport(SupportMode::Double, SupportMode::Right, 0.0), SupportMode::Double);
  EXPECT_EQ(nextRobotSupport(SupportMode::Double, SupportMode::Right, 0.999), SupportMode::Double);
  EXPECT_EQ(nextRobotSupport(SupportMode::Double, SupportMode::Right, 1.0), SupportMode::Right);
  EXPECT_EQ(nextRobotSupport(SupportMode::Double, SupportMode::Double, 0.0), SupportMode::Double);
  EXPECT_EQ(nextRobotSupport(SupportMode::Left, SupportMode::Left, 0.0), SupportMode::Left);
  EXPECT_EQ(nextRobotSupport(SupportMode::Left, SupportMode::Double, 0.0), SupportMode::Double);
  // never directly from one single support to the other
  EXPECT_EQ(nextRobotSupport(SupportMode::Left, SupportMode::Right, 1.0), SupportMode::Double);
  EXPECT_EQ(nextRobotSupport(SupportMode::Right, SupportMode::Left, 0.0), SupportMode::Double);
  // touch-down guard
  EXPECT_EQ(nextRobotSupport(SupportMode::Left, SupportMode::Double, 0.0, false),
            SupportMode::Left);
  // early entry (ImitationParams::early_single_support): within entry_offset of the foot
  EXPECT_EQ(nextRobotSupport(SupportMode::Double, SupportMode::Left, 0.04, true, 0.05),
            SupportMode::Left);
  EXPECT_EQ(nextRobotSupport(SupportMode::Double, SupportMode::Left, 0.06, true, 0.05),
            SupportMode::Double);
  EXPECT_EQ(nextRobotSupport(SupportMode::Double, SupportMode::Right, 0.96, true, 0.05),
            SupportMode::Right);
  EXPECT_EQ(nextRobotSupport(SupportMode::Double, SupportMode::Right, 0.04, true, 0.05),
            SupportMode::Double);
  EXPECT_EQ(nextRobotSupport(SupportMode::Double, SupportMode::Double, 0.0, true, 0.05),
            SupportMode::Double);
}

TEST(Stabilization, ScriptedHumanSequenceDrivesTheRobotModes) {
  // human: double (offset 0.5), then left support; robot shifts, then balances, then returns
  const double dt = 1.0 / 30.0;
  SupportMode robot = SupportMode::Double;
  double offset = 0.5;
  std::vector<SupportMode> human(10, SupportMode::Double);
  human.resize(70, SupportMode::Left);
  human.resize(100, SupportMode::Double);
  int first_single = -1, last_single = -1;
  for (int i = 0; i < static_cast<int>(human.size()); ++i) {
    const SupportMode h = human[static_cast<size_t>(i)];
    robot = im::nextRobotSupport(robot, h, offset);
    offset = robot == SupportMode::Double ? im::stepOffset(offset, im::targetOffset(h, 0.5), dt)
                                          : (robot == SupportMode::Left ? 0.0 : 1.0);
    if (robot == SupportMode::Left) {
      if (first_single < 0) first_single = i;
      last_single = i;
      EXPECT_EQ(offset, 0.0);
    }
  }
  EXPECT_GT(first_single, 10);  // delayed by the offset shift
  EXPECT_EQ(last_single, 69);   // leaves as soon as the human does
  EXPECT_NEAR(offset, 0.5, 0.2);
}

TEST(Stabilization, DoubleSupportRetargetMeetsTheTargetOffsetWithCoplanarFeet) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector3d left(0.01 * u(rng), 0.05 + 0.01 * u(rng), -0.3 + 0.02 * u(rng));
    const Eigen::Vector3d right(0.01 * u(rng), -0.05 + 0.01 * u(rng), -0.3 + 0.02 * u(rng));
    const Eigen::Vector3d com(0.02 * u(rng), 0.03 * u(rng), -0.05 + 0.02 * u(rng));
    const double target = 0.5 + 0.5 * u(rng);
    const double current = im::comOffset(com, left, right);
    const im::FootRetarget r = im::retargetDoubleSupport(com, left, right, target);
    EXPECT_NEAR(r.offset, target, 1e-6) << trial;
    // the foot on the side the CoM moves to moved towards the CoM, the other stayed
    if (target < current) {
      EXPECT_EQ(r.right, right);
      EXPECT_LE((com - r.left).norm(), (com - left).norm() + 1e-12);
    } else {
      EXPECT_EQ(r.left, left);
      EXPECT_LE((com - r.right).norm(), (com - right).norm() + 1e-12);
    }
    // Eq. 2.12: the normal is perpendicular to the feet line, so both feet lie in one plane with
    // that normal, and the CoM is straight above the target point
    EXPECT_NEAR(r.normal.norm(), 1.0, 1e-12);
    EXPECT_NEAR(r.normal.dot(r.right - r.left), 0.0, 1e-6);
    const Eigen::Vector3d foot_point = r.left + r.offset * (r.right - r.left);
    EXPECT_NEAR((com - foot_point).normalized().dot(r.normal), 1.0, 1e-9);
  }
}

TEST(Stabilization, SingleSupportNormalPointsFromTheSupportFootToTheCom) {
  const Eigen::Vector3d left(0, 0.05, -0.3), right(0, -0.05, -0.25), com(0.01, 0.0, -0.05);
  const Eigen::Vector3d n = im::supportNormal(com, left, right, 0.0);
  EXPECT_NEAR((n - (com - left).normalized()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((im::supportNormal(com, left, right, 1.0) - (com - right).normalized()).norm(), 0.0,
              1e-12);
}

// upright_trunk: the feet are made coplanar and translated in the plane; the CoM then lies on the
// normal through the target point, the normal is unchanged and the feet keep their in-plane
// relative position (independent check: the CoM's projection along the normal onto the line).
TEST(Stabilization, TranslateDoubleSupportKeepsTheNormalAndTheFeetsRelativePosition) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d n = Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 1.0).normalized();
    const Eigen::Vector3d left(0.05 * u(rng), 0.05 + 0.02 * u(rng), -0.25 + 0.02 * u(rng));
    const Eigen::Vector3d right(0.05 * u(rng), -0.05 + 0.02 * u(rng), -0.25 + 0.02 * u(rng));
    const Eigen::Vector3d com(0.03 * u(rng), 0.03 * u(rng), 0.02 * u(rng));
    const double target = 0.5 + 0.6 * u(rng);  // includes targets outside [0, 1]
    const im::FootRetarget r = im::translateDoubleSupport(com, left, right, target, 3.0 * n);
    EXPECT_NEAR((r.normal - n).norm(), 0.0, 1e-12);
    EXPECT_NEAR((r.right - r.left).dot(n), 0.0, 1e-12);  // coplanar
    const Eigen::Vector3d before = (right - left) - (right - left).dot(n) * n;
    EXPECT_NEAR(((r.right - r.left) - before).norm(), 0.0, 1e-12);  // no foot slid
    EXPECT_NEAR(0.5 * (r.left + r.right).dot(n), 0.5 * (left + right).dot(n), 1e-12);
    // the CoM is above the clamped target point: along the normal, not off the line
    const Eigen::Vector3d point = r.left + std::clamp(target, 0.0, 1.0) * (r.right - r.left);
    const Eigen::Vector3d d = com - point;
    EXPECT_NEAR((d - d.dot(n) * n).norm(), 0.0, 1e-12);
    EXPECT_NEAR(r.offset, std::clamp(target, 0.0, 1.0), 1e-9);
  }
  EXPECT_THROW(im::translateDoubleSupport(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(),
                                          -Eigen::Vector3d::UnitY(), 0.5, Eigen::Vector3d::Zero()),
               std::invalid_argument);
}

// dynamic_stepping: one pendulum step is an exact linear-inverted-pendulum step with a constant
// zero-moment point inside the admissible interval. Checked independently: the constant ZMP that
// explains the step's end position is recovered from the closed form and must also explain its
// end velocity, and a fine RK4 integration of c_ddot = omega^2 (c - p) with that p reaches the
// same state. Over many steps the capture point converges to the goal.
TEST(Stabilization, PendulumStepKeepsTheZmpInsideAndTheCapturePointConverges) {
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double dt = 1.0 / 120.0;
  int clamped = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double omega = 5.5 + 1.0 * (u(rng) + 1.0);  // CoM heights 0.20-0.32 m
    const double lo = -0.02 + 0.01 * u(rng), hi = 0.12 + 0.02 * u(rng);
    // capture point inside the interval (the pendulum can be brought to rest): x and xi drawn
    const double x0 = 0.05 + 0.05 * u(rng), xi0 = lo + (hi - lo) * 0.5 * (u(rng) + 1.0);
    im::PendulumState s{x0, (xi0 - x0) * omega};
    const double goal = 0.05 + 0.08 * u(rng);  // sometimes outside [lo, hi]
    const double rate = trial % 2 == 0 ? 1.0 : 0.5;
    for (int k = 0; k < 600; ++k) {
      const im::PendulumState next = im::stepPendulum(s, goal, lo, hi, omega, dt, rate);
      const double ch = std::cosh(omega * dt), sh = std::sinh(omega * dt);
      const double p = (next.position - s.position * ch - s.velocity / omega * sh) / (1.0 - ch);
      EXPECT_GE(p, lo - 1e-9);
      EXPECT_LE(p, hi + 1e-9);
      EXPECT_NEAR(next.velocity, (s.position - p) * omega * sh + s.velocity * ch, 1e-9);
      if (k == 0) {
        // independent RK4 integration over the step with the recovered ZMP
        double x = s.position, v = s.velocity;
        constexpr int n = 100;
        const double h = dt / n;
        for (int i = 0; i < n; ++i) {
          const auto f = [&](double xx) { return omega * omega * (xx - p); };
          const double k1x = v, k1v = f(x);
          const double k2x = v + 0.5 * h * k1v, k2v = f(x + 0.5 * h * k1x);
          const double k3x = v + 0.5 * h * k2v, k3v = f(x + 0.5 * h * k2x);
          const double k4x = v + h * k3v, k4v = f(x + h * k3x);
          x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
          v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
        }
        EXPECT_NEAR(x, next.position, 1e-10);
        EXPECT_NEAR(v, next.velocity, 1e-9);
      }
      if (p <= lo + 1e-9 || p >= hi - 1e-9) ++clamped;
      s = next;
    }
    // a capture point that started inside the interval converges to the goal clamped into it
    const double expected = std::clamp(goal, lo, hi);
    EXPECT_NEAR(im::capturePoint(s, omega), expected, 1e-3) << "trial " << trial;
    EXPECT_NEAR(s.position, expected, 1e-3) << "trial " << trial;
  }
  EXPECT_GT(clamped, 100);  // the interval bound was active in many steps
  // a capture point outside the interval cannot be caught: the ZMP stays at the bound and the
  // pendulum diverges (what the lift-off gate of the pipeline avoids)
  im::PendulumState out{0.0, 1.0};  // xi = 0.0 + 1 / 6 beyond hi = 0.1
  for (int k = 0; k < 60; ++k) out = im::stepPendulum(out, 0.05, -0.02, 0.1, 6.0, dt);
  EXPECT_GT(out.position, 0.3);
  EXPECT_NEAR(im::cartTableZmp(0.1, 0.5, 2.0), 0.1 - 0.5 / 4.0, 1e-15);
  EXPECT_THROW(im::stepPendulum({}, 0.0, 0.0, 0.1, 0.0, dt), std::invalid_argument);
  EXPECT_THROW(im::stepPendulum({}, 0.0, 0.1, 0.0, 6.0, dt), std::invalid_argument);
  EXPECT_THROW(im::stepPendulum({}, 0.0, 0.0, 0.1, 6.0, dt, 0.0), std::invalid_argument);
}

// The reach of a shrunk rectangle along a direction, against a brute-force inside test.
TEST(Stabilization, ShrunkRectangleReachMatchesTheInsideTest) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    const double hx = 0.02 + 0.05 * u(rng), hy = 0.01 + 0.03 * u(rng), margin = 0.012 * u(rng);
    const double angle = 2.0 * M_PI * u(rng);
    const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
    const double r = im::shrunkRectangleReach(hx, hy, margin, d);
    const auto inside = [&](double t) {
      const Eigen::Vector2d p = t * d;
      return std::abs(p.x()) <= hx - margin + 1e-12 && std::abs(p.y()) <= hy - margin + 1e-12;
    };
    if (margin >= std::min(hx, hy)) {
      EXPECT_EQ(r, 0.0);
      continue;
    }
    EXPECT_TRUE(inside(r * (1.0 - 1e-9)));
    EXPECT_FALSE(inside(r * (1.0 + 1e-6) + 1e-9));
  }
  EXPECT_NEAR(im::shrunkRectangleReach(0.05, 0.0265, 0.01, Eigen::Vector2d(0, 1)), 0.0165, 1e-15);
  EXPECT_EQ(im::shrunkRectangleReach(0.05, 0.01, 0.01, Eigen::Vector2d(1, 0)), 0.0);
}
