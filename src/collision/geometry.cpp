#include "geometry.hpp"

#include <mobimo/collision/shapes.hpp>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <octomap/octomap.h>
#include <assimp/Importer.hpp>

#include <cmath>
#include <filesystem>
#include <limits>

namespace mobimo::collision {

namespace {

void requirePositive(double value, const char* what, const std::string& context) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw GeometryError(context + ": " + what + " must be positive and finite (got " +
                        std::to_string(value) + ")");
  }
}

// collect the triangles of a node and its children; `transform` is the node's pose in the mesh
void collectNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& transform,
                 const Eigen::Vector3d& scale, TriangleMesh& out) {
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    const int base = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = transform * mesh.mVertices[v];
      out.vertices.emplace_back(p.x * scale.x(), p.y * scale.y(), p.z * scale.z());
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines do not collide
      out.triangles.push_back({base + static_cast<int>(face.mIndices[0]),
                               base + static_cast<int>(face.mIndices[1]),
                               base + static_cast<int>(face.mIndices[2])});
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    const aiNode& child = *node.mChildren[c];
    collectNode(scene, child, transform * child.mTransformation, scale, out);
  }
}

detail::Geometry meshGeometry(const TriangleMesh& mesh, const std::string& context) {
  if (mesh.triangles.empty()) throw GeometryError(context + ": mesh has no triangles");
  const int n = static_cast<int>(mesh.vertices.size());
  std::vector<fcl::Vector3d> points(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    for (int index : t) {
      if (index < 0 || index >= n) {
        throw GeometryError(context + ": triangle vertex index " + std::to_string(index) +
                            " out of range (mesh has " + std::to_string(n) + " vertices)");
      }
    }
    triangles.emplace_back(t[0], t[1], t[2]);
  }
  for (const auto& p : points) {
    if (!p.allFinite()) throw GeometryError(context + ": mesh vertex is not finite");
  }
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  model->beginModel(static_cast<int>(triangles.size()), n);
  model->addSubModel(points, triangles);
  model->endModel();
  model->computeLocalAABB();

  // bounding sphere: centre of the vertex box, radius to the farthest vertex
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  detail::Geometry g;
  g.center = 0.5 * (lo + hi);
  for (const auto& p : points) g.radius = std::max(g.radius, (p - g.center).norm());
  g.fcl = std::move(model);
  return g;
}

detail::Geometry octreeGeometry(std::shared_ptr<const octomap::OcTree> tree) {
  detail::Geometry g;
  auto octree = std::make_shared<fcl::OcTreed>(tree);
  octree->computeLocalAABB();
  if (tree->size() == 0) {
    g.radius = -std::numeric_limits<double>::infinity();
  } else {
    double x0, y0, z0, x1, y1, z1;
    tree->getMetricMin(x0, y0, z0);
    tree->getMetricMax(x1, y1, z1);
    const Eigen::Vector3d lo(x0, y0, z0), hi(x1, y1, z1);
    g.center = 0.5 * (lo + hi);
    g.radius = 0.5 * (hi - lo).norm() + tree->getResolution();
  }
  g.fcl = std::move(octree);
  return g;
}

}  // namespace

const char* shapeKind(const Shape& shape) {
  static constexpr const char* kNames[] = {"box",  "sphere",        "cylinder", "capsule",
                                           "mesh", "triangle mesh", "octomap"};
  return kNames[shape.index()];
}

std::shared_ptr<const octomap::OcTree> loadOctoMap(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw GeometryError("OctoMap file '" + path + "' does not exist");
  }
  std::shared_ptr<octomap::OcTree> tree;
  if (std::filesystem::path(path).extension() == ".bt") {
    tree = std::make_shared<octomap::OcTree>(0.1);
    if (!tree->readBinary(path)) {
      throw GeometryError("cannot read OctoMap file '" + path + "' (not a binary .bt octree)");
    }
  } else {
    std::unique_ptr<octomap::AbstractOcTree> any(octomap::AbstractOcTree::read(path));
    auto* octree = dynamic_cast<octomap::OcTree*>(any.get());
    if (octree == nullptr) {
      throw GeometryError("cannot read OctoMap file '" + path +
                          "' (expected an OcTree .ot or .bt)");
    }
    any.release();
    tree.reset(octree);
  }
  return tree;
}

TriangleMesh loadMesh(const std::string& path, const Eigen::Vector3d& scale) {
  if (!std::filesystem::is_regular_file(path)) {
    throw GeometryError("mesh file '" + path + "' does not exist");
  }
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw GeometryError("cannot read mesh file '" + path + "': " + importer.GetErrorString());
  }
  TriangleMesh mesh;
  // the root transform is assimp's Y-up conversion; ROS meshes are Z-up, so drop it (as RViz does)
  collectNode(*scene, *scene->mRootNode, aiMatrix4x4(), scale, mesh);
  if (mesh.triangles.empty()) throw GeometryError("mesh file '" + path + "' has no triangles");
  return mesh;
}

namespace detail {

Geometry buildGeometry(const Shape& shape, const std::string& context) {
  struct Visitor {
    const std::string& context;
    Geometry operator()(const Box& b) const {
      requirePositive(b.size.x(), "box size x", context);
      requirePositive(b.size.y(), "box size y", context);
      requirePositive(b.size.z(), "box size z", context);
      Geometry g;
      auto box = std::make_shared<fcl::Boxd>(b.size);
      box->computeLocalAABB();
      g.fcl = std::move(box);
      g.radius = 0.5 * b.size.norm();
      return g;
    }
    Geometry operator()(const Sphere& s) const {
      requirePositive(s.radius, "sphere radius", context);
      Geometry g;
      auto sphere = std::make_shared<fcl::Sphered>(s.radius);
      sphere->computeLocalAABB();
      g.fcl = std::move(sphere);
      g.radius = s.radius;
      return g;
    }
    Geometry operator()(const Cylinder& c) const {
      requirePositive(c.radius, "cylinder radius", context);
      requirePositive(c.length, "cylinder length", context);
      Geometry g;
      auto cylinder = std::make_shared<fcl::Cylinderd>(c.radius, c.length);
      cylinder->computeLocalAABB();
      g.fcl = std::move(cylinder);
      g.radius = std::hypot(c.radius, 0.5 * c.length);
      return g;
    }
    Geometry operator()(const Capsule& c) const {
      requirePositive(c.radius, "capsule radius", context);
      if (!(c.length >= 0.0) || !std::isfinite(c.length)) {
        throw GeometryError(context + ": capsule length must be >= 0 and finite");
      }
      Geometry g;
      auto capsule = std::make_shared<fcl::Capsuled>(c.radius, c.length);
      capsule->computeLocalAABB();
      g.fcl = std::move(capsule);
      g.radius = c.radius + 0.5 * c.length;
      return g;
    }
    Geometry operator()(const Mesh& m) const {
      if (!m.scale.allFinite() || (m.scale.array() == 0.0).any()) {
        throw GeometryError(context + ": mesh '" + m.file + "' has a zero or non-finite scale");
      }
      try {
        return meshGeometry(loadMesh(m.file, m.scale), context + ": mesh '" + m.file + "'");
      } catch (const GeometryError& e) {
        throw GeometryError(context + ": " + e.what());
      }
    }
    Geometry operator()(const TriangleMesh& m) const { return meshGeometry(m, context); }
    Geometry operator()(const OctoMap& o) const {
      if (o.tree) return octreeGeometry(o.tree);
      if (o.file.empty()) throw GeometryError(context + ": OctoMap has neither a tree nor a file");
      try {
        return octreeGeometry(loadOctoMap(o.file));
      } catch (const GeometryError& e) {
        throw GeometryError(context + ": " + e.what());
      }
    }
  };
  return std::visit(Visitor{context}, shape);
}

}  // namespace detail
}  // namespace mobimo::collision
