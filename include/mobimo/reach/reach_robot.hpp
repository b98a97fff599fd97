#pragma once
// ReachRobot: the kinematic side of a reachability map, rebuilt from the map itself (the map
// carries its URDF and SRDF): model, sampled chain, swing-leg chain, the per-part tables and the
// checks a whole-body configuration must pass (swing-leg closure, static stability,
// self-collision, optional scene collision). Shared by the build, the inversion and the queries.
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/core/chain.hpp>
#include <mobimo/core/ik.hpp>
#include <mobimo/core/stability.hpp>
#include <mobimo/reach/reachability_map.hpp>

#include <memory>
#include <optional>

namespace mobimo::reach {

struct ReachWorkspace;

class ReachRobot {
 public:
  /// Model from map.urdf_text, chains and tables for the map's parameters. Throws
  /// std::invalid_argument when the map does not fit its own robot (corrupt or mismatched).
  explicit ReachRobot(const ReachabilityMap& map);
  ~ReachRobot();
  ReachRobot(const ReachRobot&) = delete;
  ReachRobot& operator=(const ReachRobot&) = delete;

  const ReachabilityMap& map() const { return map_; }
  const core::Model& model() const { return model_; }
  const core::Chain& chain() const { return *chain_; }
  /// Swing-leg chain (double support), or nullptr.
  const core::Chain* swingChain() const { return swing_chain_.get(); }
  /// Collision world of the robot (copy it per thread); add scene obstacles here.
  collision::CollisionWorld& world() { return *world_; }
  const collision::CollisionWorld& world() const { return *world_; }

  /// Chain joint values (dim n) of a part-A sample and a part-B grid sample.
  Eigen::VectorXd chainValues(std::uint64_t a_linear, std::uint64_t b_linear) const;
  /// Tip pose in the root frame of entry e (from the per-part tables).
  core::Transform tipInRoot(std::size_t e) const;
  /// Whole-body configuration (dim model.nq) of entry e: chain values, swing leg, the other
  /// joints at 0 clamped into their limits, base joints at 0.
  Eigen::VectorXd wholeBody(std::size_t e) const;
  /// Whole-body configuration from chain values (dim n) and swing values (dim ns or empty).
  Eigen::VectorXd wholeBody(const Eigen::VectorXd& chain_q, const Eigen::VectorXd& swing_q) const;

  /// World pose of the model root for the stance frame placed at `stance_world`, given the
  /// whole-body configuration q (dim nq).
  core::Transform modelRootInWorld(const Eigen::VectorXd& q,
                                   const core::Transform& stance_world) const;
  /// Base joints (prismatic/revolute joints between the model root and the stance frame that
  /// are not chain or swing joints, e.g. base_x, base_y, base_theta of a mobile base): set them
  /// in q (dim nq) so that the stance frame lands at `stance_world` (x, y, yaw). Returns false
  /// when the model has no such joints (the robot is then placed by modelRootInWorld).
  bool placeBase(Eigen::VectorXd& q, const core::Transform& stance_world) const;

  /// Result of checking a whole-body candidate.
  struct CheckResult {
    bool valid = false;
    Eigen::VectorXd q;  ///< dim nq: whole-body configuration (swing leg closed)
    double position_error_m = 0.0, orientation_error_rad = 0.0;  ///< tip vs target
    const char* reason = "";  ///< why it failed: "ik", "swing", "stability", "collision"
  };
  /// Reach `target` (tip pose in the root frame) from the whole-body `seed` (dim nq) by exact IK
  /// (`restarts` random restarts); in double support the swing-sole closure is solved together
  /// with the tip task (the feet do not move). Then stability, self-collision and scene
  /// collision with the robot placed at `stance_world`. Thread-safe with one workspace each.
  CheckResult reachTarget(ReachWorkspace& ws, const core::Transform& target,
                          const Eigen::VectorXd& seed, int restarts,
                          const core::Transform& stance_world, bool scene) const;
  /// Checks only (no IK on the chain): swing closure, stability, self and scene collision for
  /// chain values (dim n) with the stance at `stance_world`.
  CheckResult checkChain(ReachWorkspace& ws, const Eigen::VectorXd& chain_q,
                         const Eigen::VectorXd* swing_seed, const core::Transform& stance_world,
                         bool scene) const;

  std::unique_ptr<ReachWorkspace> makeWorkspace() const;

  /// (Re)compute the per-part tables from the map's grids and part-A samples.
  void buildTables();
  /// Close the swing leg for the whole-body q (dim nq, chain values set): solves the swing IK
  /// from `seed` (dim ns, or the current values in q) and writes it into q. False when no
  /// solution within 1e-4 m / 1e-3 rad.
  bool closeSwingLeg(ReachWorkspace& ws, Eigen::VectorXd& q, int restarts,
                     std::uint64_t ik_seed) const;
  /// Static stability of the whole-body q (double support polygon, map margin); true in arm mode.
  bool isStable(ReachWorkspace& ws, const Eigen::VectorXd& q) const;

  int splitElements() const { return split_elements_; }
  const core::SupportPolygon& supportPolygon() const { return polygon_; }
  const Eigen::VectorXd& restConfiguration() const { return rest_q_; }
  int rootFrame() const { return root_frame_; }
  const core::Transform& aTable(std::size_t a) const { return a_tables_[a]; }
  const core::Transform& bTable(std::size_t b) const { return b_tables_[b]; }
  /// Mixed-radix decoding of a part-A / part-B linear grid index into chain values.
  void decodeA(std::uint64_t linear, Eigen::VectorXd& chain_q) const;
  void decodeB(std::uint64_t linear, Eigen::VectorXd& chain_q) const;
  std::uint64_t sizeA() const;
  std::uint64_t sizeB() const;
  /// Derived chain setup written back into a map under construction (joint names, split,
  /// stance frame and pose, swing joints, locked joints).
  void describe(ReachabilityMap& map) const;

 private:
  friend struct ReachWorkspace;
  int split_ = 0, split_elements_ = 0;
  std::string stance_name_, swing_root_name_;
  std::vector<std::string> locked_;
  core::Transform stance_in_root_;
  const ReachabilityMap& map_;
  core::Model model_;
  std::unique_ptr<core::Chain> chain_, swing_chain_, base_chain_, loop_chain_;
  std::unique_ptr<collision::CollisionWorld> world_;
  std::vector<core::Sole> soles_;
  core::SupportPolygon polygon_;  ///< double support polygon in the root frame
  Eigen::VectorXd rest_q_;        ///< dim nq: the joints the map does not move
  int stance_frame_ = 0, root_frame_ = 0, swing_root_frame_ = 0;
  std::vector<std::uint64_t> a_radix_, b_radix_;
  std::vector<core::Transform> a_tables_;  ///< dim na: split frame S in the root frame
  std::vector<core::Transform> b_tables_;  ///< dim |B grid|: tip in the split frame S
};

/// Per-thread buffers of a ReachRobot (one per thread; the collision world is a copy).
struct ReachWorkspace {
  explicit ReachWorkspace(const ReachRobot& robot);
  core::Data data;
  core::ChainData chain_data;
  core::IkWorkspace chain_ik;
  std::unique_ptr<core::ChainData> swing_data, base_data;
  std::unique_ptr<core::IkWorkspace> swing_ik, base_ik;
  collision::CollisionWorld world;
  std::vector<core::Transform> body_poses;  ///< dim bodies: scratch for world placement
};

}  // namespace mobimo::reach
