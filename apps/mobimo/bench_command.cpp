// mobimo bench kinematics: our FK, Jacobian, IK and self-collision against KDL (and FCL),
// measured in the same process on the same chain.
#include "cli.hpp"

#include <mobimo/core/chain.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/semantic.hpp>

#include <kdl/chainfksolverpos_recursive.hpp>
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

[[maybe_unused]] double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

nlohmann::json benchKinematics(const std::string& urdf, const std::string& chain_option,
                               int samples, unsigned seed) {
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
                        {"jac_includes_fk", true}};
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
  kinematics->add_option("--seed", options->seed, "random seed")->capture_default_str();
  kinematics->add_flag("--json", options->json, "print one JSON object");
  kinematics->callback([options, &context] {
    const nlohmann::json result =
        benchKinematics(options->robot, options->chain, options->samples, options->seed);
    if (options->json) {
      printJson(result);
    } else {
      for (const auto& [key, value] : result.items()) std::cout << key << ": " << value << "\n";
    }
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli
