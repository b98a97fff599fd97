// Cross-section pictures (seed Figs. 4.8, 4.11, 4.12) of a planar 2R chain: the SVG parses as
// XML and holds one coloured cell per voxel of the cut, with the value of that voxel, all
// counted from the closed-form kinematics of the chain (not from the library's FK).
#include <mobimo/reach/inverse_reachability_map.hpp>
#include <mobimo/reach/map_svg.hpp>

#include <gtest/gtest.h>
#include <pugixml.hpp>

#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "reach_test_support.hpp"

namespace mobimo::reach {
namespace {

using testing::TempDir;

// The chain: first joint at `origin` in the base frame, links l1, l2, every joint stepped by
// 0.3 rad through [-3.14159, 3.14159] (-3.0 ... 3.0, 21 values each).
constexpr double kL1 = 0.3, kL2 = 0.2, kVoxel = 0.047, kStep = 0.3;
const double kOrigin[3] = {0.0123, 0.0071, 0.013};

struct Sample {
  double q1, q2, x, y, w;
};

std::int64_t index(double value, double cell) {
  const double f = value / cell;
  // the closed form and the library's FK round differently right at a boundary: keep clear
  EXPECT_GT(std::abs(f - std::round(f)), 1e-7) << value;
  return static_cast<std::int64_t>(std::floor(f));
}

std::vector<Sample> closedForm() {
  std::vector<Sample> out;
  for (int k1 = -10; k1 <= 10; ++k1)
    for (int k2 = -10; k2 <= 10; ++k2) {
      const double q1 = k1 * kStep, q2 = k2 * kStep;
      const double ex = kL1 * std::cos(q1), ey = kL1 * std::sin(q1);  // elbow from joint 1
      const double tx = ex + kL2 * std::cos(q1 + q2), ty = ey + kL2 * std::sin(q1 + q2);
      // Yoshikawa w of the 6x2 Jacobian (linear rows z x r, angular rows z): J^T J has
      // |r1|^2 + 1, r1.r2 + 1, |r2|^2 + 1 (the cross product with z keeps planar dot products)
      const double r1r1 = tx * tx + ty * ty, r2r2 = kL2 * kL2;
      const double r1r2 = tx * (tx - ex) + ty * (ty - ey);
      const double det = (r1r1 + 1.0) * (r2r2 + 1.0) - (r1r2 + 1.0) * (r1r2 + 1.0);
      out.push_back({q1, q2, kOrigin[0] + tx, kOrigin[1] + ty, std::sqrt(std::max(det, 0.0))});
    }
  return out;
}

struct Fixture {
  TempDir dir;
  ReachabilityMap map;
  Fixture() {
    map = testing::planarTwoLinkMap(dir.file("planar.urdf"), kL1, kL2, kOrigin, kStep, kVoxel);
  }
};

pugi::xml_document parse(const std::string& svg) {
  pugi::xml_document doc;
  const pugi::xml_parse_result ok = doc.load_string(svg.c_str());
  EXPECT_TRUE(ok) << ok.description() << " at " << ok.offset;
  EXPECT_STREQ(doc.document_element().name(), "svg");
  EXPECT_TRUE(doc.select_node("/svg/g[@id='colorbar']"));
  EXPECT_FALSE(doc.select_node("/svg/text").node().text().as_string()[0] == '\0');  // title
  return doc;
}

std::map<std::pair<std::int64_t, std::int64_t>, double> cellsOf(const pugi::xml_document& doc,
                                                                const std::string& panel) {
  std::map<std::pair<std::int64_t, std::int64_t>, double> cells;
  for (const pugi::xpath_node& n :
       doc.select_nodes(("/svg/g[@id='" + panel + "']/rect[@class='cell']").c_str())) {
    const pugi::xml_node r = n.node();
    const auto key =
        std::make_pair(r.attribute("data-i").as_llong(), r.attribute("data-j").as_llong());
    EXPECT_FALSE(cells.count(key)) << "cell drawn twice";
    EXPECT_EQ(std::string(r.attribute("fill").value()).size(), 7u);  // #rrggbb
    cells[key] = r.attribute("data-value").as_double();
  }
  return cells;
}

TEST(ReachSvg, ForwardMapCrossSectionsMatchTheClosedForm) {
  Fixture f;
  const auto samples = closedForm();
  ASSERT_EQ(f.map.numEntries(), samples.size());
  // expected: horizontal cut (z layer 0 holds every voxel), vertical cut at y in [0, 0.047)
  std::map<std::pair<std::int64_t, std::int64_t>, double> horizontal, vertical;
  std::map<std::pair<std::int64_t, std::int64_t>, std::set<std::int64_t>> yaw_bins;
  for (const Sample& s : samples) {
    const auto ij = std::make_pair(index(s.x, kVoxel), index(s.y, kVoxel));
    horizontal[ij] = std::max(horizontal[ij], s.w);
    const double yaw = std::remainder(s.q1 + s.q2, 2.0 * std::numbers::pi);
    yaw_bins[ij].insert(index(yaw + std::numbers::pi, 0.3));
    if (ij.second == 0) {
      const auto iz = std::make_pair(ij.first, index(kOrigin[2], kVoxel));
      vertical[iz] = std::max(vertical[iz], s.w);
    }
  }
  ASSERT_GT(horizontal.size(), 50u);
  ASSERT_GT(vertical.size(), 5u);
  SectionSvgParams p;
  p.vertical_y = 0.03;
  const pugi::xml_document doc = parse(reachabilityMapSvg(f.map, p));
  const auto drawn_h = cellsOf(doc, "horizontal"), drawn_v = cellsOf(doc, "vertical");
  EXPECT_EQ(drawn_h.size(), horizontal.size());
  EXPECT_EQ(drawn_v.size(), vertical.size());
  for (const auto& [ij, w] : horizontal) {
    ASSERT_TRUE(drawn_h.count(ij)) << ij.first << " " << ij.second;
    EXPECT_NEAR(drawn_h.at(ij), w, 2e-6 + 1e-6 * w);
  }
  for (const auto& [ij, w] : vertical) {
    ASSERT_TRUE(drawn_v.count(ij)) << ij.first << " " << ij.second;
    EXPECT_NEAR(drawn_v.at(ij), w, 2e-6 + 1e-6 * w);
  }
  // the default horizontal layer is the busiest one (z layer 0, the only one)
  EXPECT_TRUE(
      std::string(doc.select_node("/svg/g[@id='horizontal']/text").node().text().as_string())
          .find("[0.000, 0.047)") != std::string::npos);
  // reachability index: % of the 21 x 12 x 21 roll-pitch-yaw bins of 0.3 rad reached; a planar
  // chain reaches one roll and one pitch bin, so it counts the distinct yaw bins
  p.color = SvgColor::ReachabilityIndex;
  const auto drawn_r = cellsOf(parse(reachabilityMapSvg(f.map, p)), "horizontal");
  ASSERT_EQ(drawn_r.size(), yaw_bins.size());
  for (const auto& [ij, bins] : yaw_bins)
    EXPECT_NEAR(drawn_r.at(ij), 100.0 * static_cast<double>(bins.size()) / (21.0 * 12.0 * 21.0),
                2e-6);
  EXPECT_THROW(svgColorFromString("rainbow"), std::invalid_argument);
}

TEST(ReachSvg, StanceCandidatesOnTheFloorMatchTheClosedForm) {
  Fixture f;
  const InverseReachabilityMap irm = invertReachabilityMap(f.map);
  StanceSelector selector(irm);
  // grasp at the height of the tip above the base (the base stands on the floor), yaw 0.4 rad
  const double gx = 0.5123, gy = -0.2071, gyaw = 0.4;
  const core::Transform grasp = core::transformFromXyzRpy({gx, gy, kOrigin[2]}, {0, 0, gyaw});
  // stance of the base: grasp * tip^-1, i.e. yaw gyaw - (q1 + q2), kept when |q1 + q2| <= 90 deg
  std::map<std::pair<std::int64_t, std::int64_t>, double> expected;
  std::size_t expected_count = 0;
  for (const Sample& s : closedForm()) {
    const double theta = s.q1 + s.q2;
    if (std::abs(std::remainder(theta, 2.0 * std::numbers::pi)) > 0.5 * std::numbers::pi) continue;
    const double yaw = gyaw - theta;
    const double sx = gx - (std::cos(yaw) * s.x - std::sin(yaw) * s.y);
    const double sy = gy - (std::sin(yaw) * s.x + std::cos(yaw) * s.y);
    auto& w = expected[{index(sx, kVoxel), index(sy, kVoxel)}];
    w = std::max(w, s.w);
    ++expected_count;
  }
  ASSERT_GT(expected.size(), 30u);
  StanceParams params;
  params.refine = false;
  params.method = StanceMethod::Faithful;
  const auto candidates = selector.candidates(grasp, params);
  EXPECT_EQ(candidates.size(), expected_count);
  const StanceResult chosen = selector.select(grasp, params);
  ASSERT_TRUE(chosen.found);
  const pugi::xml_document doc = parse(stanceSvg(irm, grasp, candidates, chosen));
  const auto drawn = cellsOf(doc, "floor");
  EXPECT_EQ(drawn.size(), expected.size());
  for (const auto& [ij, w] : expected) {
    ASSERT_TRUE(drawn.count(ij)) << ij.first << " " << ij.second;
    EXPECT_NEAR(drawn.at(ij), w, 2e-6 + 1e-6 * w);
  }
  // the chosen stance is the best candidate (Alg. 5) and is marked with its yaw arrow
  double best = 0.0;
  for (const auto& [ij, w] : expected) best = std::max(best, w);
  EXPECT_NEAR(chosen.manipulability, best, 1e-6);
  EXPECT_EQ(doc.select_nodes("/svg/g[@id='floor']/circle[@class='marker']").size(), 2u);
  EXPECT_EQ(doc.select_nodes("/svg/g[@id='floor']/line[@marker-end]").size(), 2u);
  // the IRM panel shows the busiest y layer of the inverse map
  EXPECT_GT(cellsOf(doc, "irm").size(), 5u);
}

}  // namespace
}  // namespace mobimo::reach
