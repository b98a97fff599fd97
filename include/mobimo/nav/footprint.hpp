#pragma once
// The robot's floor footprint for navigation: the convex hull of the vertical projection of every
// collision shape of the base and of the arm in its travel pose (base frame). With the world
// extruded vertically (seed Section 6.4.1), a base pose is collision free in 3-D exactly when this
// projection stays off the blocked cells, so base and arm are checked together in 2-D.
#include <mobimo/core/model.hpp>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace mobimo::nav {

struct Footprint {
  /// Convex hull, counter-clockwise, base frame [m]; covers every shape's projection.
  std::vector<Eigen::Vector2d> polygon;
  /// Discs (centre in the base frame, radius) whose union covers the polygon's bounding box.
  std::vector<Eigen::Vector2d> disc_centers;
  double disc_radius = 0.0;
  /// [m] largest distance of a polygon vertex from the base origin
  double reach = 0.0;
};

/// Footprint of the robot in `urdf_path` with the configuration q (dim model.nq; the planar base
/// joints are ignored: the footprint is in the base frame `base_link`). Circles are replaced by
/// circumscribed 16-gons. `disc_overshoot` bounds how far the disc cover sticks out of the
/// bounding box sideways [m].
Footprint robotFootprint(const core::Model& model, const std::string& urdf_path,
                         const Eigen::VectorXd& q, const std::string& base_link = "base_link",
                         double disc_overshoot = 0.015);

/// A footprint from a polygon (any orientation; its hull is taken) with its disc cover.
Footprint footprintFromPolygon(const std::vector<Eigen::Vector2d>& points,
                               double disc_overshoot = 0.015);

/// Convex hull (Andrew's monotone chain), counter-clockwise, collinear points dropped.
std::vector<Eigen::Vector2d> convexHull(std::vector<Eigen::Vector2d> points);

/// The polygon placed at base pose (x, y, theta) in the map frame.
std::vector<Eigen::Vector2d> placeFootprint(const std::vector<Eigen::Vector2d>& polygon,
                                            const Eigen::Vector3d& pose);

}  // namespace mobimo::nav
