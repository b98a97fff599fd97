// First-order retraction brings random configurations inside the task bounds (checked by a Chain).
#include <mobimo/core/chain.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/plan/retraction.hpp>

#include <gtest/gtest.h>

#include <random>

using namespace mobimo;

namespace {

struct Fixture {
  core::Model model =
      core::buildModelFromUrdfFile(std::string(MOBIMO_SOURCE_DIR) + "/models/omnirob.urdf");
  Eigen::VectorXd start =
      (Eigen::VectorXd(10) << 0, 0, 0, 0, 0.8, 0, -1.6, 0, -0.8, 1.5707963).finished();
  plan::TaskConstraint constraint(const std::array<bool, 6>& t_cc, const core::Vector6d& lo,
                                  const core::Vector6d& hi) {
    core::Data data(model);
    core::forwardKinematics(model, data, start);
    plan::TaskConstraint c;
    c.frame = core::framePose(model, data, model.frameIndex("tcp"));
    c.t_cc = t_cc;
    c.lower = lo;
    c.upper = hi;
    return c;
  }
};

void runRetraction(bool improved, const std::array<bool, 6>& t_cc, const core::Vector6d& bound,
                   double min_success) {
  Fixture f;
  const plan::TaskConstraint c = f.constraint(t_cc, -bound, bound);
  plan::RetractionParams params;
  params.improved = improved;
  plan::FirstOrderRetraction retraction(f.model, f.model.frameIndex("tcp"), c, params);
  const core::Chain chain(f.model, "world", "tcp");
  core::ChainData cd(chain);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 0.3);
  int converged = 0;
  const int trials = 100;
  for (int t = 0; t < trials; ++t) {
    Eigen::VectorXd q = f.start;
    for (int k = 0; k < 10; ++k) q[k] += g(rng);
    q = f.model.clampToLimits(q);
    if (retraction.project(q) != plan::RetractionStatus::Converged) continue;
    ++converged;
    // independent check: chain FK, displacement within the bounds (+ the stop tolerance)
    const core::Vector6d dx =
        plan::taskDisplacement(c.frame, core::chainForwardKinematics(chain, cd, chain.gather(q)));
    for (int i = 0; i < 6; ++i) {
      if (!t_cc[static_cast<std::size_t>(i)]) continue;
      EXPECT_LE(std::abs(dx[i]), bound[i] + 1.01e-4) << "coordinate " << i;
    }
    if (improved)
      for (int k = 3; k < 10; ++k) {
        EXPECT_GE(q[k], f.model.lower_limits[k] - 1e-12);
        EXPECT_LE(q[k], f.model.upper_limits[k] + 1e-12);
      }
  }
  EXPECT_GE(converged, static_cast<int>(min_success * trials));
}

}  // namespace

TEST(TaskConstraint, DeadZoneError) {
  plan::TaskConstraint c;
  c.t_cc = {false, false, false, true, false, true};
  c.lower << 0, 0, 0, -0.1, 0, -0.2;
  c.upper << 0, 0, 0, 0.1, 0, 0.2;
  core::Vector6d dx;
  dx << 5, 5, 5, 0.05, 3, 0.3;
  const core::Vector6d e = plan::boundedError(c, dx);
  EXPECT_EQ(e[0], 0.0);
  EXPECT_EQ(e[3], 0.0);  // inside: dead zone (Eq. 5.12)
  EXPECT_EQ(e[5], 0.3);  // outside: the full displacement
  const core::Vector6d n = plan::nearestBoundError(c, dx, 0.01);
  EXPECT_NEAR(n[5], 0.3 - 0.19, 1e-12);  // to the nearest bound, 0.01 inside
  EXPECT_NEAR(plan::constraintViolation(c, dx), 0.1, 1e-12);
}

TEST(Retraction, TaskJacobianMatchesFiniteDifferences) {
  Fixture f;
  core::Vector6d b = core::Vector6d::Constant(0.1);
  plan::FirstOrderRetraction r(f.model, f.model.frameIndex("tcp"),
                               f.constraint({true, true, true, true, true, true}, -b, b));
  Eigen::VectorXd q = f.start;
  q[4] += 0.2, q[9] += 0.3, q[2] += 0.4;
  const Eigen::MatrixXd j = r.taskJacobian(q);
  const double h = 1e-6;
  for (int k = 0; k < 10; ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp[k] += h, qm[k] -= h;
    const core::Vector6d fd = (r.displacement(qp) - r.displacement(qm)) / (2 * h);
    EXPECT_LT((fd - j.col(k)).norm(), 1e-5) << "column " << k;
  }
}

TEST(Retraction, ImprovedBringsConfigsInsideTheBounds) {
  core::Vector6d b;
  b << 0, 0, 0, 0.1745, 0, 0.1745;
  runRetraction(true, {false, false, false, true, false, true}, b, 0.9);
  core::Vector6d cart;
  cart << 0.03, 0, 0, 0, 0.5236, 0.0873;
  runRetraction(true, {true, false, false, false, true, true}, cart, 0.9);
}

TEST(Retraction, FaithfulBringsConfigsInsideTheBounds) {
  core::Vector6d b;
  b << 0, 0, 0, 0.1745, 0, 0.1745;
  runRetraction(false, {false, false, false, true, false, true}, b, 0.8);
}
