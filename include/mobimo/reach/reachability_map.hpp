#pragma once
// Reachability map (RM, seed Alg. 3): every joint of a chain root -> tip is stepped through its
// range; valid configurations are filed under the voxel of the tip (TCP) pose in the root frame
// with their Yoshikawa manipulability (Eq. 4.5).
//
//   core::Model model = core::buildModelFromUrdfFile("models/nao.urdf");
//   reach::BuildParams p;
//   p.root = "r_sole"; p.tip = "r_gripper"; p.mode = reach::ReachMode::DoubleSupport;
//   p.locked = {"RHand"}; p.steps = reach::parseStepSpec("legs=0.2,arms=0.3");
//   reach::ReachabilityMap rm = reach::buildReachabilityMap("models/nao.urdf", p);
//
// Sampling is split in two parts of the chain: part A (the proximal joints: in double support
// the support leg, up to where the swing leg branches off; in arm mode the first half) and part B
// (the rest). Everything that depends on one part only (swing-leg IK, the collision pairs within
// one part, CoM and Jacobian contributions, tip transform) is computed once per part sample; the
// A x B product then costs a transform product, a CoM sum, a 6x6 determinant and, only when the
// bounding spheres of the two parts overlap, an FCL check. The result is the same set as stepping
// through the whole chain (the seed's loop), at a fraction of the cost.
//
// Configurations are stored as indices (valid part-A sample, part-B grid sample) plus a float
// manipulability: 12 bytes each, from which the joint values are rebuilt exactly (the grids and
// the swing-leg solutions are stored once).
#include <mobimo/core/model.hpp>
#include <mobimo/core/se3.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace mobimo::reach {

enum class ReachMode {
  DoubleSupport,  ///< humanoid: root is the support sole; swing foot parallel, stable, no collision
  Arm,            ///< mobile manipulator: arm chain relative to the base, self-collision only
};
const char* toString(ReachMode mode);
/// "double-support" or "arm"; throws std::invalid_argument otherwise.
ReachMode reachModeFromString(const std::string& text);

/// One `NAME=VALUE` of a step specification. NAME matches a chain joint when it is the joint's
/// name, a prefix of it, the name of an SRDF group containing the joint, or the singular of a
/// word of such a group name ("legs" matches group "right_leg"); "default" or "*" matches all.
/// The most specific match wins (name, then prefix, then group, then default).
struct StepRule {
  std::string name;
  double step = 0.0;  ///< [rad or m], > 0
};
/// Parse "legs=0.2,arms=0.3" (or a bare number for every joint). Throws std::invalid_argument.
std::vector<StepRule> parseStepSpec(const std::string& spec);

/// Parameters of the map build (Alg. 3). Defaults follow docs/algorithms.md §3.
struct BuildParams {
  std::string root, tip;  ///< chain root and tip links
  ReachMode mode = ReachMode::Arm;
  std::vector<std::string> locked;  ///< joints frozen at 0 (e.g. a gripper joint before the tip)
  std::vector<StepRule> steps = {{"default", 0.3}};
  double voxel_size = 0.02;  ///< [m] edge of the TCP position voxels
  /// [rad] orientation bin of the TCP cells. 0 (faithful): 3-D voxels, every valid
  /// configuration is kept. > 0 (improved): cells = position voxel x roll/pitch/yaw bin, the
  /// configuration of highest manipulability is kept per cell (>= 0.15 rad).
  double orientation_bin = 0.0;
  // double support
  std::string swing_sole;  ///< "" = the SRDF sole that is not the root
  /// Swing sole pose in the support (root) sole frame: parallel at (0, 0.1, 0) by default.
  core::Transform swing_offset{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.1, 0.0)};
  double stability_margin = 0.01;  ///< [m] CoM projection inside the support polygon
  int swing_ik_restarts = 4;       ///< random restarts of the swing-leg IK (1e-4 m, 1e-3 rad)
  /// Floor frame whose pose a stance query returns. "" = the root in double support; in arm mode
  /// the link reached from the root by going up through fixed joints (the mobile base).
  std::string stance_frame;
  bool self_collision = true;
  /// Called now and then with the fraction done in [0, 1] (from the calling thread).
  std::function<void(double)> progress;
  /// Shard of a multi-process build (sharded_build.hpp): this process samples the part-A
  /// samples ia with ia % shard_count == shard_index (interleaved, so that ranks get a similar
  /// mix of cheap and expensive samples). 0 of 1: the whole map.
  int shard_index = 0, shard_count = 1;
};

/// The forward map. Every vector documents its dimension; "na" is the number of valid part-A
/// samples, "n" the chain dof, "ns" the swing-leg dof, "ne" the number of stored entries.
struct ReachabilityMap {
  static constexpr int kFormatVersion = 2;  ///< 2: build_seconds outside the checksum
  // ---- what was built
  std::string robot_name;
  std::string urdf_path;  ///< as given to the build (used to resolve meshes)
  std::string urdf_text;  ///< the robot description itself (the map is self-contained)
  std::string srdf_text;  ///< the SRDF beside the URDF, "" when absent
  std::string root, tip, stance_frame, swing_sole, swing_root;
  ReachMode mode = ReachMode::Arm;
  std::vector<std::string> locked;
  double voxel_size = 0.02;
  double orientation_bin = 0.0;
  double stability_margin = 0.01;
  bool self_collision = true;
  core::Transform swing_offset;
  core::Transform stance_in_root;              ///< stance frame in the root frame (fixed)
  std::vector<std::string> joint_names;        ///< dim n: chain joints, root to tip
  std::vector<double> steps;                   ///< dim n [rad or m]
  std::vector<std::vector<double>> grids;      ///< dim n: the values stepped through per joint
  int split = 0;                               ///< chain joints [0, split) are part A
  std::vector<std::string> swing_joint_names;  ///< dim ns
  // ---- valid part-A samples
  std::vector<std::uint64_t> a_samples;  ///< dim na: linear index into the part-A grid
  std::vector<double> a_swing;           ///< na x ns (row major): swing-leg solution
  // ---- entries (sorted by cell key)
  std::vector<std::uint32_t> entry_a;     ///< dim ne: index into a_samples
  std::vector<std::uint32_t> entry_b;     ///< dim ne: linear index into the part-B grid
  std::vector<float> entry_w;             ///< dim ne: Yoshikawa manipulability
  std::vector<std::uint64_t> entry_cell;  ///< dim ne: cell key (voxel, orientation bin)
  // ---- statistics
  std::uint64_t configs_sampled = 0;  ///< size of the joint grid (A x B)
  std::uint64_t configs_valid = 0;    ///< valid configurations before one-per-cell reduction
  std::uint64_t a_sampled = 0, b_sampled = 0, b_valid = 0;
  double build_seconds = 0.0;  ///< [s] wall time; not part of the content (nor of the checksum)
  /// A shard (shard_count > 1) holds only its own part-A samples: merge the shards with
  /// mergeReachabilityShards before using or storing the map.
  int shard_index = 0, shard_count = 1;

  std::size_t numEntries() const { return entry_w.size(); }
  /// Number of distinct position voxels.
  std::size_t numVoxels() const;
  /// Chain joint values (dim n) of entry e.
  Eigen::VectorXd chainConfiguration(std::size_t e) const;
  /// Bytes of the entry arrays and tables held in memory.
  std::size_t memoryBytes() const;
};

/// Build the map for the robot in `urdf_path` (SRDF beside it: soles, groups, ACM).
/// Throws std::invalid_argument on bad parameters (naming them), core::ModelError on bad files.
ReachabilityMap buildReachabilityMap(const std::string& urdf_path, const BuildParams& params);

/// Step of each chain joint (dim chain dof) from rules; throws naming a joint without a rule.
std::vector<double> resolveSteps(const core::Model& model, const std::string& srdf_path,
                                 const std::vector<std::string>& joint_names,
                                 const std::vector<StepRule>& rules);

/// Values stepped through in [lower, upper]: the multiples of step inside the range (so that 0
/// is one of them when it is in range); the midpoint when no multiple fits. Continuous joints:
/// [-pi, pi).
std::vector<double> jointGrid(double lower, double upper, double step);

/// Cell key of a TCP pose in the root frame: voxel indices (16 bits each, offset 2^15) and the
/// orientation bin (16 bits) when orientation_bin > 0.
std::uint64_t cellKey(const core::Transform& tcp, double voxel_size, double orientation_bin);
/// Position voxel part of a cell key.
inline std::uint64_t voxelOfCell(std::uint64_t cell) {
  return cell >> 16;
}
/// Centre [m] of a position voxel.
Eigen::Vector3d voxelCenter(std::uint64_t voxel, double voxel_size);

}  // namespace mobimo::reach
