#pragma once
// The navigation benchmark: random free start/goal pairs on a map, each planned (BI²RRT* +
// shortcut), validated (planned path and executed trajectory, independent validator) and tracked
// on the simulated base under the world's noise.
#include <mobimo/nav/navigation.hpp>

#include <functional>

namespace mobimo::nav {

struct NavBenchParams {
  int pairs = 20;
  unsigned long long seed = 1;
  world::NoiseParams noise;  ///< execution noise (its seed is advanced per pair)
  std::function<void(double)> progress;
};

/// One pair of the benchmark, for finding the tail.
struct NavBenchPair {
  Eigen::Vector3d start = Eigen::Vector3d::Zero(), goal = Eigen::Vector3d::Zero();
  bool solved = false, arrived = false;
  double plan_ms = 0.0, plan_cpu_ms = 0.0, path_length_m = 0.0;
  int iterations = 0;  ///< planner iterations
};

struct NavBenchResult {
  std::vector<NavBenchPair> pair_results;  ///< every pair, in order
  int pairs = 0;
  double solved_rate = 0.0;   ///< planner found a path the validator accepts
  double arrived_rate = 0.0;  ///< tracked to the goal within the tight thresholds
  double plan_ms_p50 = 0.0, plan_ms_p99 = 0.0, plan_ms_max = 0.0;  ///< wall time
  double plan_cpu_ms_p50 = 0.0, plan_cpu_ms_p99 = 0.0;             ///< thread CPU time
  double final_error_m_max = 0.0, final_error_rad_max = 0.0;       ///< over arrived pairs
  double final_error_m_p50 = 0.0;
  double max_tracking_error_m = 0.0;
  double path_length_m_mean = 0.0, duration_s_mean = 0.0;
  int collisions = 0;             ///< pairs whose planned path or executed trajectory collides
  int path_collisions = 0;        ///< planned (shortcut) path rejected by the validator
  int trajectory_collisions = 0;  ///< executed trajectory rejected by the validator
  long poses_validated = 0;
};

/// A uniformly random pose (x, y in the map, theta in [-pi, pi)) valid for the checker.
Eigen::Vector3d randomFreePose(const GridChecker& checker, std::uint64_t& state);

NavBenchResult runNavBench(const Navigator& nav, const NavBenchParams& params);

/// p-th percentile (0..100, nearest rank) of values (copied); 0 when empty.
double percentile(std::vector<double> values, double p);

}  // namespace mobimo::nav
