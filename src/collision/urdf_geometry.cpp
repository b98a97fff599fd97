#include <mobimo/collision/urdf_geometry.hpp>
#include <mobimo/core/model.hpp>
#include <mobimo/core/urdf_check.hpp>

#include <urdf_parser/urdf_parser.h>
#include <pugixml.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace mobimo::collision {

namespace fs = std::filesystem;

namespace {

core::Transform toTransform(const urdf::Pose& pose) {
  core::Transform t;
  Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  t.rotation = q.normalized().toRotationMatrix();
  t.translation = {pose.position.x, pose.position.y, pose.position.z};
  return t;
}

std::optional<Shape> toShape(const urdf::Geometry& geometry, const std::string& base_dir,
                             const std::string& link, const std::string& source) {
  switch (geometry.type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(geometry);
      return Box{{b.dim.x, b.dim.y, b.dim.z}};
    }
    case urdf::Geometry::SPHERE:
      return Sphere{static_cast<const urdf::Sphere&>(geometry).radius};
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(geometry);
      return Cylinder{c.radius, c.length};
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(geometry);
      try {
        return Mesh{resolveMeshPath(m.filename, base_dir), {m.scale.x, m.scale.y, m.scale.z}};
      } catch (const GeometryError& e) {
        throw GeometryError(source + ": link '" + link + "': " + e.what());
      }
    }
  }
  return std::nullopt;
}

std::vector<LinkGeometry> readGeometry(const std::string& xml, const std::string& base_dir,
                                       const std::string& source) {
  core::checkUrdfText(xml, source);  // depth and numbers, before the recursive parser
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml);
  if (!urdf) throw core::ModelError(source + ": cannot parse URDF");

  // urdfdom keeps links in a map; take the document order from the XML itself
  std::vector<std::string> order;
  pugi::xml_document doc;
  if (doc.load_string(xml.c_str())) {
    for (pugi::xml_node link : doc.child("robot").children("link")) {
      order.emplace_back(link.attribute("name").value());
    }
  }
  if (order.size() != urdf->links_.size()) {
    order.clear();
    for (const auto& [name, link] : urdf->links_) order.push_back(name);
  }

  std::vector<LinkGeometry> out;
  for (const std::string& name : order) {
    const urdf::LinkConstSharedPtr link = urdf->getLink(name);
    if (!link) continue;
    std::vector<urdf::CollisionSharedPtr> collisions = link->collision_array;
    if (collisions.empty() && link->collision) collisions.push_back(link->collision);
    LinkGeometry geometry{name, {}};
    for (const auto& collision : collisions) {
      if (!collision || !collision->geometry) continue;
      if (auto shape = toShape(*collision->geometry, base_dir, name, source)) {
        geometry.shapes.push_back({std::move(*shape), toTransform(collision->origin)});
      }
    }
    if (!geometry.shapes.empty()) out.push_back(std::move(geometry));
  }
  return out;
}

}  // namespace

std::string resolveMeshPath(const std::string& uri, const std::string& base_dir) {
  const fs::path base = base_dir.empty() ? fs::path(".") : fs::path(base_dir);
  std::vector<fs::path> candidates;
  constexpr std::string_view kFile = "file://", kPackage = "package://";
  if (uri.starts_with(kPackage)) {
    const std::string rest = uri.substr(kPackage.size());
    const auto slash = rest.find('/');
    const std::string inside = slash == std::string::npos ? rest : rest.substr(slash + 1);
    for (fs::path dir = fs::absolute(base).lexically_normal();; dir = dir.parent_path()) {
      candidates.push_back(dir / rest);
      candidates.push_back(dir / inside);
      if (dir == dir.parent_path()) break;
    }
  } else {
    const fs::path path(uri.starts_with(kFile) ? uri.substr(kFile.size()) : uri);
    candidates.push_back(path.is_absolute() ? path : base / path);
  }
  for (const auto& candidate : candidates) {
    if (fs::is_regular_file(candidate)) return candidate.lexically_normal().string();
  }
  throw GeometryError("mesh file '" + uri + "' not found (looked in '" +
                      candidates.front().parent_path().string() + "' and " +
                      std::to_string(candidates.size() - 1) + " other places)");
}

std::vector<LinkGeometry> readUrdfCollisionGeometry(const std::string& urdf_path) {
  std::ifstream in(urdf_path);
  if (!in) throw core::ModelError(urdf_path + ": cannot open URDF file");
  std::stringstream text;
  text << in.rdbuf();
  return readGeometry(text.str(), fs::path(urdf_path).parent_path().string(), urdf_path);
}

std::vector<LinkGeometry> readUrdfCollisionGeometryFromString(const std::string& xml,
                                                              const std::string& base_dir,
                                                              const std::string& source) {
  return readGeometry(xml, base_dir, source);
}

}  // namespace mobimo::collision
