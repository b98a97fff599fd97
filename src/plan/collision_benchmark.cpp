// The sphere checker against FCL on random states of a scene.
#include <mobimo/core/kinematics.hpp>
#include <mobimo/plan/collision_benchmark.hpp>
#include <mobimo/plan/robot_problem.hpp>

#include <time.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace mobimo::plan {

namespace {

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

CollisionBenchmarkResult runCollisionBenchmark(const scene::Scene& scene,
                                               const CollisionBenchmarkOptions& options) {
  if (options.states < 1) throw std::invalid_argument("the number of states must be positive");
  scene::Scene placed = scene;
  if (!options.robot.empty()) {
    placed.robot_path = options.robot;
    // the world only: attached objects, roots and end effector belong to the scene's robot
    placed.attached.clear();
    placed.start = {}, placed.goal = {};
    placed.constraint.reset();
    const core::Model other = core::buildModelFromUrdfFile(options.robot);
    placed.ee_link = other.frames.back().name;
  }
  const core::Model model = core::buildModelFromUrdfFile(placed.robot_path);
  core::Data data(model);
  collision::CollisionWorld world = scene::buildCollisionWorld(placed, model);
  const collision::SphereModel spheres = collision::loadOrGenerateSphereModel(placed.robot_path);
  const collision::SphereChecker checker(model, spheres, sphereEnvironment(placed));
  // the pairs the spheres leave to FCL, checked where the spheres call a state free
  collision::CollisionWorld exact = collision::exactPairsWorld(model, placed.robot_path, spheres);
  const bool has_exact = !spheres.exact_pairs.empty();
  const collision::SphereChecker scalar = checker.withKernel(collision::SphereKernel::Scalar);
  collision::SphereCheckData sphere_data(checker), scalar_data(scalar);
  const ConfigurationSpace space = sceneConfigurationSpace(model, placed);

  CollisionBenchmarkResult r;
  r.scene = scene.name;
  r.robot = model.name;
  r.kernel = collision::sphereKernelName(checker.kernel());
  r.spheres = checker.numSpheres();
  r.obstacles = checker.numObstacles();
  r.self_pairs = checker.numSelfPairs();
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  constexpr int kBlock = 4096;  // states drawn, then checked by each
  Eigen::MatrixXd q(model.nq, kBlock);
  std::vector<std::uint8_t> sphere_free(kBlock), scalar_free(kBlock), fcl_flags(kBlock);
  double sphere_s = 0, sphere_only_s = 0, scalar_s = 0, fcl_s = 0;
  long scalar_states = 0, fcl_free = 0;
  for (long done = 0; done < options.states;) {
    const int n = static_cast<int>(std::min<long>(kBlock, options.states - done));
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < model.nq; ++k)
        q(k, i) = space.lower[k] + unit(rng) * (space.upper[k] - space.lower[k]);
    std::array<bool, 4> free{};
    double t0 = threadCpuSeconds();
    for (int i = 0; i < n; i += 4) {
      const int k = std::min(4, n - i);
      collision::checkStates(checker, sphere_data, q.middleCols(i, k), free);
      for (int l = 0; l < k; ++l) sphere_free[static_cast<std::size_t>(i + l)] = free[l];
    }
    const double t_exact = threadCpuSeconds();
    sphere_only_s += t_exact - t0;
    if (has_exact)
      for (int i = 0; i < n; ++i) {
        if (!sphere_free[static_cast<std::size_t>(i)]) continue;
        core::forwardKinematics(model, data, q.col(i));
        exact.update(data);
        if (exact.inCollision(collision::CheckScope::Self))
          sphere_free[static_cast<std::size_t>(i)] = 0;
      }
    sphere_s += threadCpuSeconds() - t0;
    if (scalar_states < options.scalar_states) {
      t0 = threadCpuSeconds();
      for (int i = 0; i < n; i += 4) {
        const int k = std::min(4, n - i);
        collision::checkStates(scalar, scalar_data, q.middleCols(i, k), free);
        for (int l = 0; l < k; ++l) scalar_free[static_cast<std::size_t>(i + l)] = free[l];
      }
      scalar_s += threadCpuSeconds() - t0;
      scalar_states += n;
      for (int i = 0; i < n; ++i)
        if (scalar_free[static_cast<std::size_t>(i)] <
            sphere_free[static_cast<std::size_t>(i)])  // exact pairs only remove "free"
          throw std::logic_error("the scalar and the AVX2 sphere kernels disagree");
    }
    t0 = threadCpuSeconds();
    for (int i = 0; i < n; ++i) {
      core::forwardKinematics(model, data, q.col(i));
      world.update(data);
      fcl_flags[static_cast<std::size_t>(i)] = world.inCollision() ? 0 : 1;
    }
    fcl_s += threadCpuSeconds() - t0;
    for (int i = 0; i < n; ++i) {
      const bool fcl_free_state = fcl_flags[static_cast<std::size_t>(i)] != 0;
      const bool spheres_free = sphere_free[static_cast<std::size_t>(i)] != 0;
      r.fcl_colliding += !fcl_free_state;
      fcl_free += fcl_free_state;
      r.false_free += spheres_free && !fcl_free_state;
      r.false_colliding += !spheres_free && fcl_free_state;
    }
    done += n;
    if (options.progress && done % (kBlock * 256) < kBlock)
      options.progress(std::to_string(done) + " / " + std::to_string(options.states) + " states");
  }
  r.states = options.states;
  r.false_colliding_rate =
      fcl_free > 0 ? static_cast<double>(r.false_colliding) / static_cast<double>(fcl_free) : 0.0;
  r.check_ns = 1e9 * sphere_s / static_cast<double>(r.states);
  r.sphere_only_ns = 1e9 * sphere_only_s / static_cast<double>(r.states);
  r.exact_pairs = spheres.exact_pairs.size();
  r.check_ns_scalar = scalar_states > 0 ? 1e9 * scalar_s / static_cast<double>(scalar_states)
                                        : std::numeric_limits<double>::quiet_NaN();
  r.fcl_check_ns = 1e9 * fcl_s / static_cast<double>(r.states);
  return r;
}

nlohmann::json toJson(const CollisionBenchmarkResult& r) {
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"scene", r.scene},
          {"robot", r.robot},
          {"states", r.states},
          {"false_free", r.false_free},
          {"false_colliding", r.false_colliding},
          {"false_colliding_rate", r.false_colliding_rate},
          {"fcl_colliding", r.fcl_colliding},
          {"check_ns", num(r.check_ns)},
          {"check_ns_scalar", num(r.check_ns_scalar)},
          {"sphere_only_ns", num(r.sphere_only_ns)},
          {"exact_pairs", r.exact_pairs},
          {"fcl_check_ns", num(r.fcl_check_ns)},
          {"kernel", r.kernel},
          {"spheres", r.spheres},
          {"obstacles", r.obstacles},
          {"self_pairs", r.self_pairs}};
}

}  // namespace mobimo::plan
