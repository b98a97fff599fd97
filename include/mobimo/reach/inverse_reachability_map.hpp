#pragma once
// Inverse reachability map (IRM, seed Alg. 4) and stance selection (Alg. 5).
//
//   reach::InverseReachabilityMap irm = reach::invertReachabilityMap(std::move(rm));
//   reach::StanceSelector selector(irm);
//   reach::StanceResult s = selector.select(core::transformFromXyzRpy({0.5, 0, 0.3}, {0, 0, 0}));
//   // s.x, s.y, s.yaw: floor pose of the stance frame; s.q: whole-body configuration
//
// Two indexes over the same entries:
//  - faithful (Alg. 4/5): voxels of the stance-frame position relative to the TCP. A query moves
//    every voxel to the grasp, keeps those cut by the floor, and checks every configuration in
//    them (roll/pitch tolerance, yaw within +-90 deg of the grasp), best manipulability wins.
//  - floor-invariant (improved): a stance on the floor is fixed up to (x, y, yaw) by two numbers
//    of the configuration, the TCP height above the stance frame and the direction of the
//    stance frame's z axis seen from the TCP. Entries are binned by those and sorted by
//    manipulability, so a query looks at a few bins and stops at the first configuration that
//    passes (milliseconds instead of a scan over the floor layer).
// Both then optionally refine the stored configuration by a short exact IK onto the 6-D grasp
// (the stored configuration is the seed), closing the swing leg and checking stability and
// collisions again; the next candidate is tried when one fails.
#include <mobimo/reach/reach_robot.hpp>
#include <mobimo/reach/reachability_map.hpp>

#include <functional>
#include <memory>

namespace mobimo::reach {

struct InverseReachabilityMap {
  /// The forward map; entries reordered by the faithful voxel of the stance frame in the TCP
  /// frame (entry_cell then holds that voxel key).
  ReachabilityMap map;
  std::vector<std::uint64_t> voxel_keys;   ///< dim nv: sorted voxel keys
  std::vector<std::uint32_t> voxel_begin;  ///< dim nv + 1: entry ranges per voxel
  double tilt_bin = 0.1;                   ///< bin of the stance z-axis components (unit vector)
  std::vector<std::uint64_t> bin_keys;     ///< dim nk: sorted floor-invariant bin keys
  std::vector<std::uint32_t> bin_begin;    ///< dim nk + 1: ranges into bin_entries
  std::vector<std::uint32_t> bin_entries;  ///< dim ne: entries by bin, manipulability descending

  std::size_t numVoxels() const { return voxel_keys.size(); }
  /// Bytes held in memory by the entries and both indexes.
  std::size_t memoryBytes() const;
};

/// Alg. 4: file every configuration under the pose of the stance frame relative to the TCP.
/// No configuration is re-checked (inversion does not invalidate any).
InverseReachabilityMap invertReachabilityMap(ReachabilityMap map, double tilt_bin = 0.1);

/// Floor-invariant bin key of a stance frame pose relative to the TCP (internal, for tests).
std::uint64_t floorBinKey(const core::Transform& stance_in_tcp, double height_bin, double tilt_bin);

enum class StanceMethod {
  Faithful,  ///< Alg. 5: transform all voxels, intersect with the floor, scan
  Indexed,   ///< floor-invariant bins, best first
};

struct StanceParams {
  StanceMethod method = StanceMethod::Indexed;
  double roll_pitch_tolerance = 0.1;      ///< [rad] of the stance frame against the floor
  double height_tolerance = -1.0;         ///< [m] of the stance frame above the floor; < 0: voxel/2
  double yaw_limit = 1.5707963267948966;  ///< [rad] stance yaw relative to the grasp yaw
  bool refine = true;       ///< exact IK from the stored configuration onto the 6-D grasp
  int refine_restarts = 2;  ///< random restarts of that IK
  int max_candidates = 16;  ///< candidates tried (best first) when refining or checking a scene
  bool scene = true;        ///< reject candidates colliding with the world's obstacles
};

struct StanceResult {
  bool found = false;
  double x = 0.0, y = 0.0, yaw = 0.0;  ///< [m, m, rad] floor pose of the stance frame
  Eigen::VectorXd q;                   ///< dim model.nq: whole-body configuration
  double manipulability = 0.0;         ///< of the stored configuration
  std::size_t entry = 0;               ///< IRM entry
  bool refined = false;                ///< q is the refined configuration
  double position_error_m = 0.0;       ///< |tip(q) - grasp| with the robot at the stance
  double orientation_error_rad = 0.0;
  std::size_t candidates = 0;  ///< configurations examined
  double query_ms = 0.0;       ///< selection time (without refinement)
  double total_ms = 0.0;       ///< with refinement
};

/// One stance of Alg. 5's IRM_stance: a configuration whose stance frame, with the tip at the
/// grasp, lies flat on the floor within the tolerances.
struct StanceCandidate {
  double x = 0.0, y = 0.0, yaw = 0.0;  ///< [m, m, rad] floor pose of the stance frame
  double manipulability = 0.0;         ///< of the stored configuration
  std::size_t entry = 0;               ///< IRM entry
};

/// Stance queries on one IRM; owns a ReachRobot (add scene obstacles to robot().world()).
class StanceSelector {
 public:
  explicit StanceSelector(const InverseReachabilityMap& irm);
  ~StanceSelector();
  ReachRobot& robot() { return *robot_; }
  const InverseReachabilityMap& irm() const { return irm_; }
  /// Best stance for a grasp pose of the tip (world frame; the floor is z = 0).
  StanceResult select(const core::Transform& grasp, const StanceParams& params = {});
  /// Same with a caller's workspace (one per thread; make it after adding obstacles).
  StanceResult select(ReachWorkspace& ws, const core::Transform& grasp,
                      const StanceParams& params) const;
  /// Every candidate of Alg. 5 for the grasp (the faithful voxel scan: floor cut, roll/pitch and
  /// height tolerance, yaw limit; no refinement, no scene), in IRM entry order. For pictures
  /// (Fig. 4.12) and analysis; select() is the query.
  std::vector<StanceCandidate> candidates(const core::Transform& grasp,
                                          const StanceParams& params = {}) const;
  /// Floor pose (x, y, yaw) -> stance frame transform in the world.
  static core::Transform stancePose(double x, double y, double yaw);
  /// Tip pose of whole-body q (dim nq) in the world with the stance frame at `stance`.
  core::Transform tipInWorld(const Eigen::VectorXd& q, const core::Transform& stance) const;

 private:
  const InverseReachabilityMap& irm_;
  std::unique_ptr<ReachRobot> robot_;
  std::unique_ptr<ReachWorkspace> ws_;
};

/// The seed's experiment 4.9.2: random feasible 6-D grasps (a valid configuration off the grid
/// placed at a random stance), a stance from the IRM versus a random stance taken from the RM
/// layer at the grasp height. Every figure is verified the same way: exact IK from the stance
/// (feet fixed, swing leg closed, stable, collision-free), seeded with the configuration the
/// method returned.
struct EvalParams {
  int grasps = 100;
  std::uint64_t seed = 1;
  int verify_restarts = 20;  ///< random restarts of the verification IK
  /// refine is ignored: raw stance, then verification; max_candidates is also the number of
  /// random stances of the like-for-like baseline (rm_random_candidates_success)
  StanceParams stance;
  bool faithful = true;  ///< also run the faithful query (slow) on every grasp
  /// Called after every grasp with the fraction done in [0, 1] (from the calling thread).
  std::function<void(double)> progress;
};
struct EvalResult {
  int samples = 0;
  double irm_success = 0.0;            ///< indexed stance (first candidate) verified
  double irm_faithful_success = -1.0;  ///< faithful stance verified (-1: not run)
  /// Indexed with refinement and candidate fallback (up to stance.max_candidates candidates,
  /// each refined by IK with verify_restarts restarts), the returned stance verified.
  double irm_refined_success = 0.0;
  double rm_random_success = 0.0;  ///< one random RM stance verified (the seed's baseline)
  /// Up to stance.max_candidates random RM stances, each verified, success if one passes: the
  /// same number of candidates as the refined IRM query.
  double rm_random_candidates_success = 0.0;
  int candidates = 0;                                                  ///< stance.max_candidates
  double query_ms_mean = 0.0, query_ms_p50 = 0.0, query_ms_p99 = 0.0;  ///< indexed query
  /// The refined query's total time (selection + refinement of every candidate it tried).
  double refined_ms_mean = 0.0, refined_ms_p50 = 0.0, refined_ms_p99 = 0.0;
  double faithful_ms_mean = 0.0, faithful_ms_p99 = 0.0;
};
EvalResult evaluateStanceSelection(StanceSelector& selector, const EvalParams& params);

}  // namespace mobimo::reach
