// The shared planner harness: every variant (improved and faithful) solves toy problems and the
// collision_free scene, every returned path is valid, and solve() is resumable and anytime.
#include <mobimo/plan/bi2rrtstar.hpp>
#include <mobimo/plan/path_validator.hpp>
#include <mobimo/plan/robot_problem.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

using namespace mobimo;

namespace {

const std::vector<plan::RrtVariant> kVariants = {
    plan::RrtVariant::Rrt,       plan::RrtVariant::RrtStar,    plan::RrtVariant::InformedRrtStar,
    plan::RrtVariant::BiRrtStar, plan::RrtVariant::RrtConnect, plan::RrtVariant::Bi2RrtStar};

/// 2-D: a wall with a gap between start and goal; prismatic coordinates.
plan::PlanningProblem wallProblem() {
  plan::PlanningProblem p;
  p.space.lower = Eigen::Vector2d(0, 0);
  p.space.upper = Eigen::Vector2d(10, 10);
  p.space.prismatic = {true, true};
  p.space.wraps = {false, false};
  p.start = Eigen::Vector2d(1, 5);
  p.goal = Eigen::Vector2d(9, 5);
  p.edge_resolution = 0.005;  // the harness checks paths at this resolution
  p.is_valid = [](const Eigen::VectorXd& q) {
    return !(q[0] > 4.5 && q[0] < 5.5 && q[1] > 2.0);  // wall at x = 5, gap below y = 2
  };
  return p;
}

/// 3-D: x, y prismatic and a wrapping angle; the short way round the angle is blocked only for
/// the faithful (non-wrapping) planner's straight line, which still has a long way.
plan::PlanningProblem angleProblem() {
  plan::PlanningProblem p;
  p.space.lower = Eigen::Vector3d(-2, -2, -std::numbers::pi);
  p.space.upper = Eigen::Vector3d(2, 2, std::numbers::pi);
  p.space.prismatic = {true, true, false};
  p.space.wraps = {false, false, true};
  p.start = Eigen::Vector3d(-1.5, 0, 2.8);
  p.goal = Eigen::Vector3d(1.5, 0, -2.8);
  p.edge_resolution = 0.005;
  p.is_valid = [](const Eigen::VectorXd& q) {
    return !(std::abs(q[0]) < 0.3 && std::abs(q[1]) < 1.5);  // block in the middle
  };
  return p;
}

/// 2-D with a "constraint": stay within |y - 5| <= 0.5 (projection clamps y into the band).
plan::PlanningProblem bandProblem() {
  plan::PlanningProblem p = wallProblem();
  p.is_valid = [](const Eigen::VectorXd& q) {
    return std::abs(q[1] - 5.0) <= 0.5 && !(q[0] > 4.8 && q[0] < 5.2 && q[1] > 5.2);
  };
  p.project = [](Eigen::VectorXd& q) {
    q[1] = std::clamp(q[1], 4.6, 5.4);
    return true;
  };
  return p;
}

void expectSolvesToy(const plan::PlanningProblem& problem, plan::RrtVariant v, bool improved,
                     double seconds) {
  plan::Bi2RrtStarParams params = plan::Bi2RrtStarParams::variant(v, improved);
  params.seed = 11;
  plan::Bi2RrtStar planner(params);
  planner.setup(problem);
  const plan::PlannerStatus status = planner.solve(plan::timeLimit(seconds));
  ASSERT_EQ(status, plan::PlannerStatus::Solved) << toString(v) << (improved ? "" : " faithful");
  const auto path = planner.path();
  ASSERT_GE(path.size(), 2u);
  EXPECT_LT(problem.space.distance(path.front(), problem.start), 1e-9);
  EXPECT_LT(problem.space.distance(path.back(), problem.goal), 1e-9);
  // the faithful planner does not wrap angles: check its straight lines as such
  plan::PlanningProblem check = problem;
  if (!improved) std::fill(check.space.wraps.begin(), check.space.wraps.end(), false);
  const plan::ConfigurationSpace& space = check.space;
  EXPECT_EQ(plan::firstInvalidSegment(check, path, 0.005), -1)
      << toString(v) << (improved ? "" : " faithful");
  EXPECT_NEAR(plan::pathCost(space, path), planner.statistics().best_cost, 1e-6) << toString(v);
  EXPECT_GE(planner.statistics().best_cost, space.distance(problem.start, problem.goal) - 1e-9);
}

}  // namespace

TEST(PlannerHarness, EveryVariantSolvesTheToyProblems) {
  for (bool improved : {true, false})
    for (plan::RrtVariant v : kVariants) {
      expectSolvesToy(wallProblem(), v, improved, 0.3);
      expectSolvesToy(angleProblem(), v, improved, 0.3);
      expectSolvesToy(bandProblem(), v, improved, 0.3);
    }
}

TEST(PlannerHarness, NamesRoundTrip) {
  for (plan::RrtVariant v : kVariants) EXPECT_EQ(plan::rrtVariantFromString(toString(v)), v);
  EXPECT_FALSE(plan::rrtVariantFromString("prm").has_value());
}

TEST(PlannerHarness, InvalidRootsAreReported) {
  plan::PlanningProblem p = wallProblem();
  p.start = Eigen::Vector2d(5, 5);
  plan::Bi2RrtStar planner;
  planner.setup(p);
  EXPECT_EQ(planner.solve(plan::timeLimit(0.05)), plan::PlannerStatus::InvalidStart);
}

TEST(PlannerHarness, SolveIsResumableAndAnytime) {
  for (plan::RrtVariant v : {plan::RrtVariant::RrtStar, plan::RrtVariant::Bi2RrtStar}) {
    plan::Bi2RrtStar planner(plan::Bi2RrtStarParams::variant(v));
    planner.setup(wallProblem());
    ASSERT_EQ(planner.solve(plan::timeLimit(0.1)), plan::PlannerStatus::Solved);
    const double c1 = planner.statistics().best_cost;
    const long it1 = planner.statistics().iterations;
    ASSERT_EQ(planner.solve(plan::timeLimit(0.3)), plan::PlannerStatus::Solved);
    EXPECT_GT(planner.statistics().iterations, it1);
    EXPECT_LE(planner.statistics().best_cost, c1 + 1e-12);
    // the optimum through the gap: (1,5) -> (5,2) -> (9,5) is 10
    EXPECT_LT(planner.statistics().best_cost, 11.0) << toString(v);
    planner.clear();
    EXPECT_FALSE(planner.hasSolution());
  }
}

TEST(PlannerHarness, ShortcutsApproachTheWallOptimum) {
  // Optimum around the wall (x in (4.5, 5.5), gap below y = 2): (1,5) -> (4.5,2) -> (5.5,2) ->
  // (9,5), length 2 hypot(3.5, 3) + 1.
  const double optimum = 2 * std::hypot(3.5, 3.0) + 1.0;
  plan::Bi2RrtStarParams params = plan::Bi2RrtStarParams::variant(plan::RrtVariant::Bi2RrtStar);
  ASSERT_TRUE(params.shortcut);
  EXPECT_FALSE(plan::Bi2RrtStarParams::variant(plan::RrtVariant::Bi2RrtStar, false).shortcut);
  params.seed = 5;
  plan::Bi2RrtStar planner(params);
  const plan::PlanningProblem problem = wallProblem();
  planner.setup(problem);
  ASSERT_EQ(planner.solve(plan::timeLimit(0.3)), plan::PlannerStatus::Solved);
  const plan::PlannerStatistics& stats = planner.statistics();
  const auto path = planner.path();
  EXPECT_EQ(plan::firstInvalidSegment(problem, path, 0.005), -1);
  EXPECT_NEAR(plan::pathCost(problem.space, path), stats.best_cost, 1e-9);
  EXPECT_GT(stats.shortcuts, 0);
  EXPECT_LE(stats.best_cost, stats.tree_cost + 1e-12);
  EXPECT_GE(stats.best_cost, optimum - 1e-6);  // nothing beats the analytic optimum
  EXPECT_LT(stats.best_cost, optimum * 1.02);
  ASSERT_FALSE(stats.cost_history.empty());
  EXPECT_NEAR(stats.cost_history.back().second, stats.best_cost, 1e-12);
}

TEST(PlannerHarness, EveryVariantSolvesCollisionFreeScene) {
  const std::string repo = MOBIMO_SOURCE_DIR;
  const scene::Scene s = scene::loadScene(repo + "/scenes/plan/collision_free.yaml", repo);
  plan::RobotPlanningContext context(s);
  for (plan::RrtVariant v : kVariants) {
    plan::Bi2RrtStarParams params = plan::Bi2RrtStarParams::variant(v);
    params.seed = 3;
    plan::Bi2RrtStar planner(params);
    planner.setup(context.problem());
    ASSERT_EQ(planner.solve(plan::timeLimit(v == plan::RrtVariant::Rrt ||
                                                    v == plan::RrtVariant::RrtStar ||
                                                    v == plan::RrtVariant::InformedRrtStar
                                                ? 3.0
                                                : 1.0)),
              plan::PlannerStatus::Solved)
        << toString(v);
    const plan::PathValidation val = plan::validatePath(context.model(), context.world(), s.ee_link,
                                                        std::nullopt, planner.path());
    EXPECT_TRUE(val.valid) << toString(v) << ": " << val.reason;
  }
}

// The planner's contract on a constrained scene: its path is valid (limits, base bounds,
// collisions, task bounds) at its own edge resolution. (At the validator's default, 5x finer,
// paths of this scene may touch an obstacle between two of the planner's samples: the
// benchmark counts those as invalid_paths, docs/plan.md.)
TEST(PlannerHarness, ConstrainedSceneGivesPathsValidAtThePlannerResolution) {
  const std::string repo = MOBIMO_SOURCE_DIR;
  const scene::Scene s = scene::loadScene(repo + "/scenes/plan/liquid_transport.yaml", repo);
  plan::RobotPlanningContext context(s);
  plan::Bi2RrtStar planner(plan::Bi2RrtStarParams::variant(plan::RrtVariant::Bi2RrtStar));
  planner.setup(context.problem());
  ASSERT_EQ(planner.solve(plan::timeLimit(2.0)), plan::PlannerStatus::Solved);
  plan::PathValidationOptions at_planner_resolution;
  at_planner_resolution.resolution = context.problem().edge_resolution;
  at_planner_resolution.base_bounds = plan::sceneBaseBounds(s);
  const plan::PathValidation val =
      plan::validatePath(context.model(), context.world(), s.ee_link, context.constraint(),
                         planner.path(), at_planner_resolution);
  EXPECT_TRUE(val.valid) << val.reason;
  EXPECT_LE(val.max_constraint_violation, 1e-3);
}

namespace {

struct CountedRun {
  std::vector<Eigen::VectorXd> path;
  plan::PlannerStatistics stats;
  long counted_checks = 0;  ///< is_valid calls counted outside the planner
};

CountedRun runCounted(plan::PlanningProblem problem, const plan::Bi2RrtStarParams& params,
                      long iterations) {
  CountedRun out;
  const auto inner = problem.is_valid;
  problem.is_valid = [&out, inner](const Eigen::VectorXd& q) {
    ++out.counted_checks;
    return inner(q);
  };
  plan::Bi2RrtStar planner(params);
  planner.setup(problem);
  out.counted_checks = 0;  // the roots are checked in setup
  planner.solve([left = iterations]() mutable { return left-- <= 0; });
  out.path = planner.path();
  out.stats = planner.statistics();
  return out;
}

}  // namespace

TEST(PlannerHarness, BisectionEdgeOrderChangesNoDecision) {
  // Bisection order checks the same points as the linear order, so every edge gets the same
  // verdict and the run (same seed) builds the same trees and path; only the number of checks
  // on rejected edges differs. The planner's own check count must match an outside count.
  for (const plan::PlanningProblem& problem : {wallProblem(), angleProblem()}) {
    plan::Bi2RrtStarParams params = plan::Bi2RrtStarParams::variant(plan::RrtVariant::Bi2RrtStar);
    ASSERT_TRUE(params.bisection_edge_check);
    params.seed = 3;
    const CountedRun bisect = runCounted(problem, params, 300);
    params.bisection_edge_check = false;
    const CountedRun linear = runCounted(problem, params, 300);
    ASSERT_FALSE(bisect.path.empty());
    ASSERT_EQ(bisect.path.size(), linear.path.size());
    for (std::size_t i = 0; i < bisect.path.size(); ++i)
      EXPECT_LT((bisect.path[i] - linear.path[i]).norm(), 1e-12) << i;
    EXPECT_EQ(bisect.stats.nodes, linear.stats.nodes);
    EXPECT_EQ(bisect.stats.shortcuts, linear.stats.shortcuts);
    EXPECT_EQ(bisect.stats.validity_checks, bisect.counted_checks);
    EXPECT_EQ(linear.stats.validity_checks, linear.counted_checks);
    EXPECT_GT(bisect.stats.first_solution_checks, 0);
    EXPECT_LE(bisect.stats.first_solution_checks, bisect.stats.validity_checks);
  }
}

TEST(PlannerHarness, LongFirstSolutionStepKeepsPathsValid) {
  // Steps far longer than the obstacles (the wall is 1 wide, the gap 2 high): every edge is
  // still checked at the problem's resolution, so the path passes the harness check. (Not a
  // finer one: shortcuts converge to the wall's corners, which any discrete check can graze.)
  for (double first_step : {2.0, 20.0}) {
    plan::Bi2RrtStarParams params = plan::Bi2RrtStarParams::variant(plan::RrtVariant::Bi2RrtStar);
    params.first_solution_step = first_step;
    params.seed = 7;
    const plan::PlanningProblem problem = wallProblem();
    plan::Bi2RrtStar planner(params);
    planner.setup(problem);
    ASSERT_EQ(planner.solve(plan::timeLimit(0.2)), plan::PlannerStatus::Solved) << first_step;
    EXPECT_EQ(plan::firstInvalidSegment(problem, planner.path(), 0.005), -1) << first_step;
    EXPECT_GE(planner.statistics().best_cost, 2 * std::hypot(3.5, 3.0) + 1.0 - 1e-6);
  }
  // constrained problems keep the normal step (the projection of a long step drifts)
  plan::Bi2RrtStarParams params = plan::Bi2RrtStarParams::variant(plan::RrtVariant::Bi2RrtStar);
  params.first_solution_step = 20.0;
  const plan::PlanningProblem band = bandProblem();
  plan::Bi2RrtStar planner(params);
  planner.setup(band);
  ASSERT_EQ(planner.solve(plan::timeLimit(0.2)), plan::PlannerStatus::Solved);
  EXPECT_EQ(plan::firstInvalidSegment(band, planner.path(), 0.005), -1);
}

TEST(RobotEdgeCheck, MotionCulledEdgeCheckGivesThePointChecksVerdict) {
  // edgeValid (midpoints recursively, collision pairs culled by the swept bound) against the
  // plain loop over the same interior points with isValid, on random edges of every scene: short
  // and long, in free space and through obstacles, constrained and not.
  const std::string repo = MOBIMO_SOURCE_DIR;
  for (const char* name : {"collision_free", "liquid_transport", "cart_pulling"}) {
    const scene::Scene s = scene::loadScene(repo + "/scenes/plan/" + name + ".yaml", repo);
    plan::RobotPlanningContext context(s);
    const plan::ConfigurationSpace& space = context.space();
    std::mt19937_64 rng(2024);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    long valid_edges = 0, invalid_edges = 0, culled_checks = 0, point_checks = 0;
    for (int trial = 0; trial < 1200; ++trial) {
      // an edge from a start, goal or random state towards a random state, 0.05 .. 3 long
      Eigen::VectorXd a = trial % 3 == 0   ? context.start()
                          : trial % 3 == 1 ? context.goal()
                                           : context.start();
      if (trial % 3 == 2)
        for (int i = 0; i < space.dim(); ++i)
          a[i] = space.lower[i] + u(rng) * (space.upper[i] - space.lower[i]);
      Eigen::VectorXd target(space.dim());
      for (int i = 0; i < space.dim(); ++i)
        target[i] = space.lower[i] + u(rng) * (space.upper[i] - space.lower[i]);
      const double length = 0.05 + 2.95 * u(rng) * u(rng);
      const double d = space.distance(a, target);
      const Eigen::VectorXd b = space.interpolate(a, target, std::min(1.0, length / d));
      const int steps = static_cast<int>(std::ceil(space.distance(a, b) / 0.025));
      bool expected = true;
      for (int k = 1; k < steps && expected; ++k)
        expected = context.isValid(space.interpolate(a, b, static_cast<double>(k) / steps));
      std::int64_t checks = 0;
      EXPECT_EQ(context.edgeValid(a, b, steps, checks), expected) << name << " trial " << trial;
      EXPECT_EQ(context.world().motionRestrictionDepth(), 0u);
      (expected ? valid_edges : invalid_edges) += 1;
      if (expected) {
        culled_checks += checks;
        point_checks += std::max(0, steps - 1);
      }
    }
    std::cerr << name << ": " << valid_edges << " valid, " << invalid_edges
              << " invalid edges; on the valid ones " << culled_checks << " states checked of "
              << point_checks << "\n";
    EXPECT_GT(valid_edges, 50) << name;
    EXPECT_GT(invalid_edges, 50) << name;
    EXPECT_LE(culled_checks, point_checks) << name;
  }
}

TEST(PlannerHarness, MotionCullingChangesNoDecision) {
  // The culled edge check gives every edge the point checks' verdict, so a run with the same
  // seed and iterations builds the same trees and path, with fewer states checked.
  const std::string repo = MOBIMO_SOURCE_DIR;
  for (const char* name : {"collision_free", "liquid_transport"}) {
    const scene::Scene s = scene::loadScene(repo + "/scenes/plan/" + name + ".yaml", repo);
    plan::RobotPlanningContext context(s);
    plan::Bi2RrtStarParams params = plan::Bi2RrtStarParams::variant(plan::RrtVariant::Bi2RrtStar);
    ASSERT_TRUE(params.motion_culling);
    params.seed = 5;
    const CountedRun culled = runCounted(context.problem(), params, 400);
    params.motion_culling = false;
    const CountedRun plain = runCounted(context.problem(), params, 400);
    ASSERT_FALSE(culled.path.empty()) << name;
    ASSERT_EQ(culled.path.size(), plain.path.size()) << name;
    for (std::size_t i = 0; i < culled.path.size(); ++i)
      EXPECT_EQ(culled.path[i], plain.path[i]) << name << " waypoint " << i;
    EXPECT_EQ(culled.stats.nodes, plain.stats.nodes) << name;
    EXPECT_EQ(culled.stats.shortcuts, plain.stats.shortcuts) << name;
    EXPECT_EQ(culled.stats.best_cost, plain.stats.best_cost) << name;
    // unconstrained: free parts of edges need no checks; constrained: the same states (each
    // needs its task-bound check), only fewer collision pairs per state
    if (context.constraint())
      EXPECT_EQ(culled.stats.validity_checks, plain.stats.validity_checks) << name;
    else
      EXPECT_LT(culled.stats.validity_checks, plain.stats.validity_checks * 3 / 4) << name;
    std::cerr << name << ": " << culled.stats.validity_checks << " vs "
              << plain.stats.validity_checks << " states checked\n";
  }
}
