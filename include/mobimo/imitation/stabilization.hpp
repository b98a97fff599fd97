#pragma once
// Humanoid posture stabilization (seed section 2.4): CoM offset control with the quadratic
// velocity limit (Eq. 2.11, Fig. 2.4), the support-mode state machine (Fig. 2.5) and foot
// retargeting for double and single support (section 2.4.3, Eq. 2.12). Pure geometry here; the
// pipeline runs the 5-D foot IK on the results.
#include <mobimo/imitation/posture.hpp>

namespace mobimo::imitation {

/// Eq. 2.11: normalized offset of the CoM projected on the line from the left to the right foot
/// centre (0 = over the left foot, 1 = over the right foot). com, left, right: [m], one frame.
/// Returns 0.5 when the feet coincide.
double comOffset(const Eigen::Vector3d& com, const Eigen::Vector3d& left,
                 const Eigen::Vector3d& right);

/// The negative quadratic of Fig. 2.4 (green curve): admissible offset speed [1/s] at offset o,
/// min_velocity + (max_velocity - min_velocity) * (1 - (2o - 1)^2): max_velocity at o = 0.5,
/// min_velocity (near zero) at o = 0 and 1. The floor keeps the borders reachable in finite time.
struct OffsetControlParams {
  double max_velocity = 1.5;   ///< [1/s] at o = 0.5
  double min_velocity = 0.06;  ///< [1/s] at o = 0 and 1
};
double offsetVelocityLimit(double offset, const OffsetControlParams& params = {});

/// One control step: the new robot target offset o^_R moving from `current` towards `target`
/// (clamped to [0, 1]) by at most offsetVelocityLimit(current) * dt; reaches the target exactly
/// when it is within the step. dt [s] > 0.
double stepOffset(double current, double target, double dt, const OffsetControlParams& params = {});

/// Fig. 2.5: next robot support mode from the current one, the human mode and the robot offset.
/// Double -> Left only when the human is in left support and the offset is exactly 0 (Right: 1),
/// or with `entry_offset` > 0 once it is within entry_offset of 0 (1). Single -> Double as soon
/// as the human leaves that single support, provided the swing foot is on the ground
/// (`swing_foot_down`; the touch-down guard of section 2.5; true = the bare FSM).
SupportMode nextRobotSupport(SupportMode robot, SupportMode human, double robot_offset,
                             bool swing_foot_down = true, double entry_offset = 0.0);

/// Offset the robot should move to for a human mode: the human offset in double support, 0 in
/// left and 1 in right support (section 2.4.1).
double targetOffset(SupportMode human, double human_offset);

/// Double-support retargeting (Fig. 2.6): the foot on the side the CoM must move to (left when
/// target < current offset) is moved along the line towards the CoM until the CoM's orthogonal
/// projection on the line between the feet yields `target`. Inputs [m] in one frame.
struct FootRetarget {
  Eigen::Vector3d left = Eigen::Vector3d::Zero();     ///< new left foot centre [m]
  Eigen::Vector3d right = Eigen::Vector3d::Zero();    ///< new right foot centre [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit sole normal of Eq. 2.12
  double offset = 0.5;                                ///< offset achieved by the new feet
};
FootRetarget retargetDoubleSupport(const Eigen::Vector3d& com, const Eigen::Vector3d& left,
                                   const Eigen::Vector3d& right, double target);

/// Improvement to Fig. 2.6 / Eq. 2.12 (ImitationParams::upright_trunk): the ground keeps the unit
/// `normal`; the feet are first made coplanar (each moved along the normal to their mean height)
/// and then translated together within the plane until the CoM lies on the normal through the
/// point at `target` (clamped to [0, 1]) on the line between them. Their relative position
/// within the plane is unchanged (no foot slides against the other, the robot does not tilt
/// about the feet); `offset` is then `target` for a CoM that does not move with the feet.
FootRetarget translateDoubleSupport(const Eigen::Vector3d& com, const Eigen::Vector3d& left,
                                    const Eigen::Vector3d& right, double target,
                                    const Eigen::Vector3d& normal);

/// The in-plane shift (perpendicular to the unit `normal`) that moves `point` under `com`:
/// (com - point) without its component along the normal.
Eigen::Vector3d shiftUnder(const Eigen::Vector3d& com, const Eigen::Vector3d& point,
                           const Eigen::Vector3d& normal);

/// Eq. 2.12: unit normal from the point at `offset` on the line between the feet to the CoM.
Eigen::Vector3d supportNormal(const Eigen::Vector3d& com, const Eigen::Vector3d& left,
                              const Eigen::Vector3d& right, double offset);

/// Improvement (ImitationParams::dynamic_stepping): the CoM moving along the line between the
/// feet as a linear inverted pendulum (cart-table model, omega = sqrt(g / CoM height)).
/// position [m] along the line, velocity [m/s].
struct PendulumState {
  double position = 0.0;
  double velocity = 0.0;
};

/// Capture point (divergent component) xi = c + c_dot / omega: the point where the zero-moment
/// point must be for the pendulum to come to rest [m].
double capturePoint(const PendulumState& state, double omega);

/// Zero-moment point of the cart-table model, p = c - c_ddot / omega^2 [m].
double cartTableZmp(double position, double acceleration, double omega);

/// One step of length dt [s] of the pendulum: the zero-moment point p is chosen so that the
/// capture point converges to `goal` at `rate` times the pendulum's own rate (xi_dot =
/// -rate omega (xi - goal), i.e. p = xi + rate (xi - goal)), clamped into the admissible interval
/// [zmp_min, zmp_max] (the support polygon along the line), and held constant over the step
/// (integrated exactly: c_ddot = omega^2 (c - p)). The zero-moment point therefore never leaves
/// the interval, and a capture point inside it converges to the goal (clamped into it).
/// omega [1/s] > 0, rate > 0, zmp_min <= zmp_max; throws std::invalid_argument otherwise.
PendulumState stepPendulum(const PendulumState& state, double goal, double zmp_min, double zmp_max,
                           double omega, double dt, double rate = 1.0);

/// How far the rectangle with half sizes (half_x, half_y) shrunk by `margin` on every side reaches
/// from its centre along the unit `direction` given in the rectangle's axes [m]:
/// min((half_x - margin) / |d_x|, (half_y - margin) / |d_y|), 0 when the margin eats it.
/// A point on that ray closer than this lies at least `margin` inside the rectangle.
double shrunkRectangleReach(double half_x, double half_y, double margin,
                            const Eigen::Vector2d& direction);

}  // namespace mobimo::imitation
