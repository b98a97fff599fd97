// Shape loading: meshes through assimp (STL, OBJ, scale, errors naming the file) and OctoMaps.
#include <mobimo/collision/shapes.hpp>

#include <gtest/gtest.h>
#include <octomap/octomap.h>

#include <filesystem>
#include <fstream>

using namespace mobimo;
namespace fs = std::filesystem;

namespace {

fs::path tempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("mobimo_geometry_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// unit cube [0, 1]^3 as 12 triangles
const char* kCubeObj = R"(# cube
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
f 4 5 8
)";

TEST(CollisionGeometry, ObjMeshIsReadWithItsTrianglesAndScaled) {
  const fs::path dir = tempDir("obj");
  const std::string file = (dir / "cube.obj").string();
  std::ofstream(file) << kCubeObj;
  const collision::TriangleMesh mesh = collision::loadMesh(file, {2.0, 1.0, 0.5});
  EXPECT_EQ(mesh.triangles.size(), 12u);
  Eigen::Vector3d lo = mesh.vertices.front(), hi = mesh.vertices.front();
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  EXPECT_LT((lo - Eigen::Vector3d::Zero()).norm(), 1e-12);
  EXPECT_LT((hi - Eigen::Vector3d(2.0, 1.0, 0.5)).norm(), 1e-12);
  for (const auto& t : mesh.triangles) {
    for (int i : t) {
      EXPECT_GE(i, 0);
      EXPECT_LT(i, static_cast<int>(mesh.vertices.size()));
    }
  }
}

TEST(CollisionGeometry, BinaryStlIsRead) {
  const fs::path dir = tempDir("stl");
  const std::string file = (dir / "tri.stl").string();
  {
    std::ofstream out(file, std::ios::binary);
    char header[80] = {};
    out.write(header, 80);
    const std::uint32_t count = 1;
    out.write(reinterpret_cast<const char*>(&count), 4);
    const float data[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0};  // normal, 3 vertices
    out.write(reinterpret_cast<const char*>(data), sizeof data);
    const std::uint16_t attributes = 0;
    out.write(reinterpret_cast<const char*>(&attributes), 2);
  }
  const collision::TriangleMesh mesh = collision::loadMesh(file);
  ASSERT_EQ(mesh.triangles.size(), 1u);
  EXPECT_EQ(mesh.vertices.size(), 3u);
}

TEST(CollisionGeometry, MissingOrBadMeshFileIsNamedInTheError) {
  const fs::path dir = tempDir("bad");
  const std::string missing = (dir / "missing.stl").string();
  try {
    (void)collision::loadMesh(missing);
    FAIL() << "no exception";
  } catch (const collision::GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string bad = (dir / "bad.obj").string();
  std::ofstream(bad) << "v 0 0 0\nv 1 0 0\n";  // vertices but no faces
  try {
    (void)collision::loadMesh(bad);
    FAIL() << "no exception";
  } catch (const collision::GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
}

TEST(CollisionGeometry, OctoMapRoundTripsThroughBinaryAndFullFiles) {
  octomap::OcTree tree(0.1);
  tree.updateNode(octomap::point3d(0.05f, 0.05f, 0.05f), true);
  tree.updateNode(octomap::point3d(1.05f, 0.05f, 0.05f), true);
  tree.updateNode(octomap::point3d(0.55f, 0.05f, 0.05f), false);
  const fs::path dir = tempDir("octomap");
  ASSERT_TRUE(tree.writeBinary((dir / "map.bt").string()));
  ASSERT_TRUE(tree.write((dir / "map.ot").string()));
  for (const char* name : {"map.bt", "map.ot"}) {
    const auto read = collision::loadOctoMap((dir / name).string());
    ASSERT_TRUE(read);
    EXPECT_DOUBLE_EQ(read->getResolution(), 0.1);
    const auto* hit = read->search(1.05, 0.05, 0.05);
    ASSERT_NE(hit, nullptr) << name;
    EXPECT_TRUE(read->isNodeOccupied(hit)) << name;
    const auto* free = read->search(0.55, 0.05, 0.05);
    ASSERT_NE(free, nullptr) << name;
    EXPECT_FALSE(read->isNodeOccupied(free)) << name;
  }
  const std::string missing = (dir / "none.bt").string();
  try {
    (void)collision::loadOctoMap(missing);
    FAIL() << "no exception";
  } catch (const collision::GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string garbage = (dir / "garbage.bt").string();
  std::ofstream(garbage) << "not an octree";
  EXPECT_THROW((void)collision::loadOctoMap(garbage), collision::GeometryError);
}

TEST(CollisionGeometry, ShapeKindsHaveNames) {
  EXPECT_STREQ(collision::shapeKind(collision::Box{}), "box");
  EXPECT_STREQ(collision::shapeKind(collision::Capsule{}), "capsule");
  EXPECT_STREQ(collision::shapeKind(collision::OctoMap{}), "octomap");
}

}  // namespace
