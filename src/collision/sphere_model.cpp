// Conservative sphere models of robot collision geometry, and their YAML files.
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/collision/sphere_model.hpp>
#include <mobimo/core/kinematics.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>

namespace mobimo::collision {

namespace {

/// File precision: centres to the nearest micrometre, radii rounded up after adding the largest
/// centre error (sqrt(3) / 2 um < 1 um), so a stored sphere encloses the computed one.
constexpr double kQuantum = 1e-6;

LinkSphere quantized(const Eigen::Vector3d& centre, double radius) {
  LinkSphere s;
  for (int k = 0; k < 3; ++k) s.centre[k] = std::round(centre[k] / kQuantum) * kQuantum;
  s.radius = std::ceil((radius + kQuantum) / kQuantum) * kQuantum;
  return s;
}

/// Cells per axis of a box grid: refine the longest cell until no cell's sphere reaches more than
/// `overshoot` beyond a face through that cell (sphere radius - half the cell side, per axis).
Eigen::Vector3i boxCells(const Eigen::Vector3d& size, double overshoot) {
  Eigen::Vector3i n(1, 1, 1);
  for (int guard = 0; guard < 100000; ++guard) {
    const Eigen::Vector3d cell = size.cwiseQuotient(n.cast<double>());
    const double radius = 0.5 * cell.norm();
    if (radius - 0.5 * cell.minCoeff() <= overshoot) break;
    int longest = 0;
    cell.maxCoeff(&longest);
    ++n[longest];
  }
  return n;
}

void coverBox(const Eigen::Vector3d& size, const core::Transform& pose, double overshoot,
              double padding, std::vector<LinkSphere>& out) {
  const Eigen::Vector3i n = boxCells(size, overshoot);
  const Eigen::Vector3d cell = size.cwiseQuotient(n.cast<double>());
  const double radius = 0.5 * cell.norm() + padding;
  for (int i = 0; i < n.x(); ++i)
    for (int j = 0; j < n.y(); ++j)
      for (int k = 0; k < n.z(); ++k) {
        const Eigen::Vector3d local =
            -0.5 * size + cell.cwiseProduct(Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5));
        out.push_back(quantized(pose * local, radius));
      }
}

/// Spheres on the z axis, each enclosing a slab of half-height h of a solid of radius `radius`:
/// r = sqrt(radius^2 + h^2). The slab count is the smallest whose spheres reach at most `target`
/// beyond the side (r - radius) and, for cylinders, beyond the end faces (r - h); when none does
/// (a disk wide against its thickness), the smallest within `overshoot`; when none does either,
/// cells (below).
void coverAxis(double radius, double length, bool end_faces, const core::Transform& pose,
               double target, double overshoot, double padding, std::vector<LinkSphere>& out) {
  const auto excess = [&](int n) {
    const double h = 0.5 * length / n;
    const double r = std::hypot(radius, h);
    return std::max(r - radius, end_faces ? r - h : 0.0);
  };
  int best = 0;
  for (const double limit : {target, overshoot}) {
    for (int n = 1; n <= 400 && best == 0; ++n)
      if (excess(n) <= limit) best = n;
    if (best > 0) break;
  }
  if (best == 0) {
    // a disk much wider than the overshoot: cells of side overshoot / sqrt(3) that touch the
    // solid; a cell sphere's centre lies within its radius of the solid, so it reaches at most
    // twice its radius (= overshoot) beyond it
    const double side = overshoot / std::sqrt(3.0);
    const Eigen::Vector3d size(2 * radius, 2 * radius, length);
    const Eigen::Vector3i n = (size / side).array().ceil().cast<int>().max(1);
    const Eigen::Vector3d cell = size.cwiseQuotient(n.cast<double>());
    const double r = 0.5 * cell.norm() + padding;
    for (int i = 0; i < n.x(); ++i)
      for (int j = 0; j < n.y(); ++j)
        for (int k = 0; k < n.z(); ++k) {
          const Eigen::Vector3d c =
              -0.5 * size + cell.cwiseProduct(Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5));
          // nearest point of the cell to the axis within the radius: the cell touches the solid
          const double nx = std::max(0.0, std::abs(c.x()) - 0.5 * cell.x());
          const double ny = std::max(0.0, std::abs(c.y()) - 0.5 * cell.y());
          if (std::hypot(nx, ny) <= radius) out.push_back(quantized(pose * c, r));
        }
    return;
  }
  const double h = 0.5 * length / best;
  const double r = std::hypot(radius, h) + padding;
  for (int i = 0; i < best; ++i) {
    const double z = -0.5 * length + (2 * i + 1) * h;
    out.push_back(quantized(pose * Eigen::Vector3d(0, 0, z), r));
  }
}

void coverVertices(const std::vector<Eigen::Vector3d>& vertices, const core::Transform& pose,
                   double overshoot, double padding, std::vector<LinkSphere>& out) {
  if (vertices.empty()) throw GeometryError("sphere model: a mesh without vertices");
  Eigen::Vector3d lo = vertices.front(), hi = vertices.front();
  for (const Eigen::Vector3d& v : vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  core::Transform box_pose = pose;
  box_pose.translation = pose * (0.5 * (lo + hi));
  // a flat mesh still gets cells of positive size
  coverBox((hi - lo).cwiseMax(Eigen::Vector3d::Constant(1e-9)), box_pose, overshoot, padding, out);
}

double finiteNonNegative(double value, const char* what) {
  if (!std::isfinite(value) || value < 0)
    throw GeometryError(std::string("sphere model: the ") + what +
                        " must be a finite non-negative number");
  return value;
}

}  // namespace

std::size_t SphereModel::numSpheres() const {
  std::size_t n = 0;
  for (const LinkSpheres& l : links) n += l.spheres.size();
  return n;
}

std::vector<LinkSphere> enclosingSpheres(const Shape& shape, const core::Transform& pose,
                                         const SphereModelOptions& options) {
  std::vector<LinkSphere> out;
  const double pad = options.padding;
  const auto limit = [&](double smallest_half_extent) {
    return std::max(
        1e-4, std::min(options.max_overshoot, options.relative_overshoot * smallest_half_extent));
  };
  if (const auto* s = std::get_if<Sphere>(&shape)) {
    out.push_back(quantized(pose.translation, finiteNonNegative(s->radius, "sphere radius") + pad));
  } else if (const auto* b = std::get_if<Box>(&shape)) {
    for (int k = 0; k < 3; ++k) finiteNonNegative(b->size[k], "box size");
    coverBox(b->size.cwiseMax(Eigen::Vector3d::Constant(1e-9)), pose,
             limit(0.5 * b->size.minCoeff()), pad, out);
  } else if (const auto* c = std::get_if<Cylinder>(&shape)) {
    const double r = finiteNonNegative(c->radius, "cylinder radius");
    const double l = std::max(finiteNonNegative(c->length, "cylinder length"), 1e-9);
    coverAxis(r, l, true, pose, limit(r), options.max_overshoot, pad, out);
  } else if (const auto* p = std::get_if<Capsule>(&shape)) {
    const double r = finiteNonNegative(p->radius, "capsule radius");
    const double l = finiteNonNegative(p->length, "capsule length");
    out.push_back(quantized(pose * Eigen::Vector3d(0, 0, -0.5 * l), r + pad));
    out.push_back(quantized(pose * Eigen::Vector3d(0, 0, 0.5 * l), r + pad));
    if (l > 0) coverAxis(r, l, false, pose, limit(r), options.max_overshoot, pad, out);
  } else if (const auto* m = std::get_if<Mesh>(&shape)) {
    coverVertices(loadMesh(m->file, m->scale).vertices, pose, options.max_overshoot, pad, out);
  } else if (const auto* t = std::get_if<TriangleMesh>(&shape)) {
    coverVertices(t->vertices, pose, options.max_overshoot, pad, out);
  } else {
    throw GeometryError(std::string("sphere model: a ") + shapeKind(shape) +
                        " cannot be covered by spheres");
  }
  return out;
}

SphereModel generateSphereModel(const std::vector<LinkGeometry>& links,
                                const core::SemanticDescription& semantic,
                                const SphereModelOptions& options) {
  if (!(options.max_overshoot > 0) || !std::isfinite(options.max_overshoot))
    throw std::invalid_argument("sphere model: max_overshoot must be a positive number of metres");
  if (!(options.relative_overshoot > 0) || !std::isfinite(options.relative_overshoot))
    throw std::invalid_argument("sphere model: relative_overshoot must be a positive fraction");
  if (!(options.padding >= 0) || !std::isfinite(options.padding))
    throw std::invalid_argument("sphere model: padding must be a non-negative number of metres");
  SphereModel model;
  model.robot = semantic.robot_name;
  model.options = options;
  for (const LinkGeometry& link : links) {
    LinkSpheres ls{link.link, {}};
    for (const PlacedShape& placed : link.shapes) {
      std::vector<LinkSphere> s = enclosingSpheres(placed.shape, placed.pose, options);
      ls.spheres.insert(ls.spheres.end(), s.begin(), s.end());
    }
    if (!ls.spheres.empty()) model.links.push_back(std::move(ls));
  }
  for (const core::DisabledCollision& pair : semantic.disabled_collisions)
    model.allowed_pairs.emplace_back(pair.link1, pair.link2);
  return model;
}

std::vector<std::pair<std::string, std::string>> findExactPairs(const std::string& urdf_path,
                                                                const SphereModel& model,
                                                                int samples) {
  const core::Model robot = core::buildModelFromUrdfFile(urdf_path);
  core::Data data(robot);
  CollisionWorld world = CollisionWorld::fromUrdfFile(robot, urdf_path);
  const auto allowed = [&](const std::string& a, const std::string& b) {
    for (const auto& [x, y] : model.allowed_pairs)
      if ((x == a && y == b) || (x == b && y == a)) return true;
    return false;
  };
  struct Pair {
    std::size_t a, b;
    int fcl_free = 0, spheres_overlap_when_free = 0;
  };
  std::vector<Pair> pairs;
  std::vector<int> body(model.links.size()), frame(model.links.size());
  for (std::size_t i = 0; i < model.links.size(); ++i) {
    frame[i] = robot.frameIndex(model.links[i].link);
    body[i] = robot.frames[static_cast<std::size_t>(frame[i])].body;
  }
  for (std::size_t i = 0; i < model.links.size(); ++i)
    for (std::size_t j = i + 1; j < model.links.size(); ++j)
      if (body[i] != body[j] && !allowed(model.links[i].link, model.links[j].link))
        pairs.push_back({i, j});
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::vector<Eigen::Vector3d>> centres(model.links.size());
  for (int sample = 0; sample < samples; ++sample) {
    Eigen::VectorXd q(robot.nq);
    for (int k = 0; k < robot.nq; ++k) {
      const double lo = std::isfinite(robot.lower_limits[k]) ? robot.lower_limits[k] : -M_PI;
      const double hi = std::isfinite(robot.upper_limits[k]) ? robot.upper_limits[k] : M_PI;
      q[k] = lo + unit(rng) * (hi - lo);
    }
    core::forwardKinematics(robot, data, q);
    world.update(data);
    std::map<std::pair<std::string, std::string>, bool> colliding;
    for (const CollisionPair& c : world.collidingPairs(CheckScope::Self))
      colliding[{c.first, c.second}] = colliding[{c.second, c.first}] = true;
    for (std::size_t i = 0; i < model.links.size(); ++i) {
      const core::Transform pose = core::framePose(robot, data, frame[i]);
      centres[i].clear();
      for (const LinkSphere& s : model.links[i].spheres) centres[i].push_back(pose * s.centre);
    }
    for (Pair& p : pairs) {
      if (colliding.count({model.links[p.a].link, model.links[p.b].link})) continue;
      ++p.fcl_free;
      bool overlap = false;
      for (std::size_t u = 0; u < centres[p.a].size() && !overlap; ++u)
        for (std::size_t v = 0; v < centres[p.b].size() && !overlap; ++v)
          overlap = (centres[p.a][u] - centres[p.b][v]).norm() <
                    model.links[p.a].spheres[u].radius + model.links[p.b].spheres[v].radius;
      p.spheres_overlap_when_free += overlap;
    }
  }
  std::vector<std::pair<std::string, std::string>> exact;
  for (const Pair& p : pairs)
    if (p.fcl_free > 0 && 2 * p.spheres_overlap_when_free > p.fcl_free)
      exact.emplace_back(model.links[p.a].link, model.links[p.b].link);
  return exact;
}

SphereModel generateSphereModelForUrdf(const std::string& urdf_path,
                                       const SphereModelOptions& options) {
  SphereModel model = generateSphereModel(readUrdfCollisionGeometry(urdf_path),
                                          core::loadSemanticDescriptionFor(urdf_path), options);
  model.exact_pairs = findExactPairs(urdf_path, model);
  return model;
}

std::string sphereModelPathFor(const std::string& urdf_path) {
  std::filesystem::path p(urdf_path);
  p.replace_extension(".spheres.yaml");
  return p.string();
}

std::string sphereModelToYaml(const SphereModel& model) {
  std::ostringstream out;
  char line[160];
  out << "# Conservative collision spheres (every point of every URDF collision shape lies in a\n"
         "# sphere of its link), generated by `mobimo collision spheres`; do not edit by hand.\n";
  out << "robot: " << (model.robot.empty() ? "\"\"" : model.robot) << "\n";
  std::snprintf(line, sizeof line, "max_overshoot: %.6f\nrelative_overshoot: %.6f\npadding: %.6f\n",
                model.options.max_overshoot, model.options.relative_overshoot,
                model.options.padding);
  out << line << "links:\n";
  for (const LinkSpheres& l : model.links) {
    out << "  - link: " << l.link << "\n    spheres:  # [x, y, z, radius] in the link frame [m]\n";
    for (const LinkSphere& s : l.spheres) {
      std::snprintf(line, sizeof line, "      - [%.6f, %.6f, %.6f, %.6f]\n", s.centre.x(),
                    s.centre.y(), s.centre.z(), s.radius);
      out << line;
    }
  }
  out << "allowed_pairs:  # SRDF disable_collisions\n";
  for (const auto& [a, b] : model.allowed_pairs) out << "  - [" << a << ", " << b << "]\n";
  out << "exact_pairs:  # checked with FCL: their spheres overlap where the shapes are apart\n";
  for (const auto& [a, b] : model.exact_pairs) out << "  - [" << a << ", " << b << "]\n";
  return out.str();
}

void writeSphereModel(const SphereModel& model, const std::string& path) {
  std::ofstream file(path);
  if (!file) throw GeometryError("cannot write sphere file '" + path + "'");
  file << sphereModelToYaml(model);
  if (!file) throw GeometryError("cannot write sphere file '" + path + "'");
}

SphereModel parseSphereModel(const std::string& text, const std::string& source) {
  const auto fail = [&](const YAML::Node& node, const std::string& what) -> GeometryError {
    const int line = node.IsDefined() ? node.Mark().line + 1 : 0;
    return GeometryError(source + (line > 0 ? ":" + std::to_string(line) : "") + ": " + what);
  };
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw GeometryError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw GeometryError(source + ": a sphere file must be a YAML map");
  const auto number = [&](const YAML::Node& node, const std::string& what, bool positive) {
    double value = 0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      throw fail(node, what + " must be a number");
    }
    if (!std::isfinite(value) || value < 0 || (positive && value == 0))
      throw fail(
          node, what + " must be a finite " + (positive ? "positive" : "non-negative") + " number");
    return value;
  };
  SphereModel model;
  try {
    if (root["robot"]) model.robot = root["robot"].as<std::string>();
    if (!root["max_overshoot"]) throw fail(root, "missing key 'max_overshoot'");
    model.options.max_overshoot = number(root["max_overshoot"], "max_overshoot", true);
    if (root["padding"]) model.options.padding = number(root["padding"], "padding", false);
    if (root["relative_overshoot"])
      model.options.relative_overshoot =
          number(root["relative_overshoot"], "relative_overshoot", true);
    const YAML::Node links = root["links"];
    if (!links || !links.IsSequence()) throw fail(root, "missing sequence 'links'");
    for (const YAML::Node& l : links) {
      if (!l.IsMap() || !l["link"] || !l["spheres"] || !l["spheres"].IsSequence())
        throw fail(l, "each link needs 'link' and a sequence 'spheres'");
      LinkSpheres ls{l["link"].as<std::string>(), {}};
      for (const YAML::Node& s : l["spheres"]) {
        if (!s.IsSequence() || s.size() != 4) throw fail(s, "a sphere is [x, y, z, radius]");
        LinkSphere sphere;
        for (int k = 0; k < 3; ++k) {
          sphere.centre[k] = s[k].as<double>();
          if (!std::isfinite(sphere.centre[k])) throw fail(s, "a sphere centre must be finite");
        }
        sphere.radius = number(s[3], "a sphere radius", false);
        ls.spheres.push_back(sphere);
      }
      model.links.push_back(std::move(ls));
    }
    if (const YAML::Node pairs = root["allowed_pairs"]; pairs) {
      if (!pairs.IsSequence()) throw fail(pairs, "'allowed_pairs' must be a sequence");
      for (const YAML::Node& p : pairs) {
        if (!p.IsSequence() || p.size() != 2) throw fail(p, "an allowed pair is [link, link]");
        model.allowed_pairs.emplace_back(p[0].as<std::string>(), p[1].as<std::string>());
      }
    }
    if (const YAML::Node pairs = root["exact_pairs"]; pairs) {
      if (!pairs.IsSequence()) throw fail(pairs, "'exact_pairs' must be a sequence");
      for (const YAML::Node& p : pairs) {
        if (!p.IsSequence() || p.size() != 2) throw fail(p, "an exact pair is [link, link]");
        model.exact_pairs.emplace_back(p[0].as<std::string>(), p[1].as<std::string>());
      }
    }
  } catch (const YAML::Exception& e) {
    throw GeometryError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return model;
}

SphereModel readSphereModel(const std::string& path) {
  if (!std::filesystem::is_regular_file(path))
    throw GeometryError("cannot open sphere file '" + path + "'");
  std::ifstream file(path);
  std::stringstream text;
  text << file.rdbuf();
  return parseSphereModel(text.str(), path);
}

SphereModel loadOrGenerateSphereModel(const std::string& urdf_path) {
  const std::string path = sphereModelPathFor(urdf_path);
  if (std::filesystem::is_regular_file(path)) return readSphereModel(path);
  return generateSphereModelForUrdf(urdf_path);
}

}  // namespace mobimo::collision
