#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/stability.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mobimo::core {
namespace {

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

double distanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

}  // namespace

std::vector<Sole> resolveSoles(const Model& model, const std::vector<SoleRectangle>& soles) {
  std::vector<Sole> resolved;
  for (const SoleRectangle& s : soles) {
    if (s.min_x > s.max_x || s.min_y > s.max_y)
      throw std::invalid_argument("sole rectangle of '" + s.link + "' has min > max");
    resolved.push_back({model.frameIndex(s.link), s.min_x, s.max_x, s.min_y, s.max_y});
  }
  return resolved;
}

SupportPolygon convexHull(std::span<const Eigen::Vector2d> input) {
  if (input.size() > static_cast<size_t>(SupportPolygon::kCapacity))
    throw std::invalid_argument("convexHull: at most " + std::to_string(SupportPolygon::kCapacity) +
                                " points");
  std::array<Eigen::Vector2d, SupportPolygon::kCapacity> points;
  const int n = static_cast<int>(input.size());
  std::copy(input.begin(), input.end(), points.begin());
  std::sort(points.begin(), points.begin() + n, [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  SupportPolygon hull;
  if (n < 3) {
    std::copy(points.begin(), points.begin() + n, hull.vertices.begin());
    hull.size = n;
    return hull;
  }
  // Andrew's monotone chain; scratch of 2n points fits on the stack.
  std::array<Eigen::Vector2d, 2 * SupportPolygon::kCapacity> h;
  int k = 0;
  for (int i = 0; i < n; ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], points[i]) <= 0) --k;
    h[k++] = points[i];
  }
  for (int i = n - 2, t = k + 1; i >= 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], points[i]) <= 0) --k;
    h[k++] = points[i];
  }
  hull.size = std::min(k - 1, SupportPolygon::kCapacity);
  std::copy(h.begin(), h.begin() + hull.size, hull.vertices.begin());
  return hull;
}

SupportPolygon supportPolygon(const Model& model, const Data& data, std::span<const Sole> soles) {
  std::array<Eigen::Vector2d, SupportPolygon::kCapacity> corners;
  int n = 0;
  for (const Sole& sole : soles) {
    if (n + 4 > SupportPolygon::kCapacity)
      throw std::invalid_argument("supportPolygon: too many soles");
    const Transform pose = framePose(model, data, sole.frame);
    for (const double x : {sole.min_x, sole.max_x})
      for (const double y : {sole.min_y, sole.max_y})
        corners[static_cast<size_t>(n++)] = (pose * Eigen::Vector3d(x, y, 0.0)).head<2>();
  }
  return convexHull(std::span<const Eigen::Vector2d>(corners.data(), static_cast<size_t>(n)));
}

double signedDistance(const SupportPolygon& polygon, const Eigen::Vector2d& point) {
  const int n = polygon.size;
  if (n == 0) return -std::numeric_limits<double>::infinity();
  if (n == 1) return -(polygon.vertices[0] - point).norm();
  double boundary = std::numeric_limits<double>::infinity();
  bool inside = n >= 3;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = polygon.vertices[static_cast<size_t>(i)];
    const Eigen::Vector2d& b = polygon.vertices[static_cast<size_t>((i + 1) % n)];
    boundary = std::min(boundary, distanceToSegment(point, a, b));
    if (cross(a, b, point) < 0) inside = false;  // right of a CCW edge: outside
  }
  return inside ? boundary : -boundary;
}

StabilityResult checkStaticStability(const Model& model, const Data& data,
                                     std::span<const Sole> soles, double margin_m) {
  StabilityResult result;
  result.com = centerOfMass(model, data);
  const SupportPolygon polygon = supportPolygon(model, data, soles);
  result.margin_m = signedDistance(polygon, result.com.head<2>());
  result.stable = result.margin_m >= margin_m;
  return result;
}

}  // namespace mobimo::core
