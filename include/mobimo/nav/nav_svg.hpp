#pragma once
// Picture of a navigation query as in the seed's Fig. 6.5: the grid map, the start tree (blue)
// and goal tree (red) of BI²RRT*, the shortcut path, the tracked trajectory (orange), start (red)
// and goal (green) footprints.
#include <mobimo/nav/base_planner.hpp>

#include <string>

namespace mobimo::nav {

struct NavPicture {
  const world::OccupancyGrid* grid = nullptr;
  const Footprint* footprint = nullptr;
  const BasePlan* plan = nullptr;                            ///< trees and path (optional)
  const std::vector<Eigen::Vector3d>* trajectory = nullptr;  ///< tracked poses (optional)
  Eigen::Vector3d start = Eigen::Vector3d::Zero(), goal = Eigen::Vector3d::Zero();
  double pixels_per_metre = 40.0;
};

/// SVG text of the picture. Blocked cells are drawn as runs of cells per row.
std::string navSvg(const NavPicture& picture);
/// Write navSvg to `path`; throws std::runtime_error when the file cannot be written.
void writeNavSvg(const NavPicture& picture, const std::string& path);

}  // namespace mobimo::nav
