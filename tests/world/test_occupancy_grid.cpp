// The rendered grid against analytic cell counts and a supersampled footprint; the map_server
// pair round trip and its errors; the OctoMap extrusion.
#include <mobimo/world/occupancy_grid.hpp>

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace mw = mobimo::world;
namespace fs = std::filesystem;

namespace {

std::shared_ptr<const mw::WorldDescription> boxWorld(double yaw) {
  const std::string text = R"(name: box
bounds: {min: [0, 0], max: [4, 4]}
rooms:
  - {name: room, polygon: [[0, 0], [4, 0], [4, 4], [0, 4]]}
furniture:
  - {name: block, type: table, room: room, pose: [2, 2, )" +
                           std::to_string(yaw) + R"(], size: [1.0, 0.5, 0.7]}
robot: {room: room, pose: [0.5, 0.5, 0], travel_pose: []}
)";
  return std::make_shared<const mw::WorldDescription>(
      mw::parseWorld(text, "box.yaml", ".", MOBIMO_SOURCE_DIR));
}

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("mobimo_world_" + name);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(OccupancyGrid, AlignedBoxCoversExactlyItsCells) {
  const auto w = boxWorld(0.0);
  const mw::WorldState s(w);
  const mw::OccupancyGrid g = mw::renderOccupancyGrid(*w, s, 0.05);
  EXPECT_EQ(g.width, 80);
  EXPECT_EQ(g.height, 80);
  // 1.0 x 0.5 m on cell boundaries: 20 x 10 cells, no more (touching cells are not occupied)
  EXPECT_EQ(g.countCells(mw::Cell::Occupied), 200u);
  EXPECT_EQ(g.at(30, 35), mw::Cell::Occupied);  // (1.525, 1.775) inside
  EXPECT_EQ(g.at(29, 35), mw::Cell::Free);      // just left of x = 1.5
}

// Rotated box: every cell whose centre area (supersampled) lies inside is occupied, and every
// occupied cell touches the box dilated by a cell's diagonal.
TEST(OccupancyGrid, RotatedBoxMatchesSupersampling) {
  const double yaw = 0.4;
  const auto w = boxWorld(yaw);
  const mw::WorldState s(w);
  const mw::OccupancyGrid g = mw::renderOccupancyGrid(*w, s, 0.05);
  const double c = std::cos(yaw), sn = std::sin(yaw);
  const auto inside = [&](const Eigen::Vector2d& p, double grow) {
    const Eigen::Vector2d d = p - Eigen::Vector2d(2, 2);
    const double lx = c * d.x() + sn * d.y(), ly = -sn * d.x() + c * d.y();
    return std::abs(lx) <= 0.5 + grow && std::abs(ly) <= 0.25 + grow;
  };
  double area = 0.0;
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      int hits = 0;
      constexpr int kSub = 8;
      for (int a = 0; a < kSub; ++a)
        for (int b = 0; b < kSub; ++b)
          hits += inside(g.origin + Eigen::Vector2d(ix + (a + 0.5) / kSub, iy + (b + 0.5) / kSub) *
                                        g.resolution,
                         0.0);
      area += hits / double(kSub * kSub) * g.resolution * g.resolution;
      if (hits > 0) {
        EXPECT_EQ(g.at(ix, iy), mw::Cell::Occupied) << ix << " " << iy;
      }
      if (g.at(ix, iy) == mw::Cell::Occupied) {
        EXPECT_TRUE(inside(g.cellCenter(ix, iy), g.resolution * std::sqrt(0.5) + 1e-9));
      }
    }
  EXPECT_NEAR(area, 0.5, 0.01);
  EXPECT_GT(g.countCells(mw::Cell::Occupied) * g.resolution * g.resolution, 0.5);
}

TEST(OccupancyGrid, ApartmentHasRoomsWallsAndOpenDoors) {
  const auto w = std::make_shared<const mw::WorldDescription>(
      mw::loadWorld(std::string(MOBIMO_SOURCE_DIR) + "/worlds/apartment.yaml", MOBIMO_SOURCE_DIR));
  mw::WorldState s(w);
  const mw::OccupancyGrid g = mw::renderOccupancyGrid(*w, s, 0.05);
  EXPECT_EQ(g.width, 400);
  EXPECT_EQ(g.height, 400);
  const auto cell = [&](double x, double y) {
    const Eigen::Vector2i c = g.cellOf({x, y});
    return g.at(c.x(), c.y());
  };
  EXPECT_EQ(cell(7.0, 9.0), mw::Cell::Occupied);   // kitchen east wall
  EXPECT_EQ(cell(7.0, 11.0), mw::Cell::Free);      // kitchen door
  EXPECT_EQ(cell(3.5, 11.0), mw::Cell::Occupied);  // dining table
  EXPECT_EQ(cell(5.5, 12.6), mw::Cell::Free);      // robot start
  s.setDoorOpen("kitchen-door", false);
  const mw::OccupancyGrid closed = mw::renderOccupancyGrid(*w, s, 0.05);
  const Eigen::Vector2i door = closed.cellOf({7.0, 11.0});
  EXPECT_EQ(closed.at(door.x(), door.y()), mw::Cell::Occupied);
}

TEST(OccupancyGrid, MapServerPairRoundTrip) {
  const auto w = boxWorld(0.3);
  const mw::WorldState s(w);
  const mw::OccupancyGrid g = mw::renderOccupancyGrid(*w, s, 0.05);
  const fs::path dir = tempDir("roundtrip");
  mw::saveOccupancyGrid(g, (dir / "map.yaml").string());
  ASSERT_TRUE(fs::exists(dir / "map.pgm"));
  const mw::OccupancyGrid r = mw::loadOccupancyGrid((dir / "map.yaml").string());
  EXPECT_EQ(r.width, g.width);
  EXPECT_EQ(r.height, g.height);
  EXPECT_DOUBLE_EQ(r.resolution, g.resolution);
  EXPECT_EQ(r.origin, g.origin);
  EXPECT_EQ(r.cells, g.cells);
  // the PGM's first row is the top of the map (map_server): pixel (0, 0) is cell (0, height-1)
  std::ifstream pgm(dir / "map.pgm", std::ios::binary);
  std::string magic, comment;
  std::getline(pgm, magic);
  EXPECT_EQ(magic, "P5");
}

TEST(OccupancyGrid, ReadsAsciiPgmWithNegateAndComments) {
  const fs::path dir = tempDir("ascii");
  std::ofstream(dir / "m.pgm") << "P2\n# comment\n3 2\n255\n0 255 128\n255 0 255\n";
  std::ofstream(dir / "m.yaml") << "image: m.pgm\nresolution: 0.1\norigin: [-1, 2, 0]\n"
                                   "negate: 1\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  const mw::OccupancyGrid g = mw::loadOccupancyGrid((dir / "m.yaml").string());
  ASSERT_EQ(g.width, 3);
  ASSERT_EQ(g.height, 2);
  // negate: white (255) is occupied; the top row is iy = 1
  EXPECT_EQ(g.at(0, 1), mw::Cell::Free);
  EXPECT_EQ(g.at(1, 1), mw::Cell::Occupied);
  EXPECT_EQ(g.at(2, 1), mw::Cell::Unknown);
  EXPECT_EQ(g.at(1, 0), mw::Cell::Free);
  EXPECT_EQ(g.origin, Eigen::Vector2d(-1, 2));
}

TEST(OccupancyGrid, CorruptMapsNameFileAndLine) {
  const fs::path dir = tempDir("corrupt");
  const auto message = [&](const std::string& yaml, const std::string& pgm) {
    std::ofstream(dir / "c.pgm", std::ios::binary) << pgm;
    std::ofstream(dir / "c.yaml") << yaml;
    try {
      mw::loadOccupancyGrid((dir / "c.yaml").string());
    } catch (const mw::WorldError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string good_yaml = "image: c.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n";
  EXPECT_NE(message(good_yaml, "P5\n4 4\n255\nab").find("c.pgm:3: the image holds 2 bytes"),
            std::string::npos)
      << message(good_yaml, "P5\n4 4\n255\nab");
  EXPECT_NE(message(good_yaml, "GIF89a").find("not a PGM image"), std::string::npos);
  EXPECT_NE(message(good_yaml, "P5\n# c\nx 4\n255\n").find("c.pgm:3: bad width 'x'"),
            std::string::npos);
  EXPECT_NE(message("image: c.pgm\nresolution: -1\norigin: [0, 0, 0]\n", "P5\n1 1\n255\n\x01")
                .find("c.yaml:2: resolution must be positive"),
            std::string::npos);
  EXPECT_NE(message("image: c.pgm\nresolution: 0.05\n", "").find("needs 'origin'"),
            std::string::npos);
  EXPECT_NE(message("image: c.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nfoo: 1\n", "")
                .find("c.yaml:4: unknown key 'foo'"),
            std::string::npos);
  EXPECT_NE(message("image: nothere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", "")
                .find("cannot read the map image"),
            std::string::npos);
  EXPECT_THROW(mw::loadOccupancyGrid((dir / "missing.yaml").string()), mw::WorldError);
}

// Every blocked cell becomes a column of ceil(h / res) occupied voxels; free cells stay empty.
TEST(OccupancyGrid, ExtrusionFillsColumns) {
  const auto w = boxWorld(0.0);
  const mw::WorldState s(w);
  const mw::OccupancyGrid g = mw::renderOccupancyGrid(*w, s, 0.1);
  const auto tree = mw::extrudeToOctoMap(g, 1.0);
  std::size_t occupied = 0;
  for (auto it = tree->begin_leafs(); it != tree->end_leafs(); ++it)
    if (tree->isNodeOccupied(*it)) {
      const double edge = it.getSize() / g.resolution;
      occupied += static_cast<std::size_t>(std::llround(edge * edge * edge));
    }
  EXPECT_EQ(occupied, g.countCells(mw::Cell::Occupied) * 10);
  const auto* inside = tree->search(2.05, 2.05, 0.55);
  ASSERT_NE(inside, nullptr);
  EXPECT_TRUE(tree->isNodeOccupied(inside));
  const auto* above = tree->search(2.05, 2.05, 1.25);
  EXPECT_TRUE(above == nullptr || !tree->isNodeOccupied(above));
  const auto* free = tree->search(0.55, 0.55, 0.55);
  EXPECT_TRUE(free == nullptr || !tree->isNodeOccupied(free));
}
