#pragma once
// Shared pieces of the reach tests: planar chains written as URDF files.
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <mobimo/reach/reachability_map.hpp>

namespace mobimo::reach::testing {

/// Temporary folder removed at destruction.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    char name[] = "/tmp/mobimo_reach_test_XXXXXX";
    path = mkdtemp(name);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

/// Planar chain in the xy plane: revolute z joints j1..jn with links of the given lengths along
/// x, a fixed tip frame at the end. `geometry` adds a base box (0.3 m) and a box along the last
/// link, so that folding the last link back over the base collides. `origin` places the first
/// joint in the base frame (x y z [m]).
inline std::string planarUrdf(const std::vector<double>& lengths, bool geometry = false,
                              const std::string& origin = "0 0 0") {
  std::ostringstream u;
  u << "<robot name=\"planar\">\n<link name=\"base\">";
  if (geometry)
    u << "<collision><origin xyz=\"0 0 0\"/><geometry><box size=\"0.3 0.3 0.02\"/></geometry>"
         "</collision>";
  u << "<inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" "
       "izz=\"1\"/></inertial></link>\n";
  double previous = 0.0;
  for (std::size_t i = 0; i < lengths.size(); ++i) {
    const std::string parent = i == 0 ? "base" : "link" + std::to_string(i);
    const std::string child = "link" + std::to_string(i + 1);
    u << "<link name=\"" << child << "\">";
    if (geometry && i + 1 == lengths.size())
      u << "<collision><origin xyz=\"" << 0.5 * lengths[i] + 0.01
        << " 0 0\"/><geometry><box size=\"" << lengths[i] - 0.02
        << " 0.02 0.02\"/></geometry></collision>";
    u << "<inertial><mass value=\"0.1\"/><inertia ixx=\"1e-3\" ixy=\"0\" ixz=\"0\" iyy=\"1e-3\" "
         "iyz=\"0\" izz=\"1e-3\"/></inertial></link>\n";
    u << "<joint name=\"j" << i + 1 << "\" type=\"revolute\"><parent link=\"" << parent
      << "\"/><child link=\"" << child << "\"/><origin xyz=\""
      << (i == 0 ? origin : std::to_string(previous) + " 0 0")
      << "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-3.14159\" upper=\"3.14159\" effort=\"1\" "
         "velocity=\"1\"/></joint>\n";
    previous = lengths[i];
  }
  u << "<link name=\"tip\"/><joint name=\"tip_joint\" type=\"fixed\"><parent link=\"link"
    << lengths.size() << "\"/><child link=\"tip\"/><origin xyz=\"" << previous
    << " 0 0\"/></joint>\n</robot>\n";
  return u.str();
}

inline std::string writeFile(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

/// The faithful map (every configuration kept) of a planar two-link arm whose first joint stands
/// at `origin` in the base, the joints stepped by `step`; the URDF is written to `urdf_path`.
inline ReachabilityMap planarTwoLinkMap(const std::string& urdf_path, double l1, double l2,
                                        const double (&origin)[3], double step, double voxel) {
  const std::string at =
      std::to_string(origin[0]) + " " + std::to_string(origin[1]) + " " + std::to_string(origin[2]);
  const std::string urdf = writeFile(urdf_path, planarUrdf({l1, l2}, false, at));
  BuildParams p;
  p.root = "base";
  p.tip = "tip";
  p.mode = ReachMode::Arm;
  p.steps = {{"default", step}};
  p.voxel_size = voxel;
  p.orientation_bin = 0.0;
  return buildReachabilityMap(urdf, p);
}

}  // namespace mobimo::reach::testing
