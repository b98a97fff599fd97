#include "obstacles.hpp"

#include <cmath>

namespace mobimo::world::detail {
namespace {

Obstacle box(const std::string& name, const Eigen::Vector3d& size, const Eigen::Vector3d& center,
             double yaw) {
  Obstacle o;
  o.name = name;
  o.shape = collision::Box{size};
  o.pose = core::transformFromXyzRpy(center, {0, 0, yaw});
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double hx = size.x() / 2, hy = size.y() / 2;
  for (const auto& [sx, sy] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
    const double lx = sx * hx, ly = sy * hy;
    o.polygon.emplace_back(center.x() + c * lx - s * ly, center.y() + s * lx + c * ly);
  }
  o.z_min = center.z() - size.z() / 2;
  o.z_max = center.z() + size.z() / 2;
  return o;
}

Obstacle cylinder(const std::string& name, double radius, double length,
                  const Eigen::Vector3d& center) {
  Obstacle o;
  o.name = name;
  o.shape = collision::Cylinder{radius, length};
  o.pose = core::transformFromXyzRpy(center, {0, 0, 0});
  o.disc = true;
  o.center = center.head<2>();
  o.radius = radius;
  o.z_min = center.z() - length / 2;
  o.z_max = center.z() + length / 2;
  return o;
}

}  // namespace

std::vector<Obstacle> obstaclesOf(const WorldState& state, const ObstacleFilter& filter) {
  const WorldDescription& w = state.description();
  std::vector<Obstacle> out;
  for (const Wall& wall : w.walls) {
    const Eigen::Vector2d d = wall.to - wall.from;
    const Eigen::Vector2d mid = (wall.from + wall.to) / 2;
    // walls overlap at corners by half a thickness so that corners are closed
    out.push_back(box(wall.name, {d.norm() + wall.thickness, wall.thickness, wall.height},
                      {mid.x(), mid.y(), wall.height / 2}, std::atan2(d.y(), d.x())));
  }
  if (filter.closed_doors)
    for (std::size_t i = 0; i < w.doors.size(); ++i) {
      const Door& d = w.doors[i];
      if (state.doors()[i]) continue;
      out.push_back(box("door:" + d.name, {d.width, 0.05, d.height},
                        {d.center.x(), d.center.y(), d.height / 2}, d.yaw));
    }
  for (const Furniture& f : w.furniture)
    for (const Part& p : f.parts)
      out.push_back(box(f.name, p.size, f.toWorld(p.center), f.pose.z()));
  if (filter.persons)
    for (const Person& p : w.persons)
      out.push_back(cylinder(p.name, p.radius, p.height, {p.pose.x(), p.pose.y(), p.height / 2}));
  if (filter.objects)
    for (std::size_t i = 0; i < w.objects.size(); ++i) {
      const Object& o = w.objects[i];
      const ObjectState& s = state.objects()[i];
      if (state.attached() && *state.attached() == o.name) continue;
      if (const auto* b = std::get_if<collision::Box>(&o.geometry)) {
        out.push_back(box(o.name, b->size, s.position, s.yaw));
      } else if (const auto* c = std::get_if<collision::Cylinder>(&o.geometry)) {
        out.push_back(cylinder(o.name, c->radius, c->length, s.position));
      } else if (const auto* sp = std::get_if<collision::Sphere>(&o.geometry)) {
        Obstacle ob = cylinder(o.name, sp->radius, 2 * sp->radius, s.position);
        ob.shape = *sp;
        out.push_back(ob);
      }
    }
  return out;
}

}  // namespace mobimo::world::detail
