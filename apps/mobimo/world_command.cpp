// mobimo world: the simulated household (world files, docs/world.md) and its grid map.
#if defined(MOBIMO_HAS_WORLD) && defined(MOBIMO_HAS_WORLD_COMMAND)
#include "cli.hpp"

#include <mobimo/world/occupancy_grid.hpp>

#include <memory>

namespace mobimo::cli {
namespace {

struct WorldOptions {
  std::string world, out;
  double resolution = 0.05;
  bool json = false, no_persons = false;
};

std::shared_ptr<const world::WorldDescription> load(const std::string& path) {
  try {
    return std::make_shared<const world::WorldDescription>(world::loadWorld(path));
  } catch (const world::WorldError& e) {
    throw InputError(e.what());
  }
}

int runMap(const WorldOptions& o) {
  if (!(o.resolution > 0.0) || o.resolution > 1.0)
    throw InputError("--resolution must be in (0, 1] m, got " + std::to_string(o.resolution));
  const auto w = load(o.world);
  const world::WorldState state(w);
  world::RenderParams params;
  params.persons = !o.no_persons;
  const world::OccupancyGrid grid = world::renderOccupancyGrid(*w, state, o.resolution, params);
  try {
    world::saveOccupancyGrid(grid, o.out);
  } catch (const world::WorldError& e) {
    throw InputError(e.what());
  }
  const nlohmann::json result = {
      {"world", w->name},
      {"map", o.out},
      {"resolution", grid.resolution},
      {"width", grid.width},
      {"height", grid.height},
      {"origin", {grid.origin.x(), grid.origin.y()}},
      {"occupied_cells", grid.countCells(world::Cell::Occupied)},
      {"free_cells", grid.countCells(world::Cell::Free)},
      {"unknown_cells", grid.countCells(world::Cell::Unknown)},
  };
  if (o.json)
    printJson(result);
  else
    std::cout << "wrote " << o.out << " (" << grid.width << " x " << grid.height << " cells of "
              << grid.resolution << " m; " << grid.countCells(world::Cell::Occupied)
              << " occupied)\n";
  return 0;
}

int runInfo(const WorldOptions& o) {
  const auto w = load(o.world);
  nlohmann::json rooms = nlohmann::json::array(), furniture = nlohmann::json::array(),
                 objects = nlohmann::json::array(), persons = nlohmann::json::array(),
                 doors = nlohmann::json::array();
  for (const auto& r : w->rooms) {
    const Eigen::Vector2d c = r.centroid();
    rooms.push_back({{"name", r.name}, {"centroid", {c.x(), c.y()}}});
  }
  for (const auto& d : w->doors)
    doors.push_back({{"name", d.name},
                     {"between", {d.rooms[0], d.rooms[1]}},
                     {"width", d.width},
                     {"open", d.open}});
  for (const auto& f : w->furniture) {
    nlohmann::json surfaces = nlohmann::json::array();
    for (const auto& s : f.surfaces) surfaces.push_back({{"name", s.name}, {"height", s.height}});
    furniture.push_back({{"name", f.name},
                         {"type", f.type},
                         {"room", f.room},
                         {"pose", {f.pose.x(), f.pose.y(), f.pose.z()}},
                         {"size", {f.size.x(), f.size.y(), f.size.z()}},
                         {"surfaces", surfaces}});
  }
  for (const auto& ob : w->objects) {
    nlohmann::json j = {{"name", ob.name},
                        {"type", ob.type},
                        {"on", ob.on},
                        {"position", {ob.position.x(), ob.position.y(), ob.position.z()}}};
    if (!ob.surface.empty()) j["surface"] = ob.surface;
    if (!ob.content.empty()) j["content"] = ob.content;
    if (!ob.color.empty()) j["color"] = ob.color;
    if (!ob.shape.empty()) j["shape"] = ob.shape;
    if (ob.isVessel()) j["fill"] = ob.fill;
    objects.push_back(j);
  }
  for (const auto& p : w->persons)
    persons.push_back({{"name", p.name},
                       {"room", p.room},
                       {"pose", {p.pose.x(), p.pose.y(), p.pose.z()}},
                       {"seated", p.seated}});
  nlohmann::json connected = nlohmann::json::array();
  for (const auto& [a, b] : w->connectedRooms()) connected.push_back({a, b});
  const nlohmann::json result = {
      {"name", w->name},
      {"bounds",
       {{"min", {w->bounds_min.x(), w->bounds_min.y()}},
        {"max", {w->bounds_max.x(), w->bounds_max.y()}}}},
      {"rooms", rooms},
      {"connected", connected},
      {"doors", doors},
      {"walls", w->walls.size()},
      {"furniture", furniture},
      {"objects", objects},
      {"persons", persons},
      {"robot",
       {{"name", w->robot.name},
        {"urdf", w->robot.urdf},
        {"room", w->robot.room},
        {"pose", {w->robot.pose.x(), w->robot.pose.y(), w->robot.pose.z()}}}},
      {"noise",
       {{"velocity", w->noise.velocity},
        {"slip", w->noise.slip},
        {"localisation_xy", w->noise.localisation_xy},
        {"localisation_theta", w->noise.localisation_theta},
        {"localisation_tau", w->noise.localisation_tau},
        {"seed", w->noise.seed}}},
  };
  if (o.json) {
    printJson(result);
  } else {
    std::cout << w->name << ": " << w->rooms.size() << " rooms, " << w->doors.size() << " doors, "
              << w->walls.size() << " walls, " << w->furniture.size() << " pieces of furniture, "
              << w->objects.size() << " objects, " << w->persons.size() << " persons\n";
  }
  return 0;
}

}  // namespace

void addWorldCommand(CLI::App& app, Context& context) {
  CLI::App* group = app.add_subcommand(
      "world", "The simulated household: world files (docs/world.md) and their grid maps");
  group->footer(
      "Examples:\n"
      "  mobimo world info worlds/apartment.yaml --json\n"
      "  mobimo world map worlds/apartment.yaml --resolution 0.05 --out map.yaml --json\n"
      "World files hold rooms, walls, doors, furniture, objects (knowledge-base names), persons,\n"
      "the robot's start and the simulation noise; docs/world.md describes the format.");
  group->require_subcommand(1);
  auto o = std::make_shared<WorldOptions>();

  CLI::App* map = group->add_subcommand(
      "map",
      "Render the 2-D occupancy grid of a world (walls, furniture, closed doors, persons) and "
      "write it as ROS map_server's pair: map.yaml and map.pgm beside it");
  map->add_option("world", o->world, "world file (YAML)")->required();
  map->add_option("--resolution", o->resolution, "cell size [m] (default 0.05)");
  map->add_option("--out", o->out, "the map's YAML file; the PGM gets the same stem")->required();
  map->add_flag("--no-persons", o->no_persons, "leave persons out of the map");
  map->add_flag("--json", o->json, "print one JSON object");
  map->callback([o, &context] { context.exit_code = runMap(*o); });

  CLI::App* info = group->add_subcommand(
      "info", "Rooms, doors, furniture, objects (knowledge-base names), persons and noise");
  info->add_option("world", o->world, "world file (YAML)")->required();
  info->add_flag("--json", o->json, "print one JSON object");
  info->callback([o, &context] { context.exit_code = runInfo(*o); });
}

}  // namespace mobimo::cli
#endif
