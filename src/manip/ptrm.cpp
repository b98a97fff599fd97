// PTRM construction (seed Section 6.4.2): sample, keep what IK reaches, join neighbours.
#include "position_index.hpp"

#include <mobimo/core/ik.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/manip/arm_checker.hpp>
#include <mobimo/manip/ptrm.hpp>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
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
  map.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return map;
}

}  // namespace mobimo::manip
