#pragma once
// Stage 5 of the imitation pipeline: stabilization (seed section 2.4). Two steps per frame:
//  1. a Stabilizer chooses the robot's support mode and the CoM target offset along the line
//     between the feet. Two implementations of the one interface:
//     - OffsetControlStabilizer, the seed's frame-by-frame offset control: the support FSM of
//       Fig. 2.5 and the quadratic velocity limit of Fig. 2.4 (Eq. 2.11);
//     - CapturePointStabilizer (the default, an improvement): the CoM as a linear inverted
//       pendulum whose zero-moment point stays in the support polygon, a foot lifted only when
//       the CoM and its capture point are over the other;
//  2. FootPlacement (foot_placement.hpp) moves the feet so that the CoM lies over the target
//     (Eq. 2.12's lean, or planted feet and a pelvis shift) with the 5-D foot IK.
// Both read and write the StabilizationState, which carries the stabilization from frame to
// frame (and is restored when a failing frame is stabilized again).
#include <mobimo/core/ik.hpp>
#include <mobimo/imitation/posture.hpp>
#include <mobimo/imitation/robot_limbs.hpp>
#include <mobimo/imitation/stabilization.hpp>

#include <array>
#include <memory>

namespace mobimo::imitation {

struct StabilizationParams {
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
  /// capture-point / ZMP-aware stepping (CapturePointStabilizer). The feet are planted in double
  /// support and the pelvis shifts (as upright_trunk, whose trunk_tilt_speed applies). The CoM
  /// along the line between the feet is a linear inverted pendulum (omega = sqrt(g / z), z the
  /// CoM height from FK); instead of the quadratic velocity limit (Fig. 2.4) its zero-moment
  /// point is chosen so that the capture point converges to the target at `capture_point_rate`
  /// times the pendulum's rate, clamped into the support polygon shrunk by the verification's
  /// `stability_margin` (both soles in double support, the stance sole in single support). The
  /// robot lifts a foot only when the human stands on the other and the CoM and its capture
  /// point lie over the stance sole (shrunk by the margin); in single support the CoM goes to
  /// the stance sole's centre until the swing foot is down.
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
  /// Improvement (default on, issue 18; false = the feet's relation as before): with
  /// dynamic_stepping's planted feet in single support the swing foot follows its own target in the
  /// trunk frame (from the last output at the foot speed limit), and only the stance foot moves to
  /// put the CoM over its sole. Why: before, the swing foot was placed relative to the stance foot
  /// and then shifted with it; the whole pelvis shift that balances the robot (3-4 cm on a one-leg
  /// balance) went into the swing foot's error against its mapped target (6.7 cm while held
  /// still). The trunk-frame target is what the seed measures, and the swing leg is free.
  bool swing_foot_in_trunk_frame = true;
  /// [m/s] the swing foot's speed in the trunk frame with swing_foot_in_trunk_frame: the fastest
  /// of {0.5, 0.4, 0.3, 0.2} with which the tuning recording (tests/imitation/data/
  /// swing_speed_tuning/front_kick.bvh, not reported) stays up in the MuJoCo replay with stiff
  /// and soft servos, capped at the post-processing's foot_speed_limit (0.5). Before, 0.3 was
  /// chosen on side_kick.bvh, a reported recording; at 0.5 that recording's replay falls (frame
  /// 209): docs/imitation.md, "Single-support accuracy".
  double swing_foot_speed = 0.5;
  int stabilization_passes = 3;     ///< retarget + foot IK rounds (the CoM moves with the legs)
  OffsetControlParams offset;       ///< Fig. 2.4's velocity limit
  double swing_clearance = 0.0;     ///< [m] lowest swing sole centre height above the ground
  double touchdown_height = 0.002;  ///< [m] swing foot counts as down below this height
  /// Improvement (false = faithful): the swing foot descends at most at `touchdown_speed` once
  /// it is within `touchdown_slow_height` of the ground (while following the human and while
  /// being lowered on touch-down). Servos sag under load, so the real foot meets the ground
  /// before the planned one (MuJoCo replay of the one-leg balance: peak tilt 13.0 -> 11.2 deg).
  bool gentle_touchdown = true;
  double touchdown_slow_height = 0.03;  ///< [m]
  double touchdown_speed = 0.1;         ///< [m/s]
};

/// What the stabilization borrows from the other stages' parameters and results.
struct StabilizerCoupling {
  bool postprocess = true;         ///< TargetParams: swing-foot handling, touch-down guard
  double foot_speed_limit = 0.5;   ///< TargetParams [m/s]: swing foot of planted feet, descent
  double stability_margin = 0.01;  ///< VerificationParams [m]: the capture point's polygon
  double contact_tilt_tolerance = 0.07;  ///< VerificationParams [rad]: swing foot down when flat
  double leg_reach_margin = 0.005;       ///< MappingParams [m]: levelled feet stay within reach
  std::array<double, kLimbCount> maximum_reach{};  ///< MappingStage::maximumReach() [m]
};

/// The stabilization's memory from frame to frame (chain root frame).
struct StabilizationState {
  SupportMode robot_support = SupportMode::Double;
  double robot_offset = 0.5;     ///< o^_R of the last frame
  double offset_velocity = 0.0;  ///< [1/s] of robot_offset (pendulum, acceleration limit)
  Eigen::Vector3d ground_normal = Eigen::Vector3d::UnitZ();  ///< support normal
  bool swing_down = true;                                    ///< the swing foot is on the ground
  double swing_height = 0.0;      ///< swing sole centre above the ground [m], last frame
  double touchdown_height = 0.0;  ///< height the swing foot is lowered to in this frame [m]
  /// time in double support [s]; large at the start (no touch-down to settle from)
  double double_support_time = 1e9;
  /// right minus left sole centre of the last emitted frame, in the ground plane
  Eigen::Vector3d sole_difference = Eigen::Vector3d(0.0, -0.1, 0.0);
  /// sole centres of the last emitted frame
  std::array<Eigen::Vector3d, 2> last_sole_centre{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

/// One frame's input to the stabilization.
struct StabilizerInput {
  SupportMode human_support = SupportMode::Double;
  double human_offset = 0.5;
  double dt = 1.0 / 30.0;                                                  ///< [s] > 0
  const std::array<Eigen::Vector3d, kLimbCount>* targets = nullptr;        ///< post-processed
  const std::array<Eigen::Vector3d, kLimbCount>* previous_tips = nullptr;  ///< last output
};

/// Chooses the robot support mode and the CoM target offset of a frame.
class Stabilizer {
 public:
  virtual ~Stabilizer() = default;
  /// Updates state.robot_support (and state.offset_velocity) for this frame and returns the
  /// target offset in [0, 1] the feet are placed for (state.robot_offset is still the last
  /// frame's). `limbs` holds this frame's arms and the last legs (may run forward()).
  virtual double updateSupportAndOffset(RobotLimbs& limbs, StabilizationState& state,
                                        const StabilizerInput& input) = 0;
  /// Planted feet: the feet keep their relative position and the pelvis shifts (else Eq. 2.12's
  /// lean about the feet).
  virtual bool plantsFeet() const = 0;
  /// The frame is replaced by the last stable pose (state already restored to it).
  virtual void onHold(StabilizationState& state) const = 0;
  virtual const char* name() const = 0;
};

/// The seed's frame-by-frame offset control (Fig. 2.4, 2.5), with early_single_support and the
/// experimental limit_offset_acceleration and upright_trunk.
class OffsetControlStabilizer final : public Stabilizer {
 public:
  OffsetControlStabilizer(const StabilizationParams& params, const StabilizerCoupling& coupling);
  double updateSupportAndOffset(RobotLimbs& limbs, StabilizationState& state,
                                const StabilizerInput& input) override;
  bool plantsFeet() const override { return params_.upright_trunk; }
  void onHold(StabilizationState&) const override {}
  const char* name() const override { return "frame_by_frame"; }

 private:
  StabilizationParams params_;
  StabilizerCoupling coupling_;
};

/// Capture-point stepping (StabilizationParams::dynamic_stepping).
class CapturePointStabilizer final : public Stabilizer {
 public:
  CapturePointStabilizer(const StabilizationParams& params, const StabilizerCoupling& coupling);
  double updateSupportAndOffset(RobotLimbs& limbs, StabilizationState& state,
                                const StabilizerInput& input) override;
  bool plantsFeet() const override { return true; }
  void onHold(StabilizationState& state) const override { state.offset_velocity = 0.0; }
  const char* name() const override { return "capture_point"; }

  /// The line between the sole centres of the last frame (length [m]), the pendulum constant
  /// omega = sqrt(g / CoM height) [1/s] and how far each sole reaches along the line from its
  /// centre less the stability margin [m].
  struct PendulumLine {
    double length = 0.1, omega = 6.0;
    std::array<double, 2> reach{};
    /// admissible zero-moment points along the line (from the left sole centre) [m]
    std::pair<double, double> zmpInterval(SupportMode support) const;
  };
  /// Runs limbs.forward() of limbs.q().
  PendulumLine pendulumLine(RobotLimbs& limbs, const StabilizationState& state) const;

 private:
  StabilizationParams params_;
  StabilizerCoupling coupling_;
  OffsetControlStabilizer without_step_;  ///< dt <= 0: no pendulum step
};

/// OffsetControlStabilizer or, with params.dynamic_stepping, CapturePointStabilizer. Throws
/// ImitationError on a non-positive capture_point_rate / offset_acceleration or a negative
/// trunk_tilt_speed.
std::unique_ptr<Stabilizer> makeStabilizer(const StabilizationParams& params,
                                           const StabilizerCoupling& coupling);

}  // namespace mobimo::imitation
