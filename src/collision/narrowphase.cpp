#include "narrowphase.hpp"

namespace mobimo::collision::detail {

namespace {

// a libccd object on the stack, filled as fcl's GJKInitializer<S, Shape>::createGJKObject does
struct CcdObject {
  union {
    fcl::detail::ccd_box_t box;
    fcl::detail::ccd_cyl_t cylinder;
    fcl::detail::ccd_cap_t capsule;
  };
  void* object = nullptr;
  fcl::detail::GJKSupportFunction support = nullptr;
  fcl::detail::GJKCenterFunction center = nullptr;

  CcdObject(const fcl::CollisionGeometryd* g, Primitive p, const fcl::Transform3d& tf) {
    using fcl::detail::GJKInitializer;
    switch (p) {
      case Primitive::Box:
        fcl::detail::boxToGJK(*static_cast<const fcl::Boxd*>(g), tf, &box);
        object = &box;
        support = GJKInitializer<double, fcl::Boxd>::getSupportFunction();
        center = GJKInitializer<double, fcl::Boxd>::getCenterFunction();
        break;
      case Primitive::Cylinder:
        fcl::detail::cylToGJK(*static_cast<const fcl::Cylinderd*>(g), tf, &cylinder);
        object = &cylinder;
        support = GJKInitializer<double, fcl::Cylinderd>::getSupportFunction();
        center = GJKInitializer<double, fcl::Cylinderd>::getCenterFunction();
        break;
      case Primitive::Capsule:
        fcl::detail::capToGJK(*static_cast<const fcl::Capsuled*>(g), tf, &capsule);
        object = &capsule;
        support = GJKInitializer<double, fcl::Capsuled>::getSupportFunction();
        center = GJKInitializer<double, fcl::Capsuled>::getCenterFunction();
        break;
      default:
        break;
    }
  }
};

bool sphereWith(const fcl::Sphered& s, const fcl::Transform3d& ts, const fcl::CollisionGeometryd* o,
                Primitive po, const fcl::Transform3d& to) {
  switch (po) {
    case Primitive::Sphere:
      return fcl::detail::sphereSphereIntersect<double>(s, ts, *static_cast<const fcl::Sphered*>(o),
                                                        to, nullptr);
    case Primitive::Box:
      return fcl::detail::sphereBoxIntersect<double>(s, ts, *static_cast<const fcl::Boxd*>(o), to,
                                                     nullptr);
    case Primitive::Cylinder:
      return fcl::detail::sphereCylinderIntersect<double>(
          s, ts, *static_cast<const fcl::Cylinderd*>(o), to, nullptr);
    case Primitive::Capsule:
      return fcl::detail::sphereCapsuleIntersect<double>(
          s, ts, *static_cast<const fcl::Capsuled*>(o), to, nullptr);
    default:
      return false;
  }
}

}  // namespace

Primitive primitiveOf(const fcl::CollisionGeometryd& geometry) {
  switch (geometry.getNodeType()) {
    case fcl::GEOM_SPHERE:
      return Primitive::Sphere;
    case fcl::GEOM_BOX:
      return Primitive::Box;
    case fcl::GEOM_CYLINDER:
      return Primitive::Cylinder;
    case fcl::GEOM_CAPSULE:
      return Primitive::Capsule;
    default:
      return Primitive::Other;
  }
}

NarrowPhase::NarrowPhase() {
  box_contacts_.reserve(16);  // boxBox2 keeps at most 4 (maxc) contacts
  // the solver fcl::collide builds: GJKSolver_libccd with the request's tolerance
  fcl::detail::GJKSolver_libccd<double> solver;
  max_iterations_ = solver.max_collision_iterations;
  tolerance_ = request_.gjk_tolerance;
}

NarrowPhase::NarrowPhase(const NarrowPhase& other)
    : request_(other.request_),
      max_iterations_(other.max_iterations_),
      tolerance_(other.tolerance_) {
  box_contacts_.reserve(16);
}

NarrowPhase& NarrowPhase::operator=(const NarrowPhase& other) {
  request_ = other.request_;
  max_iterations_ = other.max_iterations_;
  tolerance_ = other.tolerance_;
  box_contacts_.reserve(16);
  return *this;
}

bool NarrowPhase::collide(const fcl::CollisionGeometryd* a, Primitive pa,
                          const fcl::Transform3d& ta, const fcl::CollisionGeometryd* b,
                          Primitive pb, const fcl::Transform3d& tb) {
  if (pa == Primitive::Other || pb == Primitive::Other) {
    result_.clear();
    return fcl::collide(a, ta, b, tb, request_, result_) > 0;
  }
  // fcl's specialised tests (gjk_solver_libccd-inl.h): sphere with anything, box with box
  if (pa == Primitive::Sphere)
    return sphereWith(*static_cast<const fcl::Sphered*>(a), ta, b, pb, tb);
  if (pb == Primitive::Sphere)
    return sphereWith(*static_cast<const fcl::Sphered*>(b), tb, a, pa, ta);
  if (pa == Primitive::Box && pb == Primitive::Box) {
    // boxBoxIntersect without its local contact vector
    box_contacts_.clear();
    int code = 0;
    fcl::Vector3d normal;
    double depth = 0.0;
    fcl::detail::boxBox2<double>(static_cast<const fcl::Boxd*>(a)->side, ta,
                                 static_cast<const fcl::Boxd*>(b)->side, tb, normal, &depth, &code,
                                 4, box_contacts_);
    return code != 0;
  }
  // everything else: libccd MPR, as ShapeIntersectLibccdImpl without contacts
  CcdObject oa(a, pa, ta), ob(b, pb, tb);
  return fcl::detail::GJKCollide<double>(oa.object, oa.support, oa.center, ob.object, ob.support,
                                         ob.center, max_iterations_, tolerance_, nullptr, nullptr,
                                         nullptr);
}

}  // namespace mobimo::collision::detail
