// IK solvers: convergence on random reachable targets, DLS joint-limit weighting, weighted-DLS
// identities (W = I is plain DLS, zero weight freezes a joint, null-space motion is invisible in
// the task), task masks, misuse, and a timing printout against KDL's ChainIkSolverPos_NR_JL.
#include <gtest/gtest.h>
#include <mobimo/core/ik.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <vector>

#include "test_ik_common.hpp"

namespace mobimo::core {
namespace {

using ik_test::loadLwr;
using ik_test::loadNaoRightArm;
using ik_test::LwrQuery;
using ik_test::randomConfiguration;
using ik_test::TestArm;

enum class Dim { Position3, PositionAxis5, Pose6 };

IkTask taskFor(Dim dim, const Transform& tip) {
  switch (dim) {
    case Dim::Position3:
      return IkTask::position(tip.translation);
    case Dim::PositionAxis5:
      return IkTask::positionAxis(tip.translation, tip.rotation.col(2));
    case Dim::Pose6:
      break;
  }
  return IkTask::pose(tip);
}

const char* name(Dim dim) {
  return dim == Dim::Position3 ? "3-D" : dim == Dim::PositionAxis5 ? "5-D" : "6-D";
}

enum class Solver { Exact, DlsToTolerance, DlsFixed, WeightedDls };

const char* name(Solver s) {
  switch (s) {
    case Solver::Exact:
      return "exact LM";
    case Solver::DlsToTolerance:
      return "DLS to 1mm/0.033rad";
    case Solver::DlsFixed:
      return "DLS fixed 30 it";
    case Solver::WeightedDls:
      return "weighted DLS";
  }
  return "?";
}

struct RateStats {
  double success = 0.0;
  double median_us = 0.0;
  double mean_iterations = 0.0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Random reachable targets (FK of a random q), solved from another random q; verifies the
// reported errors against an independent FK of the returned configuration.
RateStats convergenceRate(const TestArm& arm, Solver solver, Dim dim, int trials,
                          std::uint64_t seed) {
  const Chain& chain = *arm.chain;
  ChainData data(chain);
  IkWorkspace ws(chain, seed);
  std::mt19937_64 rng(seed);
  int ok = 0;
  long iterations = 0;
  std::vector<double> times;
  for (int t = 0; t < trials; ++t) {
    const Eigen::VectorXd q_goal = randomConfiguration(chain, rng);
    const Transform tip = chainForwardKinematics(chain, data, q_goal);
    const IkTask task = taskFor(dim, tip);
    Eigen::VectorXd q = randomConfiguration(chain, rng);
    ws.resetHistory();
    const auto start = std::chrono::steady_clock::now();
    IkResult r;
    switch (solver) {
      case Solver::Exact:
        r = solveExact(chain, data, ws, task, q);
        break;
      case Solver::DlsToTolerance:
        r = solveDls(chain, data, ws, task, q, DlsParams::toTolerance());
        break;
      case Solver::DlsFixed:
        r = solveDls(chain, data, ws, task, q, DlsParams::arm());
        break;
      case Solver::WeightedDls:
        r = solveWeightedDls(chain, data, ws, task, q);
        break;
    }
    times.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
            .count());
    iterations += r.iterations;
    // independent check of the result
    const Transform got = chainForwardKinematics(chain, data, q);
    const double pos = (got.translation - tip.translation).norm();
    double rot = 0.0;
    if (dim == Dim::Pose6) rot = rotationError(tip.rotation, got.rotation).norm();
    if (dim == Dim::PositionAxis5)
      rot = std::acos(std::clamp(got.rotation.col(2).dot(tip.rotation.col(2)), -1.0, 1.0));
    EXPECT_NEAR(pos, r.position_error_m, 1e-9);
    EXPECT_NEAR(rot, r.orientation_error_rad, 1e-6);
    EXPECT_TRUE(((q.array() >= chain.lowerLimits().array() - 1e-12) &&
                 (q.array() <= chain.upperLimits().array() + 1e-12))
                    .all());
    if (r.converged()) ++ok;
  }
  RateStats stats;
  stats.success = static_cast<double>(ok) / trials;
  stats.median_us = median(times);
  stats.mean_iterations = static_cast<double>(iterations) / trials;
  std::fprintf(stderr, "[ik] %-32s %-22s %s: success %6.2f%%  median %8.2f us  mean it %7.1f\n",
               chain.tipName().c_str(), name(solver), name(dim), 100.0 * stats.success,
               stats.median_us, stats.mean_iterations);
  return stats;
}

// ---------------------------------------------------------------------------------------------

TEST(IkExact, LwrRandomReachableTargets) {
  const TestArm arm = loadLwr();
  std::fprintf(stderr, "[ik] LWR model: %s\n", arm.source.c_str());
  EXPECT_GE(convergenceRate(arm, Solver::Exact, Dim::Pose6, 2000, 1).success, 0.995);
  EXPECT_GE(convergenceRate(arm, Solver::Exact, Dim::PositionAxis5, 1000, 2).success, 0.995);
  EXPECT_GE(convergenceRate(arm, Solver::Exact, Dim::Position3, 1000, 3).success, 0.995);
}

TEST(IkExact, NaoRightArmRandomReachableTargets) {
  const std::optional<TestArm> arm = loadNaoRightArm();
  ASSERT_TRUE(arm) << "models/nao.urdf is part of the repository";
  EXPECT_GE(convergenceRate(*arm, Solver::Exact, Dim::Pose6, 2000, 4).success, 0.995);
  EXPECT_GE(convergenceRate(*arm, Solver::Exact, Dim::PositionAxis5, 1000, 5).success, 0.995);
  EXPECT_GE(convergenceRate(*arm, Solver::Exact, Dim::Position3, 1000, 6).success, 0.995);
}

TEST(IkDls, LwrRandomReachableTargets) {
  const TestArm arm = loadLwr();
  // seeds are far from the targets (uniform in the limits): DLS is a local tracker, the rates
  // document how far it gets, the thresholds guard against regressions
  EXPECT_GE(convergenceRate(arm, Solver::DlsToTolerance, Dim::Position3, 300, 7).success, 0.8);
  EXPECT_GE(convergenceRate(arm, Solver::DlsToTolerance, Dim::PositionAxis5, 300, 8).success, 0.55);
  EXPECT_GE(convergenceRate(arm, Solver::DlsToTolerance, Dim::Pose6, 300, 9).success, 0.4);
  convergenceRate(arm, Solver::DlsFixed, Dim::Position3, 300, 10);
  convergenceRate(arm, Solver::DlsFixed, Dim::Pose6, 300, 11);
}

// The imitation use: the seed is the previous frame's solution, the target moved a little.
TEST(IkDls, ConvergesFromNearbySeeds) {
  std::vector<TestArm> arms;
  arms.push_back(loadLwr());
  if (std::optional<TestArm> nao = loadNaoRightArm()) arms.push_back(std::move(*nao));
  for (const TestArm& arm : arms) {
    const Chain& chain = *arm.chain;
    ChainData data(chain);
    IkWorkspace ws(chain);
    std::mt19937_64 rng(91);
    for (const Dim dim : {Dim::Position3, Dim::PositionAxis5, Dim::Pose6}) {
      int ok = 0, ok_fixed = 0;
      const int trials = 500;
      for (int t = 0; t < trials; ++t) {
        const Eigen::VectorXd q_goal = randomConfiguration(chain, rng);
        Eigen::VectorXd q_seed = q_goal;
        for (int j = 0; j < chain.dof(); ++j)
          q_seed[j] += std::uniform_real_distribution<double>(-0.1, 0.1)(rng);
        q_seed = q_seed.cwiseMax(chain.lowerLimits()).cwiseMin(chain.upperLimits());
        const IkTask task = taskFor(dim, chainForwardKinematics(chain, data, q_goal));
        Eigen::VectorXd q = q_seed;
        ws.resetHistory();
        ok += solveDls(chain, data, ws, task, q, DlsParams::toTolerance()).converged();
        q = q_seed;
        ws.resetHistory();
        ok_fixed += solveDls(chain, data, ws, task, q, DlsParams::arm()).converged();
      }
      std::fprintf(stderr,
                   "[ik] %-10s DLS from seeds within 0.1 rad, %s: to tolerance %6.2f%%, "
                   "fixed 30 it %6.2f%%\n",
                   chain.tipName().c_str(), name(dim), 100.0 * ok / trials,
                   100.0 * ok_fixed / trials);
      // lambda = 0.3 is heavy damping for the small NAO arm (Jacobian singular values ~0.1)
      const double threshold = &arm == &arms.front() ? 0.95 : 0.85;
      EXPECT_GE(ok, threshold * trials) << chain.tipName() << " " << name(dim);
    }
  }
}

TEST(IkDls, NaoRightArmRandomReachableTargets) {
  const std::optional<TestArm> arm = loadNaoRightArm();
  ASSERT_TRUE(arm) << "models/nao.urdf is part of the repository";
  EXPECT_GE(convergenceRate(*arm, Solver::DlsToTolerance, Dim::Position3, 300, 12).success, 0.6);
  EXPECT_GE(convergenceRate(*arm, Solver::DlsToTolerance, Dim::PositionAxis5, 300, 13).success,
            0.15);
  convergenceRate(*arm, Solver::DlsToTolerance, Dim::Pose6, 300, 14);
}

TEST(IkWeightedDls, LwrRandomReachableTargets) {
  const TestArm arm = loadLwr();
  EXPECT_GE(convergenceRate(arm, Solver::WeightedDls, Dim::Position3, 300, 15).success, 0.88);
  EXPECT_GE(convergenceRate(arm, Solver::WeightedDls, Dim::PositionAxis5, 300, 16).success, 0.65);
  EXPECT_GE(convergenceRate(arm, Solver::WeightedDls, Dim::Pose6, 300, 17).success, 0.48);
}

TEST(IkWeightedDls, NaoRightArmRandomReachableTargets) {
  const std::optional<TestArm> arm = loadNaoRightArm();
  ASSERT_TRUE(arm) << "models/nao.urdf is part of the repository";
  EXPECT_GE(convergenceRate(*arm, Solver::WeightedDls, Dim::Position3, 300, 18).success, 0.7);
  convergenceRate(*arm, Solver::WeightedDls, Dim::PositionAxis5, 300, 19);
}

// ---------------------------------------------------------------------------------------------

TEST(IkDls, JointLimitGradientMatchesEq210) {
  // H(q) = sum range^2 / (4 (qmax - q)(q - qmin)); dH/dq by central differences
  const double lo = -1.2, hi = 2.0;
  auto h = [&](double q) { return (hi - lo) * (hi - lo) / (4.0 * (hi - q) * (q - lo)); };
  for (double q : {-1.1, -0.5, 0.4, 1.0, 1.9}) {
    const double fd = (h(q + 1e-6) - h(q - 1e-6)) / 2e-6;
    EXPECT_NEAR(jointLimitCriterionGradient(q, lo, hi), fd, 1e-5 * std::max(1.0, std::abs(fd)));
  }
  EXPECT_DOUBLE_EQ(jointLimitCriterionGradient(0.4, lo, hi), 0.0);  // middle of the range
  EXPECT_EQ(jointLimitCriterionGradient(0.3, -INFINITY, INFINITY), 0.0);
  EXPECT_TRUE(std::isinf(jointLimitCriterionGradient(hi, lo, hi)));
}

TEST(IkDls, JointLimitWeightingKeepsJointsInsideLimits) {
  // targets that the arm reaches only with a joint beyond its limit.
  //  - tracking (the seed's use: the target moves a little per frame, 30 iterations per frame):
  //    the weighting alone, without clamping, holds every joint inside its limits;
  //  - one big jump to the target (to tolerance): clamping (default) keeps the result inside;
  //    without clamping Eq. 2.9 cannot stop a full-size step of a joint that was moving away from
  //    one limit, so it violates less often than unweighted DLS but not never (printed).
  LwrQuery lwr(21);
  auto& [arm, chain, data, ws, rng] = lwr;
  const Eigen::ArrayXd lo = chain.lowerLimits().array(), hi = chain.upperLimits().array();
  auto violation = [&](const Eigen::VectorXd& q) {
    return std::max((lo - q.array()).maxCoeff(), (q.array() - hi).maxCoeff());
  };
  const int trials = 100;
  int weighted_violations = 0, plain_violations = 0, tracking_plain_violations = 0;
  double tracking_worst = -1.0, predictive_worst = -1.0, weighted_worst = 0.0, plain_worst = 0.0;
  for (int t = 0; t < trials; ++t) {
    Eigen::VectorXd q_start = randomConfiguration(chain, rng);
    q_start = q_start.cwiseMax(chain.lowerLimits() * 0.6).cwiseMin(chain.upperLimits() * 0.6);
    Eigen::VectorXd q_goal = q_start;
    const int j = static_cast<int>(rng() % 7);
    q_goal[j] = (rng() % 2 ? 1.25 : -1.25) * chain.upperLimits()[j];

    DlsParams tracking = DlsParams::arm();
    tracking.clamp_to_limits = false;
    DlsParams tracking_plain = tracking;
    tracking_plain.joint_limit_weighting = false;
    DlsParams tracking_predictive = tracking;
    tracking_predictive.predictive_weighting = true;
    Eigen::VectorXd q = q_start, q_plain = q_start, q_predictive = q_start;
    IkWorkspace ws_predictive(chain);
    ws.resetHistory();
    double worst_plain = -1.0;
    for (int frame = 1; frame <= 60; ++frame) {
      const Eigen::VectorXd q_frame = q_start + (q_goal - q_start) * (frame / 60.0);
      const IkTask task = IkTask::pose(chainForwardKinematics(chain, data, q_frame));
      solveDls(chain, data, ws, task, q, tracking);
      tracking_worst = std::max(tracking_worst, violation(q));
      solveDls(chain, data, ws_predictive, task, q_predictive, tracking_predictive);
      predictive_worst = std::max(predictive_worst, violation(q_predictive));
      solveDls(chain, data, ws, task, q_plain, tracking_plain);
      worst_plain = std::max(worst_plain, violation(q_plain));
    }
    if (worst_plain > 0.0) ++tracking_plain_violations;

    const IkTask task = IkTask::pose(chainForwardKinematics(chain, data, q_goal));
    DlsParams clamped = DlsParams::toTolerance(300);
    ws.resetHistory();
    q = q_start;
    solveDls(chain, data, ws, task, q, clamped);
    EXPECT_LE(violation(q), 0.0);

    DlsParams weighted = clamped;
    weighted.clamp_to_limits = false;
    ws.resetHistory();
    q = q_start;
    solveDls(chain, data, ws, task, q, weighted);
    if (violation(q) > 0.0) ++weighted_violations;
    weighted_worst = std::max(weighted_worst, violation(q));

    DlsParams plain = weighted;
    plain.joint_limit_weighting = false;
    q = q_start;
    solveDls(chain, data, ws, task, q, plain);
    if (violation(q) > 0.0) ++plain_violations;
    plain_worst = std::max(plain_worst, violation(q));
  }
  std::fprintf(stderr,
               "[ik] DLS, %d targets beyond the limits, no clamping: tracking: worst violation "
               "%.4f rad (Eq. 2.9), %.4f rad (predictive), unweighted violates in %d; one jump: "
               "weighted violates in %d (worst %.3f rad), unweighted in %d (worst %.3f rad)\n",
               trials, tracking_worst, predictive_worst, tracking_plain_violations,
               weighted_violations, weighted_worst, plain_violations, plain_worst);
  EXPECT_LT(tracking_worst, 0.05);  // Eq. 2.9: a sliver after a direction reversal at most
  EXPECT_LE(predictive_worst, 0.0);
  EXPECT_GT(tracking_plain_violations, trials / 2);  // the targets really pull the joints out
  EXPECT_LT(weighted_violations, plain_violations);
}

TEST(IkDls, WeightOnlyWhileMovingTowardsALimit) {
  // Eq. 2.9 via dlsStep: a joint moving away from its limit gets weight 1 (full step)
  LwrQuery lwr;
  auto& [arm, chain, data, ws, rng] = lwr;
  Eigen::VectorXd q = Eigen::VectorXd::Constant(7, 0.3);
  q[3] = 1.9;  // J4 close to its upper limit 2.0943
  Eigen::VectorXd q_goal = q;
  q_goal[3] = 1.2;  // target pulls J4 away from the limit
  const IkTask task = IkTask::position(chainForwardKinematics(chain, data, q_goal).translation);
  Eigen::VectorXd qdot_weighted(7), qdot_plain(7);
  DlsParams plain;
  plain.joint_limit_weighting = false;
  // history: the previous |dH/dq| was larger (the joint came from closer to the limit)
  ws.previous_abs_gradient[3] = 1e9;
  dlsStep(chain, data, ws, task, q, DlsParams{}, qdot_weighted);
  dlsStep(chain, data, ws, task, q, plain, qdot_plain);
  EXPECT_NEAR(qdot_weighted[3], qdot_plain[3], 0.2 * std::abs(qdot_plain[3]) + 1e-9);
  // now the history says |dH/dq| grows: J4 is damped hard
  ws.resetHistory();
  dlsStep(chain, data, ws, task, q, DlsParams{}, qdot_weighted);
  EXPECT_LT(std::abs(qdot_weighted[3]), 0.5 * std::abs(qdot_plain[3]));
}

// ---------------------------------------------------------------------------------------------

TEST(IkWeightedDls, IdentityWeightsEqualPlainDlsStep) {
  LwrQuery lwr(31);
  auto& [arm, chain, data, ws, rng] = lwr;
  for (int t = 0; t < 50; ++t) {
    const Eigen::VectorXd q = randomConfiguration(chain, rng);
    const IkTask task =
        IkTask::pose(chainForwardKinematics(chain, data, randomConfiguration(chain, rng)));
    DlsParams dls;
    dls.joint_limit_weighting = false;  // W = I in Eq. 2.7
    Eigen::VectorXd qdot_dls(7), qdot_wdls(7);
    dlsStep(chain, data, ws, task, q, dls, qdot_dls);
    WeightedDlsParams wdls;
    wdls.joint_weights = Eigen::VectorXd::Ones(7);
    wdls.nullspace_gain = 0.0;
    wdls.max_damping = dls.damping;  // sigma / epsilon ~ 0: lambda^2 = lambda_max^2
    wdls.manipulability_threshold = 1e300;
    const WeightedDlsStepInfo info =
        weightedDlsVelocity(chain, data, ws, task, Vector6d::Zero(), q, wdls, qdot_wdls);
    EXPECT_NEAR(info.damping_squared, 0.09, 1e-12);
    EXPECT_LT((qdot_dls - qdot_wdls).norm(), 1e-12 * std::max(1.0, qdot_dls.norm()));
  }
}

TEST(IkWeightedDls, VariableDampingFollowsEq39) {
  LwrQuery lwr;
  auto& [arm, chain, data, ws, rng] = lwr;
  Eigen::VectorXd qdot(7);
  const IkTask task = IkTask::pose(Transform::identity());
  WeightedDlsParams p;
  // a regular configuration: no damping
  Eigen::VectorXd q(7);
  q << 0.3, 0.8, -0.4, 1.2, 0.5, -0.9, 0.2;
  WeightedDlsStepInfo info =
      weightedDlsVelocity(chain, data, ws, task, Vector6d::Zero(), q, p, qdot);
  if (info.manipulability >= p.manipulability_threshold) {
    EXPECT_EQ(info.damping_squared, 0.0);
  } else {
    EXPECT_GT(info.damping_squared, 0.0);
  }
  // stretched arm (J2 = J4 = J6 = 0) is singular: full damping
  q.setZero();
  info = weightedDlsVelocity(chain, data, ws, task, Vector6d::Zero(), q, p, qdot);
  EXPECT_LT(info.manipulability, 1e-9);
  EXPECT_NEAR(info.damping_squared, p.max_damping * p.max_damping, 1e-12);
  EXPECT_TRUE(qdot.allFinite());
}

TEST(IkWeightedDls, ZeroWeightFreezesAJoint) {
  LwrQuery lwr(41);
  auto& [arm, chain, data, ws, rng] = lwr;
  for (int t = 0; t < 20; ++t) {
    const int frozen = t % 7;
    WeightedDlsParams p;
    p.joint_weights = Eigen::VectorXd::Ones(7);
    p.joint_weights[frozen] = 0.0;
    p.joint_weights[(frozen + 3) % 7] = 0.5;
    Eigen::VectorXd q = randomConfiguration(chain, rng);
    const Eigen::VectorXd q0 = q;
    const IkTask task = IkTask::position(
        chainForwardKinematics(chain, data, randomConfiguration(chain, rng)).translation);
    Eigen::VectorXd qdot(7);
    weightedDlsVelocity(chain, data, ws, task, Vector6d::Zero(), q, p, qdot);
    EXPECT_EQ(qdot[frozen], 0.0);
    p.max_iterations = 50;
    solveWeightedDls(chain, data, ws, task, q, p);
    EXPECT_EQ(q[frozen], q0[frozen]);
  }
}

TEST(IkWeightedDls, NullSpaceMotionLeavesTaskVelocityUnchanged) {
  LwrQuery lwr(51);
  auto& [arm, chain, data, ws, rng] = lwr;
  int active = 0;
  for (int t = 0; t < 50; ++t) {
    // joints near their limits so that z (Eq. 3.10) is active
    Eigen::VectorXd q = randomConfiguration(chain, rng);
    q = q.cwiseSign().cwiseProduct(chain.upperLimits()) * 0.92;
    q[t % 7] *= 0.1;
    const IkTask task =
        IkTask::pose(chainForwardKinematics(chain, data, q + 0.05 * Eigen::VectorXd::Ones(7)));
    WeightedDlsParams p;
    p.max_damping = 0.0;  // undamped: J (I - J+ J) = 0 exactly
    Eigen::VectorXd weights = Eigen::VectorXd::Ones(7);
    weights[2] = 0.4;
    weights[5] = 1.7;
    p.joint_weights = weights;
    Eigen::VectorXd with_null(7), without_null(7);
    weightedDlsVelocity(chain, data, ws, task, Vector6d::Zero(), q, p, with_null);
    WeightedDlsParams no_null = p;
    no_null.nullspace_gain = 0.0;
    weightedDlsVelocity(chain, data, ws, task, Vector6d::Zero(), q, no_null, without_null);
    chainForwardKinematics(chain, data, q);
    const Matrix6Xd j = chainJacobian(chain, data);
    const Eigen::VectorXd null_motion = with_null - without_null;
    if (null_motion.norm() > 1e-6) ++active;
    EXPECT_LT((j * null_motion).norm(), 1e-9 * std::max(1.0, null_motion.norm()));
    // with W = I the null-space motion lowers the joint-limit cost: it points against z
    WeightedDlsParams unweighted = p, unweighted_no_null = no_null;
    unweighted.joint_weights.resize(0);
    unweighted_no_null.joint_weights.resize(0);
    weightedDlsVelocity(chain, data, ws, task, Vector6d::Zero(), q, unweighted, with_null);
    weightedDlsVelocity(chain, data, ws, task, Vector6d::Zero(), q, unweighted_no_null,
                        without_null);
    double zdot = 0.0;
    for (int i = 0; i < 7; ++i)
      zdot +=
          (with_null - without_null)[i] *
          jointLimitAvoidanceGradient(q[i], chain.lowerLimits()[i], chain.upperLimits()[i], 0.2);
    EXPECT_LE(zdot, 1e-12);
  }
  EXPECT_GT(active, 40);
}

TEST(IkWeightedDls, VelocityControllerTracksATrajectoryAt120Hz) {
  LwrQuery lwr;
  auto& [arm, chain, data, ws, rng] = lwr;
  Eigen::VectorXd q(7);
  q << 0.2, 0.6, -0.3, -1.3, 0.4, 0.8, 0.1;
  const Transform start = chainForwardKinematics(chain, data, q);
  const double dt = 1.0 / 120.0, radius = 0.1, omega = 2.0;
  WeightedDlsParams p;
  Eigen::VectorXd qdot(7);
  double worst = 0.0;
  for (int k = 0; k <= 360; ++k) {
    const double t = k * dt;
    IkTask task = IkTask::pose(start);
    task.target.translation +=
        radius * Eigen::Vector3d(std::sin(omega * t), 1 - std::cos(omega * t), 0);
    Vector6d xdot = Vector6d::Zero();
    xdot.head<3>() = radius * omega * Eigen::Vector3d(std::cos(omega * t), std::sin(omega * t), 0);
    const WeightedDlsStepInfo info = weightedDlsVelocity(chain, data, ws, task, xdot, q, p, qdot);
    worst = std::max(worst, info.position_error_m);
    q += dt * qdot;
  }
  std::fprintf(stderr, "[ik] 120 Hz circle tracking: worst position error %.2f mm\n", 1e3 * worst);
  EXPECT_LT(worst, 2e-3);
}

// ---------------------------------------------------------------------------------------------

TEST(IkTasks, MaskLeavesUnmaskedCoordinatesFree) {
  const TestArm arm = loadLwr();
  const Chain& chain = *arm.chain;
  ChainData data(chain);
  IkWorkspace ws(chain, 7);
  std::mt19937_64 rng(61);
  int yaw_differs = 0, converged = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    const Transform target = chainForwardKinematics(chain, data, randomConfiguration(chain, rng));
    // position + roll + pitch: rotation about the root z axis stays free
    const IkTask task = IkTask::masked(target, kTaskPosition | kTaskRoll | kTaskPitch);
    EXPECT_EQ(task.dimension(), 5);
    Eigen::VectorXd q = randomConfiguration(chain, rng);
    const IkResult r = solveExact(chain, data, ws, task, q);
    if (!r.converged()) continue;
    ++converged;
    const Transform got = chainForwardKinematics(chain, data, q);
    const Eigen::Vector3d rot = rotationError(target.rotation, got.rotation);
    EXPECT_LT((got.translation - target.translation).norm(), 1e-5);
    EXPECT_LT(std::hypot(rot.x(), rot.y()), 1e-5);
    if (std::abs(rot.z()) > 1e-3) ++yaw_differs;
  }
  EXPECT_GE(converged, trials * 99 / 100);
  EXPECT_GT(yaw_differs, converged / 2);

  // single coordinate in target axes: only the height along the target z axis matters
  const Transform target = transformFromXyzRpy({0.3, 0.2, 0.6}, {0.4, -0.2, 1.0});
  const IkTask task = IkTask::masked(target, kTaskZ, TaskAxes::Target);
  Eigen::VectorXd q = Eigen::VectorXd::Constant(7, 0.4);
  ASSERT_TRUE(solveExact(chain, data, ws, task, q).converged());
  const Transform got = chainForwardKinematics(chain, data, q);
  const Eigen::Vector3d in_target =
      target.rotation.transpose() * (got.translation - target.translation);
  EXPECT_LT(std::abs(in_target.z()), 1e-6);
  EXPECT_GT(std::hypot(in_target.x(), in_target.y()), 1e-3);
}

TEST(IkTasks, PositionAxisAlignsTheChosenTipAxis) {
  const TestArm arm = loadLwr();
  const Chain& chain = *arm.chain;
  ChainData data(chain);
  IkWorkspace ws(chain, 3);
  std::mt19937_64 rng(71);
  for (int t = 0; t < 100; ++t) {
    const Transform target = chainForwardKinematics(chain, data, randomConfiguration(chain, rng));
    // align the tip x axis with the target's x axis
    const IkTask task =
        IkTask::positionAxis(target.translation, target.rotation.col(0), Eigen::Vector3d::UnitX());
    Eigen::VectorXd q = randomConfiguration(chain, rng);
    ASSERT_TRUE(solveExact(chain, data, ws, task, q).converged());
    const Transform got = chainForwardKinematics(chain, data, q);
    EXPECT_GT(got.rotation.col(0).dot(target.rotation.col(0)), 1.0 - 1e-10);
  }
}

TEST(IkTasks, Misuse) {
  LwrQuery lwr;
  auto& [arm, chain, data, ws, rng] = lwr;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  const IkTask pose = IkTask::pose(Transform::identity());
  EXPECT_THROW(solveExact(chain, data, ws, pose, q), std::invalid_argument);
  EXPECT_THROW(solveDls(chain, data, ws, pose, q), std::invalid_argument);
  EXPECT_THROW(solveWeightedDls(chain, data, ws, pose, q), std::invalid_argument);
  q = Eigen::VectorXd::Zero(7);
  WeightedDlsParams bad;
  bad.joint_weights = Eigen::VectorXd::Ones(3);
  EXPECT_THROW(solveWeightedDls(chain, data, ws, pose, q, bad), std::invalid_argument);
  Eigen::VectorXd qdot(3);
  EXPECT_THROW(weightedDlsVelocity(chain, data, ws, pose, Vector6d::Zero(), q, {}, qdot),
               std::invalid_argument);
  EXPECT_THROW(solveExact(chain, data, ws, IkTask::masked(Transform::identity(), 0), q),
               std::invalid_argument);
  EXPECT_THROW(
      solveExact(chain, data, ws, IkTask::positionAxis({0, 0, 1}, Eigen::Vector3d::Zero()), q),
      std::invalid_argument);
  const Chain shorter(*arm.model, "lwr_link_0", "lwr_link_5");
  ChainData short_data(shorter);
  EXPECT_THROW(solveExact(shorter, short_data, ws, pose, q), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------

// 1000 random reachable 6-D targets on the LWR: every solution solveExact reports as converged
// reaches its target under KDL's FK (kdl_parser on the same URDF, an independent
// implementation) within the tolerance and lies in the limits; so does every solution KDL's
// NR_JL reports, on the same targets and seeds. (Speed is measured by `mobimo bench kinematics`.)
TEST(IkExact, SolutionsReachTheTargetsUnderKdlForwardKinematics) {
  const TestArm arm = loadLwr();
  const Chain& chain = *arm.chain;
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromString(arm.urdf, tree));
  KDL::Chain kdl_chain;
  ASSERT_TRUE(tree.getChain("lwr_link_0", "tcp", kdl_chain));
  ASSERT_EQ(static_cast<int>(kdl_chain.getNrOfJoints()), chain.dof());
  const unsigned n = kdl_chain.getNrOfJoints();
  KDL::JntArray q_min(n), q_max(n);
  for (unsigned j = 0; j < n; ++j) {
    q_min(j) = chain.lowerLimits()[j];
    q_max(j) = chain.upperLimits()[j];
  }
  KDL::ChainFkSolverPos_recursive fk(kdl_chain);
  KDL::ChainIkSolverVel_pinv ik_vel(kdl_chain);
  const double eps = 1e-6;
  KDL::ChainIkSolverPos_NR_JL kdl_ik(kdl_chain, q_min, q_max, fk, ik_vel, 100, eps);
  // KDL stops when every twist component is within eps; ours when the norms are
  const double bound = std::sqrt(3.0) * eps + 1e-12;
  const auto reaches = [&](const KDL::JntArray& q, const KDL::Frame& target) {
    for (unsigned j = 0; j < n; ++j)
      if (q(j) < q_min(j) - 1e-9 || q(j) > q_max(j) + 1e-9) return false;
    KDL::Frame reached;
    fk.JntToCart(q, reached);
    const KDL::Twist error = KDL::diff(reached, target);
    return error.vel.Norm() <= bound && error.rot.Norm() <= bound;
  };

  ChainData data(chain);
  IkWorkspace ws(chain, 99);
  ExactIkParams params;
  params.position_tolerance = eps;
  params.orientation_tolerance = eps;
  std::mt19937_64 rng(81);
  const int trials = 1000;
  int ours_ok = 0, kdl_claimed = 0;
  for (int t = 0; t < trials; ++t) {
    const Eigen::VectorXd q_goal = randomConfiguration(chain, rng);
    const Eigen::VectorXd q_seed = randomConfiguration(chain, rng);
    KDL::JntArray kq_seed(n), kq_out(n), kq_goal(n), kq_ours(n);
    for (unsigned j = 0; j < n; ++j) {
      kq_seed(j) = q_seed[j];
      kq_goal(j) = q_goal[j];
    }
    KDL::Frame target;  // the target from KDL's FK, the task from ours
    fk.JntToCart(kq_goal, target);
    Eigen::VectorXd q = q_seed;
    const IkResult r = solveExact(
        chain, data, ws, IkTask::pose(chainForwardKinematics(chain, data, q_goal)), q, params);
    if (r.converged()) {
      for (unsigned j = 0; j < n; ++j) kq_ours(j) = q[j];
      EXPECT_TRUE(reaches(kq_ours, target)) << "target " << t;
      ++ours_ok;
    }
    if (kdl_ik.CartToJnt(kq_seed, target, kq_out) >= 0) {
      ++kdl_claimed;
      EXPECT_TRUE(reaches(kq_out, target)) << "KDL, target " << t;
    }
  }
  EXPECT_GE(ours_ok, trials * 995 / 1000);
  EXPECT_GT(kdl_claimed, 0);  // the verifier saw KDL solutions too
}

}  // namespace
}  // namespace mobimo::core
