#pragma once
// Real-time whole-body imitation (seed Chapter 2): for every motion-capture frame a statically
// stable robot configuration, through six stages, each in its own header with its own
// parameters:
//
//   1. posture extraction    posture_stage.hpp          human posture, support mode, CoM offset
//   2. mapping               mapping_stage.hpp          Eqs. 2.3-2.6, reachable shells
//   3. target post-processing target_postprocessing.hpp section 2.5
//   4. limb IK               limb_ik.hpp                DLS, Eqs. 2.7-2.10 (+ LM finish)
//   5. stabilization         stabilizer.hpp             support mode and CoM offset: the seed's
//                            foot_placement.hpp         offset control or capture-point stepping;
//                                                       the feet placed by 5-D foot IK
//   6. verification and hold verification.hpp          independent static-stability check; a
//                                                       failing frame is stabilized again from
//                                                       the last stable legs, else held
//   4b. head gaze            head_gaze.hpp              (follow_head_gaze) head yaw and pitch
//                                                       from the human head, within the limits
//   7. joint speed limit     limb_ik.hpp                the legs' step scaled to the URDF
//                            (limit_joint_speed)        velocity limits, re-checked (the arms'
//                                                       limit is part of stage 4)
//
// Robot frames: all four chains start at the same trunk frame; the ground is the plane of the
// support sole(s), so the trunk's tilt in the world follows from the feet (robot_limbs.hpp).
//
// Lifecycle: construct (robot, config, params) -> start(metadata) (T-pose calibration) ->
// process(frame) per frame. One pipeline per thread; process() allocates nothing.
#include <mobimo/imitation/foot_placement.hpp>
#include <mobimo/imitation/frame_result.hpp>
#include <mobimo/imitation/head_gaze.hpp>
#include <mobimo/imitation/imitation_summary.hpp>
#include <mobimo/imitation/limb_ik.hpp>
#include <mobimo/imitation/mapping_stage.hpp>
#include <mobimo/imitation/posture_stage.hpp>
#include <mobimo/imitation/robot_limbs.hpp>
#include <mobimo/imitation/stabilizer.hpp>
#include <mobimo/imitation/target_postprocessing.hpp>
#include <mobimo/imitation/verification.hpp>

#include <array>
#include <memory>

namespace mobimo::imitation {

/// Every stage's parameters, with the seed's values (docs/imitation.md) as defaults except for
/// the improvements marked there. Each switch is declared in its stage's struct; a stage takes
/// its own part (`params.limbIk()`, or the ImitationParams itself where a stage's struct is
/// expected).
struct ImitationParams : PostureParams,
                         MappingParams,
                         TargetParams,
                         LimbIkParams,
                         StabilizationParams,
                         VerificationParams,
                         HeadGazeParams {
  const PostureParams& posture() const { return *this; }
  const MappingParams& mapping() const { return *this; }
  const TargetParams& targets() const { return *this; }
  const LimbIkParams& limbIk() const { return *this; }
  const StabilizationParams& stabilization() const { return *this; }
  const VerificationParams& verification() const { return *this; }
  const HeadGazeParams& headGaze() const { return *this; }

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
    p.limit_joint_speed = false;
    return p;
  }
  /// Today's output before the joint speed limit (issue 18): the default without it.
  static ImitationParams withoutJointSpeedLimit(ImitationParams p = {}) {
    p.limit_joint_speed = false;
    return p;
  }
};

class ImitationPipeline {
 public:
  /// Chains and soles from `config` (soles' rectangles from `semantic`); throws ImitationError
  /// naming the config on unknown frames/joints, chains with different roots or chains that
  /// share a variable, and on invalid parameters.
  ImitationPipeline(const core::Model& model, const core::SemanticDescription& semantic,
                    const RobotImitationConfig& config, ImitationParams params = {});
  ImitationPipeline(const ImitationPipeline&) = delete;
  ImitationPipeline& operator=(const ImitationPipeline&) = delete;

  /// Calibrates for a source: the reference is metadata.reference() (MVNX tpose, BVH rest),
  /// else `fallback_reference` (e.g. the first frame of a live stream). Upper-body recordings
  /// keep the legs in the stance. Resets the state (support modes, offset, configuration).
  /// Throws ImitationError when there is no reference or it is unusable.
  void start(const MocapMetadata& metadata, const MocapFrame* fallback_reference = nullptr);
  bool started() const { return posture_stage_.started(); }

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
  const Eigen::VectorXd& configuration() const { return limbs_.q(); }
  const Eigen::VectorXd& referenceConfiguration() const { return q_reference_; }  ///< T-pose
  const Eigen::VectorXd& stanceConfiguration() const { return limbs_.configStance(); }
  const MappingCalibration& calibration() const { return mapping_.calibration(); }
  /// Robot end-effector targets of the last frame after mapping (chain root frame) [m].
  const std::array<Eigen::Vector3d, kLimbCount>& mappedTargets() const { return mapped_.mapped; }
  /// The mapped targets clamped into the reachable shells (chain root frame) [m].
  const std::array<Eigen::Vector3d, kLimbCount>& reachableTargets() const {
    return mapped_.reachable;
  }
  /// Shortest and longest distance from the limb's base (shoulder / hip) to its tip over the
  /// joint ranges [m], by Limb (sampled at construction).
  const std::array<double, kLimbCount>& minimumReach() const { return mapping_.minimumReach(); }
  const std::array<double, kLimbCount>& maximumReach() const { return mapping_.maximumReach(); }
  const std::array<core::Sole, 2>& soles() const { return limbs_.soles(); }
  const core::Model& model() const { return limbs_.model(); }
  const ImitationParams& params() const { return params_; }
  const Stabilizer& stabilizer() const { return *stabilizer_; }
  bool upperBodyOnly() const { return posture_stage_.upperBodyOnly(); }

 private:
  /// The frame's time step: `dt` when > 0, else from the frame rate or the frame times.
  double frameStep(const MocapFrame& frame, double dt) const;
  /// Stage 5: the stabilizer's support mode and offset, then the feet.
  int stabilize(const StabilizerInput& input, FrameResult& result);
  /// Stage 6: check; retry from the last stable legs; hold.
  int verifyAndHold(const StabilizerInput& input, const StabilizationState& before,
                    FrameResult& result);
  int retryFromStableLegs(const StabilizerInput& input, const StabilizationState& before,
                          FrameResult& result);
  /// Stage 7 (limit_joint_speed): the legs' step scaled to the URDF velocity limits, re-checked.
  void limitLegJointSpeed(double dt, const StabilizationState& before, FrameResult& result);
  /// Stage 4b (follow_head_gaze): the head joints towards the human gaze, clamped to their
  /// limits, at most at their velocity limits from the previous output.
  void steerHead(const MocapFrame& frame, double dt, bool continues_output);
  /// The emitted frame's tips, errors and joint speed; the planted feet of the next frame.
  void recordOutput(bool continues_output, double dt, FrameResult& result);
  /// start() / resumeFrom(): the stabilization restarts in double support at the pose in q.
  void resetStabilization(double offset);

  ImitationParams params_;  // first: the stages below are built from it
  RobotLimbs limbs_;
  PostureStage posture_stage_;
  MappingStage mapping_;
  LimbIk limb_ik_;
  std::unique_ptr<Stabilizer> stabilizer_;
  FootPlacement foot_placement_;
  HumanGaze human_gaze_;
  int head_yaw_ = -1, head_pitch_ = -1;  ///< model variables of the head joints (head gaze)
  GazeAngles head_target_;               ///< the human gaze of this frame (head gaze)

  Eigen::VectorXd q_reference_;  ///< robot reference (T-pose) after calibration
  Eigen::VectorXd q_previous_;   ///< the previous output (joint speed limit and ratio)
  Eigen::VectorXd leg_step_;     ///< limitLegJointSpeed: the verified configuration
  StablePose last_stable_;
  HumanPosture posture_;
  MappedTargets mapped_;
  LimbPoints targets_, previous_tips_;
  StabilizationState state_;
  bool catching_up_ = false;  ///< after resumeFrom(): all targets speed-limited
  double stance_offset_ = 0.5;
  double frame_dt_ = 1.0 / 30.0;
  double last_time_ = 0.0;
  bool first_frame_ = true;
  bool first_ik_frame_ = true;  ///< no joint speed limit from the pose before the first frame
  FrameResult result_;
};

}  // namespace mobimo::imitation
