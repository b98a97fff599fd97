#pragma once
// SphereChecker: collision checks of a robot's sphere model (sphere_model.hpp) against primitive
// obstacles and itself, four configurations at a time (AVX2 when the CPU has it, else the same
// arithmetic lane by lane), and a conservative continuous edge check.
//
//   const collision::SphereChecker checker(model, collision::loadOrGenerateSphereModel(urdf),
//                                          environment);       // immutable, share freely
//   collision::SphereCheckData data(checker);                  // per-thread buffers
//   bool free = collision::isStateFree(checker, data, q);      // no allocation
//   bool edge = collision::checkEdge(checker, data, a, b - a).free;
//
// Conservative: the spheres enclose the URDF shapes (and attached objects), so a state called
// free is free for the exact shapes; a state called colliding may be free (the false-colliding
// rate of `mobimo bench collision`) and callers that need exact answers re-check it with FCL.
// Distances to obstacles are exact Euclidean distances from a sphere centre to the solid (box,
// cylinder, sphere, capsule); self-collision checks every pair of link sphere sets on different
// bodies that the sphere model neither allows nor lists as exact (those few pairs, links that
// pass within millimetres of each other by design, are the caller's to check with FCL:
// exactPairsWorld), and attached objects against every link except
// those on their own body (as CollisionWorld does).
//
// The edge check certifies a straight joint-space edge a + t delta, t in [0, 1], free between
// its samples: at a checked state every sphere pair has a gap g; no sphere centre moves by more
// than rate * dt when t changes by dt, with rate = sum_j |delta_j| L_j and L_j a bound of the
// centre's distance from joint j's axis (the chain lengths below the joint, prismatic travel
// included; 1 for prismatic joints); for self pairs only the joints that move one sphere relative
// to the other count. An interval [t0, t1] is free when g0 / rate + g1 / rate > t1 - t0 for every
// pair; otherwise its midpoint is checked, in bisection order, four midpoints per call.
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/collision/shapes.hpp>
#include <mobimo/collision/sphere_model.hpp>
#include <mobimo/core/model.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace mobimo::collision {

/// Which arithmetic evaluates the four lanes.
enum class SphereKernel {
  Scalar,  ///< plain C++, one lane after the other (any x86-64 / any CPU)
  Avx2     ///< AVX2 (4 doubles per register), compiled with -mavx2 -mfma in its own file
};
/// Avx2 when the CPU supports AVX2 and FMA (__builtin_cpu_supports), else Scalar.
SphereKernel bestSphereKernel();
/// True when `kernel` can run on this CPU.
bool sphereKernelAvailable(SphereKernel kernel);
const char* sphereKernelName(SphereKernel kernel);

/// What the robot moves among: obstacles in the world, objects attached to links.
struct SphereEnvironment {
  struct Obstacle {
    std::string name;
    PlacedShape shape;  ///< pose in the world; Box, Sphere, Cylinder or Capsule
  };
  struct Attached {
    std::string name;
    std::string link;   ///< a frame of the model
    PlacedShape shape;  ///< pose in the link frame; any shape enclosingSpheres covers
  };
  std::vector<Obstacle> obstacles;
  std::vector<Attached> attached;
};

struct SphereCheckerOptions {
  SphereKernel kernel = bestSphereKernel();
  /// [m] in clearance queries (edge checks) a link's spheres are looked at one by one only when
  /// its bounding sphere is nearer than this to an obstacle (or another link); farther, the
  /// bounding sphere's gap is used (a smaller but valid clearance).
  double descend_margin = 0.05;
  /// Edge checks give up (report "not certified") below intervals of this fraction of the edge.
  double min_interval = 1.0 / 4096;
  int max_edge_states = 4096;  ///< and after this many checked states
};

struct SphereEdgeResult {
  bool free = false;  ///< certified collision free over the whole edge (between samples too)
  /// false and not colliding: the bound could not certify the edge within min_interval /
  /// max_edge_states (the edge passes closer to something than the bound can resolve)
  bool colliding = false;   ///< a checked state's spheres collide
  int states = 0;           ///< configurations evaluated (endpoints included)
  double colliding_t = -1;  ///< the t of the colliding state, when colliding
};

/// The robot's links with FCL in which only the sphere model's exact pairs are checked (every
/// other pair allowed, no environment): the part of a state check the spheres leave to FCL.
/// Call update() and inCollision(CheckScope::Self) as usual.
CollisionWorld exactPairsWorld(const core::Model& model, const std::string& urdf_path,
                               const SphereModel& spheres);

/// Per-thread buffers of the checks (allocated once, sized by the checker).
class SphereCheckData;

/// Immutable after construction: the robot's sphere sets on its bodies, the obstacles, the
/// checked pairs and the edge-rate coefficients, in flat arrays for the kernels.
class SphereChecker {
 public:
  /// Throws std::invalid_argument naming the link or obstacle: a sphere link that is not a frame
  /// of the model, an obstacle shape other than box, sphere, cylinder or capsule (meshes and
  /// OctoMaps are not supported), an unavailable kernel.
  SphereChecker(const core::Model& model, const SphereModel& spheres,
                const SphereEnvironment& environment = {}, SphereCheckerOptions options = {});

  int nq() const { return nq_; }
  SphereKernel kernel() const { return options_.kernel; }
  const SphereCheckerOptions& options() const { return options_; }
  std::size_t numSpheres() const { return sphere_r_.size(); }
  std::size_t numObstacles() const { return obstacles_.size(); }
  std::size_t numSelfPairs() const { return self_pairs_.size(); }
  /// The same checker with another kernel (for tests and benchmarks).
  SphereChecker withKernel(SphereKernel kernel) const;

  // ---- flat data for the kernels (src/collision/sphere_kernel.hpp) ------------------------
  struct BodyData {
    int parent = -1, variable = -1;
    bool prismatic = false;
    double multiplier = 1, offset = 0;
    std::array<double, 9> rotation{};  ///< placement, row-major
    std::array<double, 3> translation{};
  };
  struct Group {  ///< the spheres of one link or attached object
    std::string name;
    int body = 0;
    int begin = 0, end = 0;                  ///< sphere index range
    int cluster_begin = 0, cluster_end = 0;  ///< cluster index range
    std::array<double, 3> centre{};          ///< bounding sphere in the body frame
    double radius = 0;
  };
  /// About sqrt(n) neighbouring spheres of a group under one bounding sphere: a big link (the
  /// omniRob's base box) is looked at cluster by cluster, not sphere by sphere.
  struct Cluster {
    int group = 0;
    int begin = 0, end = 0;          ///< sphere index range
    std::array<double, 3> centre{};  ///< bounding sphere in the body frame
    double radius = 0;
  };
  enum class ObstacleKind : int { Point, Segment, Box, Cylinder };
  struct ObstacleData {  ///< a solid = the points within `inflate` of a core shape
    std::string name;
    ObstacleKind kind = ObstacleKind::Point;
    std::array<double, 9> world_to_local{};  ///< row-major rotation (transpose of the pose's)
    std::array<double, 3> origin{};          ///< world
    std::array<double, 3> half{};  ///< box half sizes; cylinder (radius, 0, half length); segment
                                   ///< (0, 0, half length)
    double inflate = 0;            ///< sphere and capsule radius
  };
  const std::vector<BodyData>& bodies() const { return bodies_; }
  const std::vector<Group>& groups() const { return groups_; }
  const std::vector<Cluster>& clusters() const { return clusters_; }
  const std::vector<ObstacleData>& obstacles() const { return obstacles_; }
  const std::vector<std::array<int, 2>>& selfPairs() const { return self_pairs_; }
  const std::vector<double>& sphereX() const { return sphere_x_; }
  const std::vector<double>& sphereY() const { return sphere_y_; }
  const std::vector<double>& sphereZ() const { return sphere_z_; }
  const std::vector<double>& sphereR() const { return sphere_r_; }
  /// Rate coefficients, row-major (group or self pair) x nq: rate = sum_v coef[v] |delta_v|.
  const std::vector<double>& groupRateCoefficients() const { return group_rate_; }
  const std::vector<double>& pairRateCoefficients() const { return pair_rate_; }

 private:
  int nq_ = 0;
  SphereCheckerOptions options_;
  std::vector<BodyData> bodies_;
  std::vector<Group> groups_;
  std::vector<Cluster> clusters_;
  std::vector<ObstacleData> obstacles_;
  std::vector<std::array<int, 2>> self_pairs_;
  std::vector<double> sphere_x_, sphere_y_, sphere_z_, sphere_r_;  ///< body frame
  std::vector<double> group_rate_, pair_rate_;
};

class SphereCheckData {
 public:
  explicit SphereCheckData(const SphereChecker& checker);

  // buffers (lane-major: value * 4 + lane)
  std::vector<double> q;                    ///< nq x 4
  std::vector<double> body_pose;            ///< bodies x 12 x 4 (rotation row-major, translation)
  std::vector<double> group_centre;         ///< groups x 3 x 4, world
  std::vector<double> cluster_centre;       ///< clusters x 3 x 4, world (per group on demand)
  std::vector<double> sphere_centre;        ///< spheres x 3 x 4, world (per cluster on demand)
  std::vector<std::uint8_t> sphere_ready;   ///< per cluster: sphere_centre filled this call
  std::vector<std::uint8_t> cluster_ready;  ///< per group: cluster_centre filled this call
  std::vector<double> group_inv_rate, pair_inv_rate;  ///< edge checks: 1 / rate (per unit t)
  struct Interval {
    double t0, t1, tau0, tau1;
  };
  std::vector<Interval> queue;  ///< edge check work list
};

/// Evaluate up to four configurations (columns of `q`, nq x k, 1 <= k <= 4): free[i] is true
/// when the spheres of configuration i touch nothing. Allocates nothing.
void checkStates(const SphereChecker& checker, SphereCheckData& data,
                 const Eigen::Ref<const Eigen::MatrixXd>& q, std::array<bool, 4>& free);
/// One configuration (dim nq).
bool isStateFree(const SphereChecker& checker, SphereCheckData& data,
                 const Eigen::Ref<const Eigen::VectorXd>& q);
/// Smallest gap [m] between a sphere and an obstacle or two checked spheres at q (negative when
/// they overlap; +infinity when nothing is checked); every sphere looked at (no bounding
/// shortcut), for tests and reports.
double stateClearance(const SphereChecker& checker, SphereCheckData& data,
                      const Eigen::Ref<const Eigen::VectorXd>& q);
/// Conservative check of the straight edge a + t delta, t in [0, 1] (dim nq each; the caller
/// gives delta with the short way round for wrapping joints). Allocates nothing once the work
/// list has grown to its largest size.
SphereEdgeResult checkEdge(const SphereChecker& checker, SphereCheckData& data,
                           const Eigen::Ref<const Eigen::VectorXd>& a,
                           const Eigen::Ref<const Eigen::VectorXd>& delta);

}  // namespace mobimo::collision
