#pragma once
// `mobimo bench collision`: the sphere checker against FCL on random states of a scene, in the
// same process: verdicts (false "free" must be 0, false "colliding" counted) and the amortised
// cost of a state check (forward kinematics included) of both.
//
//   auto r = plan::runCollisionBenchmark(scene::loadScene("scenes/plan/collision_free.yaml"), {});
//   std::cout << plan::toJson(r).dump();
#include <mobimo/scene/scene.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>

namespace mobimo::plan {

struct CollisionBenchmarkOptions {
  long states = 1000000;  ///< random states, each checked by both
  std::uint64_t seed = 1;
  /// URDF of another robot placed in the scene's world (its own limits; the scene's bounds for
  /// world-aligned prismatic joints); empty: the scene's robot.
  std::string robot;
  /// the scalar kernel is timed on this many of the states as well (0: not timed)
  long scalar_states = 1000000;
  std::function<void(const std::string& line)> progress;
};

struct CollisionBenchmarkResult {
  std::string scene, robot, kernel;
  long states = 0;
  long false_free = 0;              ///< spheres free, FCL colliding (must be 0)
  long fcl_colliding = 0;           ///< states FCL finds colliding
  long false_colliding = 0;         ///< spheres colliding, FCL free
  double false_colliding_rate = 0;  ///< false_colliding / FCL-free states
  /// [ns CPU] per state: sphere checks in blocks of four, then FCL on the exact pairs for the
  /// states the spheres call free (the whole verdict)
  double check_ns = 0;
  double sphere_only_ns = 0;   ///< [ns CPU] the sphere checks alone
  double check_ns_scalar = 0;  ///< [ns CPU] the spheres alone, scalar kernel (NaN: not timed)
  double fcl_check_ns = 0;     ///< [ns CPU] per state: FK, CollisionWorld::update, inCollision
  std::size_t spheres = 0, obstacles = 0, self_pairs = 0, exact_pairs = 0;
};

/// Throws ProblemError / std::invalid_argument on scenes the sphere checker cannot take and on
/// a non-positive number of states.
CollisionBenchmarkResult runCollisionBenchmark(const scene::Scene& scene,
                                               const CollisionBenchmarkOptions& options);

/// {states, false_free, false_colliding_rate, check_ns, fcl_check_ns, ...}
nlohmann::json toJson(const CollisionBenchmarkResult& result);

}  // namespace mobimo::plan
