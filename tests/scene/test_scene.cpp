// Scene files: the three planning scenes parse, errors name the line.
#include <mobimo/core/kinematics.hpp>
#include <mobimo/scene/scene.hpp>

#include <gtest/gtest.h>

using namespace mobimo;

namespace {

const std::string kRepo = MOBIMO_SOURCE_DIR;

std::string errorOf(const std::string& text) {
  try {
    scene::parseScene(text, "test.yaml", kRepo, kRepo);
  } catch (const scene::SceneError& e) {
    return e.what();
  }
  return "";
}

const char* kMinimal = R"(name: t
robot: models/omnirob.urdf
task:
  ee_link: tcp
  start: {config: [0, 0, 0, 0, 0.5, 0, -1.2, 0, 0.6, 0]}
  goal: {ee_pose: {xyz: [1, 2, 0.9], rpy: [0, 0, 0]}}
)";

}  // namespace

TEST(Scene, ParsesThePlanningScenes) {
  for (const char* name : {"collision_free", "liquid_transport", "cart_pulling"}) {
    const scene::Scene s = scene::loadScene(kRepo + "/scenes/plan/" + name + ".yaml", kRepo);
    EXPECT_EQ(s.name, name);
    EXPECT_EQ(s.ee_link, "tcp");
    EXPECT_FALSE(s.obstacles.empty());
    const core::Model model = core::buildModelFromUrdfFile(s.robot_path);
    collision::CollisionWorld world = scene::buildCollisionWorld(s, model);
    ASSERT_TRUE(s.start.config.has_value());
    core::Data data(model);
    core::forwardKinematics(model, data, *s.start.config);
    world.update(data);
    EXPECT_FALSE(world.inCollision()) << name << ": start in collision";
    EXPECT_EQ(world.attachedObjectNames().size(), s.attached.size());
  }
  const scene::Scene liquid = scene::loadScene(kRepo + "/scenes/plan/liquid_transport.yaml", kRepo);
  ASSERT_TRUE(liquid.constraint.has_value());
  EXPECT_TRUE(liquid.constraint->frame_is_start);
  EXPECT_EQ(liquid.constraint->t_cc, (std::array<bool, 6>{false, false, false, true, false, true}));
  EXPECT_DOUBLE_EQ(liquid.constraint->bounds[3][0], -0.1745);
  ASSERT_EQ(liquid.attached.size(), 1u);
  EXPECT_EQ(liquid.attached[0].link, "tcp");
}

TEST(Scene, MinimalSceneAndShapes) {
  std::string text = kMinimal;
  text += R"(world:
  obstacles:
    - {name: a, type: box, size: [1, 2, 3], pose: {xyz: [1, 0, 0], rpy: [0, 0, 1]}}
    - {name: b, type: cylinder, radius: 0.1, length: 2}
    - {name: c, type: sphere, radius: 0.3}
)";
  const scene::Scene s = scene::parseScene(text, "t.yaml", kRepo, kRepo);
  ASSERT_EQ(s.obstacles.size(), 3u);
  EXPECT_TRUE(std::holds_alternative<collision::Box>(s.obstacles[0].shape));
  EXPECT_NEAR(s.obstacles[0].pose.translation.x(), 1.0, 1e-12);
  EXPECT_TRUE(std::holds_alternative<collision::Sphere>(s.obstacles[2].shape));
  ASSERT_TRUE(s.goal.ee_pose.has_value());
  EXPECT_NEAR(s.goal.ee_pose->translation.y(), 2.0, 1e-12);
  EXPECT_FALSE(s.constraint.has_value());
}

TEST(Scene, UnknownKeysAndBadValuesNameTheLine) {
  std::string text = kMinimal;
  text += "colour: red\n";
  EXPECT_NE(errorOf(text).find("test.yaml:7: unknown key 'colour'"), std::string::npos)
      << errorOf(text);
  std::string nested = kMinimal;
  nested += "world:\n  obstacles:\n    - {name: a, type: box, size: [1, 1, 1], colr: 3}\n";
  EXPECT_NE(errorOf(nested).find("test.yaml:9: unknown key 'colr'"), std::string::npos)
      << errorOf(nested);
  std::string shape = kMinimal;
  shape += "world:\n  obstacles:\n    - {name: a, type: cone, radius: 1}\n";
  EXPECT_NE(errorOf(shape).find("test.yaml:9:"), std::string::npos) << errorOf(shape);
  std::string bounds = kMinimal;
  bounds += "  constraint:\n    t_cc: [0, 0, 0, 1, 0, 1]\n    bounds: [[0, 0], [0, 0]]\n";
  EXPECT_NE(errorOf(bounds).find("test.yaml:9:"), std::string::npos) << errorOf(bounds);
  EXPECT_NE(errorOf("name: x\nrobot: models/none.urdf\n").find("test.yaml:2: file not found"),
            std::string::npos);
  EXPECT_NE(errorOf("name: [1\n").find("test.yaml:"), std::string::npos);
  // fuzz_scene: a name the file system refuses escaped as std::filesystem_error
  EXPECT_NE(errorOf("name: x\nrobot: models/" + std::string(5000, 'u') + ".urdf\n")
                .find("test.yaml:2: file not found"),
            std::string::npos);
  std::string both =
      "name: t\nrobot: models/omnirob.urdf\ntask:\n  ee_link: tcp\n"
      "  start: {config: [0], ee_pose: {xyz: [0, 0, 0]}}\n  goal: {config: [0]}\n";
  EXPECT_NE(errorOf(both).find("test.yaml:5: task.start needs exactly one"), std::string::npos)
      << errorOf(both);
}

TEST(Scene, ValidationAgainstTheModel) {
  std::string text =
      "name: t\nrobot: models/omnirob.urdf\ntask:\n  ee_link: tcp\n"
      "  start: {config: [0, 0, 0]}\n  goal: {config: [0, 0, 0]}\n";
  const scene::Scene s = scene::parseScene(text, "t.yaml", kRepo, kRepo);
  const core::Model model = core::buildModelFromUrdfFile(s.robot_path);
  EXPECT_THROW(scene::validateScene(s, model), scene::SceneError);
}
