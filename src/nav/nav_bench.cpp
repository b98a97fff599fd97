#include <mobimo/nav/nav_bench.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mobimo::nav {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size())));
  return v[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
}

namespace {
// splitmix64: a small, seedable generator whose sequence is the same on every platform
double uniform01(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}
}  // namespace

Eigen::Vector3d randomFreePose(const GridChecker& checker, std::uint64_t& s) {
  const world::OccupancyGrid& g = checker.grid();
  const Eigen::Vector2d lo = g.origin, hi = g.maxCorner();
  for (int attempt = 0; attempt < 1000000; ++attempt) {
    const Eigen::Vector3d p(lo.x() + uniform01(s) * (hi.x() - lo.x()),
                            lo.y() + uniform01(s) * (hi.y() - lo.y()),
                            -std::numbers::pi + 2 * std::numbers::pi * uniform01(s));
    if (checker.isValid(p)) return p;
  }
  throw std::runtime_error("randomFreePose: no free pose found in 1e6 samples");
}

NavBenchResult runNavBench(const Navigator& nav, const NavBenchParams& params) {
  if (params.pairs <= 0) throw std::invalid_argument("nav bench: pairs must be positive");
  NavBenchResult r;
  r.pairs = params.pairs;
  std::uint64_t rng = params.seed;
  std::vector<double> plan_ms, plan_cpu_ms, errors;
  int solved = 0, arrived = 0;
  double length_sum = 0, duration_sum = 0;
  // one world state per pair: only the base pose, time and noise matter here
  for (int i = 0; i < params.pairs; ++i) {
    const Eigen::Vector3d start = randomFreePose(nav.checker(), rng);
    const Eigen::Vector3d goal = randomFreePose(nav.checker(), rng);
    NavParams np = nav.params();
    np.planner.planner.seed = params.seed * 1000003ULL + static_cast<unsigned long long>(i);
    world::NoiseParams noise = params.noise;
    noise.seed = params.noise.seed + static_cast<unsigned long long>(i) * 104729ULL;
    // plan and execute exactly as the move skill does
    BasePlan plan = planBasePath(nav.checker(), start, goal, np.planner);
    plan_ms.push_back(plan.plan_ms);
    plan_cpu_ms.push_back(plan.plan_cpu_ms);
    NavBenchPair& record = r.pair_results.emplace_back();
    record.start = start;
    record.goal = goal;
    record.plan_ms = plan.plan_ms;
    record.plan_cpu_ms = plan.plan_cpu_ms;
    record.iterations = static_cast<int>(plan.statistics.iterations);
    record.path_length_m = plan.path_length_m;
    if (plan.status != plan::PlannerStatus::Solved) continue;
    const ValidationResult pc = validatePath(nav.grid(), nav.footprint().polygon, plan.path,
                                             np.validate_step_m, np.validate_step_rad);
    r.poses_validated += static_cast<long>(pc.poses_checked);
    if (!pc.valid) {
      ++r.path_collisions;
      ++r.collisions;
      continue;
    }
    ++solved;
    record.solved = true;
    length_sum += plan.path_length_m;
    control::SimulatedBase base(noise, np.wheels, start);
    const auto waypoints = control::densifyPath(plan.path, np.densify_m, np.densify_rad);
    const control::TrackResult t = control::trackPath(waypoints, base, np.tracker, {},
                                                      np.time_limit_s + 3.0 * plan.path_length_m);
    const ValidationResult tc = validatePath(nav.grid(), nav.footprint().polygon, t.trajectory,
                                             np.validate_step_m, np.validate_step_rad);
    r.poses_validated += static_cast<long>(tc.poses_checked);
    if (!tc.valid) {
      ++r.trajectory_collisions;
      ++r.collisions;
    }
    r.max_tracking_error_m = std::max(r.max_tracking_error_m, t.max_tracking_error_m);
    duration_sum += t.duration_s;
    if (t.arrived) {
      record.arrived = true;
      ++arrived;
      errors.push_back(t.final_error_m);
      r.final_error_m_max = std::max(r.final_error_m_max, t.final_error_m);
      r.final_error_rad_max = std::max(r.final_error_rad_max, t.final_error_rad);
    }
    if (params.progress) params.progress(static_cast<double>(i + 1) / params.pairs);
  }
  r.solved_rate = static_cast<double>(solved) / params.pairs;
  r.arrived_rate = static_cast<double>(arrived) / params.pairs;
  r.plan_ms_p50 = percentile(plan_ms, 50);
  r.plan_ms_p99 = percentile(plan_ms, 99);
  r.plan_ms_max = percentile(plan_ms, 100);
  r.plan_cpu_ms_p50 = percentile(plan_cpu_ms, 50);
  r.plan_cpu_ms_p99 = percentile(plan_cpu_ms, 99);
  r.final_error_m_p50 = percentile(errors, 50);
  if (solved > 0) {
    r.path_length_m_mean = length_sum / solved;
    r.duration_s_mean = duration_sum / solved;
  }
  return r;
}

}  // namespace mobimo::nav
