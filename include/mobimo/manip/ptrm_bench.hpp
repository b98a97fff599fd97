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
  int ptrm_edges_checked = 0;
  std::string ptrm_reason;  ///< why PTRM failed
};

struct PtrmBenchResult {
  std::vector<PtrmBenchQuery> queries;
  int reachable = 0, ptrm_solved = 0, ompl_solved = 0;
  double success_rate = 0, ompl_success_rate = 0;               ///< over reachable queries
  double query_ms_p50 = 0, query_ms_p99 = 0, query_ms_max = 0;  ///< PTRM, reachable queries
  double solved_query_ms_p99 = 0;                               ///< PTRM, the solved queries only
  double ompl_query_ms_p50 = 0, ompl_query_ms_p99 = 0, ompl_query_ms_max = 0;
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
