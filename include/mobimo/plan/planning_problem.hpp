#pragma once
// A planning problem as the tree planners see it: a box of joint values with prismatic/revolute
// (and wrapping) coordinates, a state validity check, an optional projection onto the task
// constraint, and the tree roots. Robot-free, so toy problems and robots share the planners.
#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <vector>

namespace mobimo::plan {

/// The configuration space: a box, dim n = lower.size().
struct ConfigurationSpace {
  Eigen::VectorXd lower, upper;  ///< dim n [m or rad]
  /// dim n: true for prismatic coordinates (base x, y): their path length is the prismatic cost
  /// and they form the prismatic informed ellipsoid; the others are revolute.
  std::vector<bool> prismatic;
  /// dim n: coordinates that wrap (angle on the circle, range upper - lower = 2 pi).
  std::vector<bool> wraps;

  int dim() const { return static_cast<int>(lower.size()); }
  /// b - a, with the shorter way round for wrapping coordinates (dim n).
  Eigen::VectorXd difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const;
  /// Euclidean length of difference(a, b).
  double distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const;
  /// (prismatic length, revolute length) of the straight edge a -> b.
  std::pair<double, double> edgeCost(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const;
  /// Wrap wrapping coordinates of q into [lower, upper).
  void normalize(Eigen::VectorXd& q) const;
  /// a + t (b - a) along difference(a, b), normalized.
  Eigen::VectorXd interpolate(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double t) const;
  bool inBounds(const Eigen::VectorXd& q) const;
};

struct PlanningProblem {
  ConfigurationSpace space;
  /// Valid state: in bounds, collision free and, when constrained, within the task bounds
  /// (the validator's tolerance). Must be set.
  std::function<bool(const Eigen::VectorXd&)> is_valid;
  /// Projection onto the constraint region in place; true on success. Empty: unconstrained.
  std::function<bool(Eigen::VectorXd&)> project;
  /// Constraint violation [m or rad] of a state (0 when unconstrained); for reports.
  std::function<double(const Eigen::VectorXd&)> violation;
  Eigen::VectorXd start, goal;  ///< tree roots, dim n
  /// Edges are checked every `edge_resolution` of distance() (the validator's resolution).
  double edge_resolution = 0.05;
  /// Optional: are the interior points s / steps (s = 1 .. steps - 1, space.interpolate) of the
  /// straight edge a -> b all valid? Must give exactly the verdict of is_valid on each point; may
  /// skip work that cannot change it (a robot context culls the collision pairs that cannot touch
  /// anywhere on the edge). Adds the number of states it evaluated to `checks`.
  std::function<bool(const Eigen::VectorXd& a, const Eigen::VectorXd& b, int steps,
                     std::int64_t& checks)>
      edge_valid;

  bool constrained() const { return static_cast<bool>(project); }
};

/// Sum of edgeCost over consecutive waypoints: prismatic + revolute length.
double pathCost(const ConfigurationSpace& space, const std::vector<Eigen::VectorXd>& path);

/// Check a path generically: every waypoint and every point of every edge every `resolution`
/// is valid per problem.is_valid. Returns the index of the first bad segment or -1.
int firstInvalidSegment(const PlanningProblem& problem, const std::vector<Eigen::VectorXd>& path,
                        double resolution);

}  // namespace mobimo::plan
