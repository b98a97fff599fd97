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
