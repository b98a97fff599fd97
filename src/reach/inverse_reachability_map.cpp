#include <mobimo/reach/inverse_reachability_map.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>
#include <random>
#include <stdexcept>
#include <unordered_map>

namespace mobimo::reach {
namespace {

double wrapAngle(double a) {
  return std::remainder(a, 2.0 * std::numbers::pi);
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::int64_t floorIndex(double value, double bin) {
  return static_cast<std::int64_t>(std::floor(value / bin));
}

std::uint64_t packBin(std::int64_t h, std::int64_t ux, std::int64_t uy, std::int64_t uz) {
  const auto c = [](std::int64_t v, int bits) {
    return static_cast<std::uint64_t>(std::clamp<std::int64_t>(v, 0, (1LL << bits) - 1));
  };
  return (c(h + (1LL << 23), 24) << 30) | (c(ux, 10) << 20) | (c(uy, 10) << 10) | c(uz, 10);
}

// The floor tests of Alg. 5 for entry e at `grasp`: the flat stance (x, y, yaw) of the stance
// frame when its height, roll/pitch and yaw relative to the grasp are within the limits.
std::optional<Eigen::Vector3d> floorStance(const ReachRobot& robot, const ReachabilityMap& map,
                                           std::size_t e, const core::Transform& grasp,
                                           double height_tolerance, double roll_pitch_tolerance,
                                           double grasp_yaw, double yaw_limit) {
  const core::Transform stance = grasp * (robot.tipInRoot(e).inverse() * map.stance_in_root);
  if (std::abs(stance.translation.z()) > height_tolerance) return std::nullopt;
  const Eigen::Vector3d rpy = core::rpyFromRotation(stance.rotation);
  if (std::abs(rpy.x()) > roll_pitch_tolerance || std::abs(rpy.y()) > roll_pitch_tolerance)
    return std::nullopt;
  if (std::abs(wrapAngle(rpy.z() - grasp_yaw)) > yaw_limit) return std::nullopt;
  return Eigen::Vector3d(stance.translation.x(), stance.translation.y(), rpy.z());
}

// Candidate stance of an entry for a grasp.
struct Candidate {
  std::size_t entry = 0;
  double w = 0.0;
  core::Transform stance;  ///< flat stance frame pose in the world
};

}  // namespace

std::uint64_t floorBinKey(const core::Transform& stance_in_tcp, double height_bin,
                          double tilt_bin) {
  const core::Transform tcp_in_stance = stance_in_tcp.inverse();
  const Eigen::Vector3d u = stance_in_tcp.rotation.col(2);
  return packBin(floorIndex(tcp_in_stance.translation.z(), height_bin),
                 floorIndex(u.x() + 1.0, tilt_bin), floorIndex(u.y() + 1.0, tilt_bin),
                 floorIndex(u.z() + 1.0, tilt_bin));
}

std::size_t InverseReachabilityMap::memoryBytes() const {
  return map.memoryBytes() + voxel_keys.size() * 8 + voxel_begin.size() * 4 + bin_keys.size() * 8 +
         bin_begin.size() * 4 + bin_entries.size() * 4;
}

InverseReachabilityMap invertReachabilityMap(ReachabilityMap map, double tilt_bin) {
  if (!(tilt_bin >= 0.01 && tilt_bin <= 1.0))
    throw std::invalid_argument("tilt bin must be in [0.01, 1]");
  InverseReachabilityMap irm;
  irm.tilt_bin = tilt_bin;
  ReachRobot robot(map);
  const std::size_t ne = map.numEntries();
  std::vector<std::uint64_t> voxel(ne), bin(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    const core::Transform stance_in_tcp = robot.tipInRoot(e).inverse() * map.stance_in_root;
    voxel[e] = voxelOfCell(cellKey(stance_in_tcp, map.voxel_size, 0.0));
    bin[e] = floorBinKey(stance_in_tcp, map.voxel_size, tilt_bin);
  }
  std::vector<std::uint32_t> order(ne);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t x, std::uint32_t y) { return voxel[x] < voxel[y]; });
  ReachabilityMap& out = irm.map;
  out = std::move(map);
  const auto permute = [&](auto& v) {
    auto copy = v;
    for (std::size_t i = 0; i < ne; ++i) v[i] = copy[order[i]];
  };
  permute(out.entry_a);
  permute(out.entry_b);
  permute(out.entry_w);
  std::vector<std::uint64_t> sorted_bin(ne);
  for (std::size_t i = 0; i < ne; ++i) {
    out.entry_cell[i] = voxel[order[i]] << 16;
    sorted_bin[i] = bin[order[i]];
  }
  for (std::size_t i = 0; i < ne; ++i) {
    const std::uint64_t v = voxelOfCell(out.entry_cell[i]);
    if (i == 0 || v != irm.voxel_keys.back()) {
      irm.voxel_keys.push_back(v);
      irm.voxel_begin.push_back(static_cast<std::uint32_t>(i));
    }
  }
  irm.voxel_begin.push_back(static_cast<std::uint32_t>(ne));
  irm.bin_entries.resize(ne);
  std::iota(irm.bin_entries.begin(), irm.bin_entries.end(), 0u);
  std::stable_sort(irm.bin_entries.begin(), irm.bin_entries.end(),
                   [&](std::uint32_t x, std::uint32_t y) {
                     if (sorted_bin[x] != sorted_bin[y]) return sorted_bin[x] < sorted_bin[y];
                     return out.entry_w[x] > out.entry_w[y];
                   });
  for (std::size_t i = 0; i < ne; ++i) {
    const std::uint64_t k = sorted_bin[irm.bin_entries[i]];
    if (i == 0 || k != irm.bin_keys.back()) {
      irm.bin_keys.push_back(k);
      irm.bin_begin.push_back(static_cast<std::uint32_t>(i));
    }
  }
  irm.bin_begin.push_back(static_cast<std::uint32_t>(ne));
  return irm;
}

StanceSelector::StanceSelector(const InverseReachabilityMap& irm)
    : irm_(irm), robot_(std::make_unique<ReachRobot>(irm.map)) {}

StanceSelector::~StanceSelector() = default;

core::Transform StanceSelector::stancePose(double x, double y, double yaw) {
  return core::transformFromXyzRpy(Eigen::Vector3d(x, y, 0.0), Eigen::Vector3d(0.0, 0.0, yaw));
}

core::Transform StanceSelector::tipInWorld(const Eigen::VectorXd& q,
                                           const core::Transform& stance) const {
  core::ChainData cd(robot_->chain());
  const core::Transform tip =
      core::chainForwardKinematics(robot_->chain(), cd, robot_->chain().gather(q));
  return stance * irm_.map.stance_in_root.inverse() * tip;
}

StanceResult StanceSelector::select(const core::Transform& grasp, const StanceParams& params) {
  if (!ws_) ws_ = robot_->makeWorkspace();
  ws_->world = robot_->world();  // obstacles added since the last query
  return select(*ws_, grasp, params);
}

StanceResult StanceSelector::select(ReachWorkspace& ws, const core::Transform& grasp,
                                    const StanceParams& params) const {
  const auto t0 = std::chrono::steady_clock::now();
  const ReachabilityMap& map = irm_.map;
  const double voxel = map.voxel_size;
  const double htol = params.height_tolerance >= 0.0 ? params.height_tolerance : 0.5 * voxel;
  const double tol = params.roll_pitch_tolerance;
  const double grasp_yaw = core::rpyFromRotation(grasp.rotation).z();
  const bool scene = params.scene && !ws.world.objectNames().empty();
  const std::size_t keep =
      (params.refine || scene) ? static_cast<std::size_t>(std::max(1, params.max_candidates)) : 1;
  StanceResult result;
  std::vector<Candidate> top;  // best first, at most `keep`
  const auto worst = [&] { return top.size() < keep ? -1.0 : top.back().w; };
  const auto consider = [&](std::size_t e) -> bool {
    ++result.candidates;
    const auto flat = floorStance(*robot_, map, e, grasp, htol, tol, grasp_yaw, params.yaw_limit);
    if (!flat) return false;
    const double w = map.entry_w[e];
    if (w <= worst()) return true;
    Candidate c{e, w, stancePose(flat->x(), flat->y(), flat->z())};
    const auto it = std::find_if(top.begin(), top.end(), [&](const Candidate& o) {
      return o.w < w || (o.w == w && o.entry > e);
    });
    top.insert(it, c);
    if (top.size() > keep) top.pop_back();
    return true;
  };
  if (params.method == StanceMethod::Indexed) {
    const Eigen::Vector3d u = grasp.rotation.row(2).transpose();  // world z seen from the TCP
    const double chord = 2.0 * std::sin(0.5 * std::min(std::numbers::pi, tol * std::sqrt(2.0)));
    const double tb = irm_.tilt_bin;
    const std::int64_t h0 = floorIndex(grasp.translation.z() - htol, voxel);
    const std::int64_t h1 = floorIndex(grasp.translation.z() + htol, voxel);
    std::int64_t lo[3], hi[3];
    for (int i = 0; i < 3; ++i) {
      lo[i] = floorIndex(u[i] - chord + 1.0, tb);
      hi[i] = floorIndex(u[i] + chord + 1.0, tb);
    }
    for (std::int64_t h = h0; h <= h1; ++h)
      for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
        for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
          for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
            const std::uint64_t key = packBin(h, x, y, z);
            const auto it = std::lower_bound(irm_.bin_keys.begin(), irm_.bin_keys.end(), key);
            if (it == irm_.bin_keys.end() || *it != key) continue;
            const auto k = static_cast<std::size_t>(it - irm_.bin_keys.begin());
            std::size_t accepted = 0;
            for (std::uint32_t i = irm_.bin_begin[k]; i < irm_.bin_begin[k + 1]; ++i) {
              const std::uint32_t e = irm_.bin_entries[i];
              if (map.entry_w[e] <= worst()) break;  // sorted: nothing better in this bin
              if (consider(e) && ++accepted >= keep) break;
            }
          }
  } else {
    const double reach = 0.5 * std::sqrt(3.0) * voxel + htol;
    for (std::size_t v = 0; v < irm_.voxel_keys.size(); ++v) {
      const Eigen::Vector3d c = grasp * voxelCenter(irm_.voxel_keys[v], voxel);
      if (std::abs(c.z()) > reach) continue;  // not cut by the floor
      for (std::uint32_t e = irm_.voxel_begin[v]; e < irm_.voxel_begin[v + 1]; ++e) consider(e);
    }
  }
  result.query_ms = msSince(t0);
  for (const Candidate& c : top) {
    const Eigen::VectorXd stored = robot_->wholeBody(c.entry);
    const Eigen::VectorXd chain_q = robot_->chain().gather(stored);
    ReachRobot::CheckResult check;
    if (params.refine) {
      const core::Transform target = map.stance_in_root * c.stance.inverse() * grasp;
      check = robot_->reachTarget(ws, target, stored, params.refine_restarts, c.stance, scene);
    } else if (scene) {
      const Eigen::VectorXd swing =
          robot_->swingChain() ? robot_->swingChain()->gather(stored) : Eigen::VectorXd();
      check =
          robot_->checkChain(ws, chain_q, robot_->swingChain() ? &swing : nullptr, c.stance, true);
      if (check.valid) check.q = stored;
    } else {
      check.valid = true;
      check.q = stored;
    }
    if (!check.valid) continue;
    result.found = true;
    result.refined = params.refine;
    result.entry = c.entry;
    result.manipulability = c.w;
    result.q = check.q;
    robot_->placeBase(result.q, c.stance);
    result.x = c.stance.translation.x();
    result.y = c.stance.translation.y();
    result.yaw = core::rpyFromRotation(c.stance.rotation).z();
    const core::Transform tip = tipInWorld(result.q, c.stance);
    const core::Vector6d err = core::poseError(grasp, tip);
    result.position_error_m = err.head<3>().norm();
    result.orientation_error_rad = err.tail<3>().norm();
    break;
  }
  result.total_ms = msSince(t0);
  return result;
}

std::vector<StanceCandidate> StanceSelector::candidates(const core::Transform& grasp,
                                                        const StanceParams& params) const {
  const ReachabilityMap& map = irm_.map;
  const double voxel = map.voxel_size;
  const double htol = params.height_tolerance >= 0.0 ? params.height_tolerance : 0.5 * voxel;
  const double grasp_yaw = core::rpyFromRotation(grasp.rotation).z();
  const double reach = 0.5 * std::sqrt(3.0) * voxel + htol;
  std::vector<StanceCandidate> out;
  for (std::size_t v = 0; v < irm_.voxel_keys.size(); ++v) {
    const Eigen::Vector3d c = grasp * voxelCenter(irm_.voxel_keys[v], voxel);
    if (std::abs(c.z()) > reach) continue;  // not cut by the floor
    for (std::uint32_t e = irm_.voxel_begin[v]; e < irm_.voxel_begin[v + 1]; ++e) {
      const auto flat = floorStance(*robot_, map, e, grasp, htol, params.roll_pitch_tolerance,
                                    grasp_yaw, params.yaw_limit);
      if (flat) out.push_back({flat->x(), flat->y(), flat->z(), map.entry_w[e], e});
    }
  }
  return out;
}

EvalResult evaluateStanceSelection(StanceSelector& selector, const EvalParams& params) {
  ReachRobot& robot = selector.robot();
  const ReachabilityMap& map = selector.irm().map;
  if (map.a_samples.empty() || map.numEntries() == 0)
    throw std::invalid_argument("map has no valid configuration to evaluate");
  auto ws = robot.makeWorkspace();
  std::mt19937_64 rng(params.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const core::Chain& chain = robot.chain();
  const int n = chain.dof();
  const std::size_t ns = map.swing_joint_names.size();

  // RM layers: one representative entry per TCP voxel, by voxel height
  std::unordered_map<std::int64_t, std::vector<std::size_t>> layers;
  {
    std::unordered_map<std::uint64_t, std::size_t> best_of_voxel;
    for (std::size_t e = 0; e < map.numEntries(); ++e) {
      const core::Transform tcp = map.stance_in_root.inverse() * robot.tipInRoot(e);
      const std::uint64_t v = voxelOfCell(cellKey(tcp, map.voxel_size, 0.0));
      auto [it, inserted] = best_of_voxel.emplace(v, e);
      if (!inserted && map.entry_w[e] > map.entry_w[it->second]) it->second = e;
    }
    std::vector<std::pair<std::uint64_t, std::size_t>> sorted(best_of_voxel.begin(),
                                                              best_of_voxel.end());
    std::sort(sorted.begin(), sorted.end());
    for (const auto& [v, e] : sorted)
      layers[static_cast<std::int64_t>(v & 0xffff) - 32768].push_back(e);
  }

  EvalResult result;
  std::vector<double> times, refined_times, faithful_times;
  int irm_ok = 0, faithful_ok = 0, refined_ok = 0, random_ok = 0, random_candidates_ok = 0;
  const int candidates = std::max(1, params.stance.max_candidates);
  StanceParams raw = params.stance;
  raw.refine = false;
  const auto verify = [&](const core::Transform& stance, const core::Transform& grasp,
                          const Eigen::VectorXd& seed_q) {
    const core::Transform target = map.stance_in_root * stance.inverse() * grasp;
    return robot.reachTarget(*ws, target, seed_q, params.verify_restarts, stance, false).valid;
  };
  int attempts = 0;
  while (result.samples < params.grasps) {
    if (++attempts > params.grasps * 200)
      throw std::runtime_error("could not generate feasible grasps from the map");
    // a valid configuration off the grid: a stored part-A sample jittered, random part B
    const std::size_t a =
        static_cast<std::size_t>(unit(rng) * static_cast<double>(map.a_samples.size())) %
        map.a_samples.size();
    Eigen::VectorXd qc = robot.chainValues(map.a_samples[a], 0);
    for (int i = 0; i < n; ++i) {
      const double lo = chain.lowerLimits()[i], hi = chain.upperLimits()[i];
      const double step = map.steps[static_cast<size_t>(i)];
      if (i < map.split)
        qc[i] = std::clamp(qc[i] + (unit(rng) - 0.5) * step, lo, hi);
      else
        qc[i] = std::isfinite(lo) && std::isfinite(hi) ? lo + unit(rng) * (hi - lo)
                                                       : (unit(rng) * 2.0 - 1.0) * std::numbers::pi;
    }
    Eigen::VectorXd swing(static_cast<Eigen::Index>(ns));
    for (std::size_t j = 0; j < ns; ++j)
      swing[static_cast<Eigen::Index>(j)] = map.a_swing[a * ns + j];
    const core::Transform stance0 = StanceSelector::stancePose(
        unit(rng) * 2.0 - 1.0, unit(rng) * 2.0 - 1.0, (unit(rng) * 2.0 - 1.0) * std::numbers::pi);
    const ReachRobot::CheckResult check =
        robot.checkChain(*ws, qc, ns ? &swing : nullptr, stance0, false);
    if (!check.valid) continue;
    const core::Transform grasp = selector.tipInWorld(check.q, stance0);
    ++result.samples;

    // IRM stance (indexed), verified
    const StanceResult s = selector.select(*ws, grasp, raw);
    times.push_back(s.query_ms);
    if (s.found && verify(StanceSelector::stancePose(s.x, s.y, s.yaw), grasp, s.q)) ++irm_ok;
    StanceParams refined = params.stance;
    refined.refine = true;
    refined.refine_restarts = params.verify_restarts;
    const StanceResult r = selector.select(*ws, grasp, refined);
    refined_times.push_back(r.total_ms);
    if (r.found && verify(StanceSelector::stancePose(r.x, r.y, r.yaw), grasp, r.q)) ++refined_ok;
    if (params.faithful) {
      StanceParams faithful = raw;
      faithful.method = StanceMethod::Faithful;
      const StanceResult f = selector.select(*ws, grasp, faithful);
      faithful_times.push_back(f.query_ms);
      if (f.found && verify(StanceSelector::stancePose(f.x, f.y, f.yaw), grasp, f.q)) ++faithful_ok;
    }
    // random RM stances: a voxel of the layer at the grasp height, yaw within the limit; the
    // first is the seed's baseline, up to `candidates` of them the like-for-like one
    const auto layer =
        layers.find(static_cast<std::int64_t>(std::floor(grasp.translation.z() / map.voxel_size)));
    if (layer != layers.end() && !layer->second.empty()) {
      for (int c = 0; c < candidates; ++c) {
        const std::size_t e =
            layer->second[static_cast<std::size_t>(unit(rng) *
                                                   static_cast<double>(layer->second.size())) %
                          layer->second.size()];
        const double grasp_yaw = core::rpyFromRotation(grasp.rotation).z();
        const double yaw = grasp_yaw + (unit(rng) * 2.0 - 1.0) * params.stance.yaw_limit;
        const core::Transform tcp = map.stance_in_root.inverse() * robot.tipInRoot(e);
        const Eigen::Vector3d centre =
            voxelCenter(voxelOfCell(cellKey(tcp, map.voxel_size, 0.0)), map.voxel_size);
        const Eigen::Vector2d offset = Eigen::Rotation2Dd(yaw) * centre.head<2>();
        const core::Transform stance = StanceSelector::stancePose(
            grasp.translation.x() - offset.x(), grasp.translation.y() - offset.y(), yaw);
        if (verify(stance, grasp, robot.wholeBody(e))) {
          if (c == 0) ++random_ok;
          ++random_candidates_ok;
          break;
        }
      }
    }
    if (params.progress)
      params.progress(static_cast<double>(result.samples) / static_cast<double>(params.grasps));
  }
  const auto stats = [](std::vector<double> v, double& mean, double& p50, double& p99) {
    if (v.empty()) return;
    std::sort(v.begin(), v.end());
    mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
    p50 = v[v.size() / 2];
    p99 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(v.size())))];
  };
  stats(times, result.query_ms_mean, result.query_ms_p50, result.query_ms_p99);
  stats(refined_times, result.refined_ms_mean, result.refined_ms_p50, result.refined_ms_p99);
  double unused = 0.0;
  stats(faithful_times, result.faithful_ms_mean, unused, result.faithful_ms_p99);
  const double ns_d = static_cast<double>(result.samples);
  result.irm_success = irm_ok / ns_d;
  result.irm_refined_success = refined_ok / ns_d;
  result.rm_random_success = random_ok / ns_d;
  result.rm_random_candidates_success = random_candidates_ok / ns_d;
  result.candidates = candidates;
  if (params.faithful) result.irm_faithful_success = faithful_ok / ns_d;
  return result;
}

}  // namespace mobimo::reach
