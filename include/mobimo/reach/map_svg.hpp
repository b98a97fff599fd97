#pragma once
// Cross-section pictures of maps as plain SVG text (no plotting dependency), like the seed's
// figures: Fig. 4.8/4.10 (horizontal and vertical cut through a forward map, voxels coloured by
// manipulability or reachability index), Fig. 4.11 (cut through the inverse map: stance frame
// positions relative to the tip) and Fig. 4.12 (stance candidates on the floor at a grasp, the
// chosen stance with its yaw, the grasp). Red = low, green = high; axes in metres; a colour bar.
//
// Every coloured voxel is one <rect class="cell"> inside the <g> of its panel (id "horizontal",
// "vertical", "irm" or "floor"), with data-i/data-j (voxel indices along the panel's axes) and
// data-value, so that a picture can be checked by a program as well as by eye.
#include <mobimo/reach/inverse_reachability_map.hpp>
#include <mobimo/reach/reachability_map.hpp>

#include <optional>
#include <string>
#include <vector>

namespace mobimo::reach {

enum class SvgColor {
  Manipulability,     ///< the highest Yoshikawa manipulability in the voxel (the seed's figures)
  ReachabilityIndex,  ///< % of the roll-pitch-yaw bins (map bin, or 0.3 rad) reached in the voxel
};
/// "manipulability" or "reachability"; throws std::invalid_argument otherwise.
SvgColor svgColorFromString(const std::string& text);

struct SectionSvgParams {
  SvgColor color = SvgColor::Manipulability;
  /// [m] height (root frame) of the horizontal x-y cut; empty: the voxel layer with most voxels.
  std::optional<double> horizontal_z;
  /// [m] y (root frame) of the vertical x-z cut; empty: the voxel layer with most voxels.
  std::optional<double> vertical_y;
  std::string title;  ///< "" = robot, chain and cut heights
};

/// Fig. 4.8: horizontal and vertical cross-section through the forward map, in the root frame.
std::string reachabilityMapSvg(const ReachabilityMap& map, const SectionSvgParams& params = {});

/// Figs. 4.11 and 4.12 for one grasp (world frame, floor z = 0): left, the vertical x-z cut of
/// the inverse map through the tip (stance frame positions in the tip frame, the layer with most
/// voxels); right, the floor seen from above: the candidates (StanceSelector::candidates)
/// binned into floor cells of the map's voxel size, coloured by their best manipulability, the
/// grasp and, when found, the chosen stance with an arrow along its yaw.
std::string stanceSvg(const InverseReachabilityMap& irm, const core::Transform& grasp,
                      const std::vector<StanceCandidate>& candidates, const StanceResult& chosen,
                      const std::string& title = "");

}  // namespace mobimo::reach
