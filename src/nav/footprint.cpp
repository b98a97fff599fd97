#include <mobimo/nav/footprint.hpp>

#include <mobimo/collision/urdf_geometry.hpp>
#include <mobimo/core/data.hpp>
#include <mobimo/core/kinematics.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace mobimo::nav {

std::vector<Eigen::Vector2d> convexHull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

Footprint footprintFromPolygon(const std::vector<Eigen::Vector2d>& points, double overshoot) {
  Footprint f;
  f.polygon = convexHull(points);
  if (f.polygon.size() < 3) throw std::invalid_argument("footprint: fewer than 3 hull points");
  if (!(overshoot > 0)) throw std::invalid_argument("footprint: disc overshoot must be positive");
  Eigen::Vector2d lo = f.polygon[0], hi = f.polygon[0];
  for (const auto& v : f.polygon) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
    f.reach = std::max(f.reach, v.norm());
  }
  // discs along the longer side of the bounding box: radius^2 = (L / 2n)^2 + (W / 2)^2
  const Eigen::Vector2d size = hi - lo, mid = (lo + hi) / 2;
  const bool along_x = size.x() >= size.y();
  const double length = along_x ? size.x() : size.y(), width = along_x ? size.y() : size.x();
  const double half_w = width / 2;
  // smallest n with radius - half_w <= overshoot
  const double max_half_piece = std::sqrt(std::pow(half_w + overshoot, 2) - half_w * half_w);
  const int n = std::max(1, static_cast<int>(std::ceil(length / (2 * max_half_piece))));
  f.disc_radius = std::hypot(length / (2.0 * n), half_w);
  for (int i = 0; i < n; ++i) {
    const double s = -length / 2 + (i + 0.5) * length / n;
    f.disc_centers.push_back(along_x ? Eigen::Vector2d(mid.x() + s, mid.y())
                                     : Eigen::Vector2d(mid.x(), mid.y() + s));
  }
  return f;
}

Footprint robotFootprint(const core::Model& model, const std::string& urdf_path,
                         const Eigen::VectorXd& q, const std::string& base_link,
                         double disc_overshoot) {
  if (q.size() != model.nq)
    throw std::invalid_argument("robotFootprint: q has " + std::to_string(q.size()) +
                                " values, the model " + std::to_string(model.nq));
  core::Data data(model);
  core::forwardKinematics(model, data, q);
  core::updateFramePoses(model, data);
  const int base = model.frameIndex(base_link);  // throws naming an unknown link
  const core::Transform base_inv = data.frame_poses[static_cast<std::size_t>(base)].inverse();
  std::vector<Eigen::Vector2d> points;
  constexpr int kSides = 16;
  const double circumscribe = 1.0 / std::cos(std::numbers::pi / kSides);
  for (const collision::LinkGeometry& link : collision::readUrdfCollisionGeometry(urdf_path)) {
    const std::optional<int> found = model.findFrame(link.link);
    if (!found) continue;
    const int frame = *found;
    const core::Transform link_in_base =
        base_inv * data.frame_poses[static_cast<std::size_t>(frame)];
    for (const collision::PlacedShape& placed : link.shapes) {
      const core::Transform t = link_in_base * placed.pose;
      const auto add = [&](const Eigen::Vector3d& local) {
        points.push_back((t * local).head<2>());
      };
      const auto circle = [&](const Eigen::Vector3d& center_local, double r, bool ball) {
        // ball: a horizontal circle of radius r about the projected centre; else the cap circle
        for (int k = 0; k < kSides; ++k) {
          const double a = 2 * std::numbers::pi * k / kSides;
          const double rc = r * circumscribe;
          if (ball) {
            const Eigen::Vector2d c = (t * center_local).head<2>();
            points.push_back(c + rc * Eigen::Vector2d(std::cos(a), std::sin(a)));
          } else {
            add(center_local + rc * Eigen::Vector3d(std::cos(a), std::sin(a), 0));
          }
        }
      };
      if (const auto* b = std::get_if<collision::Box>(&placed.shape)) {
        for (int k = 0; k < 8; ++k)
          add(Eigen::Vector3d((k & 1 ? 0.5 : -0.5) * b->size.x(),
                              (k & 2 ? 0.5 : -0.5) * b->size.y(),
                              (k & 4 ? 0.5 : -0.5) * b->size.z()));
      } else if (const auto* c = std::get_if<collision::Cylinder>(&placed.shape)) {
        circle({0, 0, c->length / 2}, c->radius, false);
        circle({0, 0, -c->length / 2}, c->radius, false);
      } else if (const auto* s = std::get_if<collision::Sphere>(&placed.shape)) {
        circle({0, 0, 0}, s->radius, true);
      } else if (const auto* cap = std::get_if<collision::Capsule>(&placed.shape)) {
        circle({0, 0, cap->length / 2}, cap->radius, true);
        circle({0, 0, -cap->length / 2}, cap->radius, true);
      } else {
        throw std::invalid_argument("robotFootprint: link " + link.link + " has a " +
                                    collision::shapeKind(placed.shape) +
                                    " (only primitives are supported)");
      }
    }
  }
  return footprintFromPolygon(points, disc_overshoot);
}

std::vector<Eigen::Vector2d> placeFootprint(const std::vector<Eigen::Vector2d>& polygon,
                                            const Eigen::Vector3d& pose) {
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  std::vector<Eigen::Vector2d> out;
  out.reserve(polygon.size());
  for (const auto& p : polygon)
    out.emplace_back(pose.x() + c * p.x() - s * p.y(), pose.y() + s * p.x() + c * p.y());
  return out;
}

}  // namespace mobimo::nav
