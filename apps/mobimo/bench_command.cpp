// mobimo bench kinematics: our FK, Jacobian, IK and self-collision against KDL (and FCL),
// measured in the same process on the same chain (peers::runKinematicsBenchmark).
#include "cli.hpp"

#include "kinematics_benchmark.hpp"

#include <cmath>

namespace mobimo::cli {
namespace {

nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json toJson(const peers::KinematicsBenchmarkResult& r) {
  const peers::IkPair& single = r.ik_single;
  const peers::IkPair& restarts = r.ik_restarts;
  nlohmann::json out = {
      {"robot", r.robot},
      {"chain", r.chain},
      {"chain_dof", r.chain_dof},
      {"samples", r.samples},
      {"fk_ns", r.fk_ns},
      {"fk_kdl_ns", r.fk_kdl_ns},
      {"fk_speedup", r.fk_kdl_ns / r.fk_ns},
      {"jac_ns", r.jac_ns},
      {"jac_kdl_ns", r.jac_kdl_ns},
      {"jac_speedup", r.jac_kdl_ns / r.jac_ns},
      {"jac_includes_fk", true},
      {"ik6d_tolerance", r.tolerance},
      {"ik6d_verify_tolerance", r.verify_tolerance},
      // ours as shipped: built-in restarts (200); median over its solved targets
      {"ik6d_trials", r.ik_shipped.trials},
      {"ik6d_success", r.ik_shipped.success},
      {"ik6d_median_us", number(r.ik_shipped.median_us)},
      // single attempt each (0 restarts vs NR_JL), medians over the targets both solved
      {"ik6d_kdl_trials", single.kdl.trials},
      {"ik6d_single_both_solved", single.both_solved},
      {"ik6d_norestart_success", single.ours.success},
      {"ik6d_norestart_median_us", number(single.ours.median_us)},
      {"ik6d_kdl_success", single.kdl.success},
      {"ik6d_kdl_median_us", number(single.kdl.median_us)},
      {"ik6d_norestart_median_all_us", number(single.ours.median_all_us)},
      {"ik6d_kdl_median_all_us", number(single.kdl.median_all_us)},
      {"ik6d_speedup", number(single.kdl.median_us / single.ours.median_us)},
      // the same random-restart loop and wall-time budget around both (TRAC-IK style)
      {"ik6d_budget_us", r.ik_budget_us},
      {"ik6d_restarts_both_solved", restarts.both_solved},
      {"ik6d_restarts_success", restarts.ours.success},
      {"ik6d_restarts_median_us", number(restarts.ours.median_us)},
      {"ik6d_restarts_mean_attempts", restarts.ours.mean_attempts},
      {"ik6d_kdl_restarts_success", restarts.kdl.success},
      {"ik6d_kdl_restarts_median_us", number(restarts.kdl.median_us)},
      {"ik6d_kdl_restarts_mean_attempts", restarts.kdl.mean_attempts},
      // solutions a solver claimed that the common verifier rejected (each ends that target)
      {"ik6d_unverified",
       {{"norestart", single.ours.unverified},
        {"kdl", single.kdl.unverified},
        {"restarts", restarts.ours.unverified},
        {"kdl_restarts", restarts.kdl.unverified}}},
      {"ik6d_restarts_speedup", number(restarts.kdl.median_us / restarts.ours.median_us)}};
  if (r.selfcollision_ns) {
    out["selfcollision_ns"] = *r.selfcollision_ns;
    out["selfcollision_includes_fk"] = true;
    out["selfcollision_pairs"] = r.selfcollision_pairs;
    out["selfcollision_colliding_fraction"] = r.selfcollision_colliding_fraction;
  }
  return out;
}

}  // namespace

void addBenchCommand(CLI::App& app, Context& context) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks against peer libraries (JSON)");
  bench->require_subcommand(1);
  CLI::App* kinematics = bench->add_subcommand(
      "kinematics",
      "FK, Jacobian, 6-D IK and self-collision of one chain, side by side with KDL\n"
      "(kdl_parser on the same URDF) in the same process. 6-D IK, same targets, seeds and\n"
      "verifier (KDL FK, 2e-6): ik6d_norestart_* (0 restarts) beside ik6d_kdl_* (NR_JL, one\n"
      "attempt); ik6d_restarts_* beside ik6d_kdl_restarts_* (the same random-restart loop and\n"
      "--ik-budget-us around both, as TRAC-IK wraps KDL); medians over the targets both solved.\n"
      "ik6d_success / ik6d_median_us: ours as shipped (200 built-in restarts).\n"
      "Example: mobimo bench kinematics --robot models/nao.urdf --chain r_sole:r_gripper --json");
  struct Options {
    std::string robot = "models/omnirob.urdf";
    std::string chain;
    int samples = 200000;
    int ik_trials = 2000;
    int kdl_ik_trials = 500;
    double ik_budget_us = 5000;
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
                   "how many of those the single-attempt and restart-loop pairs get (KDL is slow)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  kinematics
      ->add_option("--ik-budget-us", options->ik_budget_us,
                   "CPU-time budget per target of the restart loop around both solvers [us]")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  kinematics->add_option("--seed", options->seed, "random seed")->capture_default_str();
  kinematics->add_flag("--json", options->json, "print one JSON object");
  kinematics->callback([options, &context] {
    peers::KinematicsBenchmarkOptions o;
    o.urdf = options->robot;
    if (!options->chain.empty()) {
      const auto colon = options->chain.find(':');
      if (colon == std::string::npos || colon == 0 || colon + 1 == options->chain.size())
        throw InputError("--chain must be ROOT:TIP (e.g. r_sole:r_gripper), got '" +
                         options->chain + "'");
      o.root = options->chain.substr(0, colon);
      o.tip = options->chain.substr(colon + 1);
    }
    o.samples = options->samples;
    o.ik_trials = options->ik_trials;
    o.kdl_ik_trials = options->kdl_ik_trials;
    o.ik_budget_us = options->ik_budget_us;
    o.seed = options->seed;
    const nlohmann::json result = toJson(peers::runKinematicsBenchmark(o));  // bad input throws
    if (options->json) {
      printJson(result);
    } else {
      for (const auto& [key, value] : result.items()) std::cout << key << ": " << value << "\n";
    }
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli
