// The viewer's data of a map (reach/map_view.hpp) for a planar 2R chain, against the chain's
// closed-form kinematics (not the library's FK): one voxel per distinct voxel of the tip
// positions, each with the highest Yoshikawa manipulability of its configurations and the share
// of yaw bins reached; placed with the stance; the same voxels from the inverse map's file.
#include <mobimo/reach/inverse_reachability_map.hpp>
#include <mobimo/reach/map_io.hpp>
#include <mobimo/reach/map_view.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <tuple>

#include "reach_test_support.hpp"

namespace mobimo::reach {
namespace {

using testing::TempDir;

// first joint at kOrigin in the base, links kL1, kL2, joints stepped by 0.3 rad (-3.0 ... 3.0)
constexpr double kL1 = 0.3, kL2 = 0.2, kVoxel = 0.047, kStep = 0.3;
constexpr double kOrigin[3] = {0.0123, 0.0071, 0.013};

using VoxelIndex = std::tuple<std::int64_t, std::int64_t, std::int64_t>;
struct Expected {
  double w = 0.0;
  std::set<std::int64_t> yaw_bins;
};

std::int64_t cell(double value, double size) {
  return static_cast<std::int64_t>(std::floor(value / size));
}

// Tip voxel, Yoshikawa w of the 6x2 Jacobian (linear rows z x r_i, angular rows z: J^T J =
// [|r1|^2 + 1, r1.r2 + 1; r1.r2 + 1, |r2|^2 + 1]) and tip yaw bin of every grid configuration.
std::map<VoxelIndex, Expected> closedFormVoxels() {
  std::map<VoxelIndex, Expected> out;
  for (int k1 = -10; k1 <= 10; ++k1)
    for (int k2 = -10; k2 <= 10; ++k2) {
      const double q1 = k1 * kStep, q2 = k2 * kStep;
      const double ex = kL1 * std::cos(q1), ey = kL1 * std::sin(q1);
      const double tx = ex + kL2 * std::cos(q1 + q2), ty = ey + kL2 * std::sin(q1 + q2);
      const double r1r1 = tx * tx + ty * ty, r2r2 = kL2 * kL2,
                   r1r2 = tx * (tx - ex) + ty * (ty - ey);
      const double det = (r1r1 + 1.0) * (r2r2 + 1.0) - (r1r2 + 1.0) * (r1r2 + 1.0);
      Expected& e = out[{cell(kOrigin[0] + tx, kVoxel), cell(kOrigin[1] + ty, kVoxel),
                         cell(kOrigin[2], kVoxel)}];
      e.w = std::max(e.w, std::sqrt(std::max(det, 0.0)));
      const double yaw = std::remainder(q1 + q2, 2.0 * std::numbers::pi);
      e.yaw_bins.insert(cell(yaw + std::numbers::pi, 0.3));
    }
  return out;
}

struct Files {
  TempDir dir;
  std::string rm, irm;
  Files() {
    ReachabilityMap map =
        testing::planarTwoLinkMap(dir.file("planar.urdf"), kL1, kL2, kOrigin, kStep, kVoxel);
    rm = dir.file("rm.h5");
    irm = dir.file("irm.h5");
    saveReachabilityMap(map, rm);
    saveInverseReachabilityMap(invertReachabilityMap(std::move(map)), irm);
  }
};

VoxelIndex indexOf(const Eigen::Vector3d& centre) {
  return {cell(centre.x(), kVoxel), cell(centre.y(), kVoxel), cell(centre.z(), kVoxel)};
}

TEST(MapView, VoxelsAreTheClosedFormsWithTheirManipulabilityAndReachability) {
  const Files f;
  const auto expected = closedFormVoxels();
  const double yaw_bins = std::ceil(2.0 * std::numbers::pi / 0.3);
  const double all_bins = yaw_bins * (std::ceil(std::numbers::pi / 0.3) + 1.0) * yaw_bins;
  for (const std::string& file : {f.rm, f.irm}) {
    MapViewParams p;
    p.color = MapViewColor::ReachabilityIndex;
    const MapView view = mapView(file, p);
    EXPECT_EQ(view.kind, file == f.rm ? "rm" : "irm");
    ASSERT_EQ(view.voxels.size(), expected.size()) << file;
    std::set<VoxelIndex> seen;
    for (const MapViewVoxel& v : view.voxels) {
      const VoxelIndex ijk = indexOf(v.center);  // stance frame = root at the origin
      ASSERT_TRUE(expected.count(ijk)) << file << ": a voxel the chain does not reach";
      EXPECT_TRUE(seen.insert(ijk).second) << "voxel listed twice";
      const Expected& e = expected.at(ijk);
      EXPECT_NEAR(v.manipulability, e.w, 2e-6 + 1e-6 * e.w);
      EXPECT_NEAR(v.reachability, 100.0 * static_cast<double>(e.yaw_bins.size()) / all_bins, 1e-9);
    }
    const nlohmann::json j = toJson(view);
    EXPECT_EQ(j["voxels"]["centers"].size(), expected.size());
    EXPECT_EQ(j["voxels"]["color_by"], "reachability");
    double lo = 1.0, hi = 0.0;
    for (const auto& t : j["voxels"]["values"]) {
      lo = std::min(lo, t.get<double>());
      hi = std::max(hi, t.get<double>());
    }
    EXPECT_DOUBLE_EQ(lo, 0.0);  // the colour scale spans the map's own range
    EXPECT_DOUBLE_EQ(hi, 1.0);
  }
}

TEST(MapView, TheStanceCarriesTheVoxelsAndTheRobot) {
  const Files f;
  const MapView at_origin = mapView(f.rm);
  MapViewParams p;
  p.stance = MapViewStance{0.4, -0.2, 0.5, {{"j2", 0.3}}};
  const MapView moved = mapView(f.rm, p);
  ASSERT_EQ(moved.voxels.size(), at_origin.voxels.size());
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (std::size_t k = 0; k < moved.voxels.size(); ++k) {
    const Eigen::Vector3d want = r * at_origin.voxels[k].center + Eigen::Vector3d(0.4, -0.2, 0.0);
    EXPECT_LT((moved.voxels[k].center - want).norm(), 1e-12);
  }
  // the planar chain has no base joints: its model root is placed at the stance
  EXPECT_LT((moved.model_root.translation - Eigen::Vector3d(0.4, -0.2, 0.0)).norm(), 1e-12);
  EXPECT_EQ(moved.q[1], 0.3);
  const nlohmann::json j = toJson(moved);
  EXPECT_NEAR(j["stance"]["yaw"].get<double>(), 0.5, 1e-12);
  EXPECT_EQ(j["frames"][0]["joints"]["j2"], 0.3);
  p.stance->configuration = {{"no_such_joint", 1.0}};
  EXPECT_THROW(mapView(f.rm, p), std::invalid_argument);
}

TEST(MapView, StancesAreReadFromReachStanceJsonOrNumbersAndBadOnesNamed) {
  const TempDir dir;
  const MapViewStance s = parseMapViewStance("0.5,-1,0.25");
  EXPECT_EQ(std::make_tuple(s.x, s.y, s.yaw), std::make_tuple(0.5, -1.0, 0.25));
  const std::string good =
      testing::writeFile(dir.file("stance.json"),
                         R"({"found": true, "stance": [1, 2, 0.5], "configuration": {"j1": 0.1}})");
  const MapViewStance g = parseMapViewStance(good);
  EXPECT_EQ(g.configuration.at("j1"), 0.1);
  EXPECT_EQ(g.yaw, 0.5);
  const auto message = [](const std::string& arg) {
    try {
      parseMapViewStance(arg);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("1,2").find("3 numbers"), std::string::npos);
  EXPECT_NE(message("1,x,2").find("bad number 'x'"), std::string::npos);
  const std::string none =
      testing::writeFile(dir.file("none.json"), R"({"found": false, "stance": null})");
  EXPECT_NE(message(none).find(none + ": the stance query found no stance"), std::string::npos);
  const std::string broken = testing::writeFile(dir.file("broken.json"), "{\"stance\": [1, 2");
  EXPECT_NE(message(broken).find(broken + ": not JSON"), std::string::npos);
  const std::string short_stance =
      testing::writeFile(dir.file("short.json"), R"({"stance": [1, 2]})");
  EXPECT_NE(message(short_stance).find("[x, y, yaw]"), std::string::npos);
  EXPECT_THROW(mapView(dir.file("missing.h5")), MapFileError);
}

}  // namespace
}  // namespace mobimo::reach
