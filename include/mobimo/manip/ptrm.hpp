#pragma once
// PTRM, the probabilistic task-space road-map of seed Section 6.4.2: an offline graph of
// end-effector poses that all share one fixed orientation (upright, horizontal, ...; one map per
// orientation). Nodes are positions sampled uniformly in the arm's hull and kept when IK reaches
// them (here also: free of self-collision); edges join nodes closer than a radius (k-d tree).
// The map lives in the chain root frame (the arm base), so it serves any base pose.
//
//   core::Chain chain(model, "lwr_link_0", "tcp");
//   manip::PtrmBuildOptions options;
//   options.orientation = manip::presetOrientation(model, chain, "upright", "base_link");
//   manip::PtrmMap map = manip::buildPtrm(model, chain, self_collision_world, options);
//   manip::savePtrm(map, "upright.h5");          // ptrm_io.hpp
//
// Queries (A* on the map, edges checked by Jacobian IK stepping) are in ptrm_planner.hpp.
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/core/chain.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace mobimo::manip {

/// Build parameters (defaults: seed Section 6.4.2 "ca. 5000 samples"; the rest are ours).
struct PtrmBuildOptions {
  std::string orientation_name = "upright";  ///< stored with the map
  /// Tip orientation of every node in the chain root frame.
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();
  int nodes = 5000;           ///< nodes to keep
  double edge_radius = 0.10;  ///< [m] nodes closer than this are joined
  std::uint64_t seed = 1;     ///< candidate i is drawn from its own stream of this seed
  int ik_restarts = 8;        ///< random restarts of the exact IK per candidate
  /// Candidates are drawn uniformly in a ball around the chain's first moving joint after the
  /// root (the shoulder) with the arm's straight length as radius, cut at this height [m] in
  /// the root frame (the floor, or the base top) from below.
  double min_height = -0.6;
  /// Improvement over the seed (false = faithful: each node keeps the IK solution of its own
  /// random restarts): re-solve the nodes' configurations breadth-first over the edges, each
  /// seeded from its parent's, so that neighbours share one IK branch and the map carries a
  /// smooth configuration per node that queries step between (path-independent edge checks).
  bool consistent_configurations = true;
  /// Improvement (needs consistent_configurations; false = faithful): keep only the edges
  /// that the query's IK stepping passes without the world (joint limits, no joint jump, no
  /// self-collision), checked once here from node to node configuration.
  bool prune_edges = true;
  int threads = 0;                  ///< 0: all cores (TBB)
  std::int64_t max_candidates = 0;  ///< 0: 200 x nodes; the build stops there (fewer nodes)
};

/// The road-map. Plain data: positions and configurations row by row, edges as CSR.
struct PtrmMap {
  static constexpr int kFormatVersion = 1;
  std::string robot;                     ///< model name
  std::string root, tip;                 ///< chain frames
  std::vector<std::string> joint_names;  ///< dim dof: chain variables
  std::string orientation_name;
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();  ///< tip orientation, root frame
  double edge_radius = 0.0;                                   ///< [m]
  std::uint64_t seed = 0;
  Eigen::Vector3d hull_center = Eigen::Vector3d::Zero();  ///< [m] root frame
  double hull_radius = 0.0, min_height = 0.0;             ///< [m]
  std::int64_t candidates = 0;             ///< candidates drawn to reach the node count
  bool consistent_configurations = false;  ///< built with that option (harmonizeConfigurations)
  bool pruned_edges = false;               ///< built with PtrmBuildOptions::prune_edges
  double build_s = 0.0;                    ///< wall time of the build (not part of the checksum)
  std::vector<Eigen::Vector3d> positions;  ///< dim nodes: tip positions [m], root frame
  /// nodes x dof, row i = the IK solution that reached node i (a seed for queries).
  std::vector<double> configurations;
  /// CSR adjacency: neighbours of node i are targets[offsets[i] .. offsets[i+1]), ascending.
  std::vector<std::uint32_t> offsets, targets;

  std::size_t size() const { return positions.size(); }
  std::size_t edgeCount() const { return targets.size() / 2; }  ///< undirected edges
  int dof() const { return static_cast<int>(joint_names.size()); }
  Eigen::Map<const Eigen::VectorXd> configuration(std::size_t node) const {
    return {configurations.data() + node * joint_names.size(),
            static_cast<Eigen::Index>(joint_names.size())};
  }
  /// Tip pose of node i in the root frame.
  core::Transform pose(std::size_t node) const { return {orientation, positions[node]}; }
};

/// Orientation presets in a reference frame whose x points forward and z up (e.g. the mobile
/// base's base_link), returned in the chain root frame (through the model's neutral pose):
///  - "upright": tip z (the approach) forward, tip x up: a vessel held along tip x stands.
///  - "horizontal": tip z forward, tip x to the left: the same grasp turned a quarter about the
///    approach, the vessel lies on its side (fully poured).
///  - "down": tip z down (a grasp from above), tip x forward.
/// `reference` may be empty (the chain root is the reference). Throws std::invalid_argument on
/// an unknown preset or link.
Eigen::Matrix3d presetOrientation(const core::Model& model, const core::Chain& chain,
                                  const std::string& preset, const std::string& reference);

/// Names presetOrientation accepts.
std::vector<std::string> orientationPresets();

/// Build the map. `self_world` checks each node's configuration (self-collision; any
/// environment objects in it count too). Parallel over candidates (TBB); the result does not
/// depend on the thread count. Throws std::invalid_argument on bad options.
PtrmMap buildPtrm(const core::Model& model, const core::Chain& chain,
                  const collision::CollisionWorld& self_world, const PtrmBuildOptions& options);

/// Join every pair of nodes closer than `radius` (k-d tree); fills map.offsets / map.targets.
void connectPtrm(PtrmMap& map, double radius);

/// Re-solve every node's configuration breadth-first over the edges from the node of highest
/// manipulability (one tree per connected component), seeded from the parent's configuration;
/// a node keeps its own solution when the seeded solve fails or leaves `self_world` valid
/// configurations. Sequential (a few ms for 5000 nodes).
void harmonizeConfigurations(PtrmMap& map, const core::Model& model, const core::Chain& chain,
                             const collision::CollisionWorld& self_world);

/// Drop the edges whose IK stepping from node to node configuration (the query's stepLine with
/// default parameters, u -> v for u < v) fails without the world; parallel (TBB).
void pruneEdges(PtrmMap& map, const core::Model& model, const core::Chain& chain,
                const collision::CollisionWorld& self_world);

/// Check that the map fits the chain (joint names, frames); throws std::invalid_argument.
void checkPtrmFitsChain(const PtrmMap& map, const core::Model& model, const core::Chain& chain);

}  // namespace mobimo::manip
