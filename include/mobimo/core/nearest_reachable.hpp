#pragma once
// The reachable tip position of a chain nearest to a target, over the joint limits, with a
// certified lower bound: "no configuration within the limits puts the tip closer than this".
//
// Why: a local IK that stops short of an unreachable target cannot tell whether a closer pose
// exists elsewhere in the joint box (a different elbow branch, a joint at its other limit).
// Branch and bound over the joint box answers it: for a box with centre c and half-widths h,
// |tip(q) - tip(c)| <= sum_k 2 r_k(c) sin(h_k / 2) for every q in the box, r_k(c) the distance
// of the tip from joint k's axis at the centre (turn the joints one at a time from the root
// outwards: joint k's circle depends only on the joints after it, still at the centre), so
// |tip(c) - target| minus that sum bounds the distance from below on the whole box. Boxes are
// split best-first (lowest bound first) along the variable with the largest term. A second bound
// uses the tip's distance from the first joint's origin, which the joints turning about that
// point (a shoulder) do not change. The upper
// bound comes from box centres refined by Levenberg-Marquardt (solveExact). The search ends when
// the best lower bound is within `tolerance` of the best distance found.
//
// Cost grows quickly with the number of joints and shrinking tolerance; it is meant for
// analysis (error floors of imitation, workspace boundaries) and for small chains (arms,
// legs), not for the real-time loop.
#include <mobimo/core/chain.hpp>
#include <mobimo/core/ik.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace mobimo::core {

/// Per chain variable k, a bound L_k [m/rad, or m/m for prismatic joints] on how far the tip
/// moves per unit change of that variable alone, at any configuration: the distance of the tip
/// from the joint axis is at most the axis-perpendicular part of the next link offset plus the
/// lengths of all later ones (mimic joints add up). dim chain.dof().
Eigen::VectorXd tipLipschitzConstants(const Chain& chain);

struct NearestReachableParams {
  double tolerance = 5e-4;  ///< [m] stop when upper - lower <= tolerance
  /// Boxes evaluated at most; when reached, the result keeps a valid but looser lower bound.
  std::size_t max_boxes = 2'000'000;
  /// Range used for a revolute variable without limits [rad] (rotations repeat after 2 pi).
  double unlimited_revolute_range = 6.283185307179586;
  /// Local refinement of box centres that improve the best distance (position task).
  ExactIkParams refine = [] {
    ExactIkParams p;
    p.position_tolerance = 1e-7;
    p.max_iterations = 60;
    p.max_restarts = 0;
    p.stall_ratio = 0.0;  // the target is usually unreachable: the cost falls slowly to > 0
    return p;
  }();
};

struct NearestReachableResult {
  Eigen::VectorXd q;       ///< dim dof: the best configuration found (within the limits)
  double upper_m = 0.0;    ///< |tip(q) - target| [m]
  double lower_m = 0.0;    ///< certified: every configuration's tip is at least this far
  std::size_t boxes = 0;   ///< boxes evaluated
  int refinements = 0;     ///< local LM runs
  bool converged = false;  ///< upper_m - lower_m <= tolerance
};

/// Buffers of the search for one chain; one per thread, reused across queries (the box pool
/// grows to the largest search's size and stays).
struct NearestReachableWorkspace {
  explicit NearestReachableWorkspace(const Chain& chain);
  Eigen::VectorXd lipschitz;  ///< tipLipschitzConstants(chain)
  /// dim dof: the one chain element a variable drives, -1 when it drives several (mimic)
  std::vector<int> single_element;
  /// Elements (from the root) that turn about the first joint's origin, the pivot: the tip's
  /// distance from the pivot depends on the other, inner variables only, which gives a second
  /// bound (a target inside the shortest reach). 0 when the chain has mimic variables.
  std::size_t pivot_elements = 0;
  std::vector<bool> inner_variable;  ///< dim dof
  IkWorkspace ik;
  bool second_order = false;  ///< every variable drives one element: bound (2) applies
  IkJointVector centre, refined, half, step, gradient;
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kIkMaxDof> linear;  ///< position Jacobian
  struct Entry {
    double lower;
    std::uint32_t box;
  };
  std::vector<Entry> heap;  ///< open boxes, min-heap on the lower bound
  /// box b: [3 dof b, 3 dof (b + 1)): lower limits, upper limits, per-variable motion bounds
  std::vector<double> bounds;
  std::vector<std::uint32_t> free_boxes;
};

/// The search described above, for a tip position target in the chain root frame [m].
/// `warm_start` (dim dof, optional) seeds the upper bound, e.g. a local IK's answer. Throws
/// std::invalid_argument on a prismatic variable without limits, wrong dimensions or a
/// non-finite target.
NearestReachableResult nearestReachablePosition(const Chain& chain, ChainData& data,
                                                NearestReachableWorkspace& ws,
                                                const Eigen::Vector3d& target,
                                                const NearestReachableParams& params = {},
                                                const Eigen::VectorXd* warm_start = nullptr);

}  // namespace mobimo::core
