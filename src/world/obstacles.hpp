#pragma once
// Internal: the obstacles of a world state as 3-D shapes with their floor footprints, shared by
// the grid renderer and the collision world so that both see the same geometry.
#include <mobimo/collision/shapes.hpp>
#include <mobimo/world/world_state.hpp>

#include <vector>

namespace mobimo::world::detail {

struct Obstacle {
  std::string name;
  collision::Shape shape;  ///< box or cylinder
  core::Transform pose;    ///< world pose of the shape frame
  bool disc = false;       ///< footprint is a disc (centre, radius) instead of a polygon
  std::vector<Eigen::Vector2d> polygon;  ///< convex footprint, counter-clockwise
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
  double z_min = 0.0, z_max = 0.0;  ///< [m] vertical extent
};

struct ObstacleFilter {
  bool objects = false;  ///< transportable objects not in the gripper
  bool persons = true;
  bool closed_doors = true;
};

std::vector<Obstacle> obstaclesOf(const WorldState& state, const ObstacleFilter& filter);

}  // namespace mobimo::world::detail
