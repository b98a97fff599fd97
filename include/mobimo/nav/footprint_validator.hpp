#pragma once
// The independent path validator: the exact footprint polygon swept along a path at a fine step,
// against every blocked cell of the grid. Written separately from the planner's checker (no
// distance transform, no disc cover): at each pose, every blocked cell (and every cell outside
// the map) under the polygon's bounding box is intersected with the polygon by Sutherland-Hodgman
// clipping; a positive intersection area is a collision.
#include <mobimo/world/occupancy_grid.hpp>

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace mobimo::nav {

struct ValidationResult {
  bool valid = true;
  std::size_t poses_checked = 0;
  std::optional<Eigen::Vector3d> first_collision;  ///< pose of the first collision
  std::size_t segment = 0;                         ///< index of the segment holding it
  Eigen::Vector2i cell = Eigen::Vector2i::Zero();  ///< a blocked cell it overlaps
};

/// Area [m^2] of the intersection of a convex polygon with the axis-aligned square [lo, hi].
double clippedArea(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& lo,
                   const Eigen::Vector2d& hi);

/// Does the footprint polygon (base frame) at `pose` overlap a blocked cell or leave the map?
/// Returns the first such cell.
std::optional<Eigen::Vector2i> footprintCollision(const world::OccupancyGrid& grid,
                                                  const std::vector<Eigen::Vector2d>& polygon,
                                                  const Eigen::Vector3d& pose);

/// Check the path (poses x, y, theta; straight segments, heading the short way round) every
/// `step_m` of translation and `step_rad` of rotation of every segment, both ends included.
ValidationResult validatePath(const world::OccupancyGrid& grid,
                              const std::vector<Eigen::Vector2d>& polygon,
                              const std::vector<Eigen::Vector3d>& path, double step_m = 0.01,
                              double step_rad = 0.01);

}  // namespace mobimo::nav
