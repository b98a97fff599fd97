#include <mobimo/core/xml_escape.hpp>
#include <mobimo/manip/ptrm_svg.hpp>

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace mobimo::manip {
namespace {

constexpr double kPanel = 420;  // panel size [px]
constexpr double kMargin = 30;

std::string number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f", v);
  return buffer;
}

}  // namespace

std::string ptrmSvg(const PtrmMap& map, const PtrmSvgOptions& options) {
  // common scale: the hull's square around its centre
  const double half = std::max(map.hull_radius, 0.1);
  const double scale = kPanel / (2 * half);
  // panel 0: top view (x right, y up); panel 1: side view (x right, z up)
  const auto project = [&](const Eigen::Vector3d& p, int panel) {
    const double u = (p.x() - map.hull_center.x() + half) * scale;
    const double w = panel == 0 ? p.y() - map.hull_center.y() : p.z() - map.hull_center.z();
    const double v = (half - w) * scale;
    return Eigen::Vector2d(kMargin + panel * (kPanel + kMargin) + u, kMargin + v);
  };
  std::ostringstream svg;
  const double width = 2 * kPanel + 3 * kMargin, height = kPanel + 2 * kMargin;
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << number(width) << "' height='"
      << number(height) << "' viewBox='0 0 " << number(width) << ' ' << number(height) << "'>\n"
      << "<rect width='100%' height='100%' fill='white'/>\n";
  const std::string title =
      options.title.empty() ? "PTRM '" + map.orientation_name + "': " + std::to_string(map.size()) +
                                  " nodes, " + std::to_string(map.edgeCount()) + " edges"
                            : options.title;
  svg << "<text x='" << number(kMargin) << "' y='18' font-family='sans-serif' font-size='13'>"
      << core::escapeXml(title) << "</text>\n";
  const char* labels[2] = {"top view (root x, y)", "side view (root x, z)"};
  for (int panel = 0; panel < 2; ++panel) {
    const double x0 = kMargin + panel * (kPanel + kMargin);
    svg << "<rect x='" << number(x0) << "' y='" << number(kMargin) << "' width='" << number(kPanel)
        << "' height='" << number(kPanel) << "' fill='none' stroke='#999'/>\n<text x='"
        << number(x0 + 4) << "' y='" << number(kMargin + kPanel - 6)
        << "' font-family='sans-serif' font-size='11' fill='#555'>" << labels[panel] << "</text>\n";
  }
  // edges, thinned evenly
  const std::size_t directed = map.targets.size();
  const std::size_t stride =
      std::max<std::size_t>(1, directed / std::max<std::size_t>(1, 2 * options.max_edges));
  svg << "<g stroke='#4a7ab8' stroke-opacity='0.25' stroke-width='0.5'>\n";
  std::size_t k = 0;
  for (std::size_t i = 0; i < map.size(); ++i)
    for (std::uint32_t e = map.offsets[i]; e < map.offsets[i + 1]; ++e, ++k) {
      const std::uint32_t j = map.targets[e];
      if (j < i || k % stride) continue;  // each undirected edge once
      for (int panel = 0; panel < 2; ++panel) {
        const auto a = project(map.positions[i], panel), b = project(map.positions[j], panel);
        svg << "<line x1='" << number(a.x()) << "' y1='" << number(a.y()) << "' x2='"
            << number(b.x()) << "' y2='" << number(b.y()) << "'/>\n";
      }
    }
  svg << "</g>\n<g fill='#1f3f73'>\n";
  for (const auto& p : map.positions)
    for (int panel = 0; panel < 2; ++panel) {
      const auto a = project(p, panel);
      svg << "<circle cx='" << number(a.x()) << "' cy='" << number(a.y()) << "' r='1.2'/>\n";
    }
  svg << "</g>\n";
  if (options.path && !options.path->waypoints.empty()) {
    const auto& w = options.path->waypoints;
    for (int panel = 0; panel < 2; ++panel) {
      svg << "<polyline fill='none' stroke='#e07000' stroke-width='2.5' points='";
      for (const auto& t : w) {
        const auto a = project(t.translation, panel);
        svg << number(a.x()) << ',' << number(a.y()) << ' ';
      }
      svg << "'/>\n";
      const auto s = project(w.front().translation, panel),
                 g = project(w.back().translation, panel);
      svg << "<circle cx='" << number(s.x()) << "' cy='" << number(s.y())
          << "' r='5' fill='#d62728'/>\n<circle cx='" << number(g.x()) << "' cy='" << number(g.y())
          << "' r='5' fill='#2ca02c'/>\n";
    }
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace mobimo::manip
