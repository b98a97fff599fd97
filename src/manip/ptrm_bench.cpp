#include <mobimo/manip/ptrm_bench.hpp>

#include <algorithm>
#include <cmath>
#include <random>

namespace mobimo::manip {

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(position);
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (position - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

namespace {

// Largest angle between the tip orientation and `orientation` along a joint-space path.
double maxTilt(const core::Chain& chain, const Eigen::Matrix3d& orientation,
               const std::vector<Eigen::VectorXd>& path, double resolution) {
  core::ChainData data(chain);
  double tilt = 0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::VectorXd d = path[i + 1] - path[i];
    const int n = std::max(1, static_cast<int>(std::ceil(d.cwiseAbs().maxCoeff() / resolution)));
    for (int s = 0; s <= n; ++s) {
      const core::Transform tip =
          core::chainForwardKinematics(chain, data, path[i] + (static_cast<double>(s) / n) * d);
      tilt = std::max(tilt, core::rotationError(orientation, tip.rotation).norm());
    }
  }
  return tilt;
}

}  // namespace

PtrmBenchResult benchPtrm(const PtrmMap& map, ArmChecker& checker, PlacementProbe& probe,
                          const std::vector<Surface>& surfaces, const PtrmBenchOptions& options) {
  if (surfaces.empty()) throw std::invalid_argument("PTRM bench: no support surfaces");
  PtrmPlanner planner(map);
  std::mt19937_64 rng(options.seed);
  const collision::Cylinder cylinder{options.object_radius, options.object_height};
  const std::string object = "ptrm_bench_object";
  const Eigen::Matrix3d tip_world = checker.rootInWorld().rotation * map.orientation;
  const core::Transform world_to_root = checker.rootInWorld().inverse();
  PtrmBenchResult result;
  std::vector<double> ptrm_ms, ompl_ms, solved_ms, ptrm_cpu_ms, ompl_cpu_ms, tilts;
  for (int i = 0; i < options.queries; ++i) {
    PtrmBenchQuery query;
    const Surface& surface = surfaces[rng() % surfaces.size()];
    query.surface = surface.name;
    const auto placed = samplePlacements(probe, surface, options.object_height, 1, rng(),
                                         options.object_radius, surface.furniture);
    if (placed.empty()) {
      result.queries.push_back(query);
      continue;
    }
    checker.world().addObject(object, cylinder, {Eigen::Matrix3d::Identity(), placed.front()});
    // start: a random node valid here
    Eigen::VectorXd q_start;
    for (int attempt = 0; attempt < 200; ++attempt) {
      const std::size_t node = rng() % map.size();
      if (checker.isValid(map.configuration(node))) {
        q_start = map.configuration(node);
        break;
      }
    }
    std::vector<core::Transform> goals;
    for (const GraspPose& g :
         sampleGrasps(placed.front(), options.object_height, tip_world, options.grasps))
      goals.push_back(world_to_root * g.approach);
    if (q_start.size() > 0) {
      query.reachable = !goalConfigurations(checker, goals, q_start, 1, 20,
                                            options.seed + static_cast<unsigned>(i))
                             .empty();
    }
    if (query.reachable) {
      const PtrmPath path = planner.plan(checker, q_start, goals, options.ptrm);
      query.ptrm_solved = path.solved();
      query.ptrm_straight = path.straight_line;
      query.ptrm_ms = path.plan_ms;
      query.ptrm_length_m = path.length_m;
      query.ptrm_edges_checked = path.edges_checked;
      query.ptrm_searches = path.searches;
      query.ptrm_fallback = path.fallback;
      query.ptrm_reason = path.reason + " (unreachable " + std::to_string(path.edge_failures[1]) +
                          ", joint jumps " + std::to_string(path.edge_failures[2]) +
                          ", collisions " + std::to_string(path.edge_failures[3]) + ")";
      query.ptrm_cpu_ms = path.plan_cpu_ms;
      ptrm_ms.push_back(path.plan_ms);
      ptrm_cpu_ms.push_back(path.plan_cpu_ms);
      result.ptrm_fallbacks += path.fallback;
      if (path.solved()) solved_ms.push_back(path.plan_ms);
      if (options.ompl) {
        OmplArmOptions o = options.ompl_options;
        o.seed = static_cast<std::uint32_t>(options.ompl_options.seed + static_cast<unsigned>(i));
        const OmplArmResult r = solveArmWithOmpl(checker, q_start, goals, o);
        query.ompl_solved = r.solved;
        query.ompl_ms = r.query_ms;
        query.ompl_cpu_ms = r.query_cpu_ms;
        if (r.solved) {
          query.ompl_max_tilt_rad = maxTilt(checker.chain(), map.orientation, r.path,
                                            options.ompl_options.joint_resolution);
          tilts.push_back(query.ompl_max_tilt_rad);
        }
        ompl_ms.push_back(r.query_ms);
        ompl_cpu_ms.push_back(r.query_cpu_ms);
      }
      ++result.reachable;
      result.ptrm_solved += query.ptrm_solved;
      result.ompl_solved += query.ompl_solved;
      result.straight_line_rate += query.ptrm_straight;
    }
    checker.world().removeObject(object);
    result.queries.push_back(query);
    if (options.progress) options.progress(i + 1, options.queries);
  }
  if (result.reachable > 0) {
    result.success_rate = static_cast<double>(result.ptrm_solved) / result.reachable;
    result.ompl_success_rate = static_cast<double>(result.ompl_solved) / result.reachable;
    result.straight_line_rate /= result.reachable;
  }
  result.query_ms_p50 = quantile(ptrm_ms, 0.5);
  result.query_ms_p99 = quantile(ptrm_ms, 0.99);
  result.query_ms_max = quantile(ptrm_ms, 1.0);
  result.solved_query_ms_p99 = quantile(solved_ms, 0.99);
  result.ompl_query_ms_p50 = quantile(ompl_ms, 0.5);
  result.ompl_query_ms_p99 = quantile(ompl_ms, 0.99);
  result.ompl_query_ms_max = quantile(ompl_ms, 1.0);
  result.ompl_max_tilt_rad_p50 = quantile(tilts, 0.5);
  result.ompl_max_tilt_rad_max = quantile(tilts, 1.0);
  result.query_cpu_ms_p50 = quantile(ptrm_cpu_ms, 0.5);
  result.query_cpu_ms_p99 = quantile(ptrm_cpu_ms, 0.99);
  result.ompl_query_cpu_ms_p50 = quantile(ompl_cpu_ms, 0.5);
  result.ompl_query_cpu_ms_p99 = quantile(ompl_cpu_ms, 0.99);
  return result;
}

}  // namespace mobimo::manip
