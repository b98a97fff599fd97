// PTRM construction (seed Section 6.4.2): sample, keep what IK reaches, join neighbours.
#include "position_index.hpp"

#include <mobimo/core/ik.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/manipulability.hpp>
#include <mobimo/manip/arm_checker.hpp>
#include <mobimo/manip/ptrm.hpp>
#include <mobimo/manip/ptrm_planner.hpp>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>
#include <stdexcept>

namespace mobimo::manip {
namespace {

// SplitMix64: candidate i gets its own stream, so the map is the same on any thread count.
struct Stream {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double gaussian() {  // Box-Muller
    const double u = std::max(uniform(), 1e-300);
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * std::numbers::pi * uniform());
  }
};

Stream candidateStream(std::uint64_t seed, std::int64_t index) {
  Stream s{seed * 0x2545f4914f6cdd1dULL + static_cast<std::uint64_t>(index)};
  s.next();
  return s;
}

struct Candidate {
  bool kept = false;
  Eigen::Vector3d position;
  Eigen::VectorXd q;
};

struct Worker {
  Worker(const core::Model& model, const core::Chain& chain, const collision::CollisionWorld& w)
      : checker(model, chain, w), data(chain), ik(chain) {}
  ArmChecker checker;
  core::ChainData data;
  core::IkWorkspace ik;
};

}  // namespace

std::vector<std::string> orientationPresets() {
  return {"upright", "horizontal", "down"};
}

Eigen::Matrix3d presetOrientation(const core::Model& model, const core::Chain& chain,
                                  const std::string& preset, const std::string& reference) {
  // columns: tip x, y, z axes in the reference frame (x forward, y left, z up)
  Eigen::Matrix3d in_reference;
  const Eigen::Vector3d forward = Eigen::Vector3d::UnitX(), left = Eigen::Vector3d::UnitY(),
                        up = Eigen::Vector3d::UnitZ();
  if (preset == "upright")
    in_reference << up, forward.cross(up), forward;
  else if (preset == "horizontal")
    in_reference << left, forward.cross(left), forward;
  else if (preset == "down")
    in_reference << forward, (-up).cross(forward), -up;
  else
    throw std::invalid_argument("unknown orientation '" + preset +
                                "' (upright, horizontal or down)");
  if (reference.empty()) return in_reference;
  core::Data data(model);
  core::forwardKinematics(model, data, model.clampToLimits(Eigen::VectorXd::Zero(model.nq)));
  const core::Transform ref = core::framePose(model, data, model.frameIndex(reference));
  const core::Transform root = core::framePose(model, data, model.frameIndex(chain.rootName()));
  return root.rotation.transpose() * ref.rotation * in_reference;
}

void checkPtrmFitsChain(const PtrmMap& map, const core::Model& model, const core::Chain& chain) {
  if (map.root != chain.rootName() || map.tip != chain.tipName() ||
      map.joint_names != chain.jointNames())
    throw std::invalid_argument("the map was built for the chain " + map.root + ":" + map.tip +
                                " of '" + map.robot + "', not " + chain.rootName() + ":" +
                                chain.tipName() + " of '" + model.name + "'");
  if (map.configurations.size() != map.size() * static_cast<std::size_t>(chain.dof()) ||
      map.offsets.size() != map.size() + 1)
    throw std::invalid_argument("the map's tables do not match its node count");
}

void connectPtrm(PtrmMap& map, double radius) {
  if (!(radius > 0)) throw std::invalid_argument("PTRM edge radius must be > 0");
  map.edge_radius = radius;
  const std::size_t n = map.size();
  const detail::PositionIndex index(map.positions);
  std::vector<std::vector<std::uint32_t>> neighbours(n);
  tbb::enumerable_thread_specific<std::vector<std::pair<std::uint32_t, double>>> scratch;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      auto& found = scratch.local();
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        index.radius(map.positions[i], radius, found);
                        auto& out = neighbours[i];
                        for (const auto& [j, d2] : found)
                          if (j != i && d2 < radius * radius) out.push_back(j);
                        std::sort(out.begin(), out.end());
                      }
                    });
  map.offsets.assign(n + 1, 0);
  map.targets.clear();
  for (std::size_t i = 0; i < n; ++i) {
    map.targets.insert(map.targets.end(), neighbours[i].begin(), neighbours[i].end());
    map.offsets[i + 1] = static_cast<std::uint32_t>(map.targets.size());
  }
}

void harmonizeConfigurations(PtrmMap& map, const core::Model& model, const core::Chain& chain,
                             const collision::CollisionWorld& self_world) {
  const std::size_t n = map.size();
  const int dof = chain.dof();
  if (map.offsets.size() != n + 1) throw std::invalid_argument("PTRM: connect the map first");
  core::ChainData data(chain);
  core::IkWorkspace ws(chain);
  ArmChecker checker(model, chain, self_world);
  core::ExactIkParams params;
  params.max_restarts = 0;
  params.position_tolerance = 1e-5;
  params.orientation_tolerance = 1e-4;
  // roots by decreasing manipulability: the best-conditioned posture of each component
  std::vector<double> manipulability(n);
  for (std::size_t i = 0; i < n; ++i) {
    core::chainForwardKinematics(chain, data, map.configuration(i));
    manipulability[i] = core::yoshikawaManipulability(core::chainJacobian(chain, data));
  }
  std::vector<std::size_t> roots(n);
  std::iota(roots.begin(), roots.end(), std::size_t{0});
  std::stable_sort(roots.begin(), roots.end(), [&](std::size_t a, std::size_t b) {
    return manipulability[a] > manipulability[b];
  });
  std::vector<std::uint8_t> seen(n, 0);
  std::vector<std::size_t> queue;
  Eigen::VectorXd q(dof);
  for (const std::size_t root : roots) {
    if (seen[root]) continue;
    seen[root] = 1;
    queue.assign(1, root);
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::size_t u = queue[head];
      const Eigen::VectorXd qu = map.configuration(u);
      for (std::uint32_t e = map.offsets[u]; e < map.offsets[u + 1]; ++e) {
        const std::size_t v = map.targets[e];
        if (seen[v]) continue;
        seen[v] = 1;
        queue.push_back(v);
        q = qu;
        if (core::solveExact(chain, data, ws, core::IkTask::pose(map.pose(v)), q, params)
                .converged() &&
            checker.isValid(q))
          std::copy(q.data(), q.data() + dof,
                    map.configurations.begin() + static_cast<std::ptrdiff_t>(v * dof));
      }
    }
  }
  map.consistent_configurations = true;
}

void pruneEdges(PtrmMap& map, const core::Model& model, const core::Chain& chain,
                const collision::CollisionWorld& self_world) {
  const std::size_t n = map.size();
  std::vector<std::uint8_t> keep(map.targets.size(), 0);
  struct Local {
    Local(const core::Model& m, const core::Chain& c, const collision::CollisionWorld& w)
        : checker(m, c, w), stepper(c) {}
    ArmChecker checker;
    LineStepper stepper;
  };
  tbb::enumerable_thread_specific<std::unique_ptr<Local>> locals;
  const LineStepParams params;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      auto& local = locals.local();
                      if (!local) local = std::make_unique<Local>(model, chain, self_world);
                      for (std::size_t u = range.begin(); u != range.end(); ++u)
                        for (std::uint32_t e = map.offsets[u]; e < map.offsets[u + 1]; ++e) {
                          const std::uint32_t v = map.targets[e];
                          if (v < u) continue;
                          Eigen::VectorXd q = map.configuration(u);
                          const Eigen::VectorXd qv = map.configuration(v);
                          keep[e] = stepLine(local->checker, local->stepper, q, map.pose(v), params,
                                             nullptr, &qv) == LineFailure::None;
                        }
                    });
  // the verdict of u -> v (u < v) holds for both directions
  for (std::size_t u = 0; u < n; ++u)
    for (std::uint32_t e = map.offsets[u]; e < map.offsets[u + 1]; ++e) {
      const std::uint32_t v = map.targets[e];
      if (v >= u) continue;
      const auto begin = map.targets.begin() + map.offsets[v];
      const auto end = map.targets.begin() + map.offsets[v + 1];
      keep[e] = keep[static_cast<std::size_t>(
          std::lower_bound(begin, end, static_cast<std::uint32_t>(u)) - map.targets.begin())];
    }
  std::vector<std::uint32_t> offsets(n + 1, 0), targets;
  for (std::size_t u = 0; u < n; ++u) {
    for (std::uint32_t e = map.offsets[u]; e < map.offsets[u + 1]; ++e)
      if (keep[e]) targets.push_back(map.targets[e]);
    offsets[u + 1] = static_cast<std::uint32_t>(targets.size());
  }
  map.offsets = std::move(offsets);
  map.targets = std::move(targets);
  map.pruned_edges = true;
}

PtrmMap buildPtrm(const core::Model& model, const core::Chain& chain,
                  const collision::CollisionWorld& self_world, const PtrmBuildOptions& options) {
  if (options.nodes < 1) throw std::invalid_argument("PTRM: nodes must be >= 1");
  if (options.ik_restarts < 0) throw std::invalid_argument("PTRM: ik_restarts must be >= 0");
  if (chain.dof() < 2) throw std::invalid_argument("PTRM: the chain needs >= 2 joints");
  const auto started = std::chrono::steady_clock::now();
  PtrmMap map;
  map.robot = model.name;
  map.root = chain.rootName();
  map.tip = chain.tipName();
  map.joint_names = chain.jointNames();
  map.orientation_name = options.orientation_name;
  map.orientation = options.orientation;
  map.seed = options.seed;
  map.min_height = options.min_height;

  // hull: ball around the shoulder (the second joint's origin at q = 0) with the length of the
  // rest of the chain as radius; the arm cannot reach beyond it
  core::ChainData zero_data(chain);
  core::chainForwardKinematics(chain, zero_data, Eigen::VectorXd::Zero(chain.dof()));
  const auto& elements = chain.elements();
  map.hull_center = zero_data.element_poses[0].translation +
                    zero_data.element_poses[0].rotation * elements[1].fixed.translation;
  map.hull_radius = chain.tipFixed().translation.norm();
  for (std::size_t k = 2; k < elements.size(); ++k)
    map.hull_radius += elements[k].fixed.translation.norm();

  const Eigen::VectorXd first_seed = (chain.lowerLimits() + chain.upperLimits()) / 2;
  core::ExactIkParams ik_params;
  ik_params.max_restarts = options.ik_restarts;
  ik_params.position_tolerance = 1e-5;
  ik_params.orientation_tolerance = 1e-4;

  const std::int64_t max_candidates =
      options.max_candidates > 0 ? options.max_candidates : 200LL * options.nodes;
  tbb::enumerable_thread_specific<std::unique_ptr<Worker>> workers;
  const int threads =
      options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  std::vector<Candidate> batch;
  std::int64_t drawn = 0;
  while (static_cast<int>(map.positions.size()) < options.nodes && drawn < max_candidates) {
    const std::int64_t missing = options.nodes - static_cast<std::int64_t>(map.positions.size());
    const std::int64_t count =
        std::min<std::int64_t>(max_candidates - drawn, std::max<std::int64_t>(512, missing * 3));
    batch.assign(static_cast<std::size_t>(count), Candidate{});
    arena.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<std::int64_t>(0, count, 16),
          [&](const tbb::blocked_range<std::int64_t>& range) {
            auto& worker = workers.local();
            if (!worker) worker = std::make_unique<Worker>(model, chain, self_world);
            for (std::int64_t c = range.begin(); c != range.end(); ++c) {
              Stream stream = candidateStream(options.seed, drawn + c);
              Eigen::Vector3d direction(stream.gaussian(), stream.gaussian(), stream.gaussian());
              if (direction.norm() < 1e-12) continue;
              const double r = map.hull_radius * std::cbrt(stream.uniform());
              const Eigen::Vector3d p = map.hull_center + r * direction.normalized();
              if (p.z() < options.min_height) continue;
              worker->ik.seed(stream.next());
              Eigen::VectorXd q = first_seed;
              const core::IkResult result =
                  core::solveExact(chain, worker->data, worker->ik,
                                   core::IkTask::pose({options.orientation, p}), q, ik_params);
              if (!result.converged() || !worker->checker.isValid(q)) continue;
              Candidate& out = batch[static_cast<std::size_t>(c)];
              out.kept = true;
              out.position = p;
              out.q = q;
            }
          });
    });
    for (const Candidate& c : batch) {
      ++drawn;
      if (!c.kept) continue;
      map.positions.push_back(c.position);
      map.configurations.insert(map.configurations.end(), c.q.data(), c.q.data() + c.q.size());
      if (static_cast<int>(map.positions.size()) == options.nodes) break;
    }
  }
  map.candidates = drawn;
  arena.execute([&] { connectPtrm(map, options.edge_radius); });
  if (options.consistent_configurations) harmonizeConfigurations(map, model, chain, self_world);
  if (options.consistent_configurations && options.prune_edges)
    arena.execute([&] { pruneEdges(map, model, chain, self_world); });
  map.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return map;
}

}  // namespace mobimo::manip
