#pragma once
// Goal poses of the manipulation queries (seed Section 6.4.2): grasp poses sampled around an
// object, drop poses from free placements on a support surface. All poses are tip poses in the
// world; the tip orientation is the road-map's (one map per orientation), so "around the object"
// varies the grasp height and the approach distance, not the approach direction.
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/core/se3.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mobimo::manip {

/// A horizontal rectangle objects stand on, in the world.
struct Surface {
  std::string name;
  std::string furniture;  ///< environment object the surface belongs to (ignored by placements)
  core::Transform pose;   ///< centre of the rectangle, z up (world)
  Eigen::Vector2d size = Eigen::Vector2d::Ones();  ///< [m] along the pose's x, y
};

/// A grasp: the tip pose that holds the object and the pre-grasp pose `approach` behind it along
/// the tip's approach axis (z), the goal of the road-map query.
struct GraspPose {
  core::Transform grasp, approach;  ///< world
  /// The object's frame (geometry centre) in the tip frame while held.
  core::Transform object_in_tip;
};

struct GraspSampling {
  int heights = 3;                 ///< grasp heights, spread over the middle of the object
  double low = 0.35, high = 0.65;  ///< fractions of the object height (from its bottom)
  std::vector<double> approach_distances{0.08, 0.12};  ///< [m] pre-grasp behind the grasp
};

/// Grasps of an upright object whose geometry centre is `object_center` (world) with `height`
/// [m], for the tip orientation `tip_rotation` (world). Nearest-first ordering is the planner's.
std::vector<GraspPose> sampleGrasps(const Eigen::Vector3d& object_center, double height,
                                    const Eigen::Matrix3d& tip_rotation,
                                    const GraspSampling& sampling = {});

/// Collision probe for placements: the object's shape as the only link of a one-body model, and
/// whatever environment the caller adds to world(). Copy per thread.
class PlacementProbe {
 public:
  explicit PlacementProbe(const collision::Shape& shape);
  ~PlacementProbe();
  PlacementProbe(const PlacementProbe&) = delete;
  PlacementProbe& operator=(const PlacementProbe&) = delete;
  collision::CollisionWorld& world() { return *world_; }
  /// True when the shape at `pose` (world) touches no environment object (but `ignore`).
  bool isFree(const core::Transform& pose, const std::string& ignore = "");

 private:
  std::unique_ptr<core::Model> model_;
  std::unique_ptr<collision::CollisionWorld> world_;
};

/// Up to `count` placements (object-centre positions, world) of an upright object of `height`
/// [m] on `surface`, drawn uniformly over it (kept `margin` [m] inside its edges), lifted 2 mm,
/// free by `probe` (`ignore`: the surface's own furniture). Deterministic in `seed`; at most
/// 50 x count draws.
std::vector<Eigen::Vector3d> samplePlacements(PlacementProbe& probe, const Surface& surface,
                                              double height, int count, std::uint64_t seed,
                                              double margin = 0.05, const std::string& ignore = "");

}  // namespace mobimo::manip
