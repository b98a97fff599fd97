#pragma once
// Internal: FCL geometries built from mobimo shapes, with a bounding sphere for cheap pre-tests.
#include <mobimo/collision/shapes.hpp>

#include <fcl/fcl.h>

#include <memory>
#include <string>

namespace mobimo::collision::detail {

/// An FCL geometry and its bounding sphere in the shape frame.
struct Geometry {
  std::shared_ptr<const fcl::CollisionGeometryd> fcl;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< [m] bounding sphere centre, shape frame
  /// [m] bounding sphere radius; -infinity for geometry that can never collide (empty OctoMap)
  double radius = 0.0;
};

/// Build the FCL geometry of a shape (meshes loaded with assimp, OctoMaps read when given by file).
/// `context` names the owner in error messages ("link 'torso'"). Throws GeometryError.
Geometry buildGeometry(const Shape& shape, const std::string& context);

/// Convert a mobimo transform to FCL's isometry.
inline fcl::Transform3d toFcl(const core::Transform& t) {
  fcl::Transform3d out = fcl::Transform3d::Identity();
  out.linear() = t.rotation;
  out.translation() = t.translation;
  return out;
}

}  // namespace mobimo::collision::detail
