// URDF collision elements: shapes, origins, several shapes per link, mesh path resolution.
#include <mobimo/collision/urdf_geometry.hpp>
#include <mobimo/core/model.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace mobimo;
namespace fs = std::filesystem;

namespace {

fs::path tempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("mobimo_urdf_geometry_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

const char* kRobot = R"(<robot name="r">
  <link name="zeta"><collision><origin xyz="1 2 3" rpy="0 0 1.5707963267948966"/>
    <geometry><box size="0.1 0.2 0.3"/></geometry></collision></link>
  <joint name="j" type="fixed"><parent link="zeta"/><child link="alpha"/></joint>
  <link name="alpha">
    <collision><geometry><cylinder radius="0.05" length="0.4"/></geometry></collision>
    <collision><origin xyz="0 0 0.2"/><geometry><sphere radius="0.07"/></geometry></collision>
  </link>
  <joint name="k" type="fixed"><parent link="alpha"/><child link="bare"/></joint>
  <link name="bare"/>
</robot>)";

TEST(CollisionUrdfGeometry, ShapesAndOriginsInDocumentOrder) {
  const auto links = collision::readUrdfCollisionGeometryFromString(kRobot);
  ASSERT_EQ(links.size(), 2u);  // "bare" has no collision
  EXPECT_EQ(links[0].link, "zeta");
  EXPECT_EQ(links[1].link, "alpha");
  ASSERT_EQ(links[0].shapes.size(), 1u);
  const auto* box = std::get_if<collision::Box>(&links[0].shapes[0].shape);
  ASSERT_NE(box, nullptr);
  EXPECT_EQ(box->size, Eigen::Vector3d(0.1, 0.2, 0.3));
  const core::Transform& o = links[0].shapes[0].pose;
  EXPECT_LT((o.translation - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  EXPECT_LT((o.rotation * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-9);
  ASSERT_EQ(links[1].shapes.size(), 2u);
  const auto* cylinder = std::get_if<collision::Cylinder>(&links[1].shapes[0].shape);
  ASSERT_NE(cylinder, nullptr);
  EXPECT_DOUBLE_EQ(cylinder->radius, 0.05);
  EXPECT_DOUBLE_EQ(cylinder->length, 0.4);
  const auto* sphere = std::get_if<collision::Sphere>(&links[1].shapes[1].shape);
  ASSERT_NE(sphere, nullptr);
  EXPECT_DOUBLE_EQ(sphere->radius, 0.07);
  EXPECT_DOUBLE_EQ(links[1].shapes[1].pose.translation.z(), 0.2);
}

TEST(CollisionUrdfGeometry, MeshPathsResolveRelativeFileAndPackageUris) {
  const fs::path dir = tempDir("mesh");
  fs::create_directories(dir / "pkg" / "meshes");
  fs::create_directories(dir / "robot");
  std::ofstream(dir / "pkg" / "meshes" / "a.stl") << "solid a\nendsolid a\n";
  std::ofstream(dir / "robot" / "b.stl") << "solid b\nendsolid b\n";
  const std::string base = (dir / "robot").string();
  EXPECT_EQ(collision::resolveMeshPath("b.stl", base), (dir / "robot" / "b.stl").string());
  EXPECT_EQ(collision::resolveMeshPath("file://" + (dir / "robot" / "b.stl").string(), base),
            (dir / "robot" / "b.stl").string());
  EXPECT_EQ(collision::resolveMeshPath("package://pkg/meshes/a.stl", base),
            (dir / "pkg" / "meshes" / "a.stl").string());
  try {
    (void)collision::resolveMeshPath("package://pkg/meshes/none.stl", base);
    FAIL() << "no exception";
  } catch (const collision::GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find("package://pkg/meshes/none.stl"), std::string::npos);
  }

  // a URDF file naming a mesh: resolved against the URDF's folder; a missing one names the link
  const std::string urdf = (dir / "robot" / "r.urdf").string();
  std::ofstream(urdf) << R"(<robot name="r"><link name="hand"><collision>
      <geometry><mesh filename="b.stl" scale="2 2 2"/></geometry></collision></link></robot>)";
  const auto links = collision::readUrdfCollisionGeometry(urdf);
  ASSERT_EQ(links.size(), 1u);
  const auto* mesh = std::get_if<collision::Mesh>(&links[0].shapes[0].shape);
  ASSERT_NE(mesh, nullptr);
  EXPECT_EQ(mesh->file, (dir / "robot" / "b.stl").string());
  EXPECT_EQ(mesh->scale, Eigen::Vector3d::Constant(2.0));
  std::ofstream(urdf) << R"(<robot name="r"><link name="hand"><collision>
      <geometry><mesh filename="gone.stl"/></geometry></collision></link></robot>)";
  try {
    (void)collision::readUrdfCollisionGeometry(urdf);
    FAIL() << "no exception";
  } catch (const collision::GeometryError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("gone.stl"), std::string::npos) << what;
    EXPECT_NE(what.find("hand"), std::string::npos) << what;
    EXPECT_NE(what.find(urdf), std::string::npos) << what;
  }
}

TEST(CollisionUrdfGeometry, UnreadableUrdfThrowsModelError) {
  EXPECT_THROW((void)collision::readUrdfCollisionGeometry("/nonexistent/robot.urdf"),
               core::ModelError);
  EXPECT_THROW((void)collision::readUrdfCollisionGeometryFromString("<robot"), core::ModelError);
}

TEST(CollisionUrdfGeometry, ProjectModelsHaveCollisionShapesOnTheirLinks) {
  for (const char* name : {"nao", "omnirob"}) {
    const std::string urdf = std::string(MOBIMO_SOURCE_DIR) + "/models/" + name + ".urdf";
    if (!fs::exists(urdf)) continue;
    const auto links = collision::readUrdfCollisionGeometry(urdf);
    EXPECT_GE(links.size(), 5u) << name;
  }
}

}  // namespace
