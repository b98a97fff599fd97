// World files (YAML) -> WorldDescription. Every error names the file and line.
#include <mobimo/world/world.hpp>

#include <mobimo/scene/yaml_fields.hpp>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>

namespace mobimo::world {

bool Room::contains(const Eigen::Vector2d& p) const {
  bool inside = false;  // even-odd rule
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

Eigen::Vector2d Room::centroid() const {
  double area = 0.0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % n];
    const double cross = a.x() * b.y() - b.x() * a.y();
    area += cross;
    c += (a + b) * cross;
  }
  return std::abs(area) > 1e-12 ? Eigen::Vector2d(c / (3.0 * area)) : polygon.front();
}

Eigen::Vector3d Furniture::toWorld(const Eigen::Vector3d& p) const {
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  return {pose.x() + c * p.x() - s * p.y(), pose.y() + s * p.x() + c * p.y(), p.z()};
}

Eigen::Vector3d Person::toWorld(const Eigen::Vector3d& p) const {
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  return {pose.x() + c * p.x() - s * p.y(), pose.y() + s * p.x() + c * p.y(), p.z()};
}

bool Object::isVessel() const {
  return type == "bottle" || type == "cup" || type == "glass" || type == "vase";
}

namespace {
template <typename T>
const T* findByName(const std::vector<T>& items, std::string_view name) {
  for (const T& item : items)
    if (item.name == name) return &item;
  return nullptr;
}
}  // namespace

const Room* WorldDescription::findRoom(std::string_view n) const {
  return findByName(rooms, n);
}
const Furniture* WorldDescription::findFurniture(std::string_view n) const {
  return findByName(furniture, n);
}
const Object* WorldDescription::findObject(std::string_view n) const {
  return findByName(objects, n);
}
const Person* WorldDescription::findPerson(std::string_view n) const {
  return findByName(persons, n);
}
int WorldDescription::objectIndex(std::string_view n) const {
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (objects[i].name == n) return static_cast<int>(i);
  return -1;
}
const Room* WorldDescription::roomAt(const Eigen::Vector2d& p) const {
  for (const Room& r : rooms)
    if (r.contains(p)) return &r;
  return nullptr;
}
std::vector<std::pair<std::string, std::string>> WorldDescription::connectedRooms() const {
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const Door& d : doors) {
    const bool seen = std::any_of(pairs.begin(), pairs.end(), [&](const auto& p) {
      return (p.first == d.rooms[0] && p.second == d.rooms[1]) ||
             (p.first == d.rooms[1] && p.second == d.rooms[0]);
    });
    if (!seen) pairs.emplace_back(d.rooms[0], d.rooms[1]);
  }
  return pairs;
}

namespace {

namespace fs = std::filesystem;

struct Parser : scene::YamlFields<WorldError> {
  std::string base_dir, repository_root;

  double positive(const YAML::Node& node, const std::string& what) const {
    const double v = number(node, what);
    if (!(v > 0)) fail(node, what + " must be positive");
    return v;
  }
  bool boolean(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) fail(node, what + " must be true or false");
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      fail(node, what + " must be true or false");
    }
  }
  std::string text(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar() || node.Scalar().empty()) fail(node, what + " must be a non-empty string");
    return node.Scalar();
  }
  Eigen::VectorXd vector(const YAML::Node& node, const std::string& what, int size = -1) const {
    if (!node.IsSequence()) fail(node, what + " must be a list of numbers");
    if (size >= 0 && static_cast<int>(node.size()) != size)
      fail(node, what + " needs " + std::to_string(size) + " numbers, got " +
                     std::to_string(node.size()));
    Eigen::VectorXd v(static_cast<Eigen::Index>(node.size()));
    for (std::size_t i = 0; i < node.size(); ++i)
      v[static_cast<Eigen::Index>(i)] = number(node[i], what);
    return v;
  }
  Eigen::Vector2d vec2(const YAML::Node& node, const std::string& what) const {
    return Eigen::Vector2d(vector(node, what, 2));
  }
  Eigen::Vector3d vec3(const YAML::Node& node, const std::string& what) const {
    return Eigen::Vector3d(vector(node, what, 3));
  }
  Eigen::Vector3d positiveVec3(const YAML::Node& node, const std::string& what) const {
    const Eigen::Vector3d v = vec3(node, what);
    if ((v.array() <= 0).any()) fail(node, what + " must be positive");
    return v;
  }
  std::string resolve(const YAML::Node& node, const std::string& file) const {
    const fs::path p(file);
    if (p.is_absolute()) {
      if (!fs::exists(p)) fail(node, "file not found: " + file);
      return file;
    }
    const fs::path local = fs::path(base_dir) / p;
    if (fs::exists(local)) return local.string();
    const fs::path repo = (repository_root.empty() ? fs::path(".") : fs::path(repository_root)) / p;
    if (fs::exists(repo)) return repo.string();
    fail(node, "file not found: " + file);
  }

  // ---- sections -------------------------------------------------------------------------

  Room room(const YAML::Node& n) const {
    checkKeys(n, "room", {"name", "polygon"});
    Room r;
    r.name = text(require(n, "name", "room"), "room.name");
    const YAML::Node poly = require(n, "polygon", "room " + r.name);
    if (!poly.IsSequence() || poly.size() < 3)
      fail(poly, "room " + r.name + ": polygon needs at least 3 [x, y] points");
    for (const auto& p : poly) r.polygon.push_back(vec2(p, "room " + r.name + " polygon point"));
    return r;
  }

  Wall wall(const YAML::Node& n, std::size_t index) const {
    checkKeys(n, "wall", {"name", "from", "to", "thickness", "height"});
    Wall w;
    w.name = n["name"] ? text(n["name"], "wall.name") : "wall" + std::to_string(index);
    w.from = vec2(require(n, "from", "wall " + w.name), "wall " + w.name + ".from");
    w.to = vec2(require(n, "to", "wall " + w.name), "wall " + w.name + ".to");
    if ((w.to - w.from).norm() < 1e-6) fail(n, "wall " + w.name + " has zero length");
    if (n["thickness"]) w.thickness = positive(n["thickness"], "wall " + w.name + ".thickness");
    if (n["height"]) w.height = positive(n["height"], "wall " + w.name + ".height");
    return w;
  }

  Door door(const YAML::Node& n, const std::set<std::string>& rooms) const {
    checkKeys(n, "door", {"name", "between", "center", "yaw", "width", "height", "open"});
    Door d;
    d.name = text(require(n, "name", "door"), "door.name");
    const YAML::Node between = require(n, "between", "door " + d.name);
    if (!between.IsSequence() || between.size() != 2)
      fail(between, "door " + d.name + ".between needs two room names");
    for (int i = 0; i < 2; ++i) {
      d.rooms[i] = text(between[static_cast<std::size_t>(i)], "door " + d.name + ".between");
      if (!rooms.count(d.rooms[i]))
        fail(between[static_cast<std::size_t>(i)],
             "door " + d.name + ": unknown room '" + d.rooms[i] + "'");
    }
    d.center = vec2(require(n, "center", "door " + d.name), "door " + d.name + ".center");
    if (n["yaw"]) d.yaw = number(n["yaw"], "door " + d.name + ".yaw");
    if (n["width"]) d.width = positive(n["width"], "door " + d.name + ".width");
    if (n["height"]) d.height = positive(n["height"], "door " + d.name + ".height");
    if (n["open"]) d.open = boolean(n["open"], "door " + d.name + ".open");
    return d;
  }

  Furniture furniture(const YAML::Node& n, const std::set<std::string>& rooms) const {
    checkKeys(n, "furniture",
              {"name", "type", "room", "pose", "size", "parts", "surfaces", "boards"});
    Furniture f;
    f.name = text(require(n, "name", "furniture"), "furniture.name");
    const std::string what = "furniture " + f.name;
    f.type = text(require(n, "type", what), what + ".type");
    f.room = text(require(n, "room", what), what + ".room");
    if (!rooms.count(f.room)) fail(n["room"], what + ": unknown room '" + f.room + "'");
    f.pose = vec3(require(n, "pose", what), what + ".pose (x, y, yaw)");
    f.size = positiveVec3(require(n, "size", what), what + ".size");
    if (n["parts"] && n["boards"]) fail(n["boards"], what + ": give either parts or boards");
    if (const YAML::Node parts = n["parts"]) {
      if (!parts.IsSequence() || parts.size() == 0) fail(parts, what + ".parts must be a list");
      for (const auto& p : parts) {
        checkKeys(p, what + " part", {"size", "center"});
        Part part;
        part.size = positiveVec3(require(p, "size", what + " part"), what + " part.size");
        part.center = vec3(require(p, "center", what + " part"), what + " part.center");
        f.parts.push_back(part);
      }
    } else if (const YAML::Node boards = n["boards"]) {
      // A shelf: two side panels, a back panel, a board at each height and the top, open front.
      if (!boards.IsSequence() || boards.size() == 0)
        fail(boards, what + ".boards must be a list of heights");
      constexpr double kPanel = 0.02;
      const double d = f.size.x(), w = f.size.y(), h = f.size.z();
      f.parts.push_back({{d, kPanel, h}, {0, (w - kPanel) / 2, h / 2}});
      f.parts.push_back({{d, kPanel, h}, {0, -(w - kPanel) / 2, h / 2}});
      f.parts.push_back({{kPanel, w, h}, {-(d - kPanel) / 2, 0, h / 2}});
      f.parts.push_back({{d, w, kPanel}, {0, 0, h - kPanel / 2}});
      int index = 0;
      for (const auto& b : boards) {
        const double z = number(b, what + ".boards");
        if (z <= kPanel || z >= h - kPanel)
          fail(b, what + ": board height must lie inside the shelf (0, " + std::to_string(h) + ")");
        f.parts.push_back({{d, w, kPanel}, {0, 0, z - kPanel / 2}});
        f.surfaces.push_back(
            {"board" + std::to_string(++index), {kPanel / 2, 0}, {d - kPanel, w - 2 * kPanel}, z});
      }
    } else {
      f.parts.push_back({f.size, {0, 0, f.size.z() / 2}});
    }
    if (const YAML::Node surfaces = n["surfaces"]) {
      if (!surfaces.IsSequence()) fail(surfaces, what + ".surfaces must be a list");
      for (const auto& s : surfaces) {
        checkKeys(s, what + " surface", {"name", "center", "size", "height"});
        SupportSurface surface;
        surface.name = text(require(s, "name", what + " surface"), what + " surface.name");
        surface.center =
            s["center"] ? vec2(s["center"], what + " surface.center") : Eigen::Vector2d::Zero();
        surface.size = vec2(require(s, "size", what + " surface"), what + " surface.size");
        if ((surface.size.array() <= 0).any())
          fail(s["size"], what + " surface.size must be positive");
        surface.height =
            positive(require(s, "height", what + " surface"), what + " surface.height");
        f.surfaces.push_back(surface);
      }
    }
    if (f.surfaces.empty()) f.surfaces.push_back({"top", {0, 0}, f.size.head<2>(), f.size.z()});
    return f;
  }

  collision::Shape geometry(const YAML::Node& n, const std::string& what, double& height) const {
    checkKeys(n, what, {"type", "size", "radius", "length"});
    const std::string type = text(require(n, "type", what), what + ".type");
    if (type == "box") {
      const Eigen::Vector3d size = positiveVec3(require(n, "size", what), what + ".size");
      height = size.z();
      return collision::Box{size};
    }
    if (type == "cylinder") {
      const double r = positive(require(n, "radius", what), what + ".radius");
      const double l = positive(require(n, "length", what), what + ".length");
      height = l;
      return collision::Cylinder{r, l};
    }
    if (type == "sphere") {
      const double r = positive(require(n, "radius", what), what + ".radius");
      height = 2 * r;
      return collision::Sphere{r};
    }
    fail(n["type"], what + ".type '" + type + "' is not box, cylinder or sphere");
  }

  Person person(const YAML::Node& n, const std::set<std::string>& rooms) const {
    checkKeys(n, "person", {"name", "room", "pose", "seated", "radius", "height", "hand", "mouth"});
    Person p;
    p.name = text(require(n, "name", "person"), "person.name");
    const std::string what = "person " + p.name;
    p.room = text(require(n, "room", what), what + ".room");
    if (!rooms.count(p.room)) fail(n["room"], what + ": unknown room '" + p.room + "'");
    p.pose = vec3(require(n, "pose", what), what + ".pose (x, y, yaw)");
    if (n["seated"]) p.seated = boolean(n["seated"], what + ".seated");
    if (!p.seated) {
      p.height = 1.75;
      p.hand = {0.45, -0.15, 1.05};
      p.mouth = {0.12, 0.0, 1.6};
    }
    if (n["radius"]) p.radius = positive(n["radius"], what + ".radius");
    if (n["height"]) p.height = positive(n["height"], what + ".height");
    if (n["hand"]) p.hand = vec3(n["hand"], what + ".hand");
    if (n["mouth"]) p.mouth = vec3(n["mouth"], what + ".mouth");
    return p;
  }

  NoiseParams noise(const YAML::Node& n) const {
    checkKeys(
        n, "noise",
        {"velocity", "slip", "localisation_xy", "localisation_theta", "localisation_tau", "seed"});
    NoiseParams p;
    const auto nonNegative = [&](const char* key, double& v) {
      if (!n[key]) return;
      v = number(n[key], std::string("noise.") + key);
      if (v < 0) fail(n[key], std::string("noise.") + key + " must be >= 0");
    };
    nonNegative("velocity", p.velocity);
    nonNegative("slip", p.slip);
    nonNegative("localisation_xy", p.localisation_xy);
    nonNegative("localisation_theta", p.localisation_theta);
    nonNegative("localisation_tau", p.localisation_tau);
    if (p.slip >= 1) fail(n["slip"], "noise.slip must be below 1");
    if (n["seed"]) {
      const double s = number(n["seed"], "noise.seed");
      if (s < 0 || s != std::floor(s)) fail(n["seed"], "noise.seed must be a whole number >= 0");
      p.seed = static_cast<unsigned long long>(s);
    }
    return p;
  }

  RobotStart robot(const YAML::Node& n, const std::set<std::string>& rooms) const {
    checkKeys(n, "robot", {"name", "urdf", "room", "pose", "travel_pose"});
    RobotStart r;
    if (n["name"]) r.name = text(n["name"], "robot.name");
    const YAML::Node urdf = n["urdf"];
    r.urdf = resolve(urdf ? urdf : n, urdf ? text(urdf, "robot.urdf") : r.urdf);
    r.room = text(require(n, "room", "robot"), "robot.room");
    if (!rooms.count(r.room)) fail(n["room"], "robot: unknown room '" + r.room + "'");
    r.pose = vec3(require(n, "pose", "robot"), "robot.pose (x, y, yaw)");
    r.travel_pose = vector(require(n, "travel_pose", "robot"), "robot.travel_pose");
    return r;
  }

  // Place an object on its holder: z from the support surface (or the vase's top), xy checked.
  void place(Object& o, const YAML::Node& n, const WorldDescription& w,
             const std::vector<bool>& placed) const {
    const std::string what = "object " + o.name;
    const YAML::Node xy = n["xy"];
    if (const Furniture* f = w.findFurniture(o.on)) {
      const Eigen::Vector2d p = vec2(require(n, "xy", what), what + ".xy");
      const double c = std::cos(f->pose.z()), s = std::sin(f->pose.z());
      const Eigen::Vector2d d = p - f->pose.head<2>();
      const Eigen::Vector2d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
      const SupportSurface* chosen = nullptr;
      for (const SupportSurface& surface : f->surfaces) {
        if (!o.surface.empty() && surface.name != o.surface) continue;
        const Eigen::Vector2d rel = local - surface.center;
        if (std::abs(rel.x()) <= surface.size.x() / 2 &&
            std::abs(rel.y()) <= surface.size.y() / 2) {
          chosen = &surface;
          break;
        }
      }
      if (!chosen)
        fail(xy, what + ": xy is not on " + (o.surface.empty() ? "a" : "the '" + o.surface + "'") +
                     " support surface of " + o.on);
      o.surface = chosen->name;
      o.position = {p.x(), p.y(), chosen->height + o.height / 2};
      return;
    }
    if (n["surface"]) fail(n["surface"], what + ": surface only applies to furniture");
    const int holder = w.objectIndex(o.on);
    if (holder >= 0) {
      if (!placed[static_cast<std::size_t>(holder)])
        fail(n["on"], what + ": its holder " + o.on + " must be listed before it");
      const Object& vase = w.objects[static_cast<std::size_t>(holder)];
      if (vase.type != "vase")
        fail(n["on"], what + ": only a vase holds objects, " + o.on + " is a " + vase.type);
      if (xy) fail(xy, what + ": an object in a vase takes the vase's position (no xy)");
      // the stem stands in the vase, the blossom above it
      o.position = {vase.position.x(), vase.position.y(),
                    vase.position.z() - vase.height / 2 + o.height / 2 + 0.02};
      return;
    }
    if (const Person* p = w.findPerson(o.on)) {
      if (xy) fail(xy, what + ": an object held by a person takes the hand's position (no xy)");
      o.position = p->toWorld(p->hand);
      return;
    }
    fail(n["on"], what + ": unknown holder '" + o.on + "' (furniture, vase or person)");
  }

  WorldDescription world(const YAML::Node& root) const {
    checkKeys(root, "a world",
              {"name", "bounds", "rooms", "walls", "doors", "furniture", "objects", "persons",
               "robot", "noise"});
    WorldDescription w;
    w.source = source;
    w.name = text(require(root, "name", "a world"), "name");
    const YAML::Node bounds = require(root, "bounds", "a world");
    checkKeys(bounds, "bounds", {"min", "max"});
    w.bounds_min = vec2(require(bounds, "min", "bounds"), "bounds.min");
    w.bounds_max = vec2(require(bounds, "max", "bounds"), "bounds.max");
    if ((w.bounds_min.array() >= w.bounds_max.array()).any()) fail(bounds, "bounds: min >= max");

    std::set<std::string> names;  // one namespace, as in the knowledge base
    const auto claim = [&](const YAML::Node& n, const std::string& name) {
      if (!names.insert(name).second) fail(n, "duplicate name '" + name + "'");
    };
    const YAML::Node rooms = require(root, "rooms", "a world");
    if (!rooms.IsSequence() || rooms.size() == 0) fail(rooms, "rooms must be a non-empty list");
    std::set<std::string> room_names;
    for (const auto& r : rooms) {
      w.rooms.push_back(room(r));
      claim(r, w.rooms.back().name);
      room_names.insert(w.rooms.back().name);
    }
    if (const YAML::Node walls = root["walls"]) {
      if (!walls.IsSequence()) fail(walls, "walls must be a list");
      for (const auto& n : walls) w.walls.push_back(wall(n, w.walls.size()));
    }
    if (const YAML::Node doors = root["doors"]) {
      if (!doors.IsSequence()) fail(doors, "doors must be a list");
      for (const auto& n : doors) {
        w.doors.push_back(door(n, room_names));
        claim(n, w.doors.back().name);
      }
    }
    if (const YAML::Node furniture = root["furniture"]) {
      if (!furniture.IsSequence()) fail(furniture, "furniture must be a list");
      for (const auto& n : furniture) {
        w.furniture.push_back(this->furniture(n, room_names));
        claim(n, w.furniture.back().name);
      }
    }
    if (const YAML::Node persons = root["persons"]) {
      if (!persons.IsSequence()) fail(persons, "persons must be a list");
      for (const auto& n : persons) {
        w.persons.push_back(person(n, room_names));
        claim(n, w.persons.back().name);
      }
    }
    w.robot = robot(require(root, "robot", "a world"), room_names);
    claim(root["robot"], w.robot.name);
    if (root["noise"]) w.noise = noise(root["noise"]);

    if (const YAML::Node objects = root["objects"]) {
      if (!objects.IsSequence()) fail(objects, "objects must be a list");
      // names first, so that a flower may name its vase before or after; placement in order
      for (const auto& n : objects) {
        checkKeys(n, "object",
                  {"name", "type", "on", "surface", "xy", "yaw", "geometry", "content", "color",
                   "shape", "fill"});
        Object o;
        o.name = text(require(n, "name", "object"), "object.name");
        claim(n, o.name);
        const std::string what = "object " + o.name;
        o.type = text(require(n, "type", what), what + ".type");
        o.on = text(require(n, "on", what), what + ".on");
        if (n["surface"]) o.surface = text(n["surface"], what + ".surface");
        if (n["yaw"]) o.yaw = number(n["yaw"], what + ".yaw");
        o.geometry = geometry(require(n, "geometry", what), what + ".geometry", o.height);
        if (n["content"]) o.content = text(n["content"], what + ".content");
        if (n["color"]) o.color = text(n["color"], what + ".color");
        if (n["shape"]) o.shape = text(n["shape"], what + ".shape");
        if (n["fill"]) {
          o.fill = number(n["fill"], what + ".fill");
          if (o.fill < 0 || o.fill > 1) fail(n["fill"], what + ".fill must be in [0, 1]");
          if (!o.isVessel()) fail(n["fill"], what + ": only vessels have a fill level");
        }
        if (!o.content.empty() && o.fill == 0.0 && o.isVessel()) o.fill = 0.8;
        if (o.content.empty() && o.fill > 0)
          fail(n["fill"], what + ": a filled vessel needs a content");
        w.objects.push_back(o);
      }
      std::vector<bool> placed(w.objects.size(), false);
      std::size_t i = 0;
      for (const auto& n : objects) {
        place(w.objects[i], n, w, placed);
        placed[i++] = true;
      }
    }
    // the robot starts inside the map
    const Eigen::Vector2d start = w.robot.pose.head<2>();
    if ((start.array() < w.bounds_min.array()).any() ||
        (start.array() > w.bounds_max.array()).any())
      fail(root["robot"]["pose"], "robot.pose lies outside the bounds");
    return w;
  }
};

}  // namespace

WorldDescription parseWorld(const std::string& text, const std::string& source,
                            const std::string& base_dir, const std::string& repository_root) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw WorldError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  const Parser parser{{source}, base_dir, repository_root};
  try {
    return parser.world(root);
  } catch (const YAML::Exception& e) {
    throw WorldError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

WorldDescription loadWorld(const std::string& path, const std::string& repository_root) {
  std::ifstream in(path);
  if (!in) throw WorldError(path + ": cannot read the world file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const fs::path parent = fs::path(path).parent_path();
  return parseWorld(buffer.str(), path, parent.empty() ? "." : parent.string(), repository_root);
}

}  // namespace mobimo::world
