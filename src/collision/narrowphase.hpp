#pragma once
// Internal: boolean narrow phase without heap allocation. For pairs of primitives (sphere, box,
// cylinder, capsule) it runs exactly the algorithm fcl::collide runs with the default request
// (GJKSolver_libccd: the specialised sphere and box-box tests, else libccd's MPR), but with the
// libccd shape objects on the stack instead of `new` and a reused contact buffer for box-box.
// Other pairs (meshes, octrees) go through fcl::collide itself.
#include <fcl/fcl.h>

#include <vector>

namespace mobimo::collision::detail {

enum class Primitive : unsigned char { Sphere, Box, Cylinder, Capsule, Other };

/// Which primitive an FCL geometry is.
Primitive primitiveOf(const fcl::CollisionGeometryd& geometry);

/// Scratch for collision tests; one per thread.
class NarrowPhase {
 public:
  NarrowPhase();
  NarrowPhase(const NarrowPhase& other);
  NarrowPhase& operator=(const NarrowPhase& other);

  /// True when the two geometries at the given world poses intersect (same answer as
  /// fcl::collide with a default CollisionRequestd). Allocates nothing for primitive pairs.
  bool collide(const fcl::CollisionGeometryd* a, Primitive pa, const fcl::Transform3d& ta,
               const fcl::CollisionGeometryd* b, Primitive pb, const fcl::Transform3d& tb);

 private:
  fcl::CollisionRequestd request_;
  fcl::CollisionResultd result_;
  std::vector<fcl::ContactPointd> box_contacts_;
  unsigned max_iterations_ = 500;
  double tolerance_ = 1e-6;
};

}  // namespace mobimo::collision::detail
