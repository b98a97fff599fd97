// Grid rendering (exact footprint / cell overlap), map_server PGM + YAML, OctoMap extrusion.
#include <mobimo/world/occupancy_grid.hpp>

#include "obstacles.hpp"

#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace mobimo::world {

Eigen::Vector2i OccupancyGrid::cellOf(const Eigen::Vector2d& p) const {
  return {static_cast<int>(std::floor((p.x() - origin.x()) / resolution)),
          static_cast<int>(std::floor((p.y() - origin.y()) / resolution))};
}

Eigen::Vector2d OccupancyGrid::cellCenter(int ix, int iy) const {
  return origin + Eigen::Vector2d(ix + 0.5, iy + 0.5) * resolution;
}

Eigen::Vector2d OccupancyGrid::maxCorner() const {
  return origin + Eigen::Vector2d(width, height) * resolution;
}

bool OccupancyGrid::containsPoint(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d hi = maxCorner();
  return p.x() >= origin.x() && p.y() >= origin.y() && p.x() < hi.x() && p.y() < hi.y();
}

std::size_t OccupancyGrid::countCells(Cell c) const {
  return static_cast<std::size_t>(std::count(cells.begin(), cells.end(), c));
}

namespace {

constexpr double kTouch = 1e-9;  // overlaps thinner than this are contacts, not overlaps

// Separating-axis test of a convex polygon against the square [lo, hi]: positive-area overlap.
bool polygonOverlapsSquare(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& lo,
                           const Eigen::Vector2d& hi) {
  double pmin_x = poly[0].x(), pmax_x = poly[0].x(), pmin_y = poly[0].y(), pmax_y = poly[0].y();
  for (const auto& p : poly) {
    pmin_x = std::min(pmin_x, p.x());
    pmax_x = std::max(pmax_x, p.x());
    pmin_y = std::min(pmin_y, p.y());
    pmax_y = std::max(pmax_y, p.y());
  }
  if (pmax_x <= lo.x() + kTouch || pmin_x >= hi.x() - kTouch) return false;
  if (pmax_y <= lo.y() + kTouch || pmin_y >= hi.y() - kTouch) return false;
  const Eigen::Vector2d corners[4] = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e = poly[(i + 1) % n] - poly[i];
    const Eigen::Vector2d axis(-e.y(), e.x());
    const double len = axis.norm();
    if (len < 1e-15) continue;
    double a0 = 1e300, a1 = -1e300, b0 = 1e300, b1 = -1e300;
    for (const auto& p : poly) {
      const double v = axis.dot(p) / len;
      a0 = std::min(a0, v);
      a1 = std::max(a1, v);
    }
    for (const auto& c : corners) {
      const double v = axis.dot(c) / len;
      b0 = std::min(b0, v);
      b1 = std::max(b1, v);
    }
    if (a1 <= b0 + kTouch || b1 <= a0 + kTouch) return false;
  }
  return true;
}

bool discOverlapsSquare(const Eigen::Vector2d& c, double r, const Eigen::Vector2d& lo,
                        const Eigen::Vector2d& hi) {
  const Eigen::Vector2d q = c.cwiseMax(lo).cwiseMin(hi);
  return (q - c).squaredNorm() < r * r - kTouch;
}

}  // namespace

OccupancyGrid renderOccupancyGrid(const WorldDescription& world, const WorldState& state,
                                  double resolution, const RenderParams& params) {
  if (!(resolution > 0) || !std::isfinite(resolution))
    throw std::invalid_argument("grid resolution must be positive");
  OccupancyGrid grid;
  grid.resolution = resolution;
  grid.origin = world.bounds_min;
  const Eigen::Vector2d extent = world.bounds_max - world.bounds_min;
  grid.width = static_cast<int>(std::ceil(extent.x() / resolution - 1e-9));
  grid.height = static_cast<int>(std::ceil(extent.y() / resolution - 1e-9));
  grid.cells.assign(static_cast<std::size_t>(grid.width) * grid.height, Cell::Unknown);
  for (int iy = 0; iy < grid.height; ++iy)
    for (int ix = 0; ix < grid.width; ++ix)
      if (world.roomAt(grid.cellCenter(ix, iy))) grid.set(ix, iy, Cell::Free);

  detail::ObstacleFilter filter;
  filter.persons = params.persons;
  filter.closed_doors = params.closed_doors;
  for (const detail::Obstacle& o : detail::obstaclesOf(state, filter)) {
    if (o.z_min >= params.max_height) continue;
    Eigen::Vector2d lo, hi;
    if (o.disc) {
      lo = o.center.array() - o.radius;
      hi = o.center.array() + o.radius;
    } else {
      lo = hi = o.polygon[0];
      for (const auto& p : o.polygon) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    }
    const Eigen::Vector2i c0 = grid.cellOf(lo), c1 = grid.cellOf(hi);
    for (int iy = std::max(c0.y(), 0); iy <= std::min(c1.y(), grid.height - 1); ++iy)
      for (int ix = std::max(c0.x(), 0); ix <= std::min(c1.x(), grid.width - 1); ++ix) {
        const Eigen::Vector2d cell_lo = grid.origin + Eigen::Vector2d(ix, iy) * resolution;
        const Eigen::Vector2d cell_hi = cell_lo.array() + resolution;
        const bool hit = o.disc ? discOverlapsSquare(o.center, o.radius, cell_lo, cell_hi)
                                : polygonOverlapsSquare(o.polygon, cell_lo, cell_hi);
        if (hit) grid.set(ix, iy, Cell::Occupied);
      }
  }
  return grid;
}

// ---- map_server files ---------------------------------------------------------------------

namespace fs = std::filesystem;

void saveOccupancyGrid(const OccupancyGrid& grid, const std::string& yaml_path) {
  fs::path pgm = fs::path(yaml_path);
  pgm.replace_extension(".pgm");
  {
    std::ofstream out(pgm, std::ios::binary);
    if (!out) throw WorldError(pgm.string() + ": cannot write the map image");
    out << "P5\n# mobimo occupancy grid, resolution " << grid.resolution << "\n"
        << grid.width << " " << grid.height << "\n255\n";
    std::vector<unsigned char> row(static_cast<std::size_t>(grid.width));
    for (int iy = grid.height - 1; iy >= 0; --iy) {  // first row = top of the map
      for (int ix = 0; ix < grid.width; ++ix) {
        const Cell c = grid.at(ix, iy);
        row[static_cast<std::size_t>(ix)] = c == Cell::Occupied ? 0 : c == Cell::Free ? 254 : 205;
      }
      out.write(reinterpret_cast<const char*>(row.data()),
                static_cast<std::streamsize>(row.size()));
    }
    if (!out) throw WorldError(pgm.string() + ": cannot write the map image");
  }
  std::ofstream yaml(yaml_path);
  if (!yaml) throw WorldError(yaml_path + ": cannot write the map file");
  yaml.precision(17);
  yaml << "image: " << pgm.filename().string() << "\n"
       << "mode: trinary\n"
       << "resolution: " << grid.resolution << "\n"
       << "origin: [" << grid.origin.x() << ", " << grid.origin.y() << ", 0.0]\n"
       << "negate: 0\n"
       << "occupied_thresh: 0.65\n"
       << "free_thresh: 0.196\n";
  if (!yaml) throw WorldError(yaml_path + ": cannot write the map file");
}

namespace {

// Reads a PGM token by token, skipping comments; errors name the file and line.
struct PgmReader {
  std::string path;
  std::string data;
  std::size_t pos = 0;
  int line = 1;

  [[noreturn]] void fail(const std::string& reason) const {
    throw WorldError(path + ":" + std::to_string(line) + ": " + reason);
  }
  void skipSpace() {
    while (pos < data.size()) {
      const char c = data[pos];
      if (c == '#') {
        while (pos < data.size() && data[pos] != '\n') ++pos;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        if (c == '\n') ++line;
        ++pos;
      } else {
        break;
      }
    }
  }
  std::string token() {
    skipSpace();
    const std::size_t start = pos;
    while (pos < data.size() && !std::isspace(static_cast<unsigned char>(data[pos])) &&
           data[pos] != '#')
      ++pos;
    if (start == pos) fail("unexpected end of the PGM header");
    return data.substr(start, pos - start);
  }
  long integer(const char* what) {
    const std::string t = token();
    try {
      std::size_t used = 0;
      const long v = std::stol(t, &used);
      if (used != t.size() || v <= 0) fail(std::string("bad ") + what + " '" + t + "'");
      return v;
    } catch (const std::logic_error&) {
      fail(std::string("bad ") + what + " '" + t + "'");
    }
  }
};

}  // namespace

OccupancyGrid loadOccupancyGrid(const std::string& yaml_path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::BadFile&) {
    throw WorldError(yaml_path + ": cannot read the map file");
  } catch (const YAML::Exception& e) {
    throw WorldError(yaml_path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  const auto fail = [&](const YAML::Node& n, const std::string& reason) {
    std::string where = yaml_path;
    if (n.IsDefined() && n.Mark().line >= 0) where += ":" + std::to_string(n.Mark().line + 1);
    throw WorldError(where + ": " + reason);
  };
  if (!root.IsMap()) fail(root, "a map file must be a mapping");
  const std::set<std::string> keys = {
      "image", "mode", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"};
  for (const auto& item : root)
    if (!keys.count(item.first.as<std::string>()))
      fail(item.first, "unknown key '" + item.first.as<std::string>() + "' in the map file");
  const auto number = [&](const char* key, bool required, double fallback) {
    const YAML::Node n = root[key];
    if (!n) {
      if (required) fail(root, std::string("the map file needs '") + key + "'");
      return fallback;
    }
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) fail(n, std::string(key) + " must be finite");
      return v;
    } catch (const YAML::Exception&) {
      fail(n, std::string(key) + " must be a number");
    }
    return fallback;
  };
  OccupancyGrid grid;
  grid.resolution = number("resolution", true, 0.0);
  if (!(grid.resolution > 0)) fail(root["resolution"], "resolution must be positive");
  const double negate = number("negate", false, 0.0);
  const double occupied_thresh = number("occupied_thresh", false, 0.65);
  const double free_thresh = number("free_thresh", false, 0.196);
  if (!(free_thresh < occupied_thresh)) fail(root, "free_thresh must be below occupied_thresh");
  if (root["mode"]) {
    const std::string mode = root["mode"].as<std::string>();
    if (mode != "trinary" && mode != "scale" && mode != "raw")
      fail(root["mode"], "mode '" + mode + "' is not trinary, scale or raw");
  }
  const YAML::Node origin = root["origin"];
  if (!origin) fail(root, "the map file needs 'origin'");
  if (!origin.IsSequence() || origin.size() != 3) fail(origin, "origin needs [x, y, yaw]");
  try {
    grid.origin = {origin[0].as<double>(), origin[1].as<double>()};
    if (std::abs(origin[2].as<double>()) > 1e-12)
      fail(origin, "origin yaw must be 0 (rotated maps are not supported)");
  } catch (const YAML::Exception&) {
    fail(origin, "origin needs three numbers");
  }
  const YAML::Node image = root["image"];
  if (!image || !image.IsScalar()) fail(root, "the map file needs 'image'");
  fs::path pgm(image.as<std::string>());
  if (pgm.is_relative()) pgm = fs::path(yaml_path).parent_path() / pgm;

  std::ifstream in(pgm, std::ios::binary);
  if (!in) fail(image, "cannot read the map image " + pgm.string());
  PgmReader r{pgm.string(), std::string(std::istreambuf_iterator<char>(in), {})};
  const std::string magic = r.token();
  if (magic != "P5" && magic != "P2") r.fail("not a PGM image (magic '" + magic + "')");
  grid.width = static_cast<int>(r.integer("width"));
  grid.height = static_cast<int>(r.integer("height"));
  const long maxval = r.integer("maximum value");
  if (maxval > 255) r.fail("16-bit PGM images are not supported");
  if (static_cast<double>(grid.width) * grid.height > 4e8) r.fail("the image is too large");
  const std::size_t n = static_cast<std::size_t>(grid.width) * grid.height;
  std::vector<unsigned char> pixels(n);
  if (magic == "P5") {
    ++r.pos;  // one whitespace after the maximum value
    if (r.data.size() < r.pos + n)
      r.fail("the image holds " + std::to_string(r.data.size() - std::min(r.pos, r.data.size())) +
             " bytes of pixels, " + std::to_string(n) + " expected");
    std::copy_n(reinterpret_cast<const unsigned char*>(r.data.data() + r.pos), n, pixels.begin());
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      r.skipSpace();
      if (r.pos >= r.data.size()) r.fail("the image ends after " + std::to_string(i) + " pixels");
      const std::string t = r.token();
      try {
        const long v = std::stol(t);
        if (v < 0 || v > maxval) r.fail("pixel value " + t + " out of range");
        pixels[i] = static_cast<unsigned char>(v);
      } catch (const std::logic_error&) {
        r.fail("bad pixel value '" + t + "'");
      }
    }
  }
  grid.cells.resize(n);
  for (int row = 0; row < grid.height; ++row)
    for (int ix = 0; ix < grid.width; ++ix) {
      const double value = pixels[static_cast<std::size_t>(row) * grid.width + ix];
      double p = (static_cast<double>(maxval) - value) / static_cast<double>(maxval);
      if (negate != 0.0) p = 1.0 - p;
      const Cell c = p > occupied_thresh ? Cell::Occupied
                     : p < free_thresh   ? Cell::Free
                                         : Cell::Unknown;
      grid.set(ix, grid.height - 1 - row, c);
    }
  return grid;
}

std::shared_ptr<octomap::OcTree> extrudeToOctoMap(const OccupancyGrid& grid, double height) {
  if (!(height > 0)) throw std::invalid_argument("extrusion height must be positive");
  auto tree = std::make_shared<octomap::OcTree>(grid.resolution);
  const int layers = static_cast<int>(std::ceil(height / grid.resolution - 1e-9));
  for (int iy = 0; iy < grid.height; ++iy)
    for (int ix = 0; ix < grid.width; ++ix) {
      if (grid.at(ix, iy) == Cell::Free) continue;
      const Eigen::Vector2d c = grid.cellCenter(ix, iy);
      for (int k = 0; k < layers; ++k)
        tree->updateNode(octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                          static_cast<float>((k + 0.5) * grid.resolution)),
                         true, true);
    }
  tree->updateInnerOccupancy();
  tree->prune();
  return tree;
}

}  // namespace mobimo::world
