#include <mobimo/collision/urdf_geometry.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/reach/reach_robot.hpp>
#include <mobimo/reach/reachability_map.hpp>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

namespace mobimo::reach {

const char* toString(ReachMode mode) {
  return mode == ReachMode::DoubleSupport ? "double-support" : "arm";
}

ReachMode reachModeFromString(const std::string& text) {
  if (text == "double-support") return ReachMode::DoubleSupport;
  if (text == "arm") return ReachMode::Arm;
  throw std::invalid_argument("unknown reach mode '" + text + "' (double-support or arm)");
}

std::vector<StepRule> parseStepSpec(const std::string& spec) {
  std::vector<StepRule> rules;
  std::stringstream in(spec);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    StepRule rule;
    rule.name = eq == std::string::npos ? "default" : item.substr(0, eq);
    const std::string value = eq == std::string::npos ? item : item.substr(eq + 1);
    try {
      std::size_t used = 0;
      rule.step = std::stod(value, &used);
      if (used != value.size()) throw std::invalid_argument(value);
    } catch (const std::exception&) {
      throw std::invalid_argument("step '" + item + "': expected NAME=VALUE with a number");
    }
    if (!(rule.step > 0.0) || !std::isfinite(rule.step))
      throw std::invalid_argument("step '" + item + "' must be positive");
    rules.push_back(rule);
  }
  if (rules.empty()) throw std::invalid_argument("empty step specification '" + spec + "'");
  return rules;
}

std::vector<double> resolveSteps(const core::Model& model, const std::string& srdf_path,
                                 const std::vector<std::string>& joint_names,
                                 const std::vector<StepRule>& rules) {
  core::SemanticDescription semantic;
  if (!srdf_path.empty() && std::filesystem::exists(srdf_path))
    semantic = core::loadSemanticDescription(srdf_path);
  // joints of each group
  std::vector<std::vector<std::string>> group_joints;
  for (const core::ChainGroup& g : semantic.groups) {
    try {
      group_joints.push_back(core::Chain(model, g.base_link, g.tip_link).jointNames());
    } catch (const std::exception&) {
      group_joints.emplace_back();
    }
  }
  const auto group_matches = [](const std::string& group, const std::string& name) {
    if (group == name) return true;
    std::string stem = name;
    if (stem.size() > 1 && stem.back() == 's') stem.pop_back();
    std::stringstream words(group);
    std::string word;
    while (std::getline(words, word, '_'))
      if (word == stem || word == name) return true;
    return false;
  };
  std::vector<double> steps;
  for (const std::string& joint : joint_names) {
    int best_rank = -1;
    double step = 0.0;
    for (const StepRule& rule : rules) {
      int rank = -1;
      if (rule.name == joint) {
        rank = 4;
      } else if (joint.rfind(rule.name, 0) == 0) {
        rank = 3;
      } else if (rule.name == "default" || rule.name == "*") {
        rank = 1;
      } else {
        for (std::size_t g = 0; g < semantic.groups.size(); ++g) {
          const auto& joints = group_joints[g];
          if (std::find(joints.begin(), joints.end(), joint) != joints.end() &&
              group_matches(semantic.groups[g].name, rule.name))
            rank = 2;
        }
      }
      if (rank > best_rank) {
        best_rank = rank;
        step = rule.step;
      }
    }
    if (best_rank < 0)
      throw std::invalid_argument("no step for chain joint '" + joint +
                                  "' (add NAME=VALUE or default=VALUE to --step)");
    steps.push_back(step);
  }
  return steps;
}

std::vector<double> jointGrid(double lower, double upper, double step) {
  if (!(step > 0.0)) throw std::invalid_argument("joint step must be positive");
  if (!std::isfinite(lower) || !std::isfinite(upper)) {
    lower = -std::numbers::pi;
    upper = std::numbers::pi - 1e-9;
  }
  std::vector<double> values;
  const double eps = 1e-9;
  const auto first = static_cast<long long>(std::ceil((lower - eps) / step));
  const auto last = static_cast<long long>(std::floor((upper + eps) / step));
  for (long long k = first; k <= last; ++k)
    values.push_back(std::clamp(static_cast<double>(k) * step, lower, upper));
  if (values.empty()) values.push_back(0.5 * (lower + upper));
  return values;
}

std::uint64_t cellKey(const core::Transform& tcp, double voxel_size, double orientation_bin) {
  std::uint64_t key = 0;
  for (int i = 0; i < 3; ++i) {
    const double cell = std::floor(tcp.translation[i] / voxel_size) + 32768.0;
    const auto c = static_cast<std::uint64_t>(std::clamp(cell, 0.0, 65535.0));
    key = (key << 16) | c;
  }
  std::uint64_t bin = 0;
  if (orientation_bin > 0.0) {
    const Eigen::Vector3d rpy = core::rpyFromRotation(tcp.rotation);
    const auto nr = static_cast<std::uint64_t>(std::ceil(2.0 * std::numbers::pi / orientation_bin));
    const auto np = static_cast<std::uint64_t>(std::ceil(std::numbers::pi / orientation_bin)) + 1;
    const auto index = [&](double angle, double lo, std::uint64_t n) {
      const double b = std::floor((angle - lo) / orientation_bin);
      return std::min<std::uint64_t>(static_cast<std::uint64_t>(std::max(b, 0.0)), n - 1);
    };
    bin =
        (index(rpy.x(), -std::numbers::pi, nr) * np + index(rpy.y(), -0.5 * std::numbers::pi, np)) *
            nr +
        index(rpy.z(), -std::numbers::pi, nr);
  }
  return (key << 16) | bin;
}

Eigen::Vector3d voxelCenter(std::uint64_t voxel, double voxel_size) {
  Eigen::Vector3d c;
  for (int i = 2; i >= 0; --i) {
    c[i] = (static_cast<double>(voxel & 0xffff) - 32768.0 + 0.5) * voxel_size;
    voxel >>= 16;
  }
  return c;
}

std::size_t ReachabilityMap::numVoxels() const {
  std::size_t count = 0;
  for (std::size_t e = 0; e < entry_cell.size(); ++e)
    if (e == 0 || voxelOfCell(entry_cell[e]) != voxelOfCell(entry_cell[e - 1])) ++count;
  return count;
}

Eigen::VectorXd ReachabilityMap::chainConfiguration(std::size_t e) const {
  const auto n = joint_names.size();
  Eigen::VectorXd q(static_cast<Eigen::Index>(n));
  std::uint64_t a = a_samples[entry_a[e]], b = entry_b[e];
  for (std::size_t i = 0; i < n; ++i) {
    auto& linear = static_cast<int>(i) < split ? a : b;
    q[static_cast<Eigen::Index>(i)] = grids[i][linear % grids[i].size()];
    linear /= grids[i].size();
  }
  return q;
}

std::size_t ReachabilityMap::memoryBytes() const {
  return entry_a.size() * 4 + entry_b.size() * 4 + entry_w.size() * 4 + entry_cell.size() * 8 +
         a_samples.size() * 8 + a_swing.size() * 8;
}

namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw core::ModelError(path + ": cannot open the robot description");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

using JacobianBlock = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, core::kIkMaxDof>;

double manipulability(const JacobianBlock& j) {
  if (j.cols() >= 6) {
    const core::Matrix6d m = j * j.transpose();
    return std::sqrt(std::max(m.determinant(), 0.0));
  }
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> m = j.transpose() * j;
  return std::sqrt(std::max(m.determinant(), 0.0));
}

double boundingRadius(const collision::Shape& shape) {
  if (const auto* b = std::get_if<collision::Box>(&shape)) return 0.5 * b->size.norm();
  if (const auto* s = std::get_if<collision::Sphere>(&shape)) return s->radius;
  if (const auto* c = std::get_if<collision::Cylinder>(&shape))
    return std::hypot(c->radius, 0.5 * c->length);
  if (const auto* c = std::get_if<collision::Capsule>(&shape)) return c->radius + 0.5 * c->length;
  if (const auto* m = std::get_if<collision::TriangleMesh>(&shape)) {
    double r = 0.0;
    for (const Eigen::Vector3d& v : m->vertices) r = std::max(r, v.norm());
    return r;
  }
  return std::numeric_limits<double>::infinity();
}

struct Entry {
  std::uint64_t cell;
  std::uint32_t a, b;
  float w;
};

bool better(const Entry& x, const Entry& y) {  // same cell: higher w, then lower (a, b)
  if (x.w != y.w) return x.w > y.w;
  if (x.a != y.a) return x.a < y.a;
  return x.b < y.b;
}

// Keep the best entry per cell of a vector sorted by cell.
void reduceBest(std::vector<Entry>& v) {
  std::sort(v.begin(), v.end(), [](const Entry& x, const Entry& y) {
    return x.cell != y.cell ? x.cell < y.cell : better(x, y);
  });
  v.erase(std::unique(v.begin(), v.end(),
                      [](const Entry& x, const Entry& y) { return x.cell == y.cell; }),
          v.end());
}

struct Sphere {
  int body = 0;
  core::Transform in_body;  ///< centre (translation) in the body frame
  double radius = 0.0;
};

struct AElement {
  Eigen::Vector3d z, p;  ///< axis and origin in the split frame S
  double scale = 1.0;
  int column = 0;
  bool revolute = true;
};

struct ASample {
  bool valid = false;
  std::vector<double> swing;
  std::vector<Entry> entries;
  std::uint64_t valid_configs = 0;
};

/// The split frame S of a two-part sampling (after chain element split_elements - 1; the chain
/// root when 0), in the chain root frame and in the world. Needs the model FK in `data` and the
/// chain FK in `chain_data`.
struct SplitFrame {
  core::Transform in_root, in_world;
};
SplitFrame splitFrame(const core::Model& model, const core::Data& data,
                      const core::ChainData& chain_data, int root_frame, int split_elements) {
  SplitFrame f;
  f.in_root = split_elements > 0 ? chain_data.element_poses[static_cast<size_t>(split_elements - 1)]
                                 : core::Transform::identity();
  f.in_world = core::framePose(model, data, root_frame) * f.in_root;
  return f;
}

}  // namespace

ReachabilityMap buildReachabilityMap(const std::string& urdf_path, const BuildParams& params) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(params.voxel_size > 0.0)) throw std::invalid_argument("voxel size must be positive");
  if (params.shard_count < 1 || params.shard_index < 0 || params.shard_index >= params.shard_count)
    throw std::invalid_argument("shard " + std::to_string(params.shard_index) + " of " +
                                std::to_string(params.shard_count) + " does not exist");
  if (params.orientation_bin != 0.0 && !(params.orientation_bin >= 0.15))
    throw std::invalid_argument("orientation bin must be 0 (3-D voxels) or >= 0.15 rad");
  ReachabilityMap map;
  map.urdf_path = urdf_path;
  map.urdf_text = readText(urdf_path);
  std::filesystem::path srdf(urdf_path);
  srdf.replace_extension(".srdf");
  if (std::filesystem::exists(srdf)) map.srdf_text = readText(srdf.string());
  map.root = params.root;
  map.tip = params.tip;
  map.mode = params.mode;
  map.locked = params.locked;
  map.voxel_size = params.voxel_size;
  map.orientation_bin = params.orientation_bin;
  map.stability_margin = params.stability_margin;
  map.self_collision = params.self_collision;
  map.swing_offset = params.swing_offset;
  map.swing_sole = params.swing_sole;
  map.stance_frame = params.stance_frame;

  ReachRobot robot(map);
  robot.describe(map);
  map.steps = resolveSteps(robot.model(), std::filesystem::exists(srdf) ? srdf.string() : "",
                           map.joint_names, params.steps);
  const core::Chain& chain = robot.chain();
  const core::Model& model = robot.model();
  const int n = chain.dof();
  if (n > core::kIkMaxDof) throw std::invalid_argument("chain too long for the reach module");
  for (int i = 0; i < n; ++i)
    map.grids.push_back(jointGrid(chain.lowerLimits()[i], chain.upperLimits()[i],
                                  map.steps[static_cast<size_t>(i)]));
  robot.buildTables();
  const int split = map.split, split_e = robot.splitElements();
  const bool ds = map.mode == ReachMode::DoubleSupport;
  const core::Chain* swing = robot.swingChain();
  const int ns = swing ? swing->dof() : 0;
  const std::size_t nbodies = model.bodies.size();

  // ---- which bodies move relative to the split frame S with part A (+ swing) and part B
  ReachWorkspace probe(robot);
  const auto relativePoses = [&](const Eigen::VectorXd& qc, const Eigen::VectorXd& qs) {
    Eigen::VectorXd q = robot.wholeBody(qc, qs);
    core::forwardKinematics(model, probe.data, q);
    core::chainForwardKinematics(chain, probe.chain_data, qc);
    const core::Transform world_s =
        splitFrame(model, probe.data, probe.chain_data, robot.rootFrame(), split_e)
            .in_world.inverse();
    std::vector<core::Transform> rel(nbodies);
    for (std::size_t b = 0; b < nbodies; ++b) rel[b] = world_s * probe.data.body_poses[b];
    return rel;
  };
  std::vector<char> dep_a(nbodies, 0), dep_b(nbodies, 0);
  {
    std::mt19937_64 rng(12345);
    const auto randomChain = [&](Eigen::VectorXd& qc, bool part_a) {
      for (int i = 0; i < n; ++i) {
        if ((i < split) != part_a) continue;
        const auto& g = map.grids[static_cast<size_t>(i)];
        std::uniform_int_distribution<std::size_t> pick(0, g.size() - 1);
        qc[i] = g[pick(rng)];
      }
    };
    const auto randomSwing = [&](Eigen::VectorXd& qs) {
      for (int i = 0; i < ns; ++i) {
        std::uniform_real_distribution<double> u(swing->lowerLimits()[i], swing->upperLimits()[i]);
        qs[i] = u(rng);
      }
    };
    Eigen::VectorXd qc = Eigen::VectorXd::Zero(n), qs = Eigen::VectorXd::Zero(ns);
    randomChain(qc, true);
    randomChain(qc, false);
    if (ns) randomSwing(qs);
    const auto base = relativePoses(qc, qs);
    const auto differs = [](const core::Transform& x, const core::Transform& y) {
      return (x.translation - y.translation).norm() > 1e-9 ||
             (x.rotation - y.rotation).norm() > 1e-9;
    };
    for (int k = 0; k < 3; ++k) {
      Eigen::VectorXd qa = qc, qsa = qs, qb = qc;
      randomChain(qa, true);
      if (ns) randomSwing(qsa);
      randomChain(qb, false);
      const auto ra = relativePoses(qa, qsa), rb = relativePoses(qb, qs);
      for (std::size_t b = 0; b < nbodies; ++b) {
        if (differs(ra[b], base[b])) dep_a[b] = 1;
        if (differs(rb[b], base[b])) dep_b[b] = 1;
      }
    }
  }

  // ---- collision pairs by dependency: A only (and constant), B only, both
  const collision::CollisionWorld& proto = robot.world();
  collision::CollisionWorld world_a(proto), world_b(proto), world_ab(proto);
  std::vector<Sphere> spheres_a, spheres_b;
  bool ab_always = false, ab_any = false;
  std::vector<std::pair<int, int>> sphere_pairs;  // (index in spheres_a, index in spheres_b)
  if (map.self_collision) {
    const auto body_of = [&](const std::string& link) {
      return model.frames[static_cast<size_t>(model.frameIndex(link))].body;
    };
    const auto geometry = collision::readUrdfCollisionGeometryFromString(
        map.urdf_text, std::filesystem::path(urdf_path).parent_path().string(), urdf_path);
    const auto link_spheres = [&](const std::string& link, std::vector<Sphere>& out) {
      std::vector<int> indices;
      for (const collision::LinkGeometry& lg : geometry) {
        if (lg.link != link) continue;
        const core::Frame& f = model.frames[static_cast<size_t>(model.frameIndex(link))];
        for (const collision::PlacedShape& s : lg.shapes) {
          const double r = boundingRadius(s.shape);
          if (!std::isfinite(r)) ab_always = true;
          indices.push_back(static_cast<int>(out.size()));
          out.push_back({f.body, f.placement * s.pose, r});
        }
      }
      return indices;
    };
    std::vector<std::pair<std::string, std::vector<int>>> known_a, known_b;
    const auto spheres_of = [&](const std::string& link, bool side_a) {
      auto& known = side_a ? known_a : known_b;
      for (const auto& k : known)
        if (k.first == link) return k.second;
      known.emplace_back(link, link_spheres(link, side_a ? spheres_a : spheres_b));
      return known.back().second;
    };
    for (const auto& [first, second] : proto.checkedPairs(collision::CheckScope::Self)) {
      const int b1 = body_of(first), b2 = body_of(second);
      const bool a = dep_a[static_cast<size_t>(b1)] || dep_a[static_cast<size_t>(b2)];
      const bool b = dep_b[static_cast<size_t>(b1)] || dep_b[static_cast<size_t>(b2)];
      const bool both = a && b;
      if (both) {
        ab_any = true;
        // one link on each side, unless a link depends on both parts
        const bool b1_both = dep_a[static_cast<size_t>(b1)] && dep_b[static_cast<size_t>(b1)];
        const bool b2_both = dep_a[static_cast<size_t>(b2)] && dep_b[static_cast<size_t>(b2)];
        if (b1_both || b2_both) {
          ab_always = true;
        } else {
          const bool first_is_a = dep_a[static_cast<size_t>(b1)] != 0;
          const auto ia = spheres_of(first_is_a ? first : second, true);
          const auto ib = spheres_of(first_is_a ? second : first, false);
          for (const int x : ia)
            for (const int y : ib) sphere_pairs.emplace_back(x, y);
        }
      }
      if (both || b) world_a.allowCollision(first, second);
      if (both || !b) world_b.allowCollision(first, second);
      if (!both) world_ab.allowCollision(first, second);
    }
  }

  // ---- part B table (every grid sample): validity, CoM moment, Jacobian, spheres
  const std::uint64_t nb = robot.sizeB(), na = robot.sizeA();
  map.b_sampled = nb;
  const int kb = n - split;
  std::vector<char> b_valid(nb, 0);
  std::vector<Eigen::Vector3d> b_moment(nb);
  std::vector<double> b_jac(nb * 6 * static_cast<std::size_t>(kb));
  const std::size_t nsb = spheres_b.size(), nsa = spheres_a.size();
  std::vector<Eigen::Vector3d> b_centers(nb * nsb);
  std::vector<Eigen::AlignedBox3d> b_box(nb);
  struct Tls {
    std::unique_ptr<ReachWorkspace> ws;
    collision::CollisionWorld wa, wb, wab;
  };
  tbb::enumerable_thread_specific<Tls> tls([&] {
    return Tls{robot.makeWorkspace(), world_a, world_b, world_ab};
  });
  tbb::parallel_for(
      tbb::blocked_range<std::uint64_t>(0, nb, 256),
      [&](const tbb::blocked_range<std::uint64_t>& range) {
        Tls& t = tls.local();
        ReachWorkspace& ws = *t.ws;
        Eigen::VectorXd qc = Eigen::VectorXd::Zero(n);
        for (std::uint64_t b = range.begin(); b != range.end(); ++b) {
          qc.setZero();
          robot.decodeB(b, qc);
          const Eigen::VectorXd q = robot.wholeBody(qc, Eigen::VectorXd());
          core::forwardKinematics(model, ws.data, q);
          if (map.self_collision) {
            t.wb.update(ws.data);
            if (t.wb.inSelfCollision()) continue;
          }
          b_valid[b] = 1;
          core::chainForwardKinematics(chain, ws.chain_data, qc);
          const core::Matrix6Xd& jac = core::chainJacobian(chain, ws.chain_data);
          const SplitFrame sf =
              splitFrame(model, ws.data, ws.chain_data, robot.rootFrame(), split_e);
          const core::Transform& s_root = sf.in_root;
          const core::Transform& s_world = sf.in_world;
          const core::Transform world_s = s_world.inverse();
          Eigen::Vector3d moment = Eigen::Vector3d::Zero();
          for (std::size_t k = 0; k < nbodies; ++k)
            if (dep_b[k])
              moment +=
                  model.bodies[k].mass * (world_s * (ws.data.body_poses[k] * model.bodies[k].com));
          b_moment[b] = moment;
          const Eigen::Matrix3d rt = s_root.rotation.transpose();
          for (int c = 0; c < kb; ++c) {
            double* out =
                &b_jac[(b * static_cast<std::size_t>(kb) + static_cast<std::size_t>(c)) * 6];
            const Eigen::Vector3d lin = rt * jac.col(split + c).head<3>();
            const Eigen::Vector3d ang = rt * jac.col(split + c).tail<3>();
            for (int r = 0; r < 3; ++r) {
              out[r] = lin[r];
              out[3 + r] = ang[r];
            }
          }
          Eigen::AlignedBox3d box;
          for (std::size_t s = 0; s < nsb; ++s) {
            const Sphere& sp = spheres_b[s];
            const Eigen::Vector3d c = world_s * (ws.data.body_poses[static_cast<size_t>(sp.body)] *
                                                 sp.in_body.translation);
            b_centers[b * nsb + s] = c;
            box.extend(c - Eigen::Vector3d::Constant(sp.radius));
            box.extend(c + Eigen::Vector3d::Constant(sp.radius));
          }
          b_box[b] = box;
        }
      });
  std::vector<std::uint32_t> valid_b;
  for (std::uint64_t b = 0; b < nb; ++b)
    if (b_valid[b]) valid_b.push_back(static_cast<std::uint32_t>(b));
  map.b_valid = valid_b.size();
  if (nb > std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("part-B grid too large (reduce the steps)");

  // ---- part A samples, each combined with every valid part-B sample
  const double total_mass = model.total_mass;
  const core::SupportPolygon& polygon = robot.supportPolygon();
  const bool keep_best = map.orientation_bin > 0.0;
  std::vector<Entry> best;  // keep_best: sorted by cell, one per cell
  std::vector<Entry> all;
  // this process's part-A samples: ia = shard_index + k * shard_count, k in [0, my_na)
  const auto shards = static_cast<std::uint64_t>(params.shard_count);
  const auto shard = static_cast<std::uint64_t>(params.shard_index);
  const std::uint64_t my_na = na > shard ? (na - shard + shards - 1) / shards : 0;
  map.shard_index = params.shard_index;
  map.shard_count = params.shard_count;
  map.a_sampled = my_na;
  map.configs_sampled = my_na * nb;
  const std::uint64_t chunk = 64;
  for (std::uint64_t begin = 0; begin < my_na; begin += chunk) {
    const std::uint64_t end = std::min(my_na, begin + chunk);
    std::vector<ASample> results(end - begin);
    tbb::parallel_for(
        tbb::blocked_range<std::uint64_t>(begin, end, 1),
        [&](const tbb::blocked_range<std::uint64_t>& range) {
          Tls& t = tls.local();
          ReachWorkspace& ws = *t.ws;
          Eigen::VectorXd qc = Eigen::VectorXd::Zero(n);
          std::vector<AElement> elements(static_cast<size_t>(split_e));
          std::vector<Eigen::Vector3d> a_centers(nsa);
          JacobianBlock jac(6, n);
          for (std::uint64_t mine = range.begin(); mine != range.end(); ++mine) {
            const std::uint64_t ia = shard + mine * shards;
            ASample& out = results[mine - begin];
            qc.setZero();
            robot.decodeA(ia, qc);
            Eigen::VectorXd q = robot.wholeBody(qc, Eigen::VectorXd());
            if (ds && !robot.closeSwingLeg(ws, q, params.swing_ik_restarts,
                                           0x9e3779b97f4a7c15ULL * (ia + 1)))
              continue;
            core::forwardKinematics(model, ws.data, q);
            if (map.self_collision) {
              t.wa.update(ws.data);
              if (t.wa.inSelfCollision()) continue;
            }
            out.valid = true;
            if (swing) {
              const Eigen::VectorXd qs = swing->gather(q);
              out.swing.assign(qs.data(), qs.data() + qs.size());
            }
            core::chainForwardKinematics(chain, ws.chain_data, qc);
            const SplitFrame sf =
                splitFrame(model, ws.data, ws.chain_data, robot.rootFrame(), split_e);
            const core::Transform& s_root = sf.in_root;
            const core::Transform& s_world = sf.in_world;
            const core::Transform world_s = s_world.inverse();
            const core::Transform root_s = s_root.inverse();
            Eigen::Vector3d moment_a = Eigen::Vector3d::Zero();
            for (std::size_t k = 0; k < nbodies; ++k)
              if (!dep_b[k])
                moment_a += model.bodies[k].mass *
                            (world_s * (ws.data.body_poses[k] * model.bodies[k].com));
            for (int e = 0; e < split_e; ++e) {
              const core::ChainElement& ce = chain.elements()[static_cast<size_t>(e)];
              const core::Transform& pose = ws.chain_data.element_poses[static_cast<size_t>(e)];
              elements[static_cast<size_t>(e)] = {root_s.rotation * pose.rotation.col(2),
                                                  root_s * pose.translation, ce.scale, ce.column,
                                                  ce.type == core::JointType::Revolute};
            }
            Eigen::AlignedBox3d a_box;
            for (std::size_t s = 0; s < nsa; ++s) {
              const Sphere& sp = spheres_a[s];
              a_centers[s] = world_s * (ws.data.body_poses[static_cast<size_t>(sp.body)] *
                                        sp.in_body.translation);
              a_box.extend(a_centers[s] - Eigen::Vector3d::Constant(sp.radius));
              a_box.extend(a_centers[s] + Eigen::Vector3d::Constant(sp.radius));
            }
            const std::uint32_t a_index =
                static_cast<std::uint32_t>(ia);  // remapped after the chunk
            for (const std::uint32_t b : valid_b) {
              const core::Transform& tb = robot.bTable(b);
              if (ds) {
                const Eigen::Vector3d com_s = (moment_a + b_moment[b]) / total_mass;
                const Eigen::Vector3d com = s_root * com_s;
                if (core::signedDistance(polygon, com.head<2>()) < map.stability_margin) continue;
              }
              if (ab_any) {
                bool check = ab_always;
                if (!check && a_box.intersects(b_box[b])) {
                  for (const auto& [x, y] : sphere_pairs) {
                    const double r = spheres_a[static_cast<size_t>(x)].radius +
                                     spheres_b[static_cast<size_t>(y)].radius + 1e-3;
                    if ((a_centers[static_cast<size_t>(x)] -
                         b_centers[b * nsb + static_cast<size_t>(y)])
                            .squaredNorm() < r * r) {
                      check = true;
                      break;
                    }
                  }
                }
                if (check) {
                  Eigen::VectorXd qfull = q;
                  Eigen::VectorXd qcb = qc;
                  robot.decodeB(b, qcb);
                  chain.scatter(qcb, qfull);
                  core::forwardKinematics(model, ws.data, qfull);
                  t.wab.update(ws.data);
                  if (t.wab.inSelfCollision()) continue;
                }
              }
              // manipulability of the whole chain, split-frame axes, reference point at the tip
              jac.setZero();
              const Eigen::Vector3d& tip_s = tb.translation;
              for (const AElement& e : elements) {
                if (e.revolute) {
                  jac.col(e.column).head<3>() += e.scale * e.z.cross(tip_s - e.p);
                  jac.col(e.column).tail<3>() += e.scale * e.z;
                } else {
                  jac.col(e.column).head<3>() += e.scale * e.z;
                }
              }
              for (int c = 0; c < kb; ++c)
                jac.col(split + c) = Eigen::Map<const core::Vector6d>(
                    &b_jac[(b * static_cast<std::size_t>(kb) + static_cast<std::size_t>(c)) * 6]);
              const double w = manipulability(jac);
              const core::Transform tip = s_root * tb;
              out.entries.push_back({cellKey(tip, map.voxel_size, map.orientation_bin), a_index, b,
                                     static_cast<float>(w)});
              ++out.valid_configs;
            }
            if (keep_best) reduceBest(out.entries);
          }
        });
    // merge in A order (deterministic whatever the thread count)
    std::vector<Entry> merged;
    for (std::uint64_t k = begin; k < end; ++k) {
      ASample& r = results[k - begin];
      const std::uint64_t ia = shard + k * shards;
      if (!r.valid) continue;
      const auto index = static_cast<std::uint32_t>(map.a_samples.size());
      map.a_samples.push_back(ia);
      map.a_swing.insert(map.a_swing.end(), r.swing.begin(), r.swing.end());
      map.configs_valid += r.valid_configs;
      for (Entry& e : r.entries) e.a = index;
      auto& target = keep_best ? merged : all;
      target.insert(target.end(), r.entries.begin(), r.entries.end());
    }
    if (keep_best && !merged.empty()) {
      reduceBest(merged);
      std::vector<Entry> next;
      next.reserve(best.size() + merged.size());
      std::size_t i = 0, j = 0;
      while (i < best.size() || j < merged.size()) {
        if (j == merged.size() || (i < best.size() && best[i].cell < merged[j].cell)) {
          next.push_back(best[i++]);
        } else if (i == best.size() || merged[j].cell < best[i].cell) {
          next.push_back(merged[j++]);
        } else {
          next.push_back(better(merged[j], best[i]) ? merged[j] : best[i]);
          ++i;
          ++j;
        }
      }
      best.swap(next);
    }
    if (params.progress) params.progress(static_cast<double>(end) / static_cast<double>(my_na));
  }
  if (!keep_best) {
    // a total order (cell, part-A sample, part-B sample): the same as the order of generation
    // within a cell, and what mergeReachabilityShards uses
    std::sort(all.begin(), all.end(), [](const Entry& x, const Entry& y) {
      if (x.cell != y.cell) return x.cell < y.cell;
      return x.a != y.a ? x.a < y.a : x.b < y.b;
    });
    best.swap(all);
  }
  map.entry_cell.reserve(best.size());
  for (const Entry& e : best) {
    map.entry_cell.push_back(e.cell);
    map.entry_a.push_back(e.a);
    map.entry_b.push_back(e.b);
    map.entry_w.push_back(e.w);
  }
  map.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return map;
}

}  // namespace mobimo::reach
