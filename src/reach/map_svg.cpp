#include <mobimo/core/xml_escape.hpp>
#include <mobimo/reach/map_svg.hpp>
#include <mobimo/reach/reach_robot.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace mobimo::reach {
namespace {

// voxel indices (x, y, z) of a 48-bit position voxel key (16 bits each, offset 2^15)
std::array<std::int64_t, 3> voxelIndices(std::uint64_t voxel) {
  std::array<std::int64_t, 3> ijk{};
  for (int a = 2; a >= 0; --a) {
    ijk[static_cast<std::size_t>(a)] = static_cast<std::int64_t>(voxel & 0xffff) - 32768;
    voxel >>= 16;
  }
  return ijk;
}

std::int64_t layerOf(double value, double voxel) {
  return static_cast<std::int64_t>(std::floor(value / voxel));
}

struct Cell {
  std::int64_t i = 0, j = 0;
  double value = 0.0;
};

struct Marker {
  double x = 0.0, y = 0.0, yaw = 0.0;  ///< [m, m, rad]
  bool arrow = false;
  std::string color, label;
};

struct Panel {
  std::string id, title, x_label, y_label;
  double cell = 0.02;                             ///< [m] edge of a cell
  double x0 = 0.0, x1 = 1.0, y0 = 0.0, y1 = 1.0;  ///< [m] shown range
  std::vector<Cell> cells;
  std::vector<Marker> markers;
  std::string note;  ///< text in the middle when there are no cells
};

std::string escape(const std::string& text) {
  return core::escapeXml(text);
}

std::string num(double v, int digits = 2) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << (std::abs(v) < 0.5 * std::pow(10.0, -digits) ? 0.0 : v);
  return s.str();
}

// red (low) -> yellow -> green (high), as in the seed's figures
std::string colour(double t) {
  t = std::clamp(std::isfinite(t) ? t : 1.0, 0.0, 1.0);
  const double hue = 120.0 * t, sat = 0.85, light = 0.45;
  const double c = (1.0 - std::abs(2.0 * light - 1.0)) * sat;
  const double h = hue / 60.0;
  const double x = c * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0));
  double r = 0, g = 0;
  if (h < 1.0) {
    r = c;
    g = x;
  } else {
    r = x;
    g = c;
  }
  const double m = light - 0.5 * c;
  char hex[8];
  std::snprintf(hex, sizeof hex, "#%02x%02x%02x", static_cast<int>(std::lround((r + m) * 255)),
                static_cast<int>(std::lround((g + m) * 255)),
                static_cast<int>(std::lround(m * 255)));
  return hex;
}

double niceStep(double range) {
  const double raw = range / 8.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double f : {1.0, 2.0, 5.0})
    if (raw <= f * magnitude) return f * magnitude;
  return 10.0 * magnitude;
}

// Cells' bounding box (indices) padded by one cell, also covering `points`.
void fitRange(Panel& p, const std::vector<Eigen::Vector2d>& points = {}) {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const Cell& c : p.cells) {
    x0 = std::min(x0, static_cast<double>(c.i) * p.cell);
    x1 = std::max(x1, static_cast<double>(c.i + 1) * p.cell);
    y0 = std::min(y0, static_cast<double>(c.j) * p.cell);
    y1 = std::max(y1, static_cast<double>(c.j + 1) * p.cell);
  }
  for (const Eigen::Vector2d& q : points) {
    x0 = std::min(x0, q.x());
    x1 = std::max(x1, q.x());
    y0 = std::min(y0, q.y());
    y1 = std::max(y1, q.y());
  }
  if (!std::isfinite(x0)) {
    x0 = y0 = -0.25;
    x1 = y1 = 0.25;
  }
  const double pad = std::max(p.cell, 0.05 * std::max(x1 - x0, y1 - y0));
  p.x0 = x0 - pad;
  p.x1 = x1 + pad;
  p.y0 = y0 - pad;
  p.y1 = y1 + pad;
}

// Panels side by side (one scale [px/m] for all when `same_scale`, else each panel fills the
// same size), a shared colour bar, a title.
std::string render(const std::string& title, std::vector<Panel>& panels,
                   const std::string& bar_label, bool same_scale) {
  double vmin = std::numeric_limits<double>::infinity(), vmax = -vmin;
  for (const Panel& p : panels)
    for (const Cell& c : p.cells) {
      vmin = std::min(vmin, c.value);
      vmax = std::max(vmax, c.value);
    }
  if (!std::isfinite(vmin)) vmin = vmax = 0.0;
  const auto t_of = [&](double v) { return vmax > vmin ? (v - vmin) / (vmax - vmin) : 1.0; };
  double largest = 0.0;
  for (const Panel& p : panels) largest = std::max({largest, p.x1 - p.x0, p.y1 - p.y0});
  const auto scale_of = [&](const Panel& p) {  // [px/m]
    return 380.0 / (same_scale ? largest : std::max(p.x1 - p.x0, p.y1 - p.y0));
  };
  const double left = 70.0, top = 70.0, gap = 90.0, bar_w = 18.0;
  double width = left, height = 0.0;
  for (const Panel& p : panels) {
    width += (p.x1 - p.x0) * scale_of(p) + gap;
    height = std::max(height, (p.y1 - p.y0) * scale_of(p));
  }
  const double bar_x = width - 30.0;
  width = bar_x + bar_w + 110.0;
  const double total_h = top + height + 70.0;
  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << num(width, 0)
    << "\" height=\"" << num(total_h, 0) << "\" viewBox=\"0 0 " << num(width, 0) << " "
    << num(total_h, 0) << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<defs><marker id=\"arrow\" markerWidth=\"8\" markerHeight=\"8\" refX=\"6\" refY=\"4\" "
       "orient=\"auto\"><path d=\"M0,0 L8,4 L0,8 z\" fill=\"#333\"/></marker>"
    << "<linearGradient id=\"bar\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">";
  for (int k = 0; k <= 10; ++k)
    s << "<stop offset=\"" << num(k / 10.0) << "\" stop-color=\"" << colour(k / 10.0) << "\"/>";
  s << "</linearGradient></defs>\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << num(width / 2, 1) << "\" y=\"28\" text-anchor=\"middle\" font-size=\"15\">"
    << escape(title) << "</text>\n";
  double ox = left;
  for (const Panel& p : panels) {
    const double scale = scale_of(p);
    const double pw = (p.x1 - p.x0) * scale, ph = (p.y1 - p.y0) * scale;
    const double oy = top + (height - ph);
    const auto px = [&](double x) { return ox + (x - p.x0) * scale; };
    const auto py = [&](double y) { return oy + ph - (y - p.y0) * scale; };
    s << "<g id=\"" << p.id << "\">\n"
      << "<text x=\"" << num(ox + pw / 2, 1) << "\" y=\"" << num(oy - 10, 1)
      << "\" text-anchor=\"middle\">" << escape(p.title) << "</text>\n"
      << "<rect x=\"" << num(ox, 1) << "\" y=\"" << num(oy, 1) << "\" width=\"" << num(pw, 1)
      << "\" height=\"" << num(ph, 1) << "\" fill=\"#f4f4f4\" stroke=\"none\"/>\n";
    for (const Cell& c : p.cells) {
      const double x = static_cast<double>(c.i) * p.cell, y = static_cast<double>(c.j) * p.cell;
      s << "<rect class=\"cell\" x=\"" << num(px(x)) << "\" y=\"" << num(py(y + p.cell))
        << "\" width=\"" << num(p.cell * scale) << "\" height=\"" << num(p.cell * scale)
        << "\" fill=\"" << colour(t_of(c.value)) << "\" data-i=\"" << c.i << "\" data-j=\"" << c.j
        << "\" data-value=\"" << num(c.value, 6) << "\"/>\n";
    }
    if (p.cells.empty() && !p.note.empty())
      s << "<text x=\"" << num(ox + pw / 2, 1) << "\" y=\"" << num(oy + ph / 2, 1)
        << "\" text-anchor=\"middle\" fill=\"#666\">" << escape(p.note) << "</text>\n";
    const double arrow = 0.12 * std::max(p.x1 - p.x0, p.y1 - p.y0);
    for (const Marker& m : p.markers) {
      s << "<circle class=\"marker\" cx=\"" << num(px(m.x)) << "\" cy=\"" << num(py(m.y))
        << "\" r=\"5\" fill=\"none\" stroke=\"" << m.color << "\" stroke-width=\"2\"/>\n";
      if (m.arrow)
        s << "<line x1=\"" << num(px(m.x)) << "\" y1=\"" << num(py(m.y)) << "\" x2=\""
          << num(px(m.x + arrow * std::cos(m.yaw))) << "\" y2=\""
          << num(py(m.y + arrow * std::sin(m.yaw))) << "\" stroke=\"" << m.color
          << "\" stroke-width=\"2\" marker-end=\"url(#arrow)\"/>\n";
      s << "<text x=\"" << num(px(m.x) + 8) << "\" y=\"" << num(py(m.y) - 8) << "\" fill=\""
        << m.color << "\">" << escape(m.label) << "</text>\n";
    }
    // axes: frame, ticks in metres, labels
    s << "<rect x=\"" << num(ox, 1) << "\" y=\"" << num(oy, 1) << "\" width=\"" << num(pw, 1)
      << "\" height=\"" << num(ph, 1) << "\" fill=\"none\" stroke=\"black\"/>\n";
    const double step = niceStep(std::max(p.x1 - p.x0, p.y1 - p.y0));
    const int digits = step >= 0.1 ? 1 : 2;
    for (double t = std::ceil(p.x0 / step) * step; t <= p.x1 + 1e-12; t += step)
      s << "<line x1=\"" << num(px(t)) << "\" y1=\"" << num(oy + ph) << "\" x2=\"" << num(px(t))
        << "\" y2=\"" << num(oy + ph + 5) << "\" stroke=\"black\"/><text x=\"" << num(px(t))
        << "\" y=\"" << num(oy + ph + 18) << "\" text-anchor=\"middle\">" << num(t, digits)
        << "</text>\n";
    for (double t = std::ceil(p.y0 / step) * step; t <= p.y1 + 1e-12; t += step)
      s << "<line x1=\"" << num(ox - 5) << "\" y1=\"" << num(py(t)) << "\" x2=\"" << num(ox)
        << "\" y2=\"" << num(py(t)) << "\" stroke=\"black\"/><text x=\"" << num(ox - 8) << "\" y=\""
        << num(py(t) + 4) << "\" text-anchor=\"end\">" << num(t, digits) << "</text>\n";
    s << "<text x=\"" << num(ox + pw / 2, 1) << "\" y=\"" << num(oy + ph + 40, 1)
      << "\" text-anchor=\"middle\">" << escape(p.x_label) << "</text>\n"
      << "<text transform=\"translate(" << num(ox - 50, 1) << "," << num(oy + ph / 2, 1)
      << ") rotate(-90)\" text-anchor=\"middle\">" << escape(p.y_label) << "</text>\n</g>\n";
    ox += pw + gap;
  }
  // colour bar
  const double bar_h = std::min(300.0, height), bar_y = top + height - bar_h;
  s << "<g id=\"colorbar\"><rect x=\"" << num(bar_x) << "\" y=\"" << num(bar_y) << "\" width=\""
    << num(bar_w) << "\" height=\"" << num(bar_h) << "\" fill=\"url(#bar)\" stroke=\"black\"/>\n";
  for (int k = 0; k <= 4; ++k) {
    const double v = vmin + (vmax - vmin) * k / 4.0, y = bar_y + bar_h * (1.0 - k / 4.0);
    s << "<text x=\"" << num(bar_x + bar_w + 5) << "\" y=\"" << num(y + 4) << "\">"
      << num(v, vmax < 0.01 ? 5 : 3) << "</text>\n";
  }
  s << "<text transform=\"translate(" << num(bar_x - 8) << "," << num(bar_y + bar_h / 2)
    << ") rotate(-90)\" text-anchor=\"middle\">" << escape(bar_label) << "</text></g>\n"
    << "</svg>\n";
  return s.str();
}

std::string range(std::int64_t layer, double voxel) {
  return "[" + num(static_cast<double>(layer) * voxel, 3) + ", " +
         num(static_cast<double>(layer + 1) * voxel, 3) + ") m";
}

// The layer (index along `axis`) with the most voxels; ties: the lowest.
std::int64_t busiestLayer(const std::vector<std::uint64_t>& voxels, int axis) {
  std::map<std::int64_t, std::size_t> count;
  for (const std::uint64_t v : voxels) ++count[voxelIndices(v)[static_cast<std::size_t>(axis)]];
  std::int64_t best = 0;
  std::size_t most = 0;
  for (const auto& [layer, n] : count)
    if (n > most) {
      most = n;
      best = layer;
    }
  return best;
}

}  // namespace

SvgColor svgColorFromString(const std::string& text) {
  if (text == "manipulability") return SvgColor::Manipulability;
  if (text == "reachability") return SvgColor::ReachabilityIndex;
  throw std::invalid_argument("unknown picture colour '" + text +
                              "' (manipulability or reachability)");
}

std::string reachabilityMapSvg(const ReachabilityMap& map, const SectionSvgParams& params) {
  const double voxel = map.voxel_size;
  std::vector<std::uint64_t> voxels;  // distinct, sorted (entries are sorted by cell)
  for (std::size_t e = 0; e < map.numEntries(); ++e) {
    const std::uint64_t v = voxelOfCell(map.entry_cell[e]);
    if (voxels.empty() || voxels.back() != v) voxels.push_back(v);
  }
  const std::int64_t z_layer =
      params.horizontal_z ? layerOf(*params.horizontal_z, voxel) : busiestLayer(voxels, 2);
  const std::int64_t y_layer =
      params.vertical_y ? layerOf(*params.vertical_y, voxel) : busiestLayer(voxels, 1);
  const bool reachability = params.color == SvgColor::ReachabilityIndex;
  // orientation bins: the map's own, or 0.3 rad from the tip pose for 3-D voxel maps
  const double bin = map.orientation_bin > 0.0 ? map.orientation_bin : 0.3;
  const auto nr = static_cast<double>(std::ceil(2.0 * std::numbers::pi / bin));
  const auto np = static_cast<double>(std::ceil(std::numbers::pi / bin)) + 1.0;
  std::unique_ptr<ReachRobot> robot;
  if (reachability && map.orientation_bin <= 0.0) robot = std::make_unique<ReachRobot>(map);
  std::unordered_map<std::uint64_t, double> best_w;
  std::unordered_map<std::uint64_t, std::set<std::uint64_t>> bins;
  for (std::size_t e = 0; e < map.numEntries(); ++e) {
    const std::uint64_t v = voxelOfCell(map.entry_cell[e]);
    const auto ijk = voxelIndices(v);
    if (ijk[2] != z_layer && ijk[1] != y_layer) continue;
    auto [it, inserted] = best_w.emplace(v, map.entry_w[e]);
    if (!inserted) it->second = std::max<double>(it->second, map.entry_w[e]);
    if (reachability)
      bins[v].insert(robot ? cellKey(robot->tipInRoot(e), voxel, bin) & 0xffff
                           : map.entry_cell[e] & 0xffff);
  }
  const auto value = [&](std::uint64_t v) {
    return reachability ? 100.0 * static_cast<double>(bins[v].size()) / (nr * np * nr) : best_w[v];
  };
  Panel horizontal, vertical;
  horizontal.id = "horizontal";
  vertical.id = "vertical";
  horizontal.cell = vertical.cell = voxel;
  horizontal.title = "horizontal cut, z in " + range(z_layer, voxel);
  vertical.title = "vertical cut, y in " + range(y_layer, voxel);
  horizontal.x_label = vertical.x_label = "x [m] (" + map.root + " frame)";
  horizontal.y_label = "y [m]";
  vertical.y_label = "z [m]";
  horizontal.note = vertical.note = "no voxel in this layer";
  std::int64_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (std::size_t k = 0; k < voxels.size(); ++k) {
    const auto ijk = voxelIndices(voxels[k]);
    for (int a = 0; a < 3; ++a) {
      lo[a] = k == 0 ? ijk[static_cast<std::size_t>(a)]
                     : std::min(lo[a], ijk[static_cast<std::size_t>(a)]);
      hi[a] = k == 0 ? ijk[static_cast<std::size_t>(a)]
                     : std::max(hi[a], ijk[static_cast<std::size_t>(a)]);
    }
    if (ijk[2] == z_layer) horizontal.cells.push_back({ijk[0], ijk[1], value(voxels[k])});
    if (ijk[1] == y_layer) vertical.cells.push_back({ijk[0], ijk[2], value(voxels[k])});
  }
  // both panels span the whole map, so that the cuts can be compared
  const double pad = voxel;
  horizontal.x0 = vertical.x0 = static_cast<double>(lo[0]) * voxel - pad;
  horizontal.x1 = vertical.x1 = static_cast<double>(hi[0] + 1) * voxel + pad;
  horizontal.y0 = static_cast<double>(lo[1]) * voxel - pad;
  horizontal.y1 = static_cast<double>(hi[1] + 1) * voxel + pad;
  vertical.y0 = static_cast<double>(lo[2]) * voxel - pad;
  vertical.y1 = static_cast<double>(hi[2] + 1) * voxel + pad;
  const std::string title = !params.title.empty()
                                ? params.title
                                : "Reachability map of " + map.robot_name + ", " + map.root +
                                      " -> " + map.tip + " (" + toString(map.mode) + ", " +
                                      std::to_string(map.numVoxels()) + " voxels of " +
                                      num(voxel, 3) + " m)";
  std::vector<Panel> panels{horizontal, vertical};
  return render(title, panels,
                reachability ? "reachability index [% of " + num(bin, 2) + " rad RPY bins]"
                             : "max manipulability w (Eq. 4.5)",
                true);
}

std::string stanceSvg(const InverseReachabilityMap& irm, const core::Transform& grasp,
                      const std::vector<StanceCandidate>& candidates, const StanceResult& chosen,
                      const std::string& title) {
  const ReachabilityMap& map = irm.map;
  const double voxel = map.voxel_size;
  // left: the IRM (stance frame in the tip frame), vertical x-z cut through its busiest layer
  Panel cut;
  cut.id = "irm";
  cut.cell = voxel;
  const std::int64_t y_layer = busiestLayer(irm.voxel_keys, 1);
  cut.title =
      "IRM: " + map.stance_frame + " in the " + map.tip + " frame, y in " + range(y_layer, voxel);
  cut.x_label = "x [m] (" + map.tip + " frame)";
  cut.y_label = "z [m]";
  for (std::size_t v = 0; v < irm.voxel_keys.size(); ++v) {
    const auto ijk = voxelIndices(irm.voxel_keys[v]);
    if (ijk[1] != y_layer) continue;
    float w = 0.0f;
    for (std::uint32_t e = irm.voxel_begin[v]; e < irm.voxel_begin[v + 1]; ++e)
      w = std::max(w, map.entry_w[e]);
    cut.cells.push_back({ijk[0], ijk[2], w});
  }
  fitRange(cut, {Eigen::Vector2d::Zero()});
  cut.markers.push_back({0.0, 0.0, 0.0, false, "#1f4fd0", map.tip});
  // right: the floor at the grasp, candidates binned into voxel-sized cells
  Panel floor;
  floor.id = "floor";
  floor.cell = voxel;
  floor.title = "stance candidates on the floor (" + std::to_string(candidates.size()) + ")";
  floor.x_label = "x [m] (world)";
  floor.y_label = "y [m]";
  floor.note = "no candidate stance";
  std::map<std::pair<std::int64_t, std::int64_t>, double> cells;
  for (const StanceCandidate& c : candidates) {
    auto& w = cells[{layerOf(c.x, voxel), layerOf(c.y, voxel)}];
    w = std::max(w, c.manipulability);
  }
  for (const auto& [ij, w] : cells) floor.cells.push_back({ij.first, ij.second, w});
  const double grasp_yaw = core::rpyFromRotation(grasp.rotation).z();
  std::vector<Eigen::Vector2d> points{grasp.translation.head<2>()};
  floor.markers.push_back({grasp.translation.x(), grasp.translation.y(), grasp_yaw, true, "#1f4fd0",
                           "grasp (z " + num(grasp.translation.z(), 2) + " m)"});
  if (chosen.found) {
    points.emplace_back(chosen.x, chosen.y);
    floor.markers.push_back(
        {chosen.x, chosen.y, chosen.yaw, true, "black",
         "stance, yaw " + num(chosen.yaw * 180.0 / std::numbers::pi, 0) + " deg"});
  }
  fitRange(floor, points);
  const std::string heading =
      !title.empty() ? title
                     : "Stance for the grasp (" + num(grasp.translation.x()) + ", " +
                           num(grasp.translation.y()) + ", " + num(grasp.translation.z()) +
                           ") m, yaw " + num(grasp_yaw * 180.0 / std::numbers::pi, 0) +
                           " deg: " + map.robot_name + " " + map.stance_frame;
  std::vector<Panel> panels{cut, floor};
  return render(heading, panels, "max manipulability w (Eq. 4.5)", false);
}

}  // namespace mobimo::reach
