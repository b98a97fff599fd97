// SphereChecker: flat data for the sphere kernels, the run-time kernel choice, the edge check.
#include <mobimo/collision/sphere_checker.hpp>

#include "sphere_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mobimo::collision {

namespace {

detail::SphereKernelFunction kernelFunction(SphereKernel kernel) {
  return kernel == SphereKernel::Avx2 ? &detail::sphereKernelAvx2 : &detail::sphereKernelScalar;
}

std::array<double, 9> rowMajor(const Eigen::Matrix3d& m) {
  std::array<double, 9> out{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out[static_cast<std::size_t>(3 * i + j)] = m(i, j);
  return out;
}

/// Largest |joint value| a prismatic variable reaches (infinite without limits).
double prismaticTravel(const core::Model& model, const core::Body& body) {
  const double lo = model.lower_limits[body.variable], hi = model.upper_limits[body.variable];
  return std::abs(body.multiplier) * std::max(std::abs(lo), std::abs(hi)) + std::abs(body.offset);
}

/// Upper bound of the distance between body j's origin and body k's origin, j an ancestor of
/// k, whatever the joint values: the link offsets and prismatic travel from k up to j.
double chainLength(const core::Model& model, int j, int k) {
  double length = 0;
  for (int m = k; m != j; m = model.bodies[static_cast<std::size_t>(m)].parent) {
    const core::Body& body = model.bodies[static_cast<std::size_t>(m)];
    length += body.placement.translation.norm();
    if (body.type == core::JointType::Prismatic && body.variable >= 0)
      length += prismaticTravel(model, body);
  }
  return length;
}

void fillLane(SphereCheckData& data, int nq, int lane, const double* q) {
  for (int v = 0; v < nq; ++v) data.q[static_cast<std::size_t>(4 * v + lane)] = q[v];
}

}  // namespace

bool sphereKernelAvailable(SphereKernel kernel) {
  if (kernel == SphereKernel::Scalar) return true;
#if defined(__x86_64__) || defined(__i386__)
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

SphereKernel bestSphereKernel() {
  return sphereKernelAvailable(SphereKernel::Avx2) ? SphereKernel::Avx2 : SphereKernel::Scalar;
}

const char* sphereKernelName(SphereKernel kernel) {
  return kernel == SphereKernel::Avx2 ? "avx2" : "scalar";
}

SphereChecker::SphereChecker(const core::Model& model, const SphereModel& spheres,
                             const SphereEnvironment& environment, SphereCheckerOptions options)
    : nq_(model.nq), options_(options) {
  if (!sphereKernelAvailable(options_.kernel))
    throw std::invalid_argument(std::string("sphere checker: the ") +
                                sphereKernelName(options_.kernel) +
                                " kernel does not run on this CPU");
  if (!(options_.min_interval > 0) || options_.max_edge_states < 2 ||
      !(options_.descend_margin >= 0))
    throw std::invalid_argument(
        "sphere checker: min_interval and descend_margin must be positive, max_edge_states >= 2");
  for (const core::Body& body : model.bodies) {
    BodyData b;
    b.parent = body.parent;
    b.variable = body.variable;
    b.prismatic = body.type == core::JointType::Prismatic;
    b.multiplier = body.multiplier;
    b.offset = body.offset;
    b.rotation = rowMajor(body.placement.rotation);
    for (int k = 0; k < 3; ++k)
      b.translation[static_cast<std::size_t>(k)] = body.placement.translation[k];
    bodies_.push_back(b);
  }
  // sphere groups in body frames: links of the sphere model, then attached objects
  const auto addGroup = [&](const std::string& name, std::string_view link,
                            const std::vector<LinkSphere>& in_link, bool transform) {
    const std::optional<int> frame = model.findFrame(link);
    if (!frame)
      throw std::invalid_argument("sphere checker: link '" + std::string(link) + "' of '" + name +
                                  "' is not a link of the robot '" + model.name + "'");
    const core::Frame& f = model.frames[static_cast<std::size_t>(*frame)];
    Group g;
    g.name = name;
    g.body = f.body;
    g.begin = static_cast<int>(sphere_r_.size());
    std::vector<LinkSphere> in_body;
    for (const LinkSphere& s : in_link)
      in_body.push_back({transform ? f.placement * s.centre : s.centre, s.radius});
    if (in_body.empty()) return;
    // clusters: split along the longest extent of the centres until about sqrt(n) per cluster
    const std::size_t leaf =
        std::max<std::size_t>(4, static_cast<std::size_t>(std::ceil(std::sqrt(in_body.size()))));
    std::vector<std::pair<std::size_t, std::size_t>> ranges, work = {{0, in_body.size()}};
    while (!work.empty()) {
      const auto [b, e] = work.back();
      work.pop_back();
      if (e - b <= leaf) {
        ranges.emplace_back(b, e);
        continue;
      }
      Eigen::Vector3d lo = in_body[b].centre, hi = lo;
      for (std::size_t i = b; i < e; ++i)
        lo = lo.cwiseMin(in_body[i].centre), hi = hi.cwiseMax(in_body[i].centre);
      int axis = 0;
      (hi - lo).maxCoeff(&axis);
      const auto mid = static_cast<std::ptrdiff_t>((b + e) / 2);
      std::nth_element(in_body.begin() + static_cast<std::ptrdiff_t>(b), in_body.begin() + mid,
                       in_body.begin() + static_cast<std::ptrdiff_t>(e),
                       [axis](const LinkSphere& x, const LinkSphere& y) {
                         return x.centre[axis] < y.centre[axis];
                       });
      work.emplace_back(static_cast<std::size_t>(mid), e);
      work.emplace_back(b, static_cast<std::size_t>(mid));
    }
    std::sort(ranges.begin(), ranges.end());
    const auto bound = [](const std::vector<LinkSphere>& set, std::size_t b, std::size_t e,
                          std::array<double, 3>& centre_out, double& radius_out) {
      Eigen::Vector3d lo = set[b].centre, hi = lo;
      for (std::size_t i = b; i < e; ++i)
        lo = lo.cwiseMin(set[i].centre), hi = hi.cwiseMax(set[i].centre);
      const Eigen::Vector3d centre = 0.5 * (lo + hi);
      double radius = 0;
      for (std::size_t i = b; i < e; ++i)
        radius = std::max(radius, (set[i].centre - centre).norm() + set[i].radius);
      for (int k = 0; k < 3; ++k) centre_out[static_cast<std::size_t>(k)] = centre[k];
      radius_out = radius + 1e-9;  // rounding of the norms above
    };
    g.cluster_begin = static_cast<int>(clusters_.size());
    for (const auto& [b, e] : ranges) {
      Cluster c;
      c.group = static_cast<int>(groups_.size());
      c.begin = static_cast<int>(sphere_r_.size() + b),
      c.end = static_cast<int>(sphere_r_.size() + e);
      bound(in_body, b, e, c.centre, c.radius);
      clusters_.push_back(c);
    }
    g.cluster_end = static_cast<int>(clusters_.size());
    for (const LinkSphere& s : in_body) {
      sphere_x_.push_back(s.centre.x()), sphere_y_.push_back(s.centre.y());
      sphere_z_.push_back(s.centre.z()), sphere_r_.push_back(s.radius);
    }
    g.end = static_cast<int>(sphere_r_.size());
    bound(in_body, 0, in_body.size(), g.centre, g.radius);
    groups_.push_back(g);
  };
  for (const LinkSpheres& l : spheres.links) addGroup(l.link, l.link, l.spheres, true);
  const std::size_t num_link_groups = groups_.size();
  for (const SphereEnvironment::Attached& a : environment.attached) {
    const std::optional<int> frame = model.findFrame(a.link);
    if (!frame)
      throw std::invalid_argument("sphere checker: attached object '" + a.name + "': link '" +
                                  a.link + "' is not a link of the robot");
    const core::Transform in_body =
        model.frames[static_cast<std::size_t>(*frame)].placement * a.shape.pose;
    addGroup(a.name, a.link, enclosingSpheres(a.shape.shape, in_body, spheres.options), false);
  }
  // obstacles
  for (const SphereEnvironment::Obstacle& o : environment.obstacles) {
    ObstacleData d;
    d.name = o.name;
    d.world_to_local = rowMajor(o.shape.pose.rotation.transpose());
    for (int k = 0; k < 3; ++k) d.origin[static_cast<std::size_t>(k)] = o.shape.pose.translation[k];
    if (const auto* b = std::get_if<Box>(&o.shape.shape)) {
      d.kind = ObstacleKind::Box;
      for (int k = 0; k < 3; ++k) d.half[static_cast<std::size_t>(k)] = 0.5 * b->size[k];
    } else if (const auto* s = std::get_if<Sphere>(&o.shape.shape)) {
      d.kind = ObstacleKind::Point;
      d.inflate = s->radius;
    } else if (const auto* c = std::get_if<Cylinder>(&o.shape.shape)) {
      d.kind = ObstacleKind::Cylinder;
      d.half = {c->radius, 0.0, 0.5 * c->length};
    } else if (const auto* p = std::get_if<Capsule>(&o.shape.shape)) {
      d.kind = ObstacleKind::Segment;
      d.half = {0.0, 0.0, 0.5 * p->length};
      d.inflate = p->radius;
    } else {
      throw std::invalid_argument("sphere checker: obstacle '" + o.name + "' is a " +
                                  shapeKind(o.shape.shape) +
                                  " (only box, sphere, cylinder and capsule obstacles)");
    }
    obstacles_.push_back(d);
  }
  // checked self pairs: different bodies, not allowed by the sphere model (link pairs)
  const auto allowed = [&](const std::string& a, const std::string& b) {
    for (const auto& [x, y] : spheres.allowed_pairs)
      if ((x == a && y == b) || (x == b && y == a)) return true;
    for (const auto& [x, y] : spheres.exact_pairs)  // the caller's, with FCL
      if ((x == a && y == b) || (x == b && y == a)) return true;
    return false;
  };
  for (std::size_t a = 0; a < groups_.size(); ++a)
    for (std::size_t b = a + 1; b < groups_.size(); ++b) {
      if (groups_[a].body == groups_[b].body) continue;
      if (b < num_link_groups && allowed(groups_[a].name, groups_[b].name)) continue;
      self_pairs_.push_back({static_cast<int>(a), static_cast<int>(b)});
    }
  // edge-rate coefficients (see the header): per group against the world, per self pair
  // relative, summed over the joints that move one side only
  const auto nq = static_cast<std::size_t>(nq_);
  std::vector<double> max_centre(groups_.size(), 0.0);
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    const Group& group = groups_[g];
    double m = Eigen::Vector3d(group.centre[0], group.centre[1], group.centre[2]).norm();
    for (int c = group.cluster_begin; c < group.cluster_end; ++c) {
      const auto& cc = clusters_[static_cast<std::size_t>(c)].centre;
      m = std::max(m, Eigen::Vector3d(cc[0], cc[1], cc[2]).norm());
    }
    for (int s = group.begin; s < group.end; ++s) {
      const auto i = static_cast<std::size_t>(s);
      m = std::max(m, Eigen::Vector3d(sphere_x_[i], sphere_y_[i], sphere_z_[i]).norm());
    }
    max_centre[g] = m;
  }
  const auto addJoint = [&](double* coef, std::size_t g, int j) {
    const core::Body& joint = model.bodies[static_cast<std::size_t>(j)];
    const auto v = static_cast<std::size_t>(joint.variable);
    if (joint.type == core::JointType::Prismatic)
      coef[v] += std::abs(joint.multiplier);
    else
      coef[v] +=
          std::abs(joint.multiplier) * (chainLength(model, j, groups_[g].body) + max_centre[g]);
  };
  group_rate_.assign(groups_.size() * nq, 0.0);
  for (std::size_t g = 0; g < groups_.size(); ++g)
    for (int j = 1; j < static_cast<int>(model.bodies.size()); ++j)
      if (model.bodies[static_cast<std::size_t>(j)].variable >= 0 &&
          model.isAncestor(j, groups_[g].body))
        addJoint(group_rate_.data() + g * nq, g, j);
  pair_rate_.assign(self_pairs_.size() * nq, 0.0);
  for (std::size_t p = 0; p < self_pairs_.size(); ++p) {
    const auto a = static_cast<std::size_t>(self_pairs_[p][0]);
    const auto b = static_cast<std::size_t>(self_pairs_[p][1]);
    for (int j = 1; j < static_cast<int>(model.bodies.size()); ++j) {
      if (model.bodies[static_cast<std::size_t>(j)].variable < 0) continue;
      const bool moves_a = model.isAncestor(j, groups_[a].body);
      const bool moves_b = model.isAncestor(j, groups_[b].body);
      if (moves_a && !moves_b) addJoint(pair_rate_.data() + p * nq, a, j);
      if (moves_b && !moves_a) addJoint(pair_rate_.data() + p * nq, b, j);
    }
  }
}

CollisionWorld exactPairsWorld(const core::Model& model, const std::string& urdf_path,
                               const SphereModel& spheres) {
  CollisionWorld world = CollisionWorld::fromUrdfFile(model, urdf_path);
  const std::vector<std::string> links = world.linkNames();
  const auto exact = [&](const std::string& a, const std::string& b) {
    for (const auto& [x, y] : spheres.exact_pairs)
      if ((x == a && y == b) || (x == b && y == a)) return true;
    return false;
  };
  for (std::size_t i = 0; i < links.size(); ++i)
    for (std::size_t j = i + 1; j < links.size(); ++j)
      if (!exact(links[i], links[j])) world.allowCollision(links[i], links[j]);
  return world;
}

SphereChecker SphereChecker::withKernel(SphereKernel kernel) const {
  if (!sphereKernelAvailable(kernel))
    throw std::invalid_argument(std::string("sphere checker: the ") + sphereKernelName(kernel) +
                                " kernel does not run on this CPU");
  SphereChecker copy = *this;
  copy.options_.kernel = kernel;
  return copy;
}

SphereCheckData::SphereCheckData(const SphereChecker& checker)
    : q(static_cast<std::size_t>(4 * checker.nq()), 0.0),
      body_pose(48 * checker.bodies().size(), 0.0),
      group_centre(12 * checker.groups().size(), 0.0),
      cluster_centre(12 * checker.clusters().size(), 0.0),
      sphere_centre(12 * checker.numSpheres(), 0.0),
      sphere_ready(checker.clusters().size(), 0),
      cluster_ready(checker.groups().size(), 0),
      group_inv_rate(checker.groups().size(), 1.0),
      pair_inv_rate(checker.numSelfPairs(), 1.0) {
  queue.reserve(static_cast<std::size_t>(2 * checker.options().max_edge_states + 8));
}

void checkStates(const SphereChecker& checker, SphereCheckData& data,
                 const Eigen::Ref<const Eigen::MatrixXd>& q, std::array<bool, 4>& free) {
  const int k = static_cast<int>(q.cols());
  if (q.rows() != checker.nq() || k < 1 || k > 4)
    throw std::invalid_argument("sphere checker: checkStates needs nq x 1..4 configurations");
  for (int lane = 0; lane < 4; ++lane) {
    const int col = lane < k ? lane : 0;
    for (int v = 0; v < checker.nq(); ++v)
      data.q[static_cast<std::size_t>(4 * v + lane)] = q(v, col);
  }
  double out[4];
  kernelFunction(checker.kernel())(checker, data, 0, out);
  for (int lane = 0; lane < 4; ++lane) free[static_cast<std::size_t>(lane)] = out[lane] > 0;
}

namespace {
// One configuration in all four lanes; `mode` as the kernel takes it (0: free, 2: clearance).
double checkOneState(const SphereChecker& checker, SphereCheckData& data,
                     const Eigen::Ref<const Eigen::VectorXd>& q, int mode) {
  if (q.size() != checker.nq())
    throw std::invalid_argument("sphere checker: a configuration needs " +
                                std::to_string(checker.nq()) + " values");
  for (int lane = 0; lane < 4; ++lane) fillLane(data, checker.nq(), lane, q.data());
  double out[4];
  kernelFunction(checker.kernel())(checker, data, mode, out);
  return out[0];
}
}  // namespace

bool isStateFree(const SphereChecker& checker, SphereCheckData& data,
                 const Eigen::Ref<const Eigen::VectorXd>& q) {
  return checkOneState(checker, data, q, 0) > 0;
}

double stateClearance(const SphereChecker& checker, SphereCheckData& data,
                      const Eigen::Ref<const Eigen::VectorXd>& q) {
  return checkOneState(checker, data, q, 2);
}

SphereEdgeResult checkEdge(const SphereChecker& checker, SphereCheckData& data,
                           const Eigen::Ref<const Eigen::VectorXd>& a,
                           const Eigen::Ref<const Eigen::VectorXd>& delta) {
  const int nq = checker.nq();
  if (a.size() != nq || delta.size() != nq)
    throw std::invalid_argument("sphere checker: an edge needs two vectors of " +
                                std::to_string(nq) + " values");
  const auto kernel = kernelFunction(checker.kernel());
  const auto invRate = [&](const double* coef) {
    double rate = 0;
    for (int v = 0; v < nq; ++v) rate += coef[v] * std::abs(delta[v]);
    return rate > 0 ? 1.0 / rate : 1e300;
  };
  const auto unq = static_cast<std::size_t>(nq);
  for (std::size_t g = 0; g < data.group_inv_rate.size(); ++g)
    data.group_inv_rate[g] = invRate(checker.groupRateCoefficients().data() + g * unq);
  for (std::size_t p = 0; p < data.pair_inv_rate.size(); ++p)
    data.pair_inv_rate[p] = invRate(checker.pairRateCoefficients().data() + p * unq);
  const auto setLane = [&](int lane, double t) {
    for (int v = 0; v < nq; ++v)
      data.q[static_cast<std::size_t>(4 * v + lane)] = a[v] + t * delta[v];
  };
  SphereEdgeResult result;
  double tau[4];
  setLane(0, 0.0), setLane(1, 1.0), setLane(2, 0.0), setLane(3, 0.0);
  kernel(checker, data, 1, tau);
  result.states = 2;
  if (!(tau[0] > 0) || !(tau[1] > 0)) {
    result.colliding = true;
    result.colliding_t = !(tau[0] > 0) ? 0.0 : 1.0;
    return result;
  }
  data.queue.clear();
  if (!(tau[0] + tau[1] > 1.0)) data.queue.push_back({0.0, 1.0, tau[0], tau[1]});
  const double min_half = 0.5 * checker.options().min_interval;
  for (std::size_t head = 0; head < data.queue.size();) {
    const std::size_t k = std::min<std::size_t>(4, data.queue.size() - head);
    for (std::size_t i = 0; i < 4; ++i) {
      const SphereCheckData::Interval& in = data.queue[head + (i < k ? i : 0)];
      setLane(static_cast<int>(i), 0.5 * (in.t0 + in.t1));
    }
    kernel(checker, data, 1, tau);
    result.states += static_cast<int>(k);
    for (std::size_t i = 0; i < k; ++i)
      if (!(tau[i] > 0)) {
        const SphereCheckData::Interval& in = data.queue[head + i];
        result.colliding = true;
        result.colliding_t = 0.5 * (in.t0 + in.t1);
        return result;
      }
    for (std::size_t i = 0; i < k; ++i) {
      const SphereCheckData::Interval in = data.queue[head + i];
      const double mid = 0.5 * (in.t0 + in.t1), half = mid - in.t0;
      if (half < min_half) return result;  // not certified
      if (!(in.tau0 + tau[i] > half)) data.queue.push_back({in.t0, mid, in.tau0, tau[i]});
      if (!(tau[i] + in.tau1 > half)) data.queue.push_back({mid, in.t1, tau[i], in.tau1});
    }
    head += k;
    if (result.states >= checker.options().max_edge_states) return result;
  }
  result.free = true;
  return result;
}

}  // namespace mobimo::collision
