#include <mobimo/nav/footprint_validator.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace mobimo::nav {

namespace {

// keep the part of `in` on the side where dot(axis, p) * sign <= limit * sign
std::vector<Eigen::Vector2d> clip(const std::vector<Eigen::Vector2d>& in, int axis, double limit,
                                  bool keep_below) {
  std::vector<Eigen::Vector2d> out;
  const auto inside = [&](const Eigen::Vector2d& p) {
    return keep_below ? p[axis] <= limit : p[axis] >= limit;
  };
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector2d& a = in[i];
    const Eigen::Vector2d& b = in[(i + 1) % in.size()];
    const bool ia = inside(a), ib = inside(b);
    if (ia) out.push_back(a);
    if (ia != ib) {
      const double t = (limit - a[axis]) / (b[axis] - a[axis]);
      out.push_back(a + t * (b - a));
    }
  }
  return out;
}

double angleDifference(double a, double b) {
  double d = std::fmod(b - a + std::numbers::pi, 2 * std::numbers::pi);
  if (d < 0) d += 2 * std::numbers::pi;
  return d - std::numbers::pi;
}

}  // namespace

double clippedArea(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& lo,
                   const Eigen::Vector2d& hi) {
  std::vector<Eigen::Vector2d> p = clip(polygon, 0, lo.x(), false);
  p = clip(p, 0, hi.x(), true);
  p = clip(p, 1, lo.y(), false);
  p = clip(p, 1, hi.y(), true);
  double area = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& a = p[i];
    const Eigen::Vector2d& b = p[(i + 1) % p.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  return std::abs(area) / 2;
}

std::optional<Eigen::Vector2i> footprintCollision(const world::OccupancyGrid& grid,
                                                  const std::vector<Eigen::Vector2d>& polygon,
                                                  const Eigen::Vector3d& pose) {
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  std::vector<Eigen::Vector2d> placed;
  placed.reserve(polygon.size());
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& p : polygon) {
    placed.emplace_back(pose.x() + c * p.x() - s * p.y(), pose.y() + s * p.x() + c * p.y());
    lo = lo.cwiseMin(placed.back());
    hi = hi.cwiseMax(placed.back());
  }
  const int x0 = static_cast<int>(std::floor((lo.x() - grid.origin.x()) / grid.resolution));
  const int x1 = static_cast<int>(std::floor((hi.x() - grid.origin.x()) / grid.resolution));
  const int y0 = static_cast<int>(std::floor((lo.y() - grid.origin.y()) / grid.resolution));
  const int y1 = static_cast<int>(std::floor((hi.y() - grid.origin.y()) / grid.resolution));
  constexpr double kMinArea = 1e-12;  // [m^2]: touching is not overlapping
  for (int iy = y0; iy <= y1; ++iy)
    for (int ix = x0; ix <= x1; ++ix) {
      const bool outside = ix < 0 || iy < 0 || ix >= grid.width || iy >= grid.height;
      if (!outside && grid.at(ix, iy) == world::Cell::Free) continue;
      const Eigen::Vector2d cell_lo(grid.origin.x() + ix * grid.resolution,
                                    grid.origin.y() + iy * grid.resolution);
      const Eigen::Vector2d cell_hi = cell_lo.array() + grid.resolution;
      if (clippedArea(placed, cell_lo, cell_hi) > kMinArea) return Eigen::Vector2i(ix, iy);
    }
  return std::nullopt;
}

ValidationResult validatePath(const world::OccupancyGrid& grid,
                              const std::vector<Eigen::Vector2d>& polygon,
                              const std::vector<Eigen::Vector3d>& path, double step_m,
                              double step_rad) {
  if (!(step_m > 0) || !(step_rad > 0))
    throw std::invalid_argument("validatePath: steps must be positive");
  ValidationResult r;
  const auto check = [&](const Eigen::Vector3d& pose, std::size_t segment) {
    ++r.poses_checked;
    if (const auto cell = footprintCollision(grid, polygon, pose)) {
      r.valid = false;
      r.first_collision = pose;
      r.segment = segment;
      r.cell = *cell;
      return false;
    }
    return true;
  };
  if (path.empty()) return r;
  if (!check(path.front(), 0)) return r;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector3d& a = path[i - 1];
    const Eigen::Vector3d& b = path[i];
    const double dth = angleDifference(a.z(), b.z());
    const int n = std::max(1, static_cast<int>(std::ceil(std::max((b - a).head<2>().norm() / step_m,
                                                                  std::abs(dth) / step_rad))));
    for (int k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      if (!check({a.x() + t * (b.x() - a.x()), a.y() + t * (b.y() - a.y()), a.z() + t * dth},
                 i - 1))
        return r;
    }
  }
  return r;
}

}  // namespace mobimo::nav
