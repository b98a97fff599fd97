// The kinematics benchmark: ours and KDL on the same chain, targets, seeds and verifier.
#include "kinematics_benchmark.hpp"

#include <mobimo/core/chain.hpp>
#include <mobimo/core/ik.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/semantic.hpp>
#ifdef MOBIMO_HAS_COLLISION
#include <mobimo/collision/collision_world.hpp>
#endif

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include <time.h>

#include "kdl_peer.hpp"

namespace mobimo::peers {
namespace {

using Clock = std::chrono::steady_clock;

double microsecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::micro>(Clock::now() - start).count();
}

Eigen::VectorXd randomInLimits(const core::Chain& chain, std::mt19937_64& rng) {
  Eigen::VectorXd q(chain.dof());
  for (int i = 0; i < chain.dof(); ++i) {
    const double lo =
        std::isfinite(chain.lowerLimits()[i]) ? chain.lowerLimits()[i] : -std::numbers::pi;
    const double hi =
        std::isfinite(chain.upperLimits()[i]) ? chain.upperLimits()[i] : std::numbers::pi;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

double threadCpuNanoseconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e9 * static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec);
}

/// CPU time of this thread per call [ns]: a long loop's wall time on a shared machine is mostly
/// the time other processes held the core; its CPU time is not (one clock read per loop).
template <typename F>
double nanosecondsPerCall(int calls, F&& f) {
  const double start = threadCpuNanoseconds();
  for (int i = 0; i < calls; ++i) f(i);
  return (threadCpuNanoseconds() - start) / calls;
}

double median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const std::size_t m = values.size() / 2;
  return values.size() % 2 ? values[m] : 0.5 * (values[m - 1] + values[m]);
}

KDL::Frame toKdlFrame(const core::Transform& t) {
  KDL::Frame f;
  for (int r = 0; r < 3; ++r) {
    f.p(r) = t.translation[r];
    for (int c = 0; c < 3; ++c) f.M(r, c) = t.rotation(r, c);
  }
  return f;
}

/// Outcome of one solver on one target.
struct Attempted {
  bool solved = false;
  double us = 0;
  int attempts = 0;
  bool unverified = false;  ///< the solver claimed a solution the verifier rejected
};

/// Per-target outcomes of a pair -> the pair's figures.
IkPair summarize(const std::vector<Attempted>& ours, const std::vector<Attempted>& kdl) {
  IkPair pair;
  std::vector<double> ours_both, kdl_both, ours_all, kdl_all;
  double ours_attempts = 0, kdl_attempts = 0;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    pair.ours.solved += ours[i].solved;
    pair.kdl.solved += kdl[i].solved;
    ours_all.push_back(ours[i].us);
    kdl_all.push_back(kdl[i].us);
    ours_attempts += ours[i].attempts;
    kdl_attempts += kdl[i].attempts;
    pair.ours.unverified += ours[i].unverified;
    pair.kdl.unverified += kdl[i].unverified;
    if (ours[i].solved && kdl[i].solved) {
      ++pair.both_solved;
      ours_both.push_back(ours[i].us);
      kdl_both.push_back(kdl[i].us);
    }
  }
  const auto n = static_cast<double>(ours.size());
  for (auto [figures, both, all, attempts] :
       {std::tuple{&pair.ours, &ours_both, &ours_all, ours_attempts},
        std::tuple{&pair.kdl, &kdl_both, &kdl_all, kdl_attempts}}) {
    figures->trials = static_cast<int>(ours.size());
    figures->success = figures->solved / n;
    figures->median_us = median(*both);
    figures->median_all_us = median(*all);
    figures->mean_attempts = attempts / n;
  }
  return pair;
}

}  // namespace

KinematicsBenchmarkResult runKinematicsBenchmark(const KinematicsBenchmarkOptions& options) {
  if (options.samples < 1 || options.ik_trials < 1 || options.kdl_ik_trials < 1)
    throw std::invalid_argument("samples, IK trials and KDL IK trials must be positive");
  if (!(options.ik_budget_us > 0)) throw std::invalid_argument("the IK budget must be positive");
  if (options.root.empty() != options.tip.empty())
    throw std::invalid_argument("give both chain links (ROOT:TIP) or neither");
  const core::Model model = core::buildModelFromUrdfFile(options.urdf);
  std::string root = options.root, tip = options.tip;
  if (root.empty()) {
    const core::SemanticDescription srdf = core::loadSemanticDescriptionFor(options.urdf);
    for (const core::ChainGroup& group : srdf.groups)
      if (group.name == "arm") root = group.base_link, tip = group.tip_link;
    if (root.empty())
      throw std::invalid_argument(options.urdf +
                                  ": no chain given and the SRDF has no group named 'arm'");
  }
  const core::Chain chain(model, root, tip);
  core::ChainData data(chain);
  const KdlChain kdl(options.urdf, model, chain);

  KinematicsBenchmarkResult out;
  out.robot = model.name;
  out.chain = root + ":" + tip;
  out.chain_dof = chain.dof();
  out.samples = options.samples;
  out.ik_budget_us = options.ik_budget_us;

  std::mt19937_64 rng(options.seed);
  constexpr int kConfigs = 1024;  // cycled, so the timed loops do no sampling
  std::vector<Eigen::VectorXd> configs;
  std::vector<KDL::JntArray> kdl_configs(kConfigs);
  for (int i = 0; i < kConfigs; ++i) {
    configs.push_back(randomInLimits(chain, rng));
    kdl.toKdl(configs.back(), kdl_configs[static_cast<std::size_t>(i)]);
  }
  const auto config = [&](int i) -> const Eigen::VectorXd& {
    return configs[static_cast<std::size_t>(i % kConfigs)];
  };
  const auto kdl_config = [&](int i) -> const KDL::JntArray& {
    return kdl_configs[static_cast<std::size_t>(i % kConfigs)];
  };

  double sink = 0.0;  // keeps the optimizer from dropping the work
  out.fk_ns = nanosecondsPerCall(options.samples, [&](int i) {
    sink += chainForwardKinematics(chain, data, config(i)).translation.x();
  });
  out.jac_ns = nanosecondsPerCall(options.samples, [&](int i) {
    chainForwardKinematics(chain, data, config(i));
    sink += chainJacobian(chain, data)(0, 0);
  });
  KDL::ChainFkSolverPos_recursive kdl_fk(kdl.chain());
  KDL::ChainJntToJacSolver kdl_jac(kdl.chain());
  KDL::Frame frame;
  KDL::Jacobian jacobian(kdl.chain().getNrOfJoints());
  out.fk_kdl_ns = nanosecondsPerCall(options.samples, [&](int i) {
    kdl_fk.JntToCart(kdl_config(i), frame);
    sink += frame.p.x();
  });
  out.jac_kdl_ns = nanosecondsPerCall(options.samples, [&](int i) {
    kdl_jac.JntToJac(kdl_config(i), jacobian);
    sink += jacobian(0, 0);
  });

  // ---- 6-D IK: targets = FK of random configurations, seeds = other random configurations
  struct Target {
    core::Transform pose;
    KDL::Frame kdl_pose;
    Eigen::VectorXd seed;
  };
  std::vector<Target> targets;
  for (int i = 0; i < options.ik_trials; ++i) {
    const Eigen::VectorXd goal = randomInLimits(chain, rng);
    const core::Transform pose = chainForwardKinematics(chain, data, goal);
    targets.push_back({pose, toKdlFrame(pose), randomInLimits(chain, rng)});
  }
  const int paired = std::min(options.ik_trials, options.kdl_ik_trials);

  // The one verifier of every returned solution: KDL's FK, error norms, joint limits.
  KDL::JntArray kdl_lower, kdl_upper;
  kdl.limits(kdl_lower, kdl_upper);
  const auto verified = [&](const KDL::JntArray& q, const KDL::Frame& target) {
    for (unsigned j = 0; j < q.rows(); ++j)
      if (!(q(j) >= kdl_lower(j) - 1e-9 && q(j) <= kdl_upper(j) + 1e-9)) return false;
    KDL::Frame reached;
    if (kdl_fk.JntToCart(q, reached) < 0) return false;
    const KDL::Twist error = KDL::diff(reached, target);
    return error.vel.Norm() <= out.verify_tolerance && error.rot.Norm() <= out.verify_tolerance;
  };

  core::ExactIkParams shipped;  // tolerance 1e-6 m / 1e-6 rad, 200 restarts
  out.tolerance = shipped.position_tolerance;
  core::ExactIkParams single = shipped;
  single.max_restarts = 0;
  core::IkWorkspace workspace(chain, options.seed);
  KDL::ChainIkSolverVel_pinv kdl_velocity(kdl.chain());
  KDL::ChainIkSolverPos_NR_JL kdl_ik(kdl.chain(), kdl_lower, kdl_upper, kdl_fk, kdl_velocity, 100,
                                     out.tolerance);
  Eigen::VectorXd q(chain.dof());
  KDL::JntArray kdl_q(kdl.chain().getNrOfJoints()), kdl_seed(kdl.chain().getNrOfJoints());

  // One attempt of each solver from `seed`; the solution stays in q / kdl_q.
  const auto oursAttempt = [&](const Target& t, const Eigen::VectorXd& seed,
                               const core::ExactIkParams& params) {
    q = seed;
    return core::solveExact(chain, data, workspace, core::IkTask::pose(t.pose), q, params)
        .converged();
  };
  const auto kdlAttempt = [&](const Target& t, const Eigen::VectorXd& seed) {
    kdl.toKdl(seed, kdl_seed);
    return kdl_ik.CartToJnt(kdl_seed, t.kdl_pose, kdl_q) >= 0;
  };
  const auto oursVerified = [&](const Target& t) {
    kdl.toKdl(q, kdl_seed);
    return verified(kdl_seed, t.kdl_pose);
  };

  // ours as shipped (built-in restarts), every target
  {
    std::vector<double> solved_us;
    for (const Target& t : targets) {
      const auto start = Clock::now();
      const bool claimed = oursAttempt(t, t.seed, shipped);
      const double us = microsecondsSince(start);
      if (claimed && oursVerified(t)) solved_us.push_back(us);
    }
    out.ik_shipped.trials = options.ik_trials;
    out.ik_shipped.solved = static_cast<int>(solved_us.size());
    out.ik_shipped.success = static_cast<double>(solved_us.size()) / options.ik_trials;
    out.ik_shipped.median_us = median(solved_us);
    out.ik_shipped.median_all_us = out.ik_shipped.median_us;
    out.ik_shipped.mean_attempts = 1;
  }
  // single attempt each
  {
    std::vector<Attempted> ours(static_cast<std::size_t>(paired)), peer(ours.size());
    for (int i = 0; i < paired; ++i) {
      const Target& t = targets[static_cast<std::size_t>(i)];
      // the verifier runs outside the timed interval for both
      auto start = Clock::now();
      bool claimed = oursAttempt(t, t.seed, single);
      double us = microsecondsSince(start);
      ours[static_cast<std::size_t>(i)] = {claimed && oursVerified(t), us, 1, false};
      ours[static_cast<std::size_t>(i)].unverified =
          claimed && !ours[static_cast<std::size_t>(i)].solved;
      start = Clock::now();
      claimed = kdlAttempt(t, t.seed);
      us = microsecondsSince(start);
      peer[static_cast<std::size_t>(i)] = {claimed && verified(kdl_q, t.kdl_pose), us, 1, false};
      peer[static_cast<std::size_t>(i)].unverified =
          claimed && !peer[static_cast<std::size_t>(i)].solved;
    }
    out.ik_single = summarize(ours, peer);
  }
  // the same random-restart loop and wall-time budget around both
  {
    std::vector<Attempted> ours(static_cast<std::size_t>(paired)), peer(ours.size());
    // The budget is CPU time of this thread (read after a failed attempt only): on a shared
    // machine a wall-time budget is spent by other processes. The time reported is the wall
    // time per target (its median is rarely hit by preemption).
    const auto loop = [&](const Target& t, std::uint64_t restart_seed, auto&& attempt,
                          auto&& check) {
      std::mt19937_64 restarts(restart_seed);
      Attempted a;
      const auto start = Clock::now();
      const double cpu_start = threadCpuNanoseconds();
      Eigen::VectorXd seed = t.seed;
      for (;;) {
        ++a.attempts;
        if (attempt(t, seed)) {
          a.us = microsecondsSince(start);
          a.solved = check(t);
          a.unverified = !a.solved;
          return a;
        }
        if (threadCpuNanoseconds() - cpu_start >= 1e3 * options.ik_budget_us) {
          a.us = microsecondsSince(start);
          return a;
        }
        seed = randomInLimits(chain, restarts);
      }
    };
    for (int i = 0; i < paired; ++i) {
      const Target& t = targets[static_cast<std::size_t>(i)];
      const std::uint64_t restart_seed = options.seed * 1000003ULL + static_cast<std::uint64_t>(i);
      ours[static_cast<std::size_t>(i)] = loop(
          t, restart_seed,
          [&](const Target& target, const Eigen::VectorXd& seed) {
            return oursAttempt(target, seed, single);
          },
          oursVerified);
      peer[static_cast<std::size_t>(i)] =
          loop(t, restart_seed, kdlAttempt,
               [&](const Target& target) { return verified(kdl_q, target.kdl_pose); });
    }
    out.ik_restarts = summarize(ours, peer);
  }

#ifdef MOBIMO_HAS_COLLISION
  // Self-collision: pose update of every link shape plus the check of all enabled pairs.
  collision::CollisionWorld world = collision::CollisionWorld::fromUrdfFile(model, options.urdf);
  core::Data model_data(model);
  std::vector<Eigen::VectorXd> full_configs;
  for (int i = 0; i < kConfigs; ++i) {
    Eigen::VectorXd full = model.neutralConfiguration();
    chain.scatter(config(i), full);
    full_configs.push_back(full);
  }
  int colliding = 0;
  const int collision_samples = std::max(1, options.samples / 10);
  out.selfcollision_ns = nanosecondsPerCall(collision_samples, [&](int i) {
    core::forwardKinematics(model, model_data,
                            full_configs[static_cast<std::size_t>(i % kConfigs)]);
    world.update(model_data);
    colliding += world.inSelfCollision() ? 1 : 0;
  });
  out.selfcollision_pairs = static_cast<int>(world.numShapePairs(collision::CheckScope::Self));
  out.selfcollision_colliding_fraction = static_cast<double>(colliding) / collision_samples;
#endif
  if (sink == 12345.678) out.fk_ns += 0.0;  // uses sink
  return out;
}

}  // namespace mobimo::peers
