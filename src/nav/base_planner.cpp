#include <mobimo/nav/base_planner.hpp>

#include <mobimo/control/simulated_base.hpp>

#include <chrono>
#include <cmath>
#include <numbers>

namespace mobimo::nav {

plan::Bi2RrtStarParams BasePlannerParams::defaultPlanner() {
  plan::Bi2RrtStarParams p = plan::Bi2RrtStarParams::variant(plan::RrtVariant::Bi2RrtStar);
  p.first_solution_step = 3.0;  // long greedy steps until the first solution (open rooms)
  p.bisection_edge_check = true;
  return p;
}

BasePlannerParams BasePlannerParams::faithful() {
  BasePlannerParams p;
  p.planner = plan::Bi2RrtStarParams::variant(plan::RrtVariant::Bi2RrtStar, false);
  p.shortcut = false;
  return p;
}

double pathLength(const std::vector<Eigen::Vector3d>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i)
    length += (path[i].head<2>() - path[i - 1].head<2>()).norm();
  return length;
}

namespace {
bool edgeValid(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const PoseValidity& valid,
               double resolution) {
  const double dth = control::wrapAngle(b.z() - a.z());
  const double length = std::sqrt((b - a).head<2>().squaredNorm() + dth * dth);
  const int n = std::max(1, static_cast<int>(std::ceil(length / resolution)));
  for (int k = 1; k <= n; ++k) {
    const double t = static_cast<double>(k) / n;
    if (!valid({a.x() + t * (b.x() - a.x()), a.y() + t * (b.y() - a.y()),
                control::wrapAngle(a.z() + t * dth)}))
      return false;
  }
  return true;
}
}  // namespace

std::vector<Eigen::Vector3d> shortcutPath(const std::vector<Eigen::Vector3d>& path,
                                          const PoseValidity& valid, double resolution) {
  if (path.size() <= 2) return path;
  std::vector<Eigen::Vector3d> out{path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    std::size_t j = path.size() - 1;
    while (j > i + 1 && !edgeValid(path[i], path[j], valid, resolution)) --j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

BasePlan planBasePath(const GridChecker& checker, const Eigen::Vector3d& start,
                      const Eigen::Vector3d& goal, const BasePlannerParams& params,
                      const PoseValidity& valid_override, bool keep_trees) {
  const auto t0 = std::chrono::steady_clock::now();
  const PoseValidity valid =
      valid_override ? valid_override
                     : [&checker](const Eigen::Vector3d& q) { return checker.isValid(q); };
  const world::OccupancyGrid& grid = checker.grid();
  plan::PlanningProblem problem;
  problem.space.lower = Eigen::Vector3d(grid.origin.x(), grid.origin.y(), -std::numbers::pi);
  const Eigen::Vector2d hi = grid.maxCorner();
  problem.space.upper = Eigen::Vector3d(hi.x(), hi.y(), std::numbers::pi);
  problem.space.prismatic = {true, true, false};
  problem.space.wraps = {false, false, true};
  problem.is_valid = [&](const Eigen::VectorXd& q) {
    return problem.space.inBounds(q) && valid(Eigen::Vector3d(q));
  };
  problem.start = start;
  problem.goal = goal;
  problem.space.normalize(problem.start);
  problem.space.normalize(problem.goal);
  problem.edge_resolution = params.edge_resolution;

  plan::Bi2RrtStar planner(params.planner);
  planner.setup(problem);
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  double solved_at = -1.0;
  BasePlan out;
  out.status = planner.solve([&] {
    if (planner.hasSolution()) {
      if (solved_at < 0) solved_at = elapsed();
      if (elapsed() >= solved_at + params.refine_s) return true;
    }
    return elapsed() >= params.time_limit_s;
  });
  if (planner.hasSolution()) out.status = plan::PlannerStatus::Solved;
  out.statistics = planner.statistics();
  if (keep_trees) {
    out.start_tree = planner.treeEdges(0);
    out.goal_tree = planner.treeEdges(1);
  }
  if (out.status == plan::PlannerStatus::Solved) {
    for (const Eigen::VectorXd& q : planner.path()) out.raw_path.emplace_back(q);
    out.path =
        params.shortcut ? shortcutPath(out.raw_path, valid, params.edge_resolution) : out.raw_path;
    out.path_length_m = pathLength(out.path);
  }
  out.plan_ms = elapsed() * 1e3;
  return out;
}

}  // namespace mobimo::nav
