#include <mobimo/nav/nav_svg.hpp>

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mobimo::nav {

std::string navSvg(const NavPicture& pic) {
  if (!pic.grid) throw std::invalid_argument("navSvg: no grid");
  const world::OccupancyGrid& g = *pic.grid;
  const double s = pic.pixels_per_metre;
  const double width = g.width * g.resolution * s, height = g.height * g.resolution * s;
  const auto X = [&](double x) { return (x - g.origin.x()) * s; };
  const auto Y = [&](double y) { return height - (y - g.origin.y()) * s; };
  std::ostringstream o;
  o.precision(5);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << width << " " << height << "\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  const double cell = g.resolution * s;
  for (const auto& [kind, colour] :
       {std::pair{world::Cell::Unknown, "#cccccc"}, std::pair{world::Cell::Occupied, "#222222"}}) {
    o << "<g fill=\"" << colour << "\" stroke=\"none\">\n";
    for (int iy = 0; iy < g.height; ++iy)
      for (int ix = 0; ix < g.width;) {
        if (g.at(ix, iy) != kind) {
          ++ix;
          continue;
        }
        int end = ix;
        while (end < g.width && g.at(end, iy) == kind) ++end;
        o << "<rect x=\"" << ix * cell << "\" y=\"" << height - (iy + 1) * cell << "\" width=\""
          << (end - ix) * cell << "\" height=\"" << cell << "\"/>\n";
        ix = end;
      }
    o << "</g>\n";
  }
  const auto edges = [&](const std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>>& e,
                         const char* colour) {
    if (e.empty()) return;
    o << "<path fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"0.8\" d=\"";
    for (const auto& [a, b] : e)
      o << "M" << X(a[0]) << " " << Y(a[1]) << "L" << X(b[0]) << " " << Y(b[1]);
    o << "\"/>\n";
  };
  const auto polyline = [&](const std::vector<Eigen::Vector3d>& p, const char* colour, double w) {
    if (p.empty()) return;
    o << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"" << w
      << "\" points=\"";
    for (const auto& q : p) o << X(q.x()) << "," << Y(q.y()) << " ";
    o << "\"/>\n";
  };
  if (pic.plan) {
    edges(pic.plan->start_tree, "#3060d0");
    edges(pic.plan->goal_tree, "#d03030");
    polyline(pic.plan->path, "#20a020", 2.5);
  }
  if (pic.trajectory) polyline(*pic.trajectory, "#ff8c00", 2.0);
  const auto footprint = [&](const Eigen::Vector3d& pose, const char* colour) {
    o << "<circle cx=\"" << X(pose.x()) << "\" cy=\"" << Y(pose.y()) << "\" r=\"5\" fill=\""
      << colour << "\"/>\n";
    if (!pic.footprint) return;
    o << "<polygon fill=\"" << colour << "\" fill-opacity=\"0.25\" stroke=\"" << colour
      << "\" points=\"";
    for (const auto& p : placeFootprint(pic.footprint->polygon, pose))
      o << X(p.x()) << "," << Y(p.y()) << " ";
    o << "\"/>\n";
  };
  footprint(pic.start, "#e02020");
  footprint(pic.goal, "#20b020");
  o << "</svg>\n";
  return o.str();
}

void writeNavSvg(const NavPicture& picture, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write the picture");
  out << navSvg(picture);
}

}  // namespace mobimo::nav
