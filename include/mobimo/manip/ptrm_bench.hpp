#pragma once
// The PTRM benchmark: random grasp queries on support surfaces in front of the arm, planned by
// PTRM and by OMPL's RRTConnect on the same ArmChecker, same goals, same process.
// A query: an upright cylinder placed free on a random surface (samplePlacements), start =
// a random road-map node whose configuration is valid in the world, goals = the pre-grasp
// poses of the object (sampleGrasps). A query counts as reachable when some goal pose has a
// valid IK solution (exact IK with restarts: goalConfigurations); success rates are over the
// reachable queries.
#include <mobimo/manip/grasp_poses.hpp>
#include <mobimo/manip/ompl_arm_peer.hpp>
#include <mobimo/manip/ptrm_planner.hpp>

#include <functional>
#include <vector>

namespace mobimo::manip {

struct PtrmBenchOptions {
  int queries = 100;
  std::uint64_t seed = 1;
  double object_radius = 0.035, object_height = 0.12;  ///< [m] the grasped cylinder
  GraspSampling grasps;
  PtrmQueryOptions ptrm;
  bool ompl = true;
  OmplArmOptions ompl_options;
  /// Called after each query with (index, queries) for progress output.
  std::function<void(int, int)> progress;
};

struct PtrmBenchQuery {
  std::string surface;
  bool reachable = false;
  bool ptrm_solved = false, ptrm_straight = false, ompl_solved = false;
  double ptrm_ms = 0, ompl_ms = 0, ptrm_length_m = 0;
  double ptrm_cpu_ms = 0, ompl_cpu_ms = 0;  ///< thread CPU time
  /// [rad] largest deviation of the tip from the map orientation along RRTConnect's path
  /// (states interpolated at the motion resolution); PTRM's stays within the IK tolerance.
  double ompl_max_tilt_rad = 0;
  int ptrm_edges_checked = 0, ptrm_searches = 0;
  bool ptrm_fallback = false;  ///< the goal-IK fallback ran
  std::string ptrm_reason;     ///< why PTRM failed
};

struct PtrmBenchResult {
  std::vector<PtrmBenchQuery> queries;
  int reachable = 0, ptrm_solved = 0, ompl_solved = 0;
  double success_rate = 0, ompl_success_rate = 0;               ///< over reachable queries
  double query_ms_p50 = 0, query_ms_p99 = 0, query_ms_max = 0;  ///< PTRM, reachable queries
  double solved_query_ms_p99 = 0;                               ///< PTRM, the solved queries only
  double ompl_query_ms_p50 = 0, ompl_query_ms_p99 = 0, ompl_query_ms_max = 0;
  /// thread CPU time of the same queries (what load on a shared machine does not add)
  double query_cpu_ms_p50 = 0, query_cpu_ms_p99 = 0;
  double ompl_query_cpu_ms_p50 = 0, ompl_query_cpu_ms_p99 = 0;
  int ptrm_fallbacks = 0;  ///< queries where PTRM's goal-IK fallback ran
  double ompl_max_tilt_rad_p50 = 0, ompl_max_tilt_rad_max = 0;  ///< over RRTConnect's solutions
  double straight_line_rate = 0;  ///< PTRM solutions by the straight line
};

/// `checker` holds the world (environment and the robot's base pose); `surfaces` are where the
/// objects stand; `probe` (a cylinder of the bench object's size with the same environment)
/// checks the placements. The bench object is added to and removed from checker.world() per
/// query.
PtrmBenchResult benchPtrm(const PtrmMap& map, ArmChecker& checker, PlacementProbe& probe,
                          const std::vector<Surface>& surfaces, const PtrmBenchOptions& options);

/// q-quantile (0..1) of `values` by linear interpolation (0 for an empty vector).
double quantile(std::vector<double> values, double q);

}  // namespace mobimo::manip
