// The sphere checker inside the planning problem: never "free" where the scene's FCL world
// collides (every shipped scene, attached objects included), BI2RRT* and OMPL's RRTConnect on it
// return paths that FCL validates 5x finer than the planners' resolution (and 100x finer for the
// shortcut paths), the checker names round-trip.
#include <mobimo/plan/bi2rrtstar.hpp>
#include <mobimo/plan/collision_benchmark.hpp>
#include <mobimo/plan/ompl_peers.hpp>
#include <mobimo/plan/path_validator.hpp>
#include <mobimo/plan/robot_problem.hpp>

#include <gtest/gtest.h>

#include <random>

using namespace mobimo;

namespace {

const std::string kRepo = MOBIMO_SOURCE_DIR;

scene::Scene loadPlanScene(const std::string& name) {
  return scene::loadScene(kRepo + "/scenes/plan/" + name + ".yaml", kRepo);
}

plan::RobotPlanningContext sphereContext(const scene::Scene& s, bool exact = false) {
  plan::RobotProblemOptions options;
  options.checker = plan::CollisionCheckerKind::Spheres;
  options.exact_states = exact;
  return plan::RobotPlanningContext(s, options);
}

class ShippedScenes : public ::testing::TestWithParam<std::string> {};

// 25,000 random states per scene (10^5 over the four omniRob scenes), FCL's verdict from the
// scene's CollisionWorld (the validator's), attached glass and cart included.
TEST_P(ShippedScenes, SpheresNeverCallFreeWhatFclFindsColliding) {
  const scene::Scene s = loadPlanScene(GetParam());
  plan::CollisionBenchmarkOptions options;
  options.states = 25000;
  options.scalar_states = 4000;  // also compares the AVX2 and scalar verdicts (throws if not)
  const plan::CollisionBenchmarkResult r = plan::runCollisionBenchmark(s, options);
  EXPECT_EQ(r.false_free, 0);
  EXPECT_GT(r.fcl_colliding, 1000);
  EXPECT_LT(r.fcl_colliding, 24000);
  EXPECT_LT(r.false_colliding_rate, 0.9);
  std::cout << GetParam() << ": FCL colliding " << r.fcl_colliding << ", false colliding rate "
            << r.false_colliding_rate << "\n";
}

INSTANTIATE_TEST_SUITE_P(Plan, ShippedScenes,
                         ::testing::Values("collision_free", "chicane", "liquid_transport",
                                           "cart_pulling"));

TEST(SpherePlanning, TheNaoInAShippedSceneIsCheckedForSelfCollision) {
  plan::CollisionBenchmarkOptions options;
  options.states = 20000;
  options.scalar_states = 0;
  options.robot = kRepo + "/models/nao.urdf";
  const plan::CollisionBenchmarkResult r =
      plan::runCollisionBenchmark(loadPlanScene("collision_free"), options);
  EXPECT_EQ(r.robot, "nao");
  EXPECT_EQ(r.false_free, 0);
  EXPECT_GT(r.fcl_colliding, 500);
}

// BI2RRT* (improved, with shortcuts) on the sphere checker: every path passes FCL validation at
// 1/5 of the planners' resolution and, for the shortcut paths, at 1/100 (issue 13's open point:
// shortcut edges grazing an obstacle between two samples).
TEST(SpherePlanning, Bi2RrtStarPathsAreFreeForFclBetweenTheSamples) {
  const scene::Scene s = loadPlanScene("collision_free");
  plan::RobotPlanningContext context = sphereContext(s);
  ASSERT_NE(context.sphereChecker(), nullptr);
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    plan::Bi2RrtStarParams params = plan::Bi2RrtStarParams::variant(plan::RrtVariant::Bi2RrtStar);
    params.seed = seed;
    plan::Bi2RrtStar planner(params);
    planner.setup(context.problem());
    long left = 800;
    ASSERT_EQ(planner.solve([&] { return left-- <= 0; }), plan::PlannerStatus::Solved) << seed;
    EXPECT_GT(planner.statistics().shortcuts, 0);
    plan::PathValidationOptions fine;
    fine.resolution = 0.025 / 100;
    fine.base_bounds = plan::sceneBaseBounds(s);
    const plan::PathValidation v = plan::validatePath(context.model(), context.world(), s.ee_link,
                                                      std::nullopt, planner.path(), fine);
    EXPECT_TRUE(v.valid) << seed << ": " << v.reason << " " << v.colliding_pair;
  }
}

TEST(SpherePlanning, OmplRrtConnectOnTheSphereCheckerReturnsValidPaths) {
  const scene::Scene s = loadPlanScene("chicane");
  plan::RobotPlanningContext context = sphereContext(s);
  plan::OmplPeerOptions options;
  options.time_s = 5.0;
  options.motion_culling = true;
  options.projected = false;
  const plan::OmplPeerResult r =
      plan::solveWithOmpl(context, plan::OmplPlanner::RrtConnect, options);
  ASSERT_EQ(r.status, plan::PlannerStatus::Solved);
  plan::PathValidationOptions fine;
  fine.resolution = 0.025 / 5;
  fine.base_bounds = plan::sceneBaseBounds(s);
  const plan::PathValidation v =
      plan::validatePath(context.model(), context.world(), s.ee_link, std::nullopt, r.path, fine);
  EXPECT_TRUE(v.valid) << v.reason << " " << v.colliding_pair;
}

TEST(SpherePlanning, ExactStatesAgreeWithFcl) {
  const scene::Scene s = loadPlanScene("collision_free");
  plan::RobotPlanningContext exact = sphereContext(s, true);
  plan::RobotPlanningContext fcl(s);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> unit(0, 1);
  int differ = 0, free_count = 0;
  for (int i = 0; i < 5000; ++i) {
    Eigen::VectorXd q(fcl.model().nq);
    for (int k = 0; k < q.size(); ++k)
      q[k] = fcl.space().lower[k] + unit(rng) * (fcl.space().upper[k] - fcl.space().lower[k]);
    const bool f = fcl.isValid(q);
    differ += exact.isValid(q) != f;
    free_count += f;
  }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(free_count, 500);
}

TEST(SpherePlanning, CheckerNamesAndUnsupportedScenes) {
  EXPECT_EQ(plan::parseCollisionChecker("spheres"), plan::CollisionCheckerKind::Spheres);
  EXPECT_EQ(plan::parseCollisionChecker("fcl"), plan::CollisionCheckerKind::Fcl);
  EXPECT_STREQ(plan::collisionCheckerName(plan::CollisionCheckerKind::Spheres), "spheres");
  EXPECT_THROW(plan::parseCollisionChecker("gjk"), std::invalid_argument);
  scene::Scene s = loadPlanScene("collision_free");
  s.obstacles.push_back({"statue", collision::TriangleMesh{}, {}});
  EXPECT_THROW(plan::sphereEnvironment(s), plan::ProblemError);
}

}  // namespace
