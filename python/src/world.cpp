// mobimo.world: household worlds (docs/world.md) and their occupancy grids (ROS map_server's
// PGM + YAML pair) as NumPy arrays.
#include "bindings.hpp"

#include <mobimo/world/occupancy_grid.hpp>
#include <mobimo/world/world.hpp>
#include <mobimo/world/world_state.hpp>

namespace mobimo::python {

namespace {

namespace wo = mobimo::world;

// A world description shared with the states made from it.
using SharedWorld = std::shared_ptr<const wo::WorldDescription>;

template <typename Item>
std::vector<std::string> namesOf(const std::vector<Item>& items) {
  std::vector<std::string> names;
  for (const Item& item : items) names.push_back(item.name);
  return names;
}

wo::OccupancyGrid render(const SharedWorld& w, double resolution, bool persons, bool closed_doors,
                         double max_height) {
  if (!(resolution > 0.0) || resolution > 1.0)
    throw std::invalid_argument("resolution must be in (0, 1] m, got " +
                                std::to_string(resolution));
  wo::RenderParams params;
  params.persons = persons;
  params.closed_doors = closed_doors;
  params.max_height = max_height;
  const wo::WorldState state(w);  // the world as described: doors, persons, objects at start
  return wo::renderOccupancyGrid(*w, state, resolution, params);
}

// cells as a (height, width) uint8 array, row iy (y grows with the row index), values 0 free,
// 100 occupied, 255 unknown (the Cell values); a view into the grid.
py::array_t<std::uint8_t> cellsOf(py::object self) {
  const wo::OccupancyGrid& g = self.cast<const wo::OccupancyGrid&>();
  const auto* data = reinterpret_cast<const std::uint8_t*>(g.cells.data());
  py::array_t<std::uint8_t> view({g.height, g.width},
                                 {static_cast<py::ssize_t>(g.width), py::ssize_t{1}}, data, self);
  view.attr("setflags")(py::arg("write") = false);
  return view;
}

}  // namespace

void bindWorld(py::module_& m) {
  m.doc() =
      "Household worlds (docs/world.md): rooms, doors, furniture, objects, persons; the "
      "occupancy grid of a world (ROS map_server PGM + YAML). WorldError: 'file:line: "
      "reason'.";
  py::class_<wo::WorldDescription, std::shared_ptr<wo::WorldDescription>>(m, "World")
      .def_readonly("name", &wo::WorldDescription::name)
      .def_readonly("source", &wo::WorldDescription::source)
      .def_readonly("bounds_min", &wo::WorldDescription::bounds_min)
      .def_readonly("bounds_max", &wo::WorldDescription::bounds_max)
      .def_property_readonly("rooms",
                             [](const wo::WorldDescription& w) { return namesOf(w.rooms); })
      .def_property_readonly("doors",
                             [](const wo::WorldDescription& w) { return namesOf(w.doors); })
      .def_property_readonly("furniture",
                             [](const wo::WorldDescription& w) { return namesOf(w.furniture); })
      .def_property_readonly("objects",
                             [](const wo::WorldDescription& w) { return namesOf(w.objects); })
      .def_property_readonly("persons",
                             [](const wo::WorldDescription& w) { return namesOf(w.persons); })
      .def_property_readonly("robot_urdf",
                             [](const wo::WorldDescription& w) { return w.robot.urdf; })
      .def_property_readonly(
          "robot_pose", [](const wo::WorldDescription& w) { return w.robot.pose; },
          "Start base pose (x, y, yaw).");
  m.def(
      "load",
      [](const std::string& path, const std::string& root) {
        return std::make_shared<wo::WorldDescription>(wo::loadWorld(path, root));
      },
      py::arg("path"), py::arg("repository_root") = "", "Read a world file (YAML).");

  py::class_<wo::OccupancyGrid>(m, "OccupancyGrid")
      .def_readonly("resolution", &wo::OccupancyGrid::resolution, "[m] cell edge")
      .def_readonly("origin", &wo::OccupancyGrid::origin, "[m] lower-left corner of cell (0, 0)")
      .def_readonly("width", &wo::OccupancyGrid::width)
      .def_readonly("height", &wo::OccupancyGrid::height)
      .def_property_readonly("cells", &cellsOf,
                             "(height, width) uint8 view: row iy, column ix; 0 free, 100 "
                             "occupied, 255 unknown.")
      .def("cell_of", &wo::OccupancyGrid::cellOf, py::arg("point"),
           "Cell (ix, iy) of a point [m] (may be outside the grid).")
      .def("cell_center", &wo::OccupancyGrid::cellCenter, py::arg("ix"), py::arg("iy"));
  m.def(
      "occupancy_grid",
      [](const std::shared_ptr<wo::WorldDescription>& w, double resolution, bool persons,
         bool closed_doors,
         double max_height) { return render(w, resolution, persons, closed_doors, max_height); },
      py::arg("world"), py::arg("resolution") = 0.05, py::arg("persons") = true,
      py::arg("closed_doors") = true, py::arg("max_height") = 2.0, ReleaseGil(),
      "Rasterise walls, furniture, closed doors and persons (as `mobimo world map`).");
  m.def("save_occupancy_grid", &wo::saveOccupancyGrid, py::arg("grid"), py::arg("yaml_path"),
        "Write the YAML and the PGM beside it (map_server's trinary format).");
  m.def("load_occupancy_grid", &wo::loadOccupancyGrid, py::arg("yaml_path"));
}

}  // namespace mobimo::python
