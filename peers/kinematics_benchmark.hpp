#pragma once
// The kinematics benchmark (`mobimo bench kinematics`): mobimo's FK, Jacobian, 6-D IK and
// self-collision against KDL on one chain of one URDF, measured in the same process.
//
//   peers::KinematicsBenchmarkOptions options;
//   options.urdf = "models/omnirob.urdf";          // chain: the SRDF group "arm"
//   const peers::KinematicsBenchmarkResult r = peers::runKinematicsBenchmark(options);
//   // r.ik_single.ours.median_us beside r.ik_single.kdl.median_us (one attempt each), ...
//
// 6-D IK is compared like for like (the targets are FK of random configurations, the seeds
// random configurations, both solvers asked for 1e-6 m / 1e-6 rad, every returned solution
// re-checked by one verifier: KDL's FK, error norms <= 2e-6, joint limits):
//  - single attempt: solveExact with 0 restarts beside KDL's ChainIkSolverPos_NR_JL;
//  - restart loop: both wrapped in the same random-restart loop with the same time budget per
//    target (the way TRAC-IK wraps KDL; CPU time of the thread, so that other processes on a
//    shared machine do not spend it): attempt from the seed, then from uniform random seeds (the
//    same sequence for both) until solved or out of time;
//  - ours as shipped: solveExact with its built-in restarts (200).
// Medians of a pair are over the targets both solved; success rates are over all targets.
// Not part of mobimo's hot paths: KDL is the peer here, never a dependency of the library.
#include <cstdint>
#include <optional>
#include <string>

namespace mobimo::peers {

struct KinematicsBenchmarkOptions {
  std::string urdf = "models/omnirob.urdf";
  /// Chain root and tip links; both empty: the SRDF group named "arm".
  std::string root, tip;
  int samples = 200000;        ///< timed FK / Jacobian calls (self-collision: samples / 10)
  int ik_trials = 2000;        ///< targets for ours as shipped
  int kdl_ik_trials = 500;     ///< of those, the targets of the single-attempt and restart pairs
  double ik_budget_us = 5000;  ///< CPU-time budget per target of the restart loop (TRAC-IK: 5 ms)
  std::uint64_t seed = 1;
};

/// One solver on a set of targets.
struct IkFigures {
  int trials = 0;
  int solved = 0;              ///< verified solutions
  double success = 0.0;        ///< solved / trials
  double median_us = 0.0;      ///< median wall time over the targets the pair both solved
  double median_all_us = 0.0;  ///< median over every target, failures included (old figure)
  double mean_attempts = 0.0;  ///< attempts per target (restart loop; 1 for a single attempt)
  int unverified = 0;  ///< targets where the solver claimed a solution the verifier rejected
};

/// The same targets, seeds and verifier for ours and KDL.
struct IkPair {
  IkFigures ours, kdl;
  int both_solved = 0;
};

struct KinematicsBenchmarkResult {
  std::string robot, chain;  ///< model name, "root:tip"
  int chain_dof = 0;
  int samples = 0;
  // FK, Jacobian, self-collision: CPU time of the thread per call over `samples` calls [ns].
  // IK: wall time per target (steady clock; short, so a median is rarely hit by preemption).
  double fk_ns = 0, fk_kdl_ns = 0;
  double jac_ns = 0, jac_kdl_ns = 0;  ///< ours includes the FK it needs, KDL's JntToJac too
  double tolerance = 1e-6;            ///< asked of both solvers [m and rad]
  double verify_tolerance = 2e-6;     ///< the common verifier's bound on the error norms
  double ik_budget_us = 0;
  IkFigures ik_shipped;  ///< solveExact with its default 200 restarts (median over its own solved)
  IkPair ik_single;      ///< 0 restarts vs NR_JL's single attempt
  IkPair ik_restarts;    ///< the same restart loop and budget around both
  /// FK + collision update + every enabled self pair (mobimo::collision), when built with it.
  std::optional<double> selfcollision_ns;
  int selfcollision_pairs = 0;
  double selfcollision_colliding_fraction = 0;
};

/// Runs every measurement. Throws std::invalid_argument on bad options (non-positive counts,
/// a chain that is not ROOT:TIP links, a URDF without the SRDF group "arm" when no chain is
/// given) and the model loaders' exceptions on unreadable files.
KinematicsBenchmarkResult runKinematicsBenchmark(const KinematicsBenchmarkOptions& options);

}  // namespace mobimo::peers
