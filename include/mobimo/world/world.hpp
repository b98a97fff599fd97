#pragma once
// The world description: what the PDDL knowledge base cannot hold. Rooms (polygons), walls, doors,
// furniture with pose, size and support surfaces, transportable objects with geometry and pose,
// persons, the robot's start, and the simulation noise. Read from a world file (YAML,
// docs/world.md); immutable once loaded. What the skills change lives in WorldState.
//
//   auto world = std::make_shared<const world::WorldDescription>(
//       world::loadWorld("worlds/apartment.yaml"));
//   world::WorldState state(world);                       // object poses, doors, base pose
//   world::OccupancyGrid grid = world::renderOccupancyGrid(*world, state, 0.05);
//
// Frames: the world (map) frame has z up, the floor at z = 0. Planar poses are (x, y, yaw)
// [m, m, rad]. A furniture frame sits on the floor at the centre of its footprint, x pointing to
// its front (the side a robot works from). Object names are the knowledge base's symbols.
#include <mobimo/collision/shapes.hpp>

#include <Eigen/Core>

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace mobimo::world {

/// Bad world (or map) input; the message is "file:line: reason".
class WorldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Room {
  std::string name;
  std::vector<Eigen::Vector2d> polygon;  ///< [m] floor outline, counter-clockwise or clockwise
  bool contains(const Eigen::Vector2d& p) const;
  Eigen::Vector2d centroid() const;  ///< [m] area centroid of the polygon
};

/// A straight wall: a box from `from` to `to` (its centre line), `thickness` wide.
struct Wall {
  std::string name;
  Eigen::Vector2d from = Eigen::Vector2d::Zero(), to = Eigen::Vector2d::Zero();  ///< [m]
  double thickness = 0.1;                                                        ///< [m]
  double height = 2.5;                                                           ///< [m]
};

/// An opening between two rooms; when closed, a door leaf (box width x 0.05 x height) fills it.
struct Door {
  std::string name;
  std::string rooms[2];
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< [m] middle of the opening
  double yaw = 0.0;    ///< [rad] direction of the wall the door sits in
  double width = 1.0;  ///< [m] clear width
  double height = 2.1;
  bool open = true;  ///< initial state (WorldState::door_open changes it)
};

/// A box of a piece of furniture, in the furniture frame.
struct Part {
  Eigen::Vector3d size = Eigen::Vector3d::Ones();    ///< [m] full side lengths
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< [m] box centre, furniture frame
};

/// A horizontal rectangle objects can stand on (table top, shelf board), in the furniture frame.
struct SupportSurface {
  std::string name;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< [m] furniture frame
  Eigen::Vector2d size = Eigen::Vector2d::Ones();    ///< [m] extent along furniture x, y
  double height = 0.75;                              ///< [m] above the floor
};

struct Furniture {
  std::string name;
  std::string type;  ///< knowledge-base type: table, shelf, flowerbed, seat, ...
  std::string room;
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();  ///< (x, y, yaw) [m, m, rad] on the floor
  Eigen::Vector3d size = Eigen::Vector3d::Ones();  ///< [m] bounding box (depth x, width y, height)
  std::vector<Part> parts;               ///< collision boxes (default: one solid box of `size`)
  std::vector<SupportSurface> surfaces;  ///< where objects stand (default: the top)
  /// World position of a point given in the furniture frame.
  Eigen::Vector3d toWorld(const Eigen::Vector3d& p) const;
};

/// A transportable object (bottle, cup, glass, vase, flower).
struct Object {
  std::string name;
  std::string type;  ///< knowledge-base type (bottle, cup, glass, vase, rose, tulip, sunflower)
  collision::Shape geometry;  ///< box, cylinder or sphere, centred on the object frame
  double height = 0.0;        ///< [m] extent along z of the geometry
  /// Initial pose: centre of the geometry in the world, and yaw [m, m, m, rad].
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  std::string on;       ///< holder in the knowledge base: furniture, a vase or a person
  std::string surface;  ///< support surface of `on` (furniture), "" otherwise
  // knowledge-base attributes ("" = undefined)
  std::string content, color, shape;
  double fill = 0.0;  ///< [0, 1] fill level of a vessel (0 = empty)
  bool isVessel() const;
};

struct Person {
  std::string name;
  std::string room;
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();  ///< (x, y, yaw): yaw = the way the person faces
  bool seated = true;
  double radius = 0.3;  ///< [m] of the collision cylinder
  double height = 1.3;  ///< [m] of the collision cylinder (seated default; standing 1.75)
  /// Hand-over point and mouth in the person frame [m] (x forward, z up from the floor).
  Eigen::Vector3d hand = Eigen::Vector3d(0.45, -0.15, 0.85);
  Eigen::Vector3d mouth = Eigen::Vector3d(0.12, 0.0, 1.15);
  Eigen::Vector3d toWorld(const Eigen::Vector3d& p) const;
};

struct RobotStart {
  std::string name = "omnirob";
  std::string urdf = "models/omnirob.urdf";  ///< resolved path
  std::string room;
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();  ///< (x, y, yaw) base pose
  /// Arm joints while driving (dim = the arm's joints after the base joints of the URDF)
  Eigen::VectorXd travel_pose;
};

/// Simulated execution noise (control::SimulatedBase reads it).
struct NoiseParams {
  double velocity = 0.03;  ///< std of the executed twist per component, fraction of command
  double slip = 0.02;      ///< each wheel loses a uniform fraction in [0, slip] of its speed
  double localisation_xy = 0.003;     ///< [m] std of the pose estimate error (x and y)
  double localisation_theta = 0.003;  ///< [rad] std of the heading estimate error
  /// [s] correlation time of the estimate error (a particle filter's estimate drifts slowly)
  double localisation_tau = 0.5;
  unsigned long long seed = 1;
};

struct WorldDescription {
  std::string name;
  std::string source;  ///< the world file as given
  Eigen::Vector2d bounds_min = Eigen::Vector2d(-10, -10), bounds_max = Eigen::Vector2d(10, 10);
  std::vector<Room> rooms;
  std::vector<Wall> walls;
  std::vector<Door> doors;
  std::vector<Furniture> furniture;
  std::vector<Object> objects;
  std::vector<Person> persons;
  RobotStart robot;
  NoiseParams noise;

  const Room* findRoom(std::string_view name) const;
  const Furniture* findFurniture(std::string_view name) const;
  const Object* findObject(std::string_view name) const;
  const Person* findPerson(std::string_view name) const;
  /// Index into `objects`, or -1.
  int objectIndex(std::string_view name) const;
  /// Room containing the point (first match), or nullptr.
  const Room* roomAt(const Eigen::Vector2d& p) const;
  /// Pairs of rooms joined by a door (each pair once, in door order).
  std::vector<std::pair<std::string, std::string>> connectedRooms() const;
};

/// Read a world file. Relative paths (robot urdf) are looked up beside the file, then in
/// `repository_root` (empty: the current directory). Throws WorldError "file:line: reason" on
/// unknown keys, wrong types, bad values, duplicate or unknown names.
WorldDescription loadWorld(const std::string& path, const std::string& repository_root = "");
/// Same from text; `source` names it in messages, `base_dir` resolves relative paths.
WorldDescription parseWorld(const std::string& text, const std::string& source = "<string>",
                            const std::string& base_dir = ".",
                            const std::string& repository_root = "");

}  // namespace mobimo::world
