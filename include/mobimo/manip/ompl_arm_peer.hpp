#pragma once
// The OMPL peer of a PTRM query: RRTConnect in the arm's joint space on the same ArmChecker
// (validity = ArmChecker::isValid, motions = ArmChecker::segmentValid at the PTRM edge
// resolution), with the goal poses turned into goal configurations by the same IK (exact IK
// with restarts, collision-free solutions only). The IK time counts in the query time.
// Differences from PTRM (state them beside any comparison): RRTConnect's path is a joint-space
// path; the end effector does not keep the map orientation between its states.
//
// OMPL is a private dependency: this header does not include it.
#include <mobimo/manip/arm_checker.hpp>

#include <cstdint>
#include <vector>

namespace mobimo::manip {

struct OmplArmOptions {
  double time_s = 1.0;             ///< planner budget per query [s] (IK excluded)
  std::uint32_t seed = 1;          ///< ompl::RNG::setSeed (process-global in OMPL)
  double joint_resolution = 0.02;  ///< [rad] motion check resolution (as PTRM's edge steps)
  int goal_ik_restarts = 20;       ///< exact IK restarts per goal pose
  int goal_solutions = 3;          ///< IK solutions tried per goal pose (distinct seeds)
};

struct OmplArmResult {
  bool solved = false;
  bool goal_reachable = false;        ///< some goal pose had a valid IK solution
  std::vector<Eigen::VectorXd> path;  ///< dim dof waypoints
  double query_ms = 0.0;              ///< IK of the goals + planning, wall time
  double ik_ms = 0.0;                 ///< of which goal IK
  double query_cpu_ms = 0.0;          ///< CPU time of the query (IK included)
};

/// Valid IK solutions (dim dof) of `goals` (tip poses in the chain root frame), up to
/// `per_goal` per pose, from the seed `q_seed` first, then random restarts.
std::vector<Eigen::VectorXd> goalConfigurations(ArmChecker& checker,
                                                const std::vector<core::Transform>& goals,
                                                const Eigen::VectorXd& q_seed, int per_goal,
                                                int restarts, std::uint64_t seed);

/// RRTConnect from q_start (dim dof) to any IK solution of the goal poses. Not thread safe
/// (OMPL's seed is global).
OmplArmResult solveArmWithOmpl(ArmChecker& checker, const Eigen::VectorXd& q_start,
                               const std::vector<core::Transform>& goals,
                               const OmplArmOptions& options = {});

}  // namespace mobimo::manip
