#pragma once
// Real-time whole-body imitation (seed Chapter 2): for every motion-capture frame a statically
// stable robot configuration.
//
// Per frame: posture extraction (posture.hpp) -> posture mapping (mapping.hpp, Eqs. 2.3-2.6) ->
// post-processing of the targets (section 2.5: end-effector separation, speed limit of
// non-support end-effectors, swing foot kept above the ground) -> DLS IK with joint-limit
// weighting (30 iterations per arm, 5 per leg; core/ik.hpp) -> stabilization (stabilization.hpp:
// offset control, support FSM, foot retargeting, 5-D foot IK to 1 mm / 0.033 rad) -> an
// independent static-stability check (checkSupportStability). A frame that fails the check is
// stabilized again from the last stable legs (ImitationParams::retry_unstable) and, if it still
// fails, replaced by the last stable configuration (counted in FrameResult::held).
//
// Robot frames: all four chains start at the same trunk frame; the ground is the plane of the
// support sole(s), so the trunk's tilt in the world follows from the feet.
//
// Lifecycle: construct (robot, config, params) -> start(metadata) (T-pose calibration) ->
// process(frame) per frame. One pipeline per thread; process() allocates nothing.
#include <mobimo/core/data.hpp>
#include <mobimo/core/ik.hpp>
#include <mobimo/core/semantic.hpp>
#include <mobimo/core/stability.hpp>
#include <mobimo/core/tip_seed_table.hpp>
#include <mobimo/imitation/imitation_config.hpp>
#include <mobimo/imitation/mapping.hpp>
#include <mobimo/imitation/posture.hpp>
#include <mobimo/imitation/stabilization.hpp>

#include <array>
#include <optional>
#include <utility>
#include <vector>

namespace mobimo::imitation {

/// Parameters with the seed's values (docs/algorithms.md §1) as defaults.
struct ImitationParams {
  core::DlsParams arm_ik = core::DlsParams::arm();              ///< 30 fixed iterations
  core::DlsParams leg_ik = core::DlsParams::leg();              ///< 5 fixed iterations (mapping)
  core::DlsParams foot_ik = core::DlsParams::toTolerance(200);  ///< 1 mm / 0.033 rad
  /// Improvement (false = faithful): solve the 5-D foot tasks of the stabilization with the
  /// Levenberg-Marquardt solver (core::solveExact, no restarts) instead of DLS; it converges in a
  /// few iterations near the joint limits where lambda = 0.3 DLS crawls.
  bool exact_foot_ik = true;
  core::ExactIkParams exact_foot = [] {
    core::ExactIkParams p;
    p.position_tolerance = 1e-4;
    p.orientation_tolerance = 1e-3;
    p.max_iterations = 30;
    p.max_restarts = 0;
    return p;
  }();
  /// Improvement (false = faithful): when the 30 DLS iterations of an arm leave more than
  /// `exact_arm_threshold` to its target (slow convergence near joint limits, unreachable
  /// targets), finish with Levenberg-Marquardt from the DLS result; it ends at the nearest
  /// reachable point where DLS with lambda = 0.3 stops short.
  bool exact_arm_ik = true;
  double exact_arm_threshold = 1e-3;  ///< [m]
  /// Option (default off): when an arm's local IK (DLS, then LM, both from the previous
  /// frame's configuration) leaves more than `branch_threshold` to its target, LM also starts
  /// from the `branch_seed_count` grid seeds whose tips lie nearest to the target
  /// (core::TipSeedTable, `branch_seed_samples` values per joint), and the arm takes that answer
  /// when it is at least `branch_gain` closer. A local solve stays in its branch: on the CMU walk
  /// the right arm hangs at its shoulder-pitch limit while the hand target rises beside the
  /// shoulder (hands 1.51 cm against a certified joint-limit floor of 1.44; with the seeds 1.48).
  /// Off by default because the switch to the other branch is a jump in joint space (up to 60
  /// times a joint's URDF velocity limit in one frame); with `limit_arm_joint_speed` the switch
  /// takes several frames instead (docs/imitation.md has the numbers).
  bool arm_branch_seeds = false;
  int branch_seed_samples = 6;      ///< grid values per arm joint (6^5 seeds for the NAO arm)
  int branch_seed_count = 3;        ///< seeds tried per arm and frame, 1..64
  double branch_threshold = 0.005;  ///< [m] local error above which the seeds are tried
  double branch_gain = 0.002;       ///< [m] the seeded answer must be this much closer
  /// Option (default off): every arm joint moves per frame at most by its URDF velocity limit
  /// times dt (times `arm_joint_speed_scale`), from the second frame after start() on. The IK
  /// answers of two frames can lie far apart in joint space (a new branch, the nearest reachable
  /// point of a target outside the workspace jumping along its boundary), and a servo cannot
  /// follow such a step; the hands then lag the mapped targets. Applied before the
  /// stabilization, which balances the arms as they are.
  bool limit_arm_joint_speed = false;
  double arm_joint_speed_scale = 1.0;
  core::ExactIkParams exact_arm = [] {
    core::ExactIkParams p;
    p.position_tolerance = 1e-4;
    p.max_iterations = 30;
    p.max_restarts = 0;
    return p;
  }();
  /// Improvement (false = faithful): clamp every mapped target radially into its limb's
  /// reachable shell (distance from the shoulder / hip between the shortest and the longest
  /// reach over the joint ranges; legs stop `leg_reach_margin` short of the longest reach, which
  /// keeps the knee off its stretched singularity) before post-processing and IK.
  /// The errors are still reported against the mapped targets (FrameResult::error) and also
  /// against the clamped ones (FrameResult::reachable_error) in both variants.
  bool clamp_to_workspace = true;
  double leg_reach_margin = 0.005;  ///< [m]
  /// Improvement (false = faithful): after the double-support retargeting (which only ever moves
  /// a foot towards the CoM, i.e. up) both feet shift together along the plane normal; their
  /// mean height moves from the last frame's towards that of the post-processed targets at most
  /// at `leg_height_speed`. A common shift along the normal of Eq. 2.12 leaves the offset and
  /// the normal unchanged; without it the retargeting accumulates into a crouch over a walk
  /// until the knees reach their limits and the feet leave the plane. While the robot waits in
  /// double support for a human single support, the human's lifted foot is lowered onto the
  /// ground in post-processing (instead of both feet sharing the correction), so the robot's
  /// leg height follows the human's support foot. The rate limit keeps a support change from
  /// jerking the trunk (unlimited, the first double-support frame after the one-leg balance
  /// bends both knees by 0.1-0.3 rad and the MuJoCo replay falls).
  bool keep_leg_height = true;
  double leg_height_speed = 0.05;  ///< [m/s] of the feet's common height (keep_leg_height)
  /// [s] after a touch-down the levelling holds the feet's common height this long
  double leg_height_settle_time = 0.3;
  /// Improvement (false = faithful): in double support, when a foot cannot reach its
  /// retargeted sole along the normal, the other foot follows the one that missed by more
  /// (either way: a stretched leg stops above its target, a crouch at the knee or ankle limit
  /// below it). false: the other foot always follows as if the missing leg were stretched.
  bool follow_missing_foot = true;
  /// Improvement (false = faithful): the robot enters single support once the human is in it and
  /// the robot offset is within `single_support_entry_offset` of 0 (1), not only at exactly 0
  /// (1); in single support the offset then continues to 0 (1) at the velocity limit. The
  /// quadratic limit is slowest near the borders, so the last tenth of the shift takes about as
  /// long as a human single support of a walk (0.4 s). With the feet ~10 cm apart the offset puts
  /// the CoM 0.5 cm from the sole centre at the default 0.05 (the NAO sole's inner edge is 2.65 cm
  /// from it; the check wants 1 cm).
  bool early_single_support = true;
  double single_support_entry_offset = 0.05;
  /// Experimental (default off; not part of the default improved variant): planted feet and a
  /// pelvis shift instead of Eq. 2.12's lean. The CoM is brought over its target point by
  /// translating the feet within the ground plane (a shift of the pelvis) instead of tilting the
  /// whole robot about the feet (Eq. 2.12, Fig. 2.6). Double support: the feet keep their
  /// relative position of the last frame (soles on a floor cannot slide against each other;
  /// translateDoubleSupport). Single support: the support foot stays where it stood, the swing
  /// foot moves relative to it at most at `foot_speed_limit`, both shift with the pelvis. The
  /// ground normal turns at most at `trunk_tilt_speed` (see there). MuJoCo: the one-leg balance
  /// stays up with a peak tilt of 4.1 deg (default 10.8); the CMU walk still falls (frame ~197)
  /// and its feet stay off the walking human's by 8-11 cm, since planted feet follow the human's
  /// only by stepping (docs/imitation.md).
  bool upright_trunk = false;
  /// [rad/s] upright_trunk: in single support the ground normal turns towards Eq. 2.12's (the
  /// robot leans over the stance foot, which unloads the stance hip roll: with the trunk kept
  /// vertical it saturates at its 3.35 N m effort limit and the one-leg replay falls at frame
  /// 93), in double support back to the trunk's vertical, at most at this speed; the pelvis
  /// shift does the rest. 0: the trunk's vertical throughout.
  double trunk_tilt_speed = 0.5;
  /// Experimental (default off): the robot offset's velocity changes at most at
  /// `offset_acceleration` [1/s^2] (on top of the quadratic velocity limit, Fig. 2.4) and slows
  /// down in time to stop at its end point. The velocity limit alone lets the CoM reverse from
  /// full speed in one frame when the human's offset turns; the acceleration moves the zero-moment
  /// point off the CoM projection (at 1/s^2 and 10 cm between the feet: 0.25 cm).
  bool limit_offset_acceleration = false;
  double offset_acceleration = 1.0;  ///< [1/s^2]
  /// Improvement (default on; false = the frame-by-frame variant, frameByFrame(), and the seed's):
  /// capture-point / ZMP-aware stepping. The feet are planted in double support and the pelvis
  /// shifts (as upright_trunk, whose trunk_tilt_speed applies). The CoM along the line between
  /// the feet is a linear inverted pendulum (omega = sqrt(g / z), z the CoM height from FK);
  /// instead of the quadratic velocity limit (Fig. 2.4) its zero-moment point is chosen so that
  /// the capture point converges to the target at `capture_point_rate` times the pendulum's
  /// rate, clamped into the support polygon shrunk by `stability_margin` (both soles in double
  /// support, the stance sole in single support). The robot lifts a foot only when the human
  /// stands on the other and the CoM and its capture point lie over the stance sole (shrunk by
  /// the margin); in single support the CoM goes to the stance sole's centre until the swing
  /// foot is down.
  /// Why: the frame-by-frame variant lets the feet slide against each other in double support
  /// (up to 10 cm per frame on the CMU walk) and lets the offset reverse from full speed within a
  /// frame; the cart-table ZMP then leaves the support polygon by up to 20 cm and the MuJoCo
  /// replay of the walk rocks from foot to foot and falls (frame 118). With this rule every
  /// shared recording and the one-leg balance stay up in the replay; a walking human's single
  /// supports (~0.4 s) are shorter than the CoM transfer, so the robot keeps its feet planted and
  /// shifts its weight instead of stepping (docs/imitation.md). Overrides
  /// limit_offset_acceleration and early_single_support.
  bool dynamic_stepping = true;
  /// dynamic_stepping: the capture point converges to the target at this multiple of the
  /// pendulum's own rate omega (xi_dot = -rate omega (xi - target)); > 0. At 0.25 the CoM
  /// transfer's time constant is ~0.65 s for the NAO (omega ~6.1 /s), longer than a walking
  /// human's single support: the replays stay up for 0.15-0.35; at 0.5 and above the robot
  /// starts steps during the CMU walk and falls.
  double capture_point_rate = 0.25;
  int stabilization_passes = 3;  ///< retarget + foot IK rounds (the CoM moves with the legs)
  /// [rad] a human reference limb further than this from the configured robot T-pose limb turns
  /// the robot reference limb onto it (calibration on non-T-pose references, e.g. BVH rest
  /// poses: the seed's common reference posture).
  double reference_tolerance = 0.35;
  OffsetControlParams offset;
  SupportDetectorParams support;
  // post-processing (section 2.5); speeds and distances at robot scale
  bool postprocess = true;
  double hand_speed_limit = 1.0;  ///< [m/s] non-support hands while the CoM is shifting
  /// Improvement (false = faithful): the hand speed limit applies in robot single support only.
  /// In double support the retargeting re-centres the CoM on every frame for the arms' actual
  /// pose, so a fast hand cannot push it off its path there (the check verifies each frame);
  /// false: also while the robot shifts its CoM for a human single support or lags the human's
  /// offset (most frames of a walk).
  bool hand_limit_in_single_support_only = true;
  double foot_speed_limit = 0.5;  ///< [m/s] swing foot
  double hand_separation = 0.05;  ///< [m] hand targets pushed apart below this distance
  double foot_separation = 0.08;  ///< [m] sole centres pushed apart below this distance
  /// Improvement (false = faithful): the foot separation is lateral (trunk y, the left sole at
  /// least foot_separation to the left of the right one) instead of along the feet's difference.
  /// Mapped feet can cross (the CMU rest pose splays the legs by 20 deg, so standing feet map
  /// 5.6 cm inwards): pushing along the difference keeps them crossed (410 of the CMU walk's 994
  /// frames had the left sole right of the right one, 632 overlapping soles), a pose the
  /// robot's feet cannot take.
  bool separate_feet_laterally = true;
  double swing_clearance = 0.0;     ///< [m] lowest swing sole centre height above the ground
  double touchdown_height = 0.002;  ///< [m] swing foot counts as down below this height
  /// Improvement (false = faithful): the swing foot descends at most at `touchdown_speed` once
  /// it is within `touchdown_slow_height` of the ground (while following the human and while
  /// being lowered on touch-down). Servos sag under load, so the real foot meets the ground
  /// before the planned one (MuJoCo replay of the one-leg balance: peak tilt 13.0 -> 11.2 deg).
  bool gentle_touchdown = true;
  double touchdown_slow_height = 0.03;  ///< [m]
  double touchdown_speed = 0.1;         ///< [m/s]
  double catch_up_tolerance = 0.002;    ///< [m] resumeFrom() ends when every target is this close
  // verification
  double stability_margin = 0.01;           ///< [m] CoM projection inside the polygon by this
  double contact_height_tolerance = 0.003;  ///< [m] support soles within this of one plane
  double contact_tilt_tolerance = 0.07;     ///< [rad] support soles parallel within this
  bool hold_unstable = true;  ///< emit the last stable configuration for a failing frame
  /// Improvement (false = faithful): a frame failing the check is stabilized again from the legs
  /// of the last stable frame (leg targets half way, then the feet kept; arms of this frame)
  /// before it is held.
  bool retry_unstable = true;

  /// The improved variant before dynamic_stepping: the seed's frame-by-frame offset control
  /// (Fig. 2.4 velocity limit, Eq. 2.12 lean) with every other improvement. Lower end-effector
  /// errors against the mapped targets, but feet that slide in double support; the CMU walk
  /// falls in the MuJoCo replay.
  static ImitationParams frameByFrame() {
    ImitationParams p;
    p.dynamic_stepping = false;
    return p;
  }
  /// The seed's variant: every improvement above off (DLS feet, DLS-only arms, no clamp).
  static ImitationParams faithful() {
    ImitationParams p;
    p.exact_foot_ik = false;
    p.exact_arm_ik = false;
    p.clamp_to_workspace = false;
    p.keep_leg_height = false;
    p.follow_missing_foot = false;
    p.retry_unstable = false;
    p.early_single_support = false;
    p.hand_limit_in_single_support_only = false;
    p.separate_feet_laterally = false;
    p.gentle_touchdown = false;
    p.upright_trunk = false;
    p.limit_offset_acceleration = false;
    p.dynamic_stepping = false;
    return p;
  }
};

/// Result of the independent static-stability check of one configuration.
struct SupportStability {
  bool stable = false;       ///< contacts consistent and CoM at least `margin` inside
  bool contacts_ok = false;  ///< support soles coplanar and parallel, swing sole above ground
  double margin_m = 0.0;     ///< signed distance of the CoM projection to the polygon [m]
};

/// Static stability of the configuration in `data` (after forwardKinematics) standing on the
/// soles of `support` (left and right sole of `soles`): ground normal = mean sole normal, the CoM
/// projected along it must lie `params.stability_margin` inside the convex hull of the support
/// sole rectangles; support soles must be coplanar and parallel within the contact tolerances
/// and in single support the swing sole must not be below the ground. Independent of the
/// stabilization's own bookkeeping (only FK, CoM and the sole rectangles).
SupportStability checkSupportStability(const core::Model& model, const core::Data& data,
                                       const std::array<core::Sole, 2>& soles, SupportMode support,
                                       const ImitationParams& params = {});

/// What happened in one frame.
struct FrameResult {
  double time = 0.0;  ///< [s]
  int64_t index = 0;  ///< source sample index
  SupportMode human_support = SupportMode::Double;
  SupportMode robot_support = SupportMode::Double;
  double human_offset = 0.5;     ///< o_CoM of the human (Eq. 2.11)
  double robot_offset = 0.5;     ///< o^_R, the robot target offset after the velocity limit
  double achieved_offset = 0.5;  ///< offset of the generated configuration
  /// |generated - mapped| end-effector position [m] by Limb (the seed's similarity measure).
  std::array<double, kLimbCount> error{};
  /// |generated - mapped target clamped into the reachable shell| [m] by Limb (the part of the
  /// error the robot's kinematics do not force).
  std::array<double, kLimbCount> reachable_error{};
  /// Distance of the mapped target outside the reachable shell [m] by Limb (without the leg
  /// margin): no pose of the limb is closer, so error >= unreachable.
  std::array<double, kLimbCount> unreachable{};
  /// Half the amount [m] by which the mapped left sole is less than a sole width (mean width of
  /// the SRDF sole rectangles) left of the right one (trunk y): soles side by side that do not
  /// overlap are at least that far from the mapped feet on the mean of both feet (a floor of the
  /// foot error for such poses).
  double foot_crossing = 0.0;
  int ik_iterations = 0;
  double mapping_ms = 0.0;        ///< posture extraction, mapping, post-processing and IK
  double stabilization_ms = 0.0;  ///< stabilization and verification
  double total_ms = 0.0;
  double cpu_ms = 0.0;         ///< thread CPU time of the frame (total_ms minus preemption)
  SupportStability stability;  ///< of the emitted configuration
  bool held = false;           ///< the frame failed the check; the last stable pose was emitted
  int retries = 0;             ///< stabilizations repeated from the last stable legs
  bool legs_held = false;      ///< passed only with the last stable feet (arms of this frame)
  /// max over joints of |q - previous output| / (URDF velocity limit * dt): above 1 a servo
  /// cannot follow the step within the frame; 0 on the first frame after start()
  double joint_speed_ratio = 0.0;
};

class ImitationPipeline {
 public:
  /// Chains and soles from `config` (soles' rectangles from `semantic`); throws ImitationError
  /// naming the config on unknown frames/joints, chains with different roots or chains that
  /// share a variable.
  ImitationPipeline(const core::Model& model, const core::SemanticDescription& semantic,
                    const RobotImitationConfig& config, ImitationParams params = {});

  /// Calibrates for a source: the reference is metadata.reference() (MVNX tpose, BVH rest),
  /// else `fallback_reference` (e.g. the first frame of a live stream). Upper-body recordings
  /// keep the legs in the stance. Resets the state (support modes, offset, configuration).
  /// Throws ImitationError when there is no reference or it is unusable.
  void start(const MocapMetadata& metadata, const MocapFrame* fallback_reference = nullptr);
  bool started() const { return extractor_.has_value(); }

  /// Continues from `q` (dim model.nq; a double-support pose the robot holds, e.g. the output
  /// of a stall blended towards the stance) instead of the pipeline's last state: support
  /// double, offset that of `q`. Until every end-effector has caught up with its target, the
  /// targets move from the previous tips at most at `hand_speed_limit` / `foot_speed_limit`, so
  /// the robot blends back to the live pose through the stabilization instead of jumping.
  /// Requires start().
  void resumeFrom(const Eigen::VectorXd& q);
  bool catchingUp() const { return catching_up_; }

  /// One frame; `dt` [s] is the time since the previous frame (<= 0: from the frame rate or the
  /// frame times). Throws ImitationError on a bad frame (NaN, missing segments); the state is
  /// then unchanged.
  const FrameResult& process(const MocapFrame& frame, double dt = 0.0);

  /// Configuration after the last process() (or the start pose), dim model.nq [rad or m].
  const Eigen::VectorXd& configuration() const { return q_; }
  const Eigen::VectorXd& referenceConfiguration() const { return q_reference_; }  ///< T-pose
  const Eigen::VectorXd& stanceConfiguration() const { return q_stance_; }
  const MappingCalibration& calibration() const { return calibration_; }
  /// Robot end-effector targets of the last frame after mapping (chain root frame) [m].
  const std::array<Eigen::Vector3d, kLimbCount>& mappedTargets() const { return mapped_; }
  /// The mapped targets clamped into the reachable shells (chain root frame) [m].
  const std::array<Eigen::Vector3d, kLimbCount>& reachableTargets() const { return reachable_; }
  /// Shortest and longest distance from the limb's base (shoulder / hip) to its tip over the
  /// joint ranges [m], by Limb (sampled at construction).
  const std::array<double, kLimbCount>& minimumReach() const { return reach_min_; }
  const std::array<double, kLimbCount>& maximumReach() const { return reach_max_; }
  const std::array<core::Sole, 2>& soles() const { return soles_; }
  const core::Model& model() const { return model_; }
  const ImitationParams& params() const { return params_; }
  bool upperBodyOnly() const { return upper_body_; }

 private:
  void forward();
  void sampleReach();
  Eigen::Vector3d basePoint(size_t limb) const;
  Eigen::Vector3d soleCentre(int side) const;
  core::Transform tipPose(size_t limb) const;
  int solveFoot(int side, const Eigen::Vector3d& centre, const Eigen::Vector3d& normal);
  void postprocessTargets(double dt);
  int stabilize(double dt, FrameResult& result);
  /// dynamic_stepping: the line between the sole centres of the last frame (length [m]), the
  /// pendulum constant omega = sqrt(g / CoM height) [1/s] and how far each sole reaches along the
  /// line from its centre less the stability margin [m].
  struct PendulumLine {
    double length = 0.1, omega = 6.0;
    std::array<double, 2> reach{};
    /// admissible zero-moment points along the line (from the left sole centre) [m]
    std::pair<double, double> zmpInterval(SupportMode support) const;
  };
  PendulumLine pendulumLine();
  /// DLS (and for arms the LM finish) of one limb towards targets_[limb]; updates q_.
  int solveLimb(size_t limb, const core::DlsParams& dls);
  /// arm_branch_seeds: LM from the seeds nearest to the arm's target; returns iterations.
  int trySeededBranches(size_t limb);
  /// limit_arm_joint_speed: the arm's joints step from q_frame_start_ at most at their limits.
  void limitArmJointSpeed(size_t limb, double dt);
  /// What stabilize() changes besides q_ (restored before a retry).
  struct StabilizationState {
    SupportMode robot_support;
    double robot_offset;
    Eigen::Vector3d ground_normal;
    bool swing_down;
    double swing_height, touchdown_height;
    double double_support_time;
    double offset_velocity;
  };
  StabilizationState stabilizationState() const;
  void restore(const StabilizationState& state);
  int retryFromStableLegs(double dt, const StabilizationState& before, FrameResult& result);

  const core::Model& model_;
  RobotImitationConfig config_;
  ImitationParams params_;
  core::Data data_;
  std::vector<core::Chain> chains_;  ///< by Limb
  std::vector<core::ChainData> chain_data_;
  std::vector<core::IkWorkspace> workspaces_;
  std::vector<core::TipSeedTable> seed_tables_;  ///< by arm (Limb::LeftArm, Limb::RightArm)
  std::array<int, 2> sole_frames_{};
  std::array<core::Sole, 2> soles_{};
  std::array<Eigen::Vector3d, 2> sole_centre_local_;  ///< rectangle centre in the sole frame
  int root_frame_ = 0;
  std::array<int, kLimbCount> tip_frames_{};

  Eigen::VectorXd q_, q_config_reference_, q_reference_, q_stance_, q_last_stable_;
  Eigen::VectorXd q_frame_start_;  ///< q_ before this frame's IK (limit_arm_joint_speed)
  Eigen::VectorXd q_chain_;        ///< scratch, dim max chain dof
  std::optional<PostureExtractor> extractor_;
  SupportDetector detector_;
  MappingCalibration calibration_;
  HumanPosture posture_;
  std::array<Eigen::Vector3d, kLimbCount> mapped_, reachable_, targets_, previous_tips_;
  std::array<int, kLimbCount> base_frames_{};
  std::array<double, kLimbCount> reach_min_{}, reach_max_{};
  core::Transform root_pose_inverse_;
  bool upper_body_ = false;
  bool catching_up_ = false;  ///< after resumeFrom(): all targets speed-limited
  double stance_offset_ = 0.5;
  double frame_dt_ = 1.0 / 30.0;
  double last_time_ = 0.0;
  bool first_frame_ = true;
  bool first_ik_frame_ = true;  ///< no joint speed limit from the pose before the first frame
  core::IkJointVector seed_q_, best_seed_q_;  ///< trySeededBranches scratch
  SupportMode robot_support_ = SupportMode::Double, last_stable_support_ = SupportMode::Double;
  double robot_offset_ = 0.5, last_stable_offset_ = 0.5;
  double offset_velocity_ = 0.0;  ///< [1/s] of robot_offset_ (offset acceleration limit)
  bool swing_down_ = true;
  double swing_height_ = 0.0;      ///< swing sole centre above the ground [m], last frame
  double touchdown_height_ = 0.0;  ///< height the swing foot is lowered to in this frame [m]
  /// time in double support [s]; large at the start (no touch-down to settle from)
  double double_support_time_ = 1e9;
  Eigen::Vector3d ground_normal_ = Eigen::Vector3d::UnitZ();  ///< support normal, root frame
  /// right minus left sole centre of the last emitted frame, in the ground plane (root frame)
  Eigen::Vector3d sole_difference_ = Eigen::Vector3d(0.0, -0.1, 0.0);
  /// sole centres of the last emitted frame (root frame)
  std::array<Eigen::Vector3d, 2> last_sole_centre_{Eigen::Vector3d::Zero(),
                                                   Eigen::Vector3d::Zero()};
  FrameResult result_;
};

/// Aggregate numbers over a run (the `mobimo imitate --json` fields).
struct ImitationSummary {
  std::size_t frames = 0;
  double rate_hz = 0.0;                                            ///< input frame rate
  double mean_ms = 0.0, p50_ms = 0.0, p99_ms = 0.0, max_ms = 0.0;  ///< per-frame total time
  double mapping_mean_ms = 0.0, stabilization_mean_ms = 0.0;
  double cpu_mean_ms = 0.0, cpu_p99_ms = 0.0, cpu_max_ms = 0.0;  ///< thread CPU time per frame
  double ik_iters_mean = 0.0;
  int ik_iters_max = 0;
  /// mean over frames and both hands / feet of |generated - mapped| (the seed's definition)
  double hand_err_cm = 0.0, foot_err_cm = 0.0;
  /// the same against the mapped targets clamped into the reachable shells
  double hand_err_reachable_cm = 0.0, foot_err_reachable_cm = 0.0;
  /// mean distance of the mapped targets outside the reachable shells (a floor of the seed's
  /// error that no IK can remove)
  double hand_unreachable_cm = 0.0, foot_unreachable_cm = 0.0;
  /// mean FrameResult::foot_crossing: the floor of foot_err_cm for soles that do not overlap
  double foot_crossing_cm = 0.0;
  std::size_t unstable_frames = 0;   ///< emitted frames failing the check
  std::size_t held_frames = 0;       ///< frames replaced by the last stable pose
  std::size_t retried_frames = 0;    ///< frames stabilized again from the last stable legs
  std::size_t legs_held_frames = 0;  ///< of those, frames that kept the last stable feet
  double min_stability_margin_cm = 0.0;
  std::size_t support_changes = 0;               ///< robot support-mode changes
  std::size_t single_support_frames = 0;         ///< robot frames in single support
  std::size_t joint_speed_violation_frames = 0;  ///< frames with joint_speed_ratio > 1 (+1e-6)
  double max_joint_speed_ratio = 0.0;            ///< max FrameResult::joint_speed_ratio
};
ImitationSummary summarize(const std::vector<FrameResult>& frames, double rate_hz);

}  // namespace mobimo::imitation
