// scene::loadSceneWorld, which `reach stance --scene` uses (issue 13: it had a line scanner that
// made attached objects world obstacles and dropped block-style YAML): block and flow style give
// the same objects, attached objects stay attached, robot and task may be absent, and errors
// name the file and the line.
#include <mobimo/scene/scene.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace mobimo;

namespace {

class SceneFile {
 public:
  explicit SceneFile(const std::string& text) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = (std::filesystem::temp_directory_path() /
             ("mobimo_scene_world_" + std::string(info->name()) + ".yaml"))
                .string();
    std::ofstream(path_) << text;
  }
  ~SceneFile() { std::filesystem::remove(path_); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

const char* kBlock = R"(world:
  obstacles:
    - name: table
      type: box
      size: [1.0, 0.6, 0.05]
      pose:
        xyz: [1.2, 0, 0.7]
        rpy: [0, 0, 0.3]
    - name: ball
      type: sphere
      radius: 0.1
attached:
  - name: glass
    link: tcp
    type: cylinder
    radius: 0.04
    length: 0.12
)";

const char* kFlow = R"(world:
  obstacles:
    - {name: table, type: box, size: [1.0, 0.6, 0.05], pose: {xyz: [1.2, 0, 0.7], rpy: [0, 0, 0.3]}}
    - {name: ball, type: sphere, radius: 0.1}
attached:
  - {name: glass, link: tcp, type: cylinder, radius: 0.04, length: 0.12}
)";

TEST(SceneWorld, BlockAndFlowStyleGiveTheSameObjectsAndAttachedStayAttached) {
  const SceneFile block(kBlock), flow(kFlow);
  for (const SceneFile* file : {&block, &flow}) {
    const scene::Scene s = scene::loadSceneWorld(file->path());
    ASSERT_EQ(s.obstacles.size(), 2u) << file->path();
    EXPECT_EQ(s.obstacles[0].name, "table");
    EXPECT_NEAR(s.obstacles[0].pose.translation.x(), 1.2, 1e-12);
    const auto* box = std::get_if<collision::Box>(&s.obstacles[0].shape);
    ASSERT_NE(box, nullptr);
    EXPECT_DOUBLE_EQ(box->size.y(), 0.6);
    ASSERT_EQ(s.attached.size(), 1u);
    EXPECT_EQ(s.attached[0].name, "glass");
    EXPECT_EQ(s.attached[0].link, "tcp");
    EXPECT_TRUE(s.robot_path.empty());
  }
}

TEST(SceneWorld, APlanningSceneReadsWhole) {
  const std::string repo = MOBIMO_SOURCE_DIR;
  const scene::Scene s = scene::loadSceneWorld(repo + "/scenes/plan/liquid_transport.yaml", repo);
  EXPECT_EQ(s.obstacles.size(), 9u);
  ASSERT_EQ(s.attached.size(), 1u);
  EXPECT_FALSE(s.robot_path.empty());
  EXPECT_EQ(s.ee_link, "tcp");
}

TEST(SceneWorld, ErrorsNameFileAndLine) {
  const SceneFile bad(std::string(kBlock) + "    colour: red\n");
  try {
    scene::loadSceneWorld(bad.path());
    ADD_FAILURE() << "accepted an unknown key";
  } catch (const scene::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find(".yaml:18: unknown key 'colour'"), std::string::npos)
        << e.what();
  }
  const SceneFile broken("world:\n  obstacles: [\n");
  EXPECT_THROW(scene::loadSceneWorld(broken.path()), scene::SceneError);
  try {
    scene::loadSceneWorld(std::filesystem::temp_directory_path().string());
    ADD_FAILURE() << "accepted a directory";
  } catch (const scene::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory, not a scene file"), std::string::npos)
        << e.what();
  }
}

}  // namespace
