#include <mobimo/collision/collision_world.hpp>
#include <mobimo/core/kinematics.hpp>

#include "geometry.hpp"
#include "narrowphase.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>

namespace mobimo::collision {

namespace {

enum class Kind { Link, Attached, Object };

struct EntityShape {
  detail::Geometry geometry;
  core::Transform pose;      ///< in the link frame (Link, Attached) or in the world (Object)
  core::Transform relative;  ///< Object: pose in the frame of the first shape (setObjectPose)
};

/// A named owner of shapes: a robot link, an attached object or an environment object.
struct Entity {
  std::string name;
  Kind kind = Kind::Link;
  int frame = -1;  ///< link frame (Link, Attached)
  int body = -1;   ///< body carrying it; -1 for environment objects
  std::vector<EntityShape> shapes;
};

/// One shape in the flat arrays the queries run over.
struct Item {
  const fcl::CollisionGeometryd* geometry = nullptr;  ///< owned by the entity's shape
  int entity = 0;
  int body = -1;          ///< -1: static, `local` is the world pose
  core::Transform local;  ///< shape pose in the body frame (or world when static)
  /// world pose; for moving items valid only when world_epoch equals the world's pose epoch
  fcl::Transform3d world = fcl::Transform3d::Identity();
  std::uint64_t world_epoch = 0;
  Eigen::Vector3d center_local = Eigen::Vector3d::Zero();  ///< bounding sphere, shape frame
  Eigen::Vector3d center_body = Eigen::Vector3d::Zero();   ///< bounding sphere, body frame
  /// moving items: current after update(), except under a motion restriction, where it is
  /// computed on first use (center_epoch, ensureCenter)
  Eigen::Vector3d center_world = Eigen::Vector3d::Zero();
  std::uint64_t center_epoch = 0;
  double radius = 0.0;
  /// static items only: world AABB of the shape (padded), for the sphere-box broad phase
  Eigen::Vector3d box_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_max = Eigen::Vector3d::Zero();
  detail::Primitive primitive = detail::Primitive::Other;
};

struct IndexPair {
  int a = 0, b = 0;
};

/// A body's joint as the motion bounds see it.
struct BodyJoint {
  int parent = -1;    ///< -1 for the root body
  int variable = -1;  ///< -1: no joint (root)
  double multiplier = 1.0;
  bool prismatic = false;
  /// [m] bound of the distance of the body's origin from its parent's origin over the joint
  /// range: |placement translation| plus the prismatic travel
  double offset_bound = 0.0;
  int depth = 0;  ///< 0 for the root body
  /// the joint axis in the parent body's frame (a point on it, unit direction)
  Eigen::Vector3d axis_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_direction = Eigen::Vector3d::UnitZ();
};

/// True when a shape (pose in a body frame) is unchanged as a set by any rotation about the line
/// (point, unit direction) in that frame: a sphere centred on it, a cylinder or capsule along it.
bool symmetricAbout(detail::Primitive primitive, const core::Transform& shape,
                    const Eigen::Vector3d& point, const Eigen::Vector3d& direction) {
  constexpr double tol = 1e-9;
  const Eigen::Vector3d offset = shape.translation - point;
  const bool centred = (offset - offset.dot(direction) * direction).norm() < tol;
  switch (primitive) {
    case detail::Primitive::Sphere:
      return centred;
    case detail::Primitive::Cylinder:
    case detail::Primitive::Capsule:
      return centred && shape.rotation.col(2).cross(direction).norm() < tol;
    case detail::Primitive::Box:
    case detail::Primitive::Other:
      return false;
  }
  return false;
}

/// Stand-in for unbounded prismatic travel in the motion bounds (never culls, stays finite).
constexpr double kUnboundedTravel = 1e9;

/// One level of nested motion restrictions: ranges of `restricted` (indices into env_pairs,
/// then into self_pairs).
struct RestrictionLevel {
  std::size_t env_begin = 0, env_end = 0, self_begin = 0, self_end = 0;
};

using NamePair = std::pair<std::string, std::string>;

/// Padding of the broad-phase bounds: FCL's GJK/MPR tolerance is 1e-6, so a pair farther apart
/// than the bounds by less than this could still be reported in contact; never skip those.
constexpr double kBroadPhasePadding = 1e-5;

/// Half extents of the world AABB of a primitive centred at the origin of its frame with world
/// rotation `r`; false for geometry without a closed form (meshes, OctoMaps).
bool primitiveHalfExtents(const fcl::CollisionGeometryd& geometry, detail::Primitive primitive,
                          const Eigen::Matrix3d& r, Eigen::Vector3d& half) {
  switch (primitive) {
    case detail::Primitive::Sphere:
      half.setConstant(static_cast<const fcl::Sphered&>(geometry).radius);
      return true;
    case detail::Primitive::Box:
      half.noalias() = r.cwiseAbs() * (0.5 * static_cast<const fcl::Boxd&>(geometry).side);
      return true;
    case detail::Primitive::Cylinder: {
      const auto& c = static_cast<const fcl::Cylinderd&>(geometry);
      for (int i = 0; i < 3; ++i) {
        const double axis = r(i, 2);
        half[i] =
            c.radius * std::sqrt(std::max(0.0, 1.0 - axis * axis)) + 0.5 * c.lz * std::abs(axis);
      }
      return true;
    }
    case detail::Primitive::Capsule: {
      const auto& c = static_cast<const fcl::Capsuled&>(geometry);
      half = (c.radius + 0.5 * c.lz * r.col(2).array().abs()).matrix();
      return true;
    }
    case detail::Primitive::Other:
      return false;
  }
  return false;
}

/// max over the shape of n . x (world), for a unit n; the bounding sphere's for geometry without
/// a closed form. `world` must be current.
double supportValue(const fcl::CollisionGeometryd& geometry, detail::Primitive primitive,
                    const fcl::Transform3d& world, const Eigen::Vector3d& center_world,
                    double radius, const Eigen::Vector3d& n) {
  const double at = n.dot(world.translation());
  switch (primitive) {
    case detail::Primitive::Sphere:
      return at + static_cast<const fcl::Sphered&>(geometry).radius;
    case detail::Primitive::Box: {
      const Eigen::Vector3d local = world.linear().transpose() * n;
      return at +
             0.5 *
                 static_cast<const fcl::Boxd&>(geometry).side.cwiseProduct(local.cwiseAbs()).sum();
    }
    case detail::Primitive::Cylinder: {
      const auto& c = static_cast<const fcl::Cylinderd&>(geometry);
      const double axial = n.dot(world.linear().col(2));
      return at + 0.5 * c.lz * std::abs(axial) +
             c.radius * std::sqrt(std::max(0.0, 1.0 - axial * axial));
    }
    case detail::Primitive::Capsule: {
      const auto& c = static_cast<const fcl::Capsuled&>(geometry);
      return at + 0.5 * c.lz * std::abs(n.dot(world.linear().col(2))) + c.radius;
    }
    case detail::Primitive::Other:
      break;
  }
  return n.dot(center_world) + radius;
}

/// The segment a shape is thickest around, in the world: the axis of a cylinder or capsule,
/// the longest edge direction through a box's centre, else the centre (a point).
void coreSegment(const fcl::CollisionGeometryd& geometry, detail::Primitive primitive,
                 const fcl::Transform3d& world, const Eigen::Vector3d& center_world,
                 Eigen::Vector3d& p, Eigen::Vector3d& q) {
  Eigen::Vector3d half_axis = Eigen::Vector3d::Zero();
  switch (primitive) {
    case detail::Primitive::Cylinder:
      half_axis = 0.5 * static_cast<const fcl::Cylinderd&>(geometry).lz * world.linear().col(2);
      break;
    case detail::Primitive::Capsule:
      half_axis = 0.5 * static_cast<const fcl::Capsuled&>(geometry).lz * world.linear().col(2);
      break;
    case detail::Primitive::Box: {
      const Eigen::Vector3d& side = static_cast<const fcl::Boxd&>(geometry).side;
      Eigen::Index longest = 0;
      side.maxCoeff(&longest);
      half_axis = 0.5 * side[longest] * world.linear().col(longest);
      break;
    }
    case detail::Primitive::Sphere:
      break;
    case detail::Primitive::Other:
      p = q = center_world;
      return;
  }
  p = world.translation() - half_axis;
  q = world.translation() + half_axis;
}

/// Closest points of the segments [p1, q1] and [p2, q2] (Ericson, Real-Time Collision
/// Detection, 5.1.9): c1 on the first, c2 on the second.
void closestPointsOfSegments(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                             const Eigen::Vector3d& p2, const Eigen::Vector3d& q2,
                             Eigen::Vector3d& c1, Eigen::Vector3d& c2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double eps = 1e-18;
  double s = 0.0, t = 0.0;
  if (a <= eps && e <= eps) {
  } else if (a <= eps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > eps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  c1 = p1 + s * d1;
  c2 = p2 + t * d2;
}

NamePair ordered(std::string_view a, std::string_view b) {
  return a < b ? NamePair{std::string(a), std::string(b)}
               : NamePair{std::string(b), std::string(a)};
}

}  // namespace

struct CollisionWorld::Impl {
  // robot description (copied from the model)
  std::vector<core::Frame> frames;
  std::vector<core::Transform> body_poses;  ///< dim bodies, last update
  // entities: links first, then attached and environment objects in insertion order
  std::vector<Entity> entities;
  std::map<NamePair, bool> acm;  ///< true: allowed (not checked); false: checked (overrides SRDF)

  // derived in rebuild(): items of moving entities first
  std::vector<Item> items;
  std::size_t num_dynamic_items = 0;
  std::vector<int> first_item;                                 ///< dim entities
  std::vector<IndexPair> self_pairs, env_pairs;                ///< item pairs
  std::vector<IndexPair> self_entity_pairs, env_entity_pairs;  ///< entity pairs

  /// counts update() calls; a moving item's `world` is current when its epoch matches
  std::uint64_t pose_epoch = 1;
  /// false: every checked pair goes to the narrow phase with all world poses updated eagerly
  bool broad_phase = true;

  // motion culling: joint structure (from the model), per moving item the coefficients of its
  // centre's displacement bound per ancestor joint (root first, one per depth 1 .. depth)
  std::vector<BodyJoint> body_joints;
  int nq = 0;
  std::vector<std::size_t> item_term_begin;  ///< dim items + 1 (static items: empty ranges)
  std::vector<int> term_body;                ///< body whose joint the term is
  std::vector<double> term_static_reach;     ///< [m] bound of |centre - that body's origin|
  std::vector<int> self_pair_lca_depth;  ///< dim self_pairs: depth of the bodies' common ancestor
  /// dim self_pairs: the joints deeper than this depth move shape a (b) relative to the other;
  /// the common ancestor's depth, or one more when the first joint below the other shape's body
  /// turns shape a (b) about an axis the other shape is symmetric about
  std::vector<int> self_pair_depth_a, self_pair_depth_b;
  /// dim items: the shape is symmetric about its own body's revolute joint axis, which then
  /// does not move it as a set
  std::vector<char> item_own_joint_symmetric;
  // scratch of the current push: sweeps per term (suffix sums), computed lazily per item
  std::vector<double> sweep_suffix, angle_suffix;
  std::vector<std::uint64_t> item_sweep_epoch;
  std::uint64_t sweep_epoch = 0;
  Eigen::VectorXd push_motion;
  std::vector<int> restricted;  ///< nested restriction levels, flat
  std::vector<RestrictionLevel> levels;

  // scratch reused by the queries
  detail::NarrowPhase narrow_phase;
  // nearest points; no signed distance: FCL 0.7's penetration estimates are unreliable (errors of
  // centimetres for sphere-box) and assert for meshes and octrees
  fcl::DistanceRequestd distance_request{true, false};
  fcl::DistanceResultd distance_result;

  int findEntity(std::string_view name) const {
    for (std::size_t i = 0; i < entities.size(); ++i) {
      if (entities[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }
  int findFrame(std::string_view name) const {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (frames[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }
  bool isKnownName(std::string_view name) const {
    return findFrame(name) >= 0 || findEntity(name) >= 0;
  }
  /// body carrying a named link or attached object; -1 for environment objects
  int bodyOf(std::string_view name) const {
    if (int f = findFrame(name); f >= 0) return frames[f].body;
    if (int e = findEntity(name); e >= 0) return entities[e].body;
    return -1;
  }

  bool allowed(std::string_view a, int body_a, std::string_view b, int body_b) const {
    if (body_a >= 0 && body_a == body_b) return true;
    const auto it = acm.find(ordered(a, b));
    return it != acm.end() && it->second;
  }

  void checkNewName(const std::string& name) const {
    if (name.empty()) throw std::invalid_argument("collision object name must not be empty");
    if (findFrame(name) >= 0) {
      throw std::invalid_argument("collision object name '" + name + "' is a link of the robot");
    }
    if (findEntity(name) >= 0) {
      throw std::invalid_argument("collision object name '" + name + "' is already in use");
    }
  }

  std::vector<EntityShape> buildShapes(const std::vector<PlacedShape>& shapes,
                                       const std::string& context) const {
    if (shapes.empty()) throw std::invalid_argument(context + " has no shapes");
    std::vector<EntityShape> out;
    out.reserve(shapes.size());
    for (const auto& placed : shapes) {
      out.push_back({detail::buildGeometry(placed.shape, context), placed.pose, {}});
    }
    return out;
  }

  void setItemWorld(Item& item, const core::Transform& pose) {
    item.world.linear().noalias() = pose.rotation * item.local.rotation;
    item.world.translation().noalias() = pose.rotation * item.local.translation + pose.translation;
    item.world_epoch = pose_epoch;
  }

  void setItemCenter(Item& item, const core::Transform& pose) {
    item.center_world.noalias() = pose.rotation * item.center_body + pose.translation;
    item.center_epoch = pose_epoch;
  }

  void ensureCenter(Item& item) {
    if (item.body >= 0 && item.center_epoch != pose_epoch) {
      setItemCenter(item, body_poses[static_cast<std::size_t>(item.body)]);
    }
  }

  void ensureAllCenters() {
    for (std::size_t i = 0; i < num_dynamic_items; ++i) ensureCenter(items[i]);
  }

  /// static item: world pose from `local`, and its world AABB (exact box of the primitive, else
  /// the box of the bounding sphere), padded
  void setStaticItem(Item& item) {
    setItemWorld(item, core::Transform::identity());
    item.center_world.noalias() =
        item.world.linear() * item.center_local + item.world.translation();
    Eigen::Vector3d half;
    Eigen::Vector3d mid = item.world.translation();
    if (!primitiveHalfExtents(*item.geometry, item.primitive, item.world.linear(), half)) {
      half.setConstant(std::max(0.0, item.radius));
      mid = item.center_world;
    }
    item.box_min = mid.array() - half.array() - kBroadPhasePadding;
    item.box_max = mid.array() + half.array() + kBroadPhasePadding;
  }

  /// the full world pose of moving items is only needed by the narrow phase: compute it there
  void ensureWorld(Item& item) {
    if (item.body >= 0 && item.world_epoch != pose_epoch) {
      setItemWorld(item, body_poses[static_cast<std::size_t>(item.body)]);
    }
  }

  void ensureAllWorld() {
    for (std::size_t i = 0; i < num_dynamic_items; ++i) {
      ensureWorld(items[i]);
      ensureCenter(items[i]);
    }
  }

  /// after new body poses: bounding-sphere centres now (under a motion restriction on first
  /// use: most pairs are culled), full poses lazily (eagerly without the broad phase)
  void updateDynamic() {
    ++pose_epoch;
    if (broad_phase && !levels.empty()) return;
    for (std::size_t i = 0; i < num_dynamic_items; ++i) {
      Item& item = items[i];
      const core::Transform& pose = body_poses[static_cast<std::size_t>(item.body)];
      setItemCenter(item, pose);
      if (!broad_phase) setItemWorld(item, pose);
    }
  }

  void rebuild() {
    items.clear();
    first_item.assign(entities.size(), 0);
    for (int pass = 0; pass < 2; ++pass) {
      for (std::size_t e = 0; e < entities.size(); ++e) {
        const Entity& entity = entities[e];
        if ((entity.kind == Kind::Object) != (pass == 1)) continue;
        first_item[e] = static_cast<int>(items.size());
        for (const auto& shape : entity.shapes) {
          Item item;
          item.geometry = shape.geometry.fcl.get();
          item.entity = static_cast<int>(e);
          item.body = entity.body;
          item.local = entity.body >= 0 ? frames[entity.frame].placement * shape.pose : shape.pose;
          item.center_local = shape.geometry.center;
          item.center_body = item.local.rotation * item.center_local + item.local.translation;
          item.radius = shape.geometry.radius;
          item.primitive = detail::primitiveOf(*item.geometry);
          if (entity.body < 0) setStaticItem(item);
          items.push_back(item);
        }
      }
      if (pass == 0) num_dynamic_items = items.size();
    }
    updateDynamic();
    buildMotionTerms();

    self_pairs.clear();
    env_pairs.clear();
    self_entity_pairs.clear();
    env_entity_pairs.clear();
    const auto addPairs = [&](int a, int b, std::vector<IndexPair>& item_pairs,
                              std::vector<IndexPair>& entity_pairs) {
      const Entity& ea = entities[a];
      const Entity& eb = entities[b];
      if (allowed(ea.name, ea.body, eb.name, eb.body)) return;
      entity_pairs.push_back({a, b});
      for (std::size_t i = 0; i < ea.shapes.size(); ++i) {
        for (std::size_t j = 0; j < eb.shapes.size(); ++j) {
          item_pairs.push_back(
              {first_item[a] + static_cast<int>(i), first_item[b] + static_cast<int>(j)});
        }
      }
    };
    const int n = static_cast<int>(entities.size());
    for (int a = 0; a < n; ++a) {
      if (entities[a].kind == Kind::Object) continue;
      for (int b = a + 1; b < n; ++b) {
        if (entities[b].kind != Kind::Object) addPairs(a, b, self_pairs, self_entity_pairs);
      }
    }
    for (int a = 0; a < n; ++a) {
      if (entities[a].kind == Kind::Object) continue;
      for (int b = 0; b < n; ++b) {
        if (entities[b].kind == Kind::Object) addPairs(a, b, env_pairs, env_entity_pairs);
      }
    }
    self_pair_lca_depth.clear();
    self_pair_depth_a.clear();
    self_pair_depth_b.clear();
    for (const IndexPair& p : self_pairs) {
      const Item& a = items[static_cast<std::size_t>(p.a)];
      const Item& b = items[static_cast<std::size_t>(p.b)];
      const int lca = commonAncestorDepth(a.body, b.body);
      self_pair_lca_depth.push_back(lca);
      self_pair_depth_a.push_back(lca + (symmetricAboutFirstJointTowards(b, a) ? 1 : 0));
      self_pair_depth_b.push_back(lca + (symmetricAboutFirstJointTowards(a, b) ? 1 : 0));
    }
    restricted.clear();
    levels.clear();
    restricted.reserve(4 * (self_pairs.size() + env_pairs.size()));
    levels.reserve(16);
  }

  /// `fixed`'s body is a proper ancestor of `moving`'s, the first joint on the way down is
  /// revolute and `fixed` is symmetric about its axis: that joint turns `moving` about an axis
  /// that leaves `fixed` unchanged, so it cannot change their distance
  bool symmetricAboutFirstJointTowards(const Item& fixed, const Item& moving) const {
    if (body_joints.empty() || fixed.body < 0 || moving.body < 0 || fixed.body == moving.body)
      return false;
    int child = moving.body;
    while (child >= 0 && body_joints[static_cast<std::size_t>(child)].parent != fixed.body)
      child = body_joints[static_cast<std::size_t>(child)].parent;
    if (child < 0) return false;  // not an ancestor
    const BodyJoint& joint = body_joints[static_cast<std::size_t>(child)];
    return !joint.prismatic && joint.variable >= 0 &&
           symmetricAbout(fixed.primitive, fixed.local, joint.axis_point, joint.axis_direction);
  }

  int commonAncestorDepth(int a, int b) const {
    if (body_joints.empty() || a < 0 || b < 0) return 0;
    while (a != b) {
      if (body_joints[static_cast<std::size_t>(a)].depth >=
          body_joints[static_cast<std::size_t>(b)].depth)
        a = body_joints[static_cast<std::size_t>(a)].parent;
      else
        b = body_joints[static_cast<std::size_t>(b)].parent;
      if (a < 0 || b < 0) return 0;
    }
    return body_joints[static_cast<std::size_t>(a)].depth;
  }

  /// Per moving item, one term per joint on its body's path to the root (root first, slot k for
  /// depth k + 1): the joint of body m moves the item's bounding-sphere centre by at most
  /// |multiplier| * (1 for prismatic; for revolute, the centre's distance from m's axis) per unit
  /// of motion. That distance is bounded once from the link offsets and prismatic travel
  /// (`term_static_reach`) and per query from the current poses (see ensureSweeps).
  void buildMotionTerms() {
    item_term_begin.assign(items.size() + 1, 0);
    term_body.clear();
    term_static_reach.clear();
    for (std::size_t i = 0; i < items.size(); ++i) {
      item_term_begin[i] = term_body.size();
      const Item& item = items[i];
      if (item.body < 0 || body_joints.empty()) continue;
      const auto depth =
          static_cast<std::size_t>(body_joints[static_cast<std::size_t>(item.body)].depth);
      const std::size_t begin = term_body.size();
      term_body.resize(begin + depth, 0);
      term_static_reach.resize(begin + depth, 0.0);
      double reach = item.center_body.norm();  // bound of |centre - origin of body m|
      for (int m = item.body; m >= 0 && body_joints[static_cast<std::size_t>(m)].depth > 0;
           m = body_joints[static_cast<std::size_t>(m)].parent) {
        const BodyJoint& joint = body_joints[static_cast<std::size_t>(m)];
        const std::size_t slot = begin + static_cast<std::size_t>(joint.depth - 1);
        term_body[slot] = m;
        term_static_reach[slot] = reach;
        reach += joint.offset_bound;
      }
    }
    item_term_begin[items.size()] = term_body.size();
    item_own_joint_symmetric.assign(items.size(), 0);
    for (std::size_t i = 0; i < num_dynamic_items; ++i) {
      const Item& item = items[i];
      if (body_joints.empty() || item.body <= 0) continue;
      const BodyJoint& joint = body_joints[static_cast<std::size_t>(item.body)];
      // in the body's own frame the joint axis is +z through the origin
      item_own_joint_symmetric[i] =
          !joint.prismatic && symmetricAbout(item.primitive, item.local, Eigen::Vector3d::Zero(),
                                             Eigen::Vector3d::UnitZ());
    }
    sweep_suffix.assign(term_body.size(), 0.0);
    angle_suffix.assign(term_body.size(), 0.0);
    item_sweep_epoch.assign(items.size(), 0);
  }

  /// Sweeps of item i for the current push, from its deepest joint up: S_k bounds how far the
  /// centre moves relative to the frame of joint k's parent by joints k and deeper. Joint k turns
  /// the centre about its axis at the current distance r (from the poses of the last update),
  /// which the deeper joints change by at most S_{k+1}: S_k = S_{k+1} + m_k min(R_k, r + S_{k+1})
  /// with the static bound R_k; prismatic: S_{k+1} + m_k. Angles add up the same way.
  void ensureSweeps(std::size_t i) {
    if (item_sweep_epoch[i] == sweep_epoch) return;
    item_sweep_epoch[i] = sweep_epoch;
    Item& item = items[i];
    ensureCenter(item);
    double sweep = 0.0, angle = 0.0;
    for (std::size_t t = item_term_begin[i + 1]; t-- > item_term_begin[i];) {
      const auto m = static_cast<std::size_t>(term_body[t]);
      const BodyJoint& joint = body_joints[m];
      const bool own_symmetric =
          t + 1 == item_term_begin[i + 1] && item_own_joint_symmetric[i] != 0;
      const double motion =
          own_symmetric ? 0.0 : std::abs(joint.multiplier) * push_motion[joint.variable];
      if (joint.prismatic) {
        sweep += motion;
      } else if (motion > 0.0) {
        const core::Transform& pose = body_poses[m];
        const Eigen::Vector3d d = item.center_world - pose.translation;
        const Eigen::Vector3d axis = pose.rotation.col(2);
        const double r = (d - d.dot(axis) * axis).norm();
        sweep += motion * std::min(term_static_reach[t], r + sweep);
        angle += motion;
      }
      sweep_suffix[t] = sweep;
      angle_suffix[t] = angle;
    }
  }

  /// [m] bound of the centre's displacement of item i by the joints deeper than `depth`
  double sweepBelow(std::size_t i, int depth) {
    const std::size_t begin = item_term_begin[i], end = item_term_begin[i + 1];
    const std::size_t at = begin + static_cast<std::size_t>(std::max(0, depth));
    if (at >= end) return 0.0;
    ensureSweeps(i);
    return sweep_suffix[at];
  }

  /// [m] bound of the displacement of any point of item i's shape by the joints deeper than
  /// `depth`: its sphere centre's, plus the sphere radius times the angle turned
  double pointSweepBelow(std::size_t i, int depth) {
    const std::size_t begin = item_term_begin[i], end = item_term_begin[i + 1];
    const std::size_t at = begin + static_cast<std::size_t>(std::max(0, depth));
    if (at >= end) return 0.0;
    ensureSweeps(i);
    return sweep_suffix[at] + std::max(0.0, items[i].radius) * angle_suffix[at];
  }

  /// Separation of two shapes along the unit direction n (from a towards b): min over b of n . x
  /// minus max over a of n . x, a lower bound of their distance for any n.
  double supportGap(Item& a, Item& b, const Eigen::Vector3d& n) {
    ensureWorld(a);
    ensureWorld(b);
    ensureCenter(a);
    ensureCenter(b);
    return -supportValue(*b.geometry, b.primitive, b.world, b.center_world, b.radius, -n) -
           supportValue(*a.geometry, a.primitive, a.world, a.center_world, a.radius, n);
  }

  /// false when the pair cannot touch anywhere in the motion box (sweeps of the current push):
  /// bounding spheres grown by the centre sweep, then the shapes' separation along the direction
  /// between them against the point sweep
  bool mayTouchEnv(const IndexPair& p) {
    if (!mayTouchEnvSpheres(p)) return false;
    Item& a = items[static_cast<std::size_t>(p.a)];
    Item& b = items[static_cast<std::size_t>(p.b)];
    // from the sphere centre towards the nearest point of the obstacle's box
    Eigen::Vector3d n = a.center_world.cwiseMax(b.box_min).cwiseMin(b.box_max) - a.center_world;
    if (n.squaredNorm() < 1e-12) n = b.center_world - a.center_world;
    const double length = n.norm();
    if (!(length > 1e-9)) return true;
    n /= length;
    return supportGap(a, b, n) <=
           pointSweepBelow(static_cast<std::size_t>(p.a), 0) + kBroadPhasePadding;
  }

  bool mayTouchEnvSpheres(const IndexPair& p) {
    Item& a = items[static_cast<std::size_t>(p.a)];
    const Item& b = items[static_cast<std::size_t>(p.b)];
    ensureCenter(a);
    const double ra = a.radius + sweepBelow(static_cast<std::size_t>(p.a), 0);
    const double rs = ra + b.radius + kBroadPhasePadding;
    if (!(rs >= 0.0) || (a.center_world - b.center_world).squaredNorm() > rs * rs) return false;
    if (b.body >= 0) return true;
    const Eigen::Vector3d outside =
        (a.center_world - b.box_max).cwiseMax(b.box_min - a.center_world).cwiseMax(0.0);
    return outside.squaredNorm() <= ra * ra;
  }

  bool mayTouchSelf(std::size_t pair_index) {
    const IndexPair& p = self_pairs[pair_index];
    Item& a = items[static_cast<std::size_t>(p.a)];
    Item& b = items[static_cast<std::size_t>(p.b)];
    ensureCenter(a);
    ensureCenter(b);
    const int depth_a = self_pair_depth_a[pair_index], depth_b = self_pair_depth_b[pair_index];
    const double rs = a.radius + b.radius + sweepBelow(static_cast<std::size_t>(p.a), depth_a) +
                      sweepBelow(static_cast<std::size_t>(p.b), depth_b) + kBroadPhasePadding;
    if (!(rs >= 0.0) || (a.center_world - b.center_world).squaredNorm() > rs * rs) return false;
    const double needed = pointSweepBelow(static_cast<std::size_t>(p.a), depth_a) +
                          pointSweepBelow(static_cast<std::size_t>(p.b), depth_b) +
                          kBroadPhasePadding;
    // separation along the line between the shapes' core segments (the axes of cylinders and
    // capsules, a box's long axis): tight for the thin, long links of arms
    ensureWorld(a);
    ensureWorld(b);
    Eigen::Vector3d pa, qa, pb, qb, ca, cb;
    coreSegment(*a.geometry, a.primitive, a.world, a.center_world, pa, qa);
    coreSegment(*b.geometry, b.primitive, b.world, b.center_world, pb, qb);
    closestPointsOfSegments(pa, qa, pb, qb, ca, cb);
    Eigen::Vector3d n = cb - ca;
    double length = n.norm();
    if (length > 1e-9 && supportGap(a, b, n / length) > needed) return false;
    n = b.center_world - a.center_world;
    length = n.norm();
    return !(length > 1e-9 && supportGap(a, b, n / length) > needed);
  }

  std::size_t pushRestriction(const Eigen::Ref<const Eigen::VectorXd>& motion) {
    push_motion = motion;  // same size every time: no allocation after the first push
    ++sweep_epoch;
    RestrictionLevel level;
    const bool nested = !levels.empty();
    const RestrictionLevel outer = nested ? levels.back() : RestrictionLevel{};
    level.env_begin = restricted.size();
    const auto keepEnv = [&](int k) {
      if (mayTouchEnv(env_pairs[static_cast<std::size_t>(k)])) restricted.push_back(k);
    };
    if (nested) {
      for (std::size_t r = outer.env_begin; r < outer.env_end; ++r) keepEnv(restricted[r]);
    } else {
      for (std::size_t k = 0; k < env_pairs.size(); ++k) keepEnv(static_cast<int>(k));
    }
    level.env_end = level.self_begin = restricted.size();
    const auto keepSelf = [&](int k) {
      if (mayTouchSelf(static_cast<std::size_t>(k))) restricted.push_back(k);
    };
    if (nested) {
      for (std::size_t r = outer.self_begin; r < outer.self_end; ++r) keepSelf(restricted[r]);
    } else {
      for (std::size_t k = 0; k < self_pairs.size(); ++k) keepSelf(static_cast<int>(k));
    }
    level.self_end = restricted.size();
    levels.push_back(level);
    return (level.env_end - level.env_begin) + (level.self_end - level.self_begin);
  }

  void popRestriction() {
    if (levels.empty()) return;
    restricted.resize(levels.back().env_begin);
    levels.pop_back();
    if (levels.empty()) ensureAllCenters();  // the full queries read them directly
  }

  bool anyCollisionAmong(const std::vector<IndexPair>& pairs, std::size_t begin, std::size_t end) {
    for (std::size_t r = begin; r < end; ++r) {
      const IndexPair& p = pairs[static_cast<std::size_t>(restricted[r])];
      Item& a = items[static_cast<std::size_t>(p.a)];
      Item& b = items[static_cast<std::size_t>(p.b)];
      ensureCenter(a);
      ensureCenter(b);
      if (collide(a, b)) return true;
    }
    return false;
  }

  /// false when the pair certainly does not intersect: bounding spheres apart, or (static `b`)
  /// the sphere of `a` apart from the world AABB of `b`
  static bool broadPhaseOverlap(const Item& a, const Item& b) {
    const double rs = a.radius + b.radius + kBroadPhasePadding;
    if (!(rs >= 0.0) || (a.center_world - b.center_world).squaredNorm() > rs * rs) return false;
    if (b.body >= 0) return true;
    const Eigen::Vector3d outside =
        (a.center_world - b.box_max).cwiseMax(b.box_min - a.center_world).cwiseMax(0.0);
    return outside.squaredNorm() <= a.radius * a.radius;
  }

  /// broad phase, then FCL's narrow phase on the (lazily posed) pair
  bool collide(Item& a, Item& b) {
    if (broad_phase && !broadPhaseOverlap(a, b)) return false;
    ensureWorld(a);
    ensureWorld(b);
    return narrow_phase.collide(a.geometry, a.primitive, a.world, b.geometry, b.primitive, b.world);
  }

  bool anyCollision(const std::vector<IndexPair>& pairs) {
    for (const IndexPair& p : pairs) {
      if (collide(items[static_cast<std::size_t>(p.a)], items[static_cast<std::size_t>(p.b)])) {
        return true;
      }
    }
    return false;
  }

  void collectColliding(const std::vector<IndexPair>& pairs, bool environment,
                        std::vector<CollisionPair>& out) {
    int last_a = -1, last_b = -1;  // item pairs of one entity pair are consecutive
    for (const IndexPair& p : pairs) {
      Item& a = items[static_cast<std::size_t>(p.a)];
      Item& b = items[static_cast<std::size_t>(p.b)];
      if (a.entity == last_a && b.entity == last_b) continue;
      if (collide(a, b)) {
        out.push_back({entities[a.entity].name, entities[b.entity].name, environment});
        last_a = a.entity;
        last_b = b.entity;
      }
    }
  }

  void closest(const std::vector<IndexPair>& pairs, bool environment, DistanceResult& best,
               int& best_a, int& best_b, bool& best_env) {
    for (const IndexPair& p : pairs) {
      const Item& a = items[p.a];
      const Item& b = items[p.b];
      // the bounding spheres give a lower bound of the distance
      const double bound = (a.center_world - b.center_world).norm() - a.radius - b.radius;
      if (!(bound < best.distance)) continue;
      distance_result.clear();
      // FCL reports an unspecified negative value for pairs in contact: 0 then
      const double d = std::max(0.0, fcl::distance(a.geometry, a.world, b.geometry, b.world,
                                                   distance_request, distance_result));
      if (d < best.distance) {
        best.distance = d;
        best.point_first = distance_result.nearest_points[0];
        best.point_second = distance_result.nearest_points[1];
        best_a = a.entity;
        best_b = b.entity;
        best_env = environment;
      }
    }
  }
};

CollisionWorld::CollisionWorld(const core::Model& model, const std::vector<LinkGeometry>& links,
                               const core::SemanticDescription& semantic)
    : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.frames = model.frames;
  w.nq = model.nq;
  w.body_joints.resize(model.bodies.size());
  for (std::size_t b = 0; b < model.bodies.size(); ++b) {
    const core::Body& body = model.bodies[b];
    BodyJoint& joint = w.body_joints[b];
    joint.parent = body.parent;
    joint.depth =
        body.parent < 0 ? 0 : w.body_joints[static_cast<std::size_t>(body.parent)].depth + 1;
    if (body.parent < 0) continue;
    joint.variable = body.variable;
    joint.multiplier = body.multiplier;
    joint.prismatic = body.type == core::JointType::Prismatic;
    joint.offset_bound = body.placement.translation.norm();
    joint.axis_point = body.placement.translation;
    joint.axis_direction = body.placement.rotation.col(2);
    if (joint.prismatic && body.variable >= 0) {
      const auto v = static_cast<Eigen::Index>(body.variable);
      const double lo = body.multiplier * model.lower_limits[v] + body.offset;
      const double hi = body.multiplier * model.upper_limits[v] + body.offset;
      const double travel = std::max(std::abs(lo), std::abs(hi));
      joint.offset_bound += std::isfinite(travel) ? travel : kUnboundedTravel;
    }
  }

  // the robot starts at the neutral configuration
  core::Data data(model);
  core::forwardKinematics(model, data, model.neutralConfiguration());
  w.body_poses = data.body_poses;

  // one entity per link with shapes, in model frame order
  std::vector<std::vector<const LinkGeometry*>> per_frame(model.frames.size());
  for (const LinkGeometry& link : links) {
    const auto frame = model.findFrame(link.link);
    if (!frame) {
      throw std::invalid_argument("collision geometry for unknown link '" + link.link +
                                  "' (not in model '" + model.name + "')");
    }
    per_frame[static_cast<std::size_t>(*frame)].push_back(&link);
  }
  for (std::size_t f = 0; f < per_frame.size(); ++f) {
    std::vector<PlacedShape> shapes;
    for (const LinkGeometry* link : per_frame[f]) {
      shapes.insert(shapes.end(), link->shapes.begin(), link->shapes.end());
    }
    if (shapes.empty()) continue;
    Entity entity;
    entity.name = model.frames[f].name;
    entity.kind = Kind::Link;
    entity.frame = static_cast<int>(f);
    entity.body = model.frames[f].body;
    entity.shapes = w.buildShapes(shapes, "link '" + entity.name + "'");
    w.entities.push_back(std::move(entity));
  }

  for (const core::DisabledCollision& pair : semantic.disabled_collisions) {
    for (const std::string* link : {&pair.link1, &pair.link2}) {
      if (!model.findFrame(*link)) {
        throw std::invalid_argument("disable_collisions names unknown link '" + *link +
                                    "' (not in model '" + model.name + "')");
      }
    }
    w.acm[ordered(pair.link1, pair.link2)] = true;
  }
  w.rebuild();
}

CollisionWorld CollisionWorld::fromUrdfFile(const core::Model& model,
                                            const std::string& urdf_path) {
  return CollisionWorld(model, readUrdfCollisionGeometry(urdf_path),
                        core::loadSemanticDescriptionFor(urdf_path));
}

CollisionWorld::CollisionWorld(const CollisionWorld& other)
    : impl_(std::make_unique<Impl>(*other.impl_)) {}
CollisionWorld& CollisionWorld::operator=(const CollisionWorld& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;
CollisionWorld::~CollisionWorld() = default;

void CollisionWorld::update(const core::Data& data) {
  update(std::span<const core::Transform>(data.body_poses));
}

void CollisionWorld::update(std::span<const core::Transform> body_poses) {
  Impl& w = *impl_;
  if (body_poses.size() != w.body_poses.size()) {
    throw std::invalid_argument("CollisionWorld::update: got " + std::to_string(body_poses.size()) +
                                " body poses, the model has " +
                                std::to_string(w.body_poses.size()) + " bodies");
  }
  std::copy(body_poses.begin(), body_poses.end(), w.body_poses.begin());
  w.updateDynamic();
}

void CollisionWorld::addObject(const std::string& name, const Shape& shape,
                               const core::Transform& pose) {
  addObject(name, std::vector<PlacedShape>{{shape, pose}});
}

void CollisionWorld::addObject(const std::string& name, const std::vector<PlacedShape>& shapes) {
  Impl& w = *impl_;
  w.checkNewName(name);
  Entity entity;
  entity.name = name;
  entity.kind = Kind::Object;
  entity.shapes = w.buildShapes(shapes, "object '" + name + "'");
  const core::Transform first_inverse = entity.shapes.front().pose.inverse();
  for (EntityShape& shape : entity.shapes) shape.relative = first_inverse * shape.pose;
  entity.shapes.front().relative = core::Transform::identity();
  w.entities.push_back(std::move(entity));
  w.rebuild();
}

bool CollisionWorld::removeObject(std::string_view name) {
  Impl& w = *impl_;
  const int e = w.findEntity(name);
  if (e < 0 || w.entities[e].kind != Kind::Object) return false;
  w.entities.erase(w.entities.begin() + e);
  w.rebuild();
  return true;
}

void CollisionWorld::setObjectPose(std::string_view name, const core::Transform& pose) {
  Impl& w = *impl_;
  const int e = w.findEntity(name);
  if (e < 0 || w.entities[e].kind != Kind::Object) {
    throw std::invalid_argument("setObjectPose: no environment object '" + std::string(name) + "'");
  }
  Entity& entity = w.entities[e];
  // from the relative poses fixed at addObject, so that repeated moves do not accumulate error
  for (std::size_t i = 0; i < entity.shapes.size(); ++i) {
    entity.shapes[i].pose = pose * entity.shapes[i].relative;
    Item& item = w.items[static_cast<std::size_t>(w.first_item[e]) + i];
    item.local = entity.shapes[i].pose;
    w.setStaticItem(item);
  }
}

bool CollisionWorld::hasObject(std::string_view name) const {
  const int e = impl_->findEntity(name);
  return e >= 0 && impl_->entities[e].kind == Kind::Object;
}

std::vector<std::string> CollisionWorld::objectNames() const {
  std::vector<std::string> names;
  for (const Entity& e : impl_->entities) {
    if (e.kind == Kind::Object) names.push_back(e.name);
  }
  return names;
}

void CollisionWorld::attachObject(const std::string& name, std::string_view link,
                                  const Shape& shape, const core::Transform& pose_in_link) {
  attachObject(name, link, std::vector<PlacedShape>{{shape, pose_in_link}});
}

void CollisionWorld::attachObject(const std::string& name, std::string_view link,
                                  const std::vector<PlacedShape>& shapes) {
  Impl& w = *impl_;
  const int frame = w.findFrame(link);
  if (frame < 0) {
    throw std::invalid_argument("attachObject '" + name + "': unknown link '" + std::string(link) +
                                "'");
  }
  w.checkNewName(name);
  Entity entity;
  entity.name = name;
  entity.kind = Kind::Attached;
  entity.frame = frame;
  entity.body = w.frames[frame].body;
  entity.shapes = w.buildShapes(shapes, "attached object '" + name + "'");
  w.entities.push_back(std::move(entity));
  w.rebuild();
}

bool CollisionWorld::detachObject(std::string_view name) {
  Impl& w = *impl_;
  const int e = w.findEntity(name);
  if (e < 0 || w.entities[e].kind != Kind::Attached) return false;
  w.entities.erase(w.entities.begin() + e);
  w.rebuild();
  return true;
}

bool CollisionWorld::hasAttachedObject(std::string_view name) const {
  const int e = impl_->findEntity(name);
  return e >= 0 && impl_->entities[e].kind == Kind::Attached;
}

std::vector<std::string> CollisionWorld::attachedObjectNames() const {
  std::vector<std::string> names;
  for (const Entity& e : impl_->entities) {
    if (e.kind == Kind::Attached) names.push_back(e.name);
  }
  return names;
}

void CollisionWorld::allowCollision(std::string_view first, std::string_view second, bool allowed) {
  Impl& w = *impl_;
  for (std::string_view name : {first, second}) {
    if (!w.isKnownName(name)) {
      throw std::invalid_argument("allowCollision: unknown link or object '" + std::string(name) +
                                  "'");
    }
  }
  w.acm[ordered(first, second)] = allowed;
  w.rebuild();
}

bool CollisionWorld::isCollisionAllowed(std::string_view first, std::string_view second) const {
  const Impl& w = *impl_;
  for (std::string_view name : {first, second}) {
    if (!w.isKnownName(name)) {
      throw std::invalid_argument("isCollisionAllowed: unknown link or object '" +
                                  std::string(name) + "'");
    }
  }
  return w.allowed(first, w.bodyOf(first), second, w.bodyOf(second));
}

void CollisionWorld::setBroadPhase(bool enabled) {
  Impl& w = *impl_;
  w.broad_phase = enabled;
  w.ensureAllWorld();  // centres and poses current whichever mode follows
}

std::size_t CollisionWorld::pushMotionRestriction(
    const Eigen::Ref<const Eigen::VectorXd>& joint_motion) {
  Impl& w = *impl_;
  if (joint_motion.size() != w.nq) {
    throw std::invalid_argument("CollisionWorld::pushMotionRestriction: joint_motion has " +
                                std::to_string(joint_motion.size()) + " values, the model has " +
                                std::to_string(w.nq) + " variables");
  }
  if (!joint_motion.allFinite() || (w.nq > 0 && joint_motion.minCoeff() < 0.0)) {
    throw std::invalid_argument(
        "CollisionWorld::pushMotionRestriction: joint_motion must be finite and >= 0");
  }
  return w.pushRestriction(joint_motion);
}

void CollisionWorld::popMotionRestriction() {
  impl_->popRestriction();
}

std::size_t CollisionWorld::motionRestrictionDepth() const {
  return impl_->levels.size();
}

bool CollisionWorld::broadPhase() const {
  return impl_->broad_phase;
}

bool CollisionWorld::inCollision(CheckScope scope) {
  Impl& w = *impl_;
  if (!w.levels.empty()) {
    const RestrictionLevel& level = w.levels.back();
    if (scope != CheckScope::Self &&
        w.anyCollisionAmong(w.env_pairs, level.env_begin, level.env_end))
      return true;
    return scope != CheckScope::Environment &&
           w.anyCollisionAmong(w.self_pairs, level.self_begin, level.self_end);
  }
  // environment first: its pairs are mostly rejected by the cheap sphere-box test, and in
  // planning scenes more configurations hit an obstacle than the robot itself
  if (scope != CheckScope::Self && w.anyCollision(w.env_pairs)) return true;
  return scope != CheckScope::Environment && w.anyCollision(w.self_pairs);
}

std::vector<CollisionPair> CollisionWorld::collidingPairs(CheckScope scope) {
  Impl& w = *impl_;
  w.ensureAllCenters();
  std::vector<CollisionPair> out;
  if (scope != CheckScope::Environment) w.collectColliding(w.self_pairs, false, out);
  if (scope != CheckScope::Self) w.collectColliding(w.env_pairs, true, out);
  return out;
}

DistanceResult CollisionWorld::minimumDistance(CheckScope scope) {
  Impl& w = *impl_;
  DistanceResult best;
  int a = -1, b = -1;
  bool env = false;
  w.ensureAllWorld();  // poses and centres
  if (scope != CheckScope::Environment) w.closest(w.self_pairs, false, best, a, b, env);
  if (scope != CheckScope::Self) w.closest(w.env_pairs, true, best, a, b, env);
  if (a >= 0) {
    best.first = w.entities[a].name;
    best.second = w.entities[b].name;
    best.environment = env;
  }
  return best;
}

std::vector<std::string> CollisionWorld::linkNames() const {
  std::vector<std::string> names;
  for (const Entity& e : impl_->entities) {
    if (e.kind == Kind::Link) names.push_back(e.name);
  }
  return names;
}

std::vector<std::pair<std::string, std::string>> CollisionWorld::checkedPairs(
    CheckScope scope) const {
  const Impl& w = *impl_;
  std::vector<std::pair<std::string, std::string>> out;
  const auto add = [&](const std::vector<IndexPair>& pairs) {
    for (const IndexPair& p : pairs) out.emplace_back(w.entities[p.a].name, w.entities[p.b].name);
  };
  if (scope != CheckScope::Environment) add(w.self_entity_pairs);
  if (scope != CheckScope::Self) add(w.env_entity_pairs);
  return out;
}

std::size_t CollisionWorld::numShapePairs(CheckScope scope) const {
  const Impl& w = *impl_;
  std::size_t n = 0;
  if (scope != CheckScope::Environment) n += w.self_pairs.size();
  if (scope != CheckScope::Self) n += w.env_pairs.size();
  return n;
}

std::vector<core::Transform> CollisionWorld::shapePoses(std::string_view name) const {
  const Impl& w = *impl_;
  std::vector<core::Transform> out;
  const int e = w.findEntity(name);
  if (e < 0) return out;
  for (std::size_t i = 0; i < w.entities[e].shapes.size(); ++i) {
    const Item& item = w.items[static_cast<std::size_t>(w.first_item[e]) + i];
    if (item.body < 0) {
      out.push_back({item.world.linear(), item.world.translation()});
    } else {  // the same products as setItemWorld, which may not have run since the update
      const core::Transform& pose = w.body_poses[static_cast<std::size_t>(item.body)];
      out.push_back({pose.rotation * item.local.rotation,
                     pose.rotation * item.local.translation + pose.translation});
    }
  }
  return out;
}

}  // namespace mobimo::collision
