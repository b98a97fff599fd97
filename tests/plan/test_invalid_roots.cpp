// An invalid start or goal is reported with its cause (issue 13): which joint leaves which
// range by how much, which task coordinate leaves its bound by how much, which pair collides.
// Each expectation is worked out by hand from the scene file and the URDF.
#include <mobimo/plan/robot_problem.hpp>
#include <mobimo/scene/scene.hpp>

#include <gtest/gtest.h>

using namespace mobimo;

namespace {

const std::string kRepo = MOBIMO_SOURCE_DIR;

// liquid_transport's goal configuration with some joints changed.
std::string goalError(const std::vector<std::pair<int, double>>& changes) {
  scene::Scene s = scene::loadScene(kRepo + "/scenes/plan/liquid_transport.yaml", kRepo);
  Eigen::VectorXd goal = *s.goal.config;
  for (const auto& [joint, value] : changes) goal[joint] = value;
  s.goal.config = goal;
  try {
    plan::RobotPlanningContext context(s);
  } catch (const plan::ProblemError& e) {
    return e.what();
  }
  return "(valid)";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(InvalidRoots, TheSceneAsWrittenIsValid) {
  EXPECT_EQ(goalError({}), "(valid)");
}

TEST(InvalidRoots, AJointOutsideItsLimitIsNamedWithTheExcess) {
  // lwr_joint_2 (variable 4) limit +-2.0943 in models/omnirob.urdf
  const std::string message = goalError({{4, 2.5}});
  EXPECT_TRUE(contains(message,
                       "the goal configuration is invalid: joint 'lwr_joint_2' = 2.5 is "
                       "above its joint limit 2.094 by 0.4057"))
      << message;
}

TEST(InvalidRoots, TheBaseOutsideTheSceneBoundsIsNamedAsSuch) {
  // base_x limit +-10 in the URDF, world.bounds.max x = 6.5 in the scene
  const std::string message = goalError({{0, 7.0}});
  EXPECT_TRUE(contains(message, "joint 'base_x' = 7 is above its scene bounds 6.5 by 0.5"))
      << message;
}

TEST(InvalidRoots, ACollisionNamesBothParts) {
  // the base inside the left gate post (x 3.35..3.65, y 1.0..2.5)
  const std::string message = goalError({{0, 3.5}, {1, 1.75}});
  EXPECT_TRUE(contains(message, "collides with obstacle 'gate_left'")) << message;
  EXPECT_FALSE(contains(message, "joint '")) << message;
}

TEST(InvalidRoots, ATiltedGlassNamesTheTaskCoordinateAndTheExcess) {
  // lwr_joint_6 (variable 8) from -0.8 to -0.3 turns the tcp, and the glass on its y axis, by
  // 0.5 rad about a horizontal task axis: 0.5 - 0.1745 = 0.3255 beyond the bound
  const std::string message = goalError({{8, -0.3}});
  EXPECT_TRUE(contains(message, " = -0.5 rad exceeds its lower bound -0.1745 by 0.3255") ||
              contains(message, " = 0.5 rad exceeds its upper bound 0.1745 by 0.3255"))
      << message;
  EXPECT_TRUE(contains(message, "task coordinate roll") || contains(message, "task coordinate yaw"))
      << message;
  EXPECT_TRUE(contains(message, "(tolerance 0)")) << message;
}

}  // namespace
