#pragma once
// CollisionWorld: the robot's link geometries, the allowed-collision matrix, environment objects
// and objects attached to links, with boolean collision checks and minimum distances (FCL).
//
//   core::Model model = core::buildModelFromUrdfFile("models/omnirob.urdf");
//   core::Data data(model);
//   auto world = collision::CollisionWorld::fromUrdfFile(model, "models/omnirob.urdf");
//   world.addObject("table", collision::Box{{1.0, 0.6, 0.8}}, table_pose);
//   core::forwardKinematics(model, data, q);
//   world.update(data);                    // no allocation
//   if (world.inSelfCollision()) ...       // no allocation
//
// Robot links move with their core::Body (poses from core::Data::body_poses). Pairs of links on
// the same body never move relative to each other and are never checked; every other pair of
// links is checked unless the SRDF (disable_collisions) or allowCollision says otherwise: adjacent
// links are not skipped automatically. Attached objects are part of the robot: they are checked
// against the environment, against the links (except those on the body of their link) and against
// each other. Environment objects are never checked against each other.
//
// Every query gives FCL's answer for each pair, in the order (link before link in model frame
// order, links before attached objects, robot before environment).
// The set of checked shape pairs is computed when the world changes (objects added or removed,
// allowCollision), never in a query. A world is one thread's workspace: queries reuse scratch
// buffers, so copy the world per thread (copies share the immutable geometries).
#include <mobimo/collision/urdf_geometry.hpp>
#include <mobimo/core/data.hpp>
#include <mobimo/core/semantic.hpp>

#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mobimo::collision {

/// Which pairs a query looks at. Self: link-link, attached-link and attached-attached pairs.
/// Environment: links and attached objects against environment objects. All: both.
enum class CheckScope { Self, Environment, All };

/// Two colliding entities, by name (link, attached object or environment object).
struct CollisionPair {
  std::string first, second;
  bool environment = false;  ///< true when `second` is an environment object
};

/// Closest pair of a distance query.
struct DistanceResult {
  /// [m] smallest distance over the checked pairs (FCL's GJK distance: exact for spheres and
  /// capsules, within a few millimetres for boxes and cylinders); 0 when some pair is in contact
  /// (no penetration depth); +infinity when no pair is checked.
  double distance = std::numeric_limits<double>::infinity();
  std::string first, second;  ///< names of the closest pair; empty when no pair is checked
  Eigen::Vector3d point_first = Eigen::Vector3d::Zero();   ///< [m] world, nearest point on first
  Eigen::Vector3d point_second = Eigen::Vector3d::Zero();  ///< [m] world, nearest point on second
  bool environment = false;  ///< true when `second` is an environment object
};

class CollisionWorld {
 public:
  /// Robot geometry `links` on `model` (link names must be frames of the model), allowed pairs
  /// from `semantic.disabled_collisions`. Loads meshes and OctoMaps. Throws std::invalid_argument
  /// on unknown link names and GeometryError on unreadable or bad geometry (naming link and file).
  /// The robot starts in the model's neutral configuration (call update() before querying).
  CollisionWorld(const core::Model& model, const std::vector<LinkGeometry>& links,
                 const core::SemanticDescription& semantic = {});

  /// Geometry from the URDF's collision elements, allowed pairs from the SRDF beside it
  /// (core::loadSemanticDescriptionFor). `model` must be built from the same URDF.
  static CollisionWorld fromUrdfFile(const core::Model& model, const std::string& urdf_path);

  CollisionWorld(const CollisionWorld& other);
  CollisionWorld& operator=(const CollisionWorld& other);
  CollisionWorld(CollisionWorld&&) noexcept;
  CollisionWorld& operator=(CollisionWorld&&) noexcept;
  ~CollisionWorld();

  // ---- robot pose -------------------------------------------------------------------------

  /// Move the robot and the attached objects to the body poses of `data` (after
  /// core::forwardKinematics; frame_poses is not needed). Allocates nothing.
  /// Throws std::invalid_argument when data belongs to a model with another number of bodies.
  void update(const core::Data& data);
  /// Same from world body poses (dim model.bodies.size()).
  void update(std::span<const core::Transform> body_poses);

  // ---- environment ------------------------------------------------------------------------

  /// Add an environment object with one shape at `pose` (world). Throws std::invalid_argument if
  /// the name is taken (by a link, an object or an attached object), GeometryError on bad shapes.
  void addObject(const std::string& name, const Shape& shape, const core::Transform& pose);
  /// Add an environment object made of several shapes (poses in the world).
  void addObject(const std::string& name, const std::vector<PlacedShape>& shapes);
  /// Remove an environment object; false when there is none of that name.
  bool removeObject(std::string_view name);
  /// Move an environment object: its shapes keep their relative poses, the first shape is put at
  /// `pose` (world). Throws std::invalid_argument on an unknown name. Allocates nothing.
  void setObjectPose(std::string_view name, const core::Transform& pose);
  bool hasObject(std::string_view name) const;
  std::vector<std::string> objectNames() const;

  // ---- attached objects -------------------------------------------------------------------

  /// Attach an object to `link` with one shape at `pose_in_link` (link frame). Throws
  /// std::invalid_argument on an unknown link or a taken name, GeometryError on bad shapes.
  void attachObject(const std::string& name, std::string_view link, const Shape& shape,
                    const core::Transform& pose_in_link);
  /// Attach an object made of several shapes (poses in the link frame).
  void attachObject(const std::string& name, std::string_view link,
                    const std::vector<PlacedShape>& shapes);
  /// Remove an attached object; false when there is none of that name.
  bool detachObject(std::string_view name);
  bool hasAttachedObject(std::string_view name) const;
  std::vector<std::string> attachedObjectNames() const;

  // ---- allowed-collision matrix -----------------------------------------------------------

  /// Allow (or, with allowed = false, forbid again) contact between two named entities: links of
  /// the model, attached objects or environment objects. Overrides the SRDF for link pairs.
  /// Pairs on the same body stay unchecked whatever is set here. Throws std::invalid_argument on
  /// unknown names.
  void allowCollision(std::string_view first, std::string_view second, bool allowed = true);
  /// True when the pair is not checked: same body, SRDF or allowCollision.
  bool isCollisionAllowed(std::string_view first, std::string_view second) const;

  // ---- queries (after update; allocate nothing unless stated) -----------------------------

  /// True when any checked pair in `scope` intersects (the answer of fcl::collide with a default
  /// request). Stops at the first contact. With the broad phase on (default), a pair reaches the
  /// narrow phase only when the bounding spheres overlap and, for environment objects, the link's
  /// sphere touches the object's cached world AABB; full shape poses are computed only for such
  /// pairs. Allocates nothing for primitive pairs (spheres, boxes, cylinders, capsules); pairs
  /// with a mesh or an OctoMap go through fcl::collide, which may allocate.
  /// Under a motion restriction (pushMotionRestriction) only the pairs left by it are checked.
  bool inCollision(CheckScope scope = CheckScope::All);
  bool inSelfCollision() { return inCollision(CheckScope::Self); }
  bool inEnvironmentCollision() { return inCollision(CheckScope::Environment); }

  /// Every colliding pair of entities in `scope`, each once (allocates the result).
  std::vector<CollisionPair> collidingPairs(CheckScope scope = CheckScope::All);

  /// Smallest distance over the checked pairs in `scope`, with the pair (fcl::distance per pair,
  /// pairs whose bounding spheres are farther than the best so far skipped; allocates).
  DistanceResult minimumDistance(CheckScope scope = CheckScope::All);

  // ---- motion culling (edge checks) -------------------------------------------------------

  /// Restrict inCollision() to the shape pairs that can touch at some configuration q' with
  /// |q'_i - q_i| <= joint_motion[i] for every variable i (dim model.nq), where q is the
  /// configuration of the last update(). A pair is dropped when its bounding spheres (sphere vs
  /// the cached AABB for environment objects), grown by a bound of how far the sphere centres can
  /// move relative to each other in that box, stay apart; the bound is Σ_j |multiplier_j|
  /// joint_motion_j r_j over the joints that move one shape relative to the other (r_j = 1 for
  /// prismatic joints, an upper bound of the centre's distance from the axis for revolute ones,
  /// from the link offsets and prismatic travel, independent of q). Nested: the new set is taken
  /// from the current restriction, so an edge check can refine it on halves of the edge; the
  /// verdict of inCollision() at any q' inside every box of the nesting (after update(q')) is
  /// the one of the full query. Adding, removing or attaching objects and allowCollision drop
  /// every restriction. Returns the number of shape pairs left. Allocates nothing once the nesting depth has
  /// been reached before. Throws std::invalid_argument on a wrong dimension.
  std::size_t pushMotionRestriction(const Eigen::Ref<const Eigen::VectorXd>& joint_motion);
  /// Undo the last pushMotionRestriction (no-op without one).
  void popMotionRestriction();
  /// Number of nested restrictions in force (0: queries check every pair).
  std::size_t motionRestrictionDepth() const;

  /// Switch the broad phase of the queries (on by default). Off: every checked pair goes to the
  /// narrow phase and update() computes every shape pose, the reference path; the verdicts are
  /// the same either way (the bounds are padded beyond FCL's tolerance).
  void setBroadPhase(bool enabled);
  bool broadPhase() const;

  // ---- introspection ----------------------------------------------------------------------

  /// Names of the links that carry collision shapes, in URDF order.
  std::vector<std::string> linkNames() const;
  /// The checked pairs of entities in `scope`, by name, each once.
  std::vector<std::pair<std::string, std::string>> checkedPairs(CheckScope scope) const;
  /// Number of checked shape pairs in `scope` (a link with two shapes counts twice).
  std::size_t numShapePairs(CheckScope scope) const;
  /// World pose of every shape of an entity (link, attached or environment object) after the
  /// last update, in the order the shapes were given; empty for unknown names.
  std::vector<core::Transform> shapePoses(std::string_view name) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mobimo::collision
