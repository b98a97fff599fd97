#pragma once
// Validity of a base pose (x, y, theta) on a grid map, base and arm (travel pose) together.
//
// GridChecker (default, fast): the footprint's disc cover against a Euclidean distance transform
// of the blocked cells. A pose is valid when every disc, grown by `clearance`, stays off every
// blocked cell and inside the map. Conservative: the distance of a point from the nearest blocked
// cell is bounded below through the nearest cell centre (1-Lipschitz), never overestimated.
// OctoMapChecker (faithful to the seed): FCL between the robot's 3-D geometry (URDF) in the travel
// pose and the grid extruded to an OctoMap.
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/core/model.hpp>
#include <mobimo/nav/footprint.hpp>
#include <mobimo/world/occupancy_grid.hpp>

#include <memory>

namespace mobimo::nav {

/// Distance [m] from each cell centre to the nearest blocked cell centre (exact EDT,
/// Felzenszwalb-Huttenlocher), width x height like the grid; +inf without blocked cells.
std::vector<float> distanceTransform(const world::OccupancyGrid& grid);

class GridChecker {
 public:
  /// `clearance` [m]: extra distance kept from blocked cells (tracking errors, edge steps).
  GridChecker(const world::OccupancyGrid& grid, Footprint footprint, double clearance);
  bool isValid(const Eigen::Vector3d& pose) const;
  /// Lower bound of the clearance [m] of the disc cover at `pose` (negative: may collide).
  double clearanceAt(const Eigen::Vector3d& pose) const;
  const world::OccupancyGrid& grid() const { return grid_; }
  const Footprint& footprint() const { return footprint_; }
  double clearance() const { return clearance_; }

 private:
  const world::OccupancyGrid& grid_;
  Footprint footprint_;
  double clearance_;
  std::vector<float> distance_;
};

class OctoMapChecker {
 public:
  /// The robot of `urdf_path` (model built from it) with the arm joints at `q_travel` (dim
  /// model.nq; the three planar base joints are overwritten per query) against `grid` extruded to
  /// `height`.
  OctoMapChecker(const core::Model& model, const std::string& urdf_path,
                 const world::OccupancyGrid& grid, const Eigen::VectorXd& q_travel,
                 double height = 2.0);
  ~OctoMapChecker();
  /// Not thread safe (one collision world): copy the checker per thread.
  bool isValid(const Eigen::Vector3d& pose);

 private:
  const core::Model& model_;
  const world::OccupancyGrid& grid_;
  std::unique_ptr<core::Data> data_;
  std::unique_ptr<collision::CollisionWorld> world_;
  Eigen::VectorXd q_;
};

}  // namespace mobimo::nav
