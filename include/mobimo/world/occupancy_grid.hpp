#pragma once
// The 2-D occupancy grid of a world (what a laser mapper would give, seed Section 6.4.1), stored as
// ROS map_server's PGM + YAML pair, and its vertical extrusion to an OctoMap for 3-D checks of
// base and arm (the seed's Fig. 6.5).
//
//   world::OccupancyGrid grid = world::renderOccupancyGrid(description, state, 0.05);
//   world::saveOccupancyGrid(grid, "map.yaml");             // writes map.yaml + map.pgm
//   world::OccupancyGrid again = world::loadOccupancyGrid("map.yaml");
//   auto tree = world::extrudeToOctoMap(grid, 2.0);          // occupied columns 0 .. 2 m
//
// Cell (ix, iy) covers [origin + (ix, iy) res, origin + (ix + 1, iy + 1) res); iy grows with y.
// (The PGM's first row is the top of the map, as in map_server.)
#include <mobimo/world/world_state.hpp>

#include <cstdint>
#include <memory>

namespace octomap {
class OcTree;
}

namespace mobimo::world {

enum class Cell : std::uint8_t { Free = 0, Occupied = 100, Unknown = 255 };

struct OccupancyGrid {
  double resolution = 0.05;                          ///< [m] cell edge
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< [m] lower-left corner of cell (0, 0)
  int width = 0, height = 0;                         ///< cells along x and y
  std::vector<Cell> cells;                           ///< width x height, row iy * width + ix

  Cell at(int ix, int iy) const { return cells[static_cast<std::size_t>(iy) * width + ix]; }
  void set(int ix, int iy, Cell c) { cells[static_cast<std::size_t>(iy) * width + ix] = c; }
  bool inside(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width && iy < height; }
  /// Occupied or unknown, or outside the map: the robot may not be there.
  bool blocked(int ix, int iy) const { return !inside(ix, iy) || at(ix, iy) != Cell::Free; }
  /// Cell index of a point (floor division; may be outside the grid).
  Eigen::Vector2i cellOf(const Eigen::Vector2d& p) const;
  Eigen::Vector2d cellCenter(int ix, int iy) const;
  Eigen::Vector2d maxCorner() const;  ///< [m] upper-right corner of the map
  bool containsPoint(const Eigen::Vector2d& p) const;
  std::size_t countCells(Cell c) const;
};

struct RenderParams {
  bool persons = true;       ///< persons are obstacles (cylinders)
  bool closed_doors = true;  ///< closed doors are walls
  /// Only geometry that starts below this height appears (everything the base or arm can hit).
  double max_height = 2.0;
};

/// Rasterise walls, furniture, closed doors and persons: a cell is occupied when the footprint
/// of some obstacle (exact polygon or disc) overlaps the cell's square with positive area. The map
/// covers the world bounds. Cells outside every room are Unknown; others Free.
OccupancyGrid renderOccupancyGrid(const WorldDescription& world, const WorldState& state,
                                  double resolution, const RenderParams& params = {});

/// Write `yaml_path` and the PGM beside it (same stem, .pgm; P5, occupied 0, free 254, unknown
/// 205, map_server's trinary mode with negate 0, occupied_thresh 0.65, free_thresh 0.196).
void saveOccupancyGrid(const OccupancyGrid& grid, const std::string& yaml_path);
/// Read a map_server pair (P5 or P2 PGM, `image` relative to the YAML's folder; negate,
/// thresholds and origin honoured; origin yaw must be 0). Throws WorldError "file:line: reason".
OccupancyGrid loadOccupancyGrid(const std::string& yaml_path);

/// Vertical extrusion: every occupied or unknown cell becomes a column of occupied voxels from
/// the floor to `height` (OctoMap resolution = grid resolution).
std::shared_ptr<octomap::OcTree> extrudeToOctoMap(const OccupancyGrid& grid, double height = 2.0);

}  // namespace mobimo::world
