// Capture-point stepping (an improvement on section 2.4): the CoM along the line between the
// planted feet is a linear inverted pendulum whose zero-moment point stays inside the support
// polygon; a foot lifts only once the CoM and its capture point are over the stance sole.
#include <mobimo/imitation/stabilizer.hpp>

#include <mobimo/core/kinematics.hpp>

#include <algorithm>
#include <cmath>

namespace mobimo::imitation {
namespace {
constexpr double kGravity = 9.81;  ///< [m/s^2]
}  // namespace

CapturePointStabilizer::CapturePointStabilizer(const StabilizationParams& params,
                                               const StabilizerCoupling& coupling)
    : params_(params), coupling_(coupling), without_step_(params, coupling) {}

CapturePointStabilizer::PendulumLine CapturePointStabilizer::pendulumLine(
    RobotLimbs& limbs, const StabilizationState& state) const {
  limbs.forward();
  PendulumLine line;
  const Eigen::Vector3d& n = state.ground_normal;
  const Eigen::Vector3d d = state.sole_difference - state.sole_difference.dot(n) * n;
  line.length = std::max(d.norm(), 1e-6);
  const Eigen::Vector3d u = d / line.length;
  const Eigen::Vector3d com = limbs.centerOfMass();
  const Eigen::Vector3d left = limbs.soleCentre(0), right = limbs.soleCentre(1);
  const Eigen::Vector3d ground = state.robot_support == SupportMode::Left    ? left
                                 : state.robot_support == SupportMode::Right ? right
                                                                             : 0.5 * (left + right);
  line.omega = std::sqrt(kGravity / std::max((com - ground).dot(n), 0.05));
  for (size_t s = 0; s < 2; ++s) {
    const core::Sole& sole = limbs.soles()[s];
    const Eigen::Matrix3d r = limbs.soleRotation(static_cast<int>(s));
    const Eigen::Vector3d local = r.transpose() * u;
    const Eigen::Vector2d direction = local.head<2>().norm() > 1e-9
                                          ? Eigen::Vector2d(local.head<2>().normalized())
                                          : Eigen::Vector2d::UnitX();
    // the sole shrunk by the stability margin reaches this far from its centre along the line
    line.reach[s] =
        shrunkRectangleReach(0.5 * (sole.max_x - sole.min_x), 0.5 * (sole.max_y - sole.min_y),
                             coupling_.stability_margin, direction);
  }
  return line;
}

std::pair<double, double> CapturePointStabilizer::PendulumLine::zmpInterval(
    SupportMode support) const {
  switch (support) {
    case SupportMode::Left:
      return {-reach[0], reach[0]};
    case SupportMode::Right:
      return {length - reach[1], length + reach[1]};
    case SupportMode::Double:
      break;
  }
  return {-reach[0], length + reach[1]};
}

double CapturePointStabilizer::updateSupportAndOffset(RobotLimbs& limbs, StabilizationState& state,
                                                      const StabilizerInput& input) {
  if (!(input.dt > 0.0)) return without_step_.updateSupportAndOffset(limbs, state, input);
  const double goal = targetOffset(input.human_support, input.human_offset);
  // the CoM along the line between the planted feet is a linear inverted pendulum; its
  // zero-moment point stays inside the support polygon (shrunk by the stability margin), and a
  // foot is lifted only once the CoM and its capture point are over the stance sole
  const PendulumLine line = pendulumLine(limbs, state);
  const PendulumState pendulum{state.robot_offset * line.length,
                               state.offset_velocity * line.length};
  const double xi = capturePoint(pendulum, line.omega);
  const auto over = [&](SupportMode stance) {
    const auto [lo, hi] = line.zmpInterval(stance);
    return pendulum.position >= lo && pendulum.position <= hi && xi >= lo && xi <= hi;
  };
  if (state.robot_support == SupportMode::Double) {
    if (input.human_support == SupportMode::Left && over(SupportMode::Left))
      state.robot_support = SupportMode::Left;
    else if (input.human_support == SupportMode::Right && over(SupportMode::Right))
      state.robot_support = SupportMode::Right;
  } else {
    state.robot_support =
        nextRobotSupport(state.robot_support, input.human_support, state.robot_offset,
                         coupling_.postprocess ? state.swing_down : true);
  }
  // a step that has started ends over the stance foot: the goal is its centre until the swing
  // foot is down again
  const double end = state.robot_support == SupportMode::Double
                         ? std::clamp(goal, 0.0, 1.0) * line.length
                     : state.robot_support == SupportMode::Left ? 0.0
                                                                : line.length;
  const auto [lo, hi] = line.zmpInterval(state.robot_support);
  const PendulumState next =
      stepPendulum(pendulum, end, lo, hi, line.omega, input.dt, params_.capture_point_rate);
  double target = next.position / line.length;
  state.offset_velocity = next.velocity / line.length;
  if (target < 0.0 || target > 1.0) {
    target = std::clamp(target, 0.0, 1.0);
    state.offset_velocity = 0.0;
  }
  return target;
}

}  // namespace mobimo::imitation
