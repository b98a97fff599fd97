#pragma once
// Collision shapes: the primitives of URDF (box, cylinder, sphere) plus capsules, triangle meshes
// (from a file read with assimp, or given in memory) and OctoMaps. Every shape is expressed in its
// own frame; the placement of that frame comes with the shape (`PlacedShape`).
#include <mobimo/core/se3.hpp>

#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace octomap {
class OcTree;
}

namespace mobimo::collision {

/// Box centred on its frame; full side lengths along x, y, z [m].
struct Box {
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
};

/// Sphere centred on its frame.
struct Sphere {
  double radius = 0.0;  ///< [m]
};

/// Cylinder centred on its frame, axis along z (as in URDF).
struct Cylinder {
  double radius = 0.0;  ///< [m]
  double length = 0.0;  ///< [m], along z
};

/// Capsule centred on its frame, axis along z: a cylinder of `length` capped by two hemispheres.
struct Capsule {
  double radius = 0.0;  ///< [m]
  double length = 0.0;  ///< [m], of the cylindrical part (total extent length + 2 radius)
};

/// Triangle mesh read from a file by assimp (STL, OBJ, DAE, PLY, ...); vertices scaled per axis.
struct Mesh {
  std::string file;                                 ///< path of the mesh file
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();  ///< per-axis scale of the vertices
};

/// Triangle mesh given in memory.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;      ///< [m], in the shape frame
  std::vector<std::array<int, 3>> triangles;  ///< vertex indices, one triple per triangle
};

/// Occupancy octree: `tree` when set, else read from `file` (.bt binary or .ot OctoMap file).
/// Occupied leaves collide; free and unknown space do not.
struct OctoMap {
  std::string file;
  std::shared_ptr<const octomap::OcTree> tree;
};

using Shape = std::variant<Box, Sphere, Cylinder, Capsule, Mesh, TriangleMesh, OctoMap>;

/// A shape and the pose of its frame: in the world for environment objects, in the link frame for
/// robot links and attached objects.
struct PlacedShape {
  Shape shape;
  core::Transform pose;
};

/// Bad geometry input: unreadable or empty mesh or OctoMap file, negative dimensions, bad
/// triangle indices. The message names the file or the shape.
class GeometryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Short human-readable kind of a shape ("box", "sphere", ...), for messages.
const char* shapeKind(const Shape& shape);

/// Read an OctoMap file (.bt binary or .ot). Throws GeometryError naming the file.
std::shared_ptr<const octomap::OcTree> loadOctoMap(const std::string& path);

/// Read a mesh file with assimp (all meshes of the scene, node transforms applied, triangulated),
/// vertices scaled by `scale`. Throws GeometryError naming the file.
TriangleMesh loadMesh(const std::string& path,
                      const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

}  // namespace mobimo::collision
