// The seed's frame-by-frame offset control (section 2.4.1-2.4.2): the support FSM of Fig. 2.5
// and the offset moving towards the human's at the quadratic velocity limit of Fig. 2.4.
#include <mobimo/imitation/stabilizer.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace mobimo::imitation {

OffsetControlStabilizer::OffsetControlStabilizer(const StabilizationParams& params,
                                                 const StabilizerCoupling& coupling)
    : params_(params), coupling_(coupling) {}

double OffsetControlStabilizer::updateSupportAndOffset(RobotLimbs& /*limbs*/,
                                                       StabilizationState& state,
                                                       const StabilizerInput& input) {
  const double dt = input.dt;
  const double goal = targetOffset(input.human_support, input.human_offset);
  double target = 0.0;
  state.robot_support =
      nextRobotSupport(state.robot_support, input.human_support, state.robot_offset,
                       coupling_.postprocess ? state.swing_down : true,
                       params_.early_single_support ? params_.single_support_entry_offset : 0.0);
  if (state.robot_support == SupportMode::Double)
    target = stepOffset(state.robot_offset, goal, dt, params_.offset);
  else if (params_.early_single_support)
    // entered before the offset reached the foot: the CoM continues towards the foot centre
    target = stepOffset(state.robot_offset, state.robot_support == SupportMode::Left ? 0.0 : 1.0,
                        dt, params_.offset);
  else
    target = state.robot_support == SupportMode::Left ? 0.0 : 1.0;
  if (params_.limit_offset_acceleration && dt > 0.0) {
    // the offset's velocity changes at most by offset_acceleration * dt per frame, and is at most
    // what still stops at the end point (the goal, or the foot in single support)
    const double acceleration = params_.offset_acceleration;
    const double end = state.robot_support == SupportMode::Double ? std::clamp(goal, 0.0, 1.0)
                       : state.robot_support == SupportMode::Left ? 0.0
                                                                  : 1.0;
    const double e = end - state.robot_offset;
    // the fastest speed that still stops at the end with steps decreasing by acceleration * dt
    const double half_step = 0.5 * acceleration * dt;
    const double stopping =
        std::sqrt(half_step * half_step + 2.0 * acceleration * std::abs(e)) - half_step;
    const double wanted =
        std::copysign(std::min(std::abs(target - state.robot_offset) / dt, stopping), e);
    const double v = std::clamp(wanted, state.offset_velocity - acceleration * dt,
                                state.offset_velocity + acceleration * dt);
    target = std::clamp(state.robot_offset + v * dt, 0.0, 1.0);
    if (std::abs(end - target) < 1e-4 && std::abs(v) < acceleration * dt) target = end;
    state.offset_velocity = (target - state.robot_offset) / dt;
  }
  return target;
}

std::unique_ptr<Stabilizer> makeStabilizer(const StabilizationParams& params,
                                           const StabilizerCoupling& coupling) {
  if (params.dynamic_stepping && !(params.capture_point_rate > 0.0))
    throw ImitationError("imitation params: capture_point_rate must be > 0 (got " +
                         std::to_string(params.capture_point_rate) + ")");
  if (params.limit_offset_acceleration && !(params.offset_acceleration > 0.0))
    throw ImitationError("imitation params: offset_acceleration must be > 0 (got " +
                         std::to_string(params.offset_acceleration) + ")");
  if (params.swing_foot_in_trunk_frame && !(params.swing_foot_speed > 0.0))
    throw ImitationError("imitation params: swing_foot_speed must be > 0 (got " +
                         std::to_string(params.swing_foot_speed) + ")");
  if (!(params.trunk_tilt_speed >= 0.0))
    throw ImitationError("imitation params: trunk_tilt_speed must be >= 0 (got " +
                         std::to_string(params.trunk_tilt_speed) + ")");
  if (params.dynamic_stepping) return std::make_unique<CapturePointStabilizer>(params, coupling);
  return std::make_unique<OffsetControlStabilizer>(params, coupling);
}

}  // namespace mobimo::imitation
