#pragma once
// Pictures of a PTRM (seed Fig. 6.6): the road-map in two projections of the chain root frame
// (top view x-y, side view x-z), and a query's chosen path over it.
#include <mobimo/manip/ptrm_planner.hpp>

#include <string>

namespace mobimo::manip {

struct PtrmSvgOptions {
  std::size_t max_edges = 20000;   ///< edges drawn (evenly thinned beyond this)
  const PtrmPath* path = nullptr;  ///< a query's path drawn over the map
  std::string title;
};

/// SVG text of the map (and the path). Pure: no file access.
std::string ptrmSvg(const PtrmMap& map, const PtrmSvgOptions& options = {});

}  // namespace mobimo::manip
