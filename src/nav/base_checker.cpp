#include <mobimo/nav/base_checker.hpp>

#include <mobimo/core/data.hpp>
#include <mobimo/core/kinematics.hpp>

#include <cmath>
#include <limits>

namespace mobimo::nav {

namespace {
// Blocked-free cells start at this (finite, so that the parabola arithmetic stays defined).
constexpr double kFar = 1e20;

// 1-D squared distance transform of f (Felzenszwalb & Huttenlocher 2012), in cell units:
// d[q] = min_p (q - p)^2 + f[p]. v, z: scratch of size n and n + 1.
void edt1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& v,
           std::vector<double>& z) {
  const int n = static_cast<int>(f.size());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const auto at = [](const std::vector<double>& x, int i) {
    return x[static_cast<std::size_t>(i)];
  };
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = 1; q < n; ++q) {
    double s;
    while (true) {
      const int p = v[static_cast<std::size_t>(k)];
      s = ((at(f, q) + double(q) * q) - (at(f, p) + double(p) * p)) / (2.0 * (q - p));
      if (s > z[static_cast<std::size_t>(k)] || k == 0) break;
      --k;
    }
    if (s <= z[static_cast<std::size_t>(k)]) {  // k == 0: q replaces the first parabola
      v[0] = q;
      z[1] = kInf;
      continue;
    }
    ++k;
    v[static_cast<std::size_t>(k)] = q;
    z[static_cast<std::size_t>(k)] = s;
    z[static_cast<std::size_t>(k) + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[static_cast<std::size_t>(k) + 1] < q) ++k;
    const int p = v[static_cast<std::size_t>(k)];
    d[static_cast<std::size_t>(q)] = double(q - p) * (q - p) + at(f, p);
  }
}
}  // namespace

std::vector<float> distanceTransform(const world::OccupancyGrid& g) {
  const int w = g.width, h = g.height;
  std::vector<double> grid(static_cast<std::size_t>(w) * h);
  for (int iy = 0; iy < h; ++iy)
    for (int ix = 0; ix < w; ++ix)
      grid[static_cast<std::size_t>(iy) * w + ix] = g.at(ix, iy) == world::Cell::Free ? kFar : 0.0;
  const int n = std::max(w, h);
  std::vector<double> f(static_cast<std::size_t>(n)), d(static_cast<std::size_t>(n)),
      z(static_cast<std::size_t>(n) + 1);
  std::vector<int> v(static_cast<std::size_t>(n));
  // columns, then rows
  f.resize(static_cast<std::size_t>(h));
  d.resize(static_cast<std::size_t>(h));
  for (int ix = 0; ix < w; ++ix) {
    for (int iy = 0; iy < h; ++iy)
      f[static_cast<std::size_t>(iy)] = grid[static_cast<std::size_t>(iy) * w + ix];
    edt1d(f, d, v, z);
    for (int iy = 0; iy < h; ++iy)
      grid[static_cast<std::size_t>(iy) * w + ix] = d[static_cast<std::size_t>(iy)];
  }
  f.resize(static_cast<std::size_t>(w));
  d.resize(static_cast<std::size_t>(w));
  std::vector<float> out(grid.size());
  for (int iy = 0; iy < h; ++iy) {
    for (int ix = 0; ix < w; ++ix)
      f[static_cast<std::size_t>(ix)] = grid[static_cast<std::size_t>(iy) * w + ix];
    edt1d(f, d, v, z);
    for (int ix = 0; ix < w; ++ix)
      out[static_cast<std::size_t>(iy) * w + ix] =
          static_cast<float>(std::sqrt(d[static_cast<std::size_t>(ix)]) * g.resolution);
  }
  return out;
}

GridChecker::GridChecker(const world::OccupancyGrid& grid, Footprint footprint, double clearance)
    : grid_(grid),
      footprint_(std::move(footprint)),
      clearance_(clearance),
      distance_(distanceTransform(grid)) {
  if (clearance < 0) throw std::invalid_argument("GridChecker: clearance must be >= 0");
  if (footprint_.disc_centers.empty()) throw std::invalid_argument("GridChecker: empty footprint");
}

double GridChecker::clearanceAt(const Eigen::Vector3d& pose) const {
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  const double half_diagonal = grid_.resolution * std::sqrt(0.5);
  const Eigen::Vector2d lo = grid_.origin, hi = grid_.maxCorner();
  double worst = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& d : footprint_.disc_centers) {
    const Eigen::Vector2d p(pose.x() + c * d.x() - s * d.y(), pose.y() + s * d.x() + c * d.y());
    // the map border counts as blocked
    const double border =
        std::min({p.x() - lo.x(), p.y() - lo.y(), hi.x() - p.x(), hi.y() - p.y()});
    if (border <= 0) return border - footprint_.disc_radius;
    const Eigen::Vector2i cell = grid_.cellOf(p);
    const float centre_distance =
        distance_[static_cast<std::size_t>(cell.y()) * grid_.width + cell.x()];
    // nearest blocked square from p >= its centre's distance - the square's half diagonal - |p -
    // centre|
    const double lower = static_cast<double>(centre_distance) - half_diagonal -
                         (p - grid_.cellCenter(cell.x(), cell.y())).norm();
    worst = std::min({worst, lower - footprint_.disc_radius, border - footprint_.disc_radius});
  }
  return worst;
}

bool GridChecker::isValid(const Eigen::Vector3d& pose) const {
  return clearanceAt(pose) > clearance_;
}

OctoMapChecker::OctoMapChecker(const core::Model& model, const std::string& urdf_path,
                               const world::OccupancyGrid& grid, const Eigen::VectorXd& q_travel,
                               double height)
    : model_(model), grid_(grid), data_(std::make_unique<core::Data>(model)), q_(q_travel) {
  if (q_.size() != model.nq)
    throw std::invalid_argument("OctoMapChecker: q_travel has the wrong size");
  world_ = std::make_unique<collision::CollisionWorld>(
      collision::CollisionWorld::fromUrdfFile(model, urdf_path));
  collision::OctoMap map;
  map.tree = world::extrudeToOctoMap(grid, height);
  world_->addObject("extruded_map", map, core::Transform{});
}

OctoMapChecker::~OctoMapChecker() = default;

bool OctoMapChecker::isValid(const Eigen::Vector3d& pose) {
  // the whole robot must stand on the map
  if (!grid_.containsPoint(pose.head<2>())) return false;
  q_.head<3>() = pose;
  core::forwardKinematics(model_, *data_, q_);
  world_->update(*data_);
  return !world_->inEnvironmentCollision();
}

}  // namespace mobimo::nav
