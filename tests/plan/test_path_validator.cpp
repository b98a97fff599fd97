// The validator catches a path cut through an obstacle and a bound violation.
#include <mobimo/plan/path_validator.hpp>
#include <mobimo/plan/robot_problem.hpp>

#include <gtest/gtest.h>

using namespace mobimo;

TEST(PathValidator, CatchesACollisionCut) {
  const std::string repo = MOBIMO_SOURCE_DIR;
  const scene::Scene s = scene::loadScene(repo + "/scenes/plan/collision_free.yaml", repo);
  plan::RobotPlanningContext context(s);
  // straight through the wall beside the door
  const plan::PathValidation val = plan::validatePath(
      context.model(), context.world(), s.ee_link, std::nullopt, {context.start(), context.goal()});
  EXPECT_FALSE(val.valid);
  EXPECT_EQ(val.reason, "collision");
  EXPECT_EQ(val.first_invalid_segment, 0);
  // a short free motion is valid
  Eigen::VectorXd q = context.start();
  q[0] -= 0.3;
  EXPECT_TRUE(plan::validatePath(context.model(), context.world(), s.ee_link, std::nullopt,
                                 {context.start(), q})
                  .valid);
}

TEST(PathValidator, CatchesABoundViolation) {
  const std::string repo = MOBIMO_SOURCE_DIR;
  const scene::Scene s = scene::loadScene(repo + "/scenes/plan/liquid_transport.yaml", repo);
  plan::RobotPlanningContext context(s);
  Eigen::VectorXd q = context.start();
  q[1] -= 0.2;  // base away from the shelf: the glass comes out upright
  Eigen::VectorXd tilted = q;
  tilted[8] += 0.4;  // wrist tilts the glass beyond 10 deg
  const auto ok = plan::validatePath(context.model(), context.world(), s.ee_link,
                                     context.constraint(), {context.start(), q});
  EXPECT_TRUE(ok.valid) << ok.reason;
  const auto bad = plan::validatePath(context.model(), context.world(), s.ee_link,
                                      context.constraint(), {context.start(), q, tilted});
  EXPECT_FALSE(bad.valid);
  EXPECT_EQ(bad.reason.rfind("bound", 0), 0u) << bad.reason;
  EXPECT_EQ(bad.first_invalid_segment, 1);
  EXPECT_GT(bad.max_constraint_violation, 1e-3);
}

// The default resolution is 5x finer than the planners' 0.025: a straight motion of length L is
// checked at ceil(L / 0.005) states plus its start.
TEST(PathValidator, ChecksFiveTimesFinerThanThePlanner) {
  const std::string repo = MOBIMO_SOURCE_DIR;
  const scene::Scene s = scene::loadScene(repo + "/scenes/plan/collision_free.yaml", repo);
  plan::RobotPlanningContext context(s);
  EXPECT_LE(plan::PathValidationOptions{}.resolution,
            plan::RobotProblemOptions{}.edge_resolution / 5 + 1e-12);
  Eigen::VectorXd q = context.start();
  q[0] -= 0.3;  // 0.3 m of base_x: 60 steps
  const auto v = plan::validatePath(context.model(), context.world(), s.ee_link, std::nullopt,
                                    {context.start(), q});
  ASSERT_TRUE(v.valid) << v.reason;
  EXPECT_EQ(v.states_checked, 61);
}

// The base must stay in the scene's bounds: a free motion that leaves them (joint limits are
// +-10 m, the scene's box x >= -1.5 m) is rejected only with the base bounds given.
TEST(PathValidator, KeepsTheBaseInTheSceneBounds) {
  const std::string repo = MOBIMO_SOURCE_DIR;
  scene::Scene s = scene::loadScene(repo + "/scenes/plan/collision_free.yaml", repo);
  plan::RobotPlanningContext context(s);
  Eigen::VectorXd q = context.start();
  q[0] = s.bounds_min.x() - 0.2;  // behind the start, nothing there
  plan::PathValidationOptions bounded;
  bounded.base_bounds = plan::sceneBaseBounds(s);
  const auto unbounded = plan::validatePath(context.model(), context.world(), s.ee_link,
                                            std::nullopt, {context.start(), q});
  ASSERT_TRUE(unbounded.valid) << unbounded.reason;
  const auto out = plan::validatePath(context.model(), context.world(), s.ee_link, std::nullopt,
                                      {context.start(), q}, bounded);
  EXPECT_FALSE(out.valid);
  EXPECT_EQ(out.reason, "base bounds base_x");
  // the last valid state is within one step of the bound (the check is continuous along x)
  const double travelled = (out.states_checked - 1) * bounded.resolution;
  EXPECT_NEAR(context.start()[0] - travelled, s.bounds_min.x(), bounded.resolution + 1e-9);
  // y outside its bounds too
  Eigen::VectorXd side = context.start();
  side[1] = s.bounds_max.y() + 0.1;
  EXPECT_EQ(
      plan::validatePath(context.model(), context.world(), s.ee_link, std::nullopt, {side}, bounded)
          .reason,
      "base bounds base_y");
}
