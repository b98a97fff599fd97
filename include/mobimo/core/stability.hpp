#pragma once
// Support polygon and static stability: the CoM projected on the ground (world xy) must lie
// inside the convex hull of the contact rectangles of the soles in support, shrunk by a margin.
#include <mobimo/core/data.hpp>
#include <mobimo/core/semantic.hpp>

#include <array>
#include <span>

namespace mobimo::core {

/// Convex polygon in the ground plane, counter-clockwise, fixed capacity (no allocation).
struct SupportPolygon {
  static constexpr int kCapacity = 32;
  std::array<Eigen::Vector2d, kCapacity> vertices;
  int size = 0;
};

/// A sole bound to a model frame (resolved once from a SoleRectangle).
struct Sole {
  int frame = 0;
  double min_x = 0, max_x = 0, min_y = 0, max_y = 0;
};
/// Resolve sole rectangles against a model; throws std::invalid_argument on unknown links.
std::vector<Sole> resolveSoles(const Model& model, const std::vector<SoleRectangle>& soles);

/// Convex hull (Andrew's monotone chain) of up to kCapacity points, counter-clockwise.
SupportPolygon convexHull(std::span<const Eigen::Vector2d> points);

/// Support polygon of the given soles (after forwardKinematics): hull of their rectangle
/// corners projected on the world xy plane. Double support = both soles, single = one.
SupportPolygon supportPolygon(const Model& model, const Data& data, std::span<const Sole> soles);

/// Signed distance [m] from a point to a convex polygon boundary: > 0 inside, < 0 outside.
double signedDistance(const SupportPolygon& polygon, const Eigen::Vector2d& point);

struct StabilityResult {
  bool stable = false;    ///< CoM projection at least `margin` inside the polygon
  double margin_m = 0.0;  ///< signed distance of the CoM projection to the polygon boundary
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< world CoM [m]
};

/// Static stability of the current pose (after forwardKinematics) on the given soles.
StabilityResult checkStaticStability(const Model& model, const Data& data,
                                     std::span<const Sole> soles, double margin_m = 0.01);

}  // namespace mobimo::core
