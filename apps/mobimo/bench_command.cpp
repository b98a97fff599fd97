// mobimo bench kinematics: our FK, Jacobian, IK and self-collision against KDL (and FCL),
// measured in the same process on the same chain.
#include "cli.hpp"

#include <mobimo/core/chain.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/semantic.hpp>

#include <mobimo/core/ik.hpp>
#ifdef MOBIMO_HAS_COLLISION
#include <mobimo/collision/collision_world.hpp>
#endif

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "kdl_peer.hpp"

#include <algorithm>
#include <chrono>
#include <random>

namespace mobimo::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct ChainSpec {
  std::string root, tip;
};

ChainSpec chooseChain(const std::string& option, const core::SemanticDescription& srdf,
                      const std::string& urdf) {
  if (!option.empty()) {
    const auto colon = option.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == option.size())
      throw InputError("--chain must be ROOT:TIP (e.g. r_sole:r_gripper), got '" + option + "'");
    return {option.substr(0, colon), option.substr(colon + 1)};
  }
  for (const core::ChainGroup& group : srdf.groups)
    if (group.name == "arm") return {group.base_link, group.tip_link};
  throw InputError(urdf + ": no --chain given and the SRDF has no group named 'arm'");
}

Eigen::VectorXd randomInLimits(const core::Chain& chain, std::mt19937_64& rng) {
  Eigen::VectorXd q(chain.dof());
  for (int i = 0; i < chain.dof(); ++i) {
    const double lo = std::isfinite(chain.lowerLimits()[i]) ? chain.lowerLimits()[i] : -M_PI;
    const double hi = std::isfinite(chain.upperLimits()[i]) ? chain.upperLimits()[i] : M_PI;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

template <typename F>
double nanosecondsPerCall(int calls, F&& f) {
  const auto start = Clock::now();
  for (int i = 0; i < calls; ++i) f(i);
  return std::chrono::duration<double, std::nano>(Clock::now() - start).count() / calls;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

nlohmann::json benchKinematics(const std::string& urdf, const std::string& chain_option,
                               int samples, int ik_trials, int kdl_ik_trials, unsigned seed) {
  const core::Model model = core::buildModelFromUrdfFile(urdf);
  const core::SemanticDescription srdf = core::loadSemanticDescriptionFor(urdf);
  const ChainSpec spec = chooseChain(chain_option, srdf, urdf);
  const core::Chain chain(model, spec.root, spec.tip);
  core::ChainData data(chain);
  const peers::KdlChain kdl(urdf, model, chain);

  std::mt19937_64 rng(seed);
  constexpr int kConfigs = 1024;  // cycled, so the timed loop does no sampling
  std::vector<Eigen::VectorXd> configs;
  std::vector<KDL::JntArray> kdl_configs(kConfigs);
  for (int i = 0; i < kConfigs; ++i) {
    configs.push_back(randomInLimits(chain, rng));
    kdl.toKdl(configs.back(), kdl_configs[static_cast<size_t>(i)]);
  }

  double sink = 0.0;  // keeps the optimizer from dropping the work
  const double fk_ns = nanosecondsPerCall(samples, [&](int i) {
    sink += chainForwardKinematics(chain, data, configs[static_cast<size_t>(i % kConfigs)])
                .translation.x();
  });
  const double jac_ns = nanosecondsPerCall(samples, [&](int i) {
    chainForwardKinematics(chain, data, configs[static_cast<size_t>(i % kConfigs)]);
    sink += chainJacobian(chain, data)(0, 0);
  });
  KDL::ChainFkSolverPos_recursive kdl_fk(kdl.chain());
  KDL::ChainJntToJacSolver kdl_jac(kdl.chain());
  KDL::Frame frame;
  KDL::Jacobian jacobian(kdl.chain().getNrOfJoints());
  const double fk_kdl_ns = nanosecondsPerCall(samples, [&](int i) {
    kdl_fk.JntToCart(kdl_configs[static_cast<size_t>(i % kConfigs)], frame);
    sink += frame.p.x();
  });
  const double jac_kdl_ns = nanosecondsPerCall(samples, [&](int i) {
    kdl_jac.JntToJac(kdl_configs[static_cast<size_t>(i % kConfigs)], jacobian);
    sink += jacobian(0, 0);
  });

  // 6-D IK on reachable targets: FK of a random configuration, solved from another random one.
  struct IkTrial {
    core::Transform target;
    Eigen::VectorXd seed;
  };
  std::vector<IkTrial> trials;
  for (int i = 0; i < ik_trials; ++i) {
    const Eigen::VectorXd goal = randomInLimits(chain, rng);
    trials.push_back({chainForwardKinematics(chain, data, goal), randomInLimits(chain, rng)});
  }
  const core::ExactIkParams exact;  // tolerance 1e-6 m / 1e-6 rad
  core::IkWorkspace workspace(chain, seed);
  std::vector<double> ik_us;
  int ik_success = 0;
  Eigen::VectorXd q(chain.dof());
  for (const IkTrial& trial : trials) {
    q = trial.seed;
    const auto start = Clock::now();
    const core::IkResult result =
        core::solveExact(chain, data, workspace, core::IkTask::pose(trial.target), q, exact);
    ik_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
    ik_success += result.converged() ? 1 : 0;
  }
  // KDL's Newton-Raphson with joint limits, same targets, seeds and tolerance.
  KDL::JntArray kdl_lower, kdl_upper;
  kdl.limits(kdl_lower, kdl_upper);
  KDL::ChainIkSolverVel_pinv kdl_velocity(kdl.chain());
  KDL::ChainIkSolverPos_NR_JL kdl_ik(kdl.chain(), kdl_lower, kdl_upper, kdl_fk, kdl_velocity, 100,
                                     exact.position_tolerance);
  std::vector<double> kdl_us;
  int kdl_success = 0;
  const int kdl_trials = std::min(ik_trials, kdl_ik_trials);
  for (int i = 0; i < kdl_trials; ++i) {
    const IkTrial& trial = trials[static_cast<size_t>(i)];
    KDL::JntArray seed_kdl, solution(kdl.chain().getNrOfJoints());
    kdl.toKdl(trial.seed, seed_kdl);
    KDL::Frame target;
    for (int r = 0; r < 3; ++r) {
      target.p(r) = trial.target.translation[r];
      for (int c = 0; c < 3; ++c) target.M(r, c) = trial.target.rotation(r, c);
    }
    const auto start = Clock::now();
    const int status = kdl_ik.CartToJnt(seed_kdl, target, solution);
    kdl_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
    kdl_success += status >= 0 ? 1 : 0;
  }

  nlohmann::json out = {{"robot", model.name},
                        {"chain", spec.root + ":" + spec.tip},
                        {"chain_dof", chain.dof()},
                        {"samples", samples},
                        {"fk_ns", fk_ns},
                        {"fk_kdl_ns", fk_kdl_ns},
                        {"fk_speedup", fk_kdl_ns / fk_ns},
                        {"jac_ns", jac_ns},
                        {"jac_kdl_ns", jac_kdl_ns},
                        {"jac_speedup", jac_kdl_ns / jac_ns},
                        {"jac_includes_fk", true},
                        {"ik6d_trials", ik_trials},
                        {"ik6d_success", static_cast<double>(ik_success) / ik_trials},
                        {"ik6d_median_us", median(ik_us)},
                        {"ik6d_kdl_trials", kdl_trials},
                        {"ik6d_kdl_success", static_cast<double>(kdl_success) / kdl_trials},
                        {"ik6d_kdl_median_us", median(kdl_us)},
                        {"ik6d_speedup", median(kdl_us) / median(ik_us)},
                        {"ik6d_tolerance", exact.position_tolerance}};
#ifdef MOBIMO_HAS_COLLISION
  // Self-collision: pose update of every link shape plus the check of all enabled pairs.
  collision::CollisionWorld world = collision::CollisionWorld::fromUrdfFile(model, urdf);
  core::Data model_data(model);
  std::vector<Eigen::VectorXd> full_configs;
  for (int i = 0; i < kConfigs; ++i) {
    Eigen::VectorXd full = model.neutralConfiguration();
    chain.scatter(configs[static_cast<size_t>(i)], full);
    full_configs.push_back(full);
  }
  int colliding = 0;
  const int collision_samples = std::max(1, samples / 10);
  const double collision_ns = nanosecondsPerCall(collision_samples, [&](int i) {
    core::forwardKinematics(model, model_data, full_configs[static_cast<size_t>(i % kConfigs)]);
    world.update(model_data);
    colliding += world.inSelfCollision() ? 1 : 0;
  });
  out["selfcollision_ns"] = collision_ns;
  out["selfcollision_includes_fk"] = true;
  out["selfcollision_pairs"] = world.numShapePairs(collision::CheckScope::Self);
  out["selfcollision_colliding_fraction"] = static_cast<double>(colliding) / collision_samples;
#endif
  if (sink == 12345.678) out["sink"] = sink;
  return out;
}

}  // namespace

void addBenchCommand(CLI::App& app, Context& context) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks against peer libraries (JSON)");
  bench->require_subcommand(1);
  CLI::App* kinematics = bench->add_subcommand(
      "kinematics",
      "FK, Jacobian, 6-D IK and self-collision of one chain, side by side with KDL\n"
      "(kdl_parser on the same URDF) in the same process.\n"
      "Example: mobimo bench kinematics --robot models/nao.urdf --chain r_sole:r_gripper --json");
  struct Options {
    std::string robot = "models/omnirob.urdf";
    std::string chain;
    int samples = 200000;
    int ik_trials = 2000;
    int kdl_ik_trials = 500;
    unsigned seed = 1;
    bool json = false;
  };
  auto options = std::make_shared<Options>();
  kinematics->add_option("--robot", options->robot, "URDF file")->capture_default_str();
  kinematics->add_option("--chain", options->chain,
                         "ROOT:TIP links (default: the SRDF group 'arm')");
  kinematics->add_option("--samples", options->samples, "timed calls per measurement")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  kinematics->add_option("--ik-trials", options->ik_trials, "random reachable 6-D IK targets")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  kinematics
      ->add_option("--kdl-ik-trials", options->kdl_ik_trials,
                   "how many of those KDL's NR_JL solver gets (it is slow)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  kinematics->add_option("--seed", options->seed, "random seed")->capture_default_str();
  kinematics->add_flag("--json", options->json, "print one JSON object");
  kinematics->callback([options, &context] {
    const nlohmann::json result =
        benchKinematics(options->robot, options->chain, options->samples, options->ik_trials,
                        options->kdl_ik_trials, options->seed);
    if (options->json) {
      printJson(result);
    } else {
      for (const auto& [key, value] : result.items()) std::cout << key << ": " << value << "\n";
    }
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli
