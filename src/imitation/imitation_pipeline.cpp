#include <mobimo/imitation/imitation_pipeline.hpp>

#include <mobimo/core/kinematics.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <string>
#include <utility>

namespace mobimo::imitation {
namespace {

using Clock = std::chrono::steady_clock;

double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

StabilizerCoupling couplingOf(const ImitationParams& params, const MappingStage& mapping) {
  StabilizerCoupling coupling;
  coupling.postprocess = params.postprocess;
  coupling.foot_speed_limit = params.foot_speed_limit;
  coupling.stability_margin = params.stability_margin;
  coupling.contact_tilt_tolerance = params.contact_tilt_tolerance;
  coupling.leg_reach_margin = params.leg_reach_margin;
  coupling.maximum_reach = mapping.maximumReach();
  return coupling;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// construction and calibration

ImitationPipeline::ImitationPipeline(const core::Model& model,
                                     const core::SemanticDescription& semantic,
                                     const RobotImitationConfig& config, ImitationParams params)
    : params_(params),
      limbs_(model, semantic, config),
      posture_stage_(params_.posture()),
      mapping_(limbs_, params_.mapping()),
      limb_ik_(limbs_, params_.limbIk()),
      stabilizer_(makeStabilizer(params_.stabilization(), couplingOf(params_, mapping_))),
      foot_placement_(params_.stabilization(), couplingOf(params_, mapping_)) {
  if (params_.follow_head_gaze) {
    const core::Model& robot = limbs_.model();
    for (const std::string& joint : {params_.head_yaw_joint, params_.head_pitch_joint})
      if (!robot.findVariable(joint))
        throw ImitationError("imitation params: head gaze joint '" + joint +
                             "' is not a joint of the robot");
    head_yaw_ = robot.variableIndex(params_.head_yaw_joint);
    head_pitch_ = robot.variableIndex(params_.head_pitch_joint);
  }
  q_reference_ = limbs_.configReference();
  limbs_.q() = q_reference_;
  last_stable_.q = limbs_.q();
  q_previous_ = limbs_.q();
  leg_step_ = limbs_.q();
}

void ImitationPipeline::start(const MocapMetadata& metadata, const MocapFrame* fallback_reference) {
  const MocapFrame* reference = metadata.reference();
  if (!reference) reference = fallback_reference;
  if (!reference)
    throw ImitationError(metadata.source +
                         ": no reference posture (no MVNX tpose or BVH rest frame)");
  posture_stage_.start(metadata, *reference);
  if (params_.follow_head_gaze) human_gaze_.calibrate(metadata, *reference);
  mapping_.calibrate(limbs_, posture_stage_.extractor(), posture_stage_.upperBodyOnly());
  q_reference_ = limbs_.q();
  stance_offset_ = comOffset(limbs_.centerOfMass(), limbs_.soleCentre(0), limbs_.soleCentre(1));
  previous_tips_ = mapping_.calibration().robot_reference;
  limbs_.resetIkHistory();
  frame_dt_ = metadata.frame_rate > 0.0 ? 1.0 / metadata.frame_rate : 0.0;
  first_frame_ = true;
  first_ik_frame_ = true;
  catching_up_ = false;
  resetStabilization(stance_offset_);
}

void ImitationPipeline::resumeFrom(const Eigen::VectorXd& q) {
  if (!started()) throw ImitationError("imitation pipeline: resumeFrom() before start()");
  if (q.size() != limbs_.model().nq)
    throw std::invalid_argument("resumeFrom: q has " + std::to_string(q.size()) +
                                " values, model " + std::to_string(limbs_.model().nq));
  limbs_.q() = limbs_.model().clampToLimits(q);
  limbs_.forward();
  resetStabilization(comOffset(limbs_.centerOfMass(), limbs_.soleCentre(0), limbs_.soleCentre(1)));
  for (size_t l = 0; l < kLimbCount; ++l) previous_tips_[l] = limbs_.tipPose(l).translation;
  limbs_.resetIkHistory();
  first_frame_ = false;
  catching_up_ = true;
}

void ImitationPipeline::resetStabilization(double offset) {
  last_stable_.set(limbs_.q(), SupportMode::Double, offset);
  state_.robot_support = SupportMode::Double;
  state_.robot_offset = offset;
  state_.swing_down = true;
  state_.swing_height = 0.0;
  state_.double_support_time = 1e9;
  state_.offset_velocity = 0.0;
  state_.ground_normal = Eigen::Vector3d::UnitZ();
  state_.last_sole_centre = {limbs_.soleCentre(0), limbs_.soleCentre(1)};
  state_.sole_difference = state_.last_sole_centre[1] - state_.last_sole_centre[0];
  state_.sole_difference.z() = 0.0;
}

// ---------------------------------------------------------------------------------------------
// per frame

const FrameResult& ImitationPipeline::process(const MocapFrame& frame, double dt) {
  if (!started()) throw ImitationError("imitation pipeline: process() before start()");
  const Clock::time_point start = Clock::now();
  const double cpu_start = threadCpuMs();
  FrameResult& result = result_;

  // 1. posture extraction (throws before any state changes)
  const HumanState human = posture_stage_.process(frame, posture_, stance_offset_);
  dt = frameStep(frame, dt);
  result = FrameResult{};
  result.time = frame.time;
  result.index = frame.index;
  result.human_support = human.support;
  result.human_offset = human.offset;
  if (first_frame_) {
    state_.robot_offset = targetOffset(SupportMode::Double, human.offset);
    first_frame_ = false;
  }
  last_time_ = frame.time;

  // 2. mapping (Eqs. 2.3-2.6) and the reachable shells, at the previous output's bases
  limbs_.forward();
  mapping_.map(limbs_, posture_, mapped_);
  result.unreachable = mapped_.unreachable;
  result.foot_crossing = mapped_.foot_crossing;
  targets_ = mapping_.ikTargets(mapped_);

  // 3. target post-processing (section 2.5; after resumeFrom() every target catches up first)
  if (catching_up_ &&
      limitCatchUpSteps(targets_, previous_tips_, dt, params_.targets(), !params_.dynamic_stepping))
    catching_up_ = false;
  if (params_.postprocess)
    postprocessTargets(targets_, previous_tips_,
                       {human.support, human.offset, state_.robot_support, state_.robot_offset,
                        state_.ground_normal, params_.offset, params_.keep_leg_height},
                       dt, params_.targets());

  // 4. limb IK (Eqs. 2.7-2.10) from the previous output
  q_previous_ = limbs_.q();
  const bool continues_output = !first_ik_frame_;
  int iterations = limb_ik_.solve(limbs_, targets_, q_previous_, dt, first_ik_frame_);
  first_ik_frame_ = false;
  // 4b. head gaze (before the stabilization: the head's mass moves the CoM)
  if (params_.follow_head_gaze) steerHead(frame, dt, continues_output);
  result.mapping_ms = millisecondsSince(start);

  // 5. stabilization (section 2.4) and 6. verification and hold
  const Clock::time_point stabilization_start = Clock::now();
  const StabilizerInput input{human.support, human.offset, dt, &targets_, &previous_tips_};
  const StabilizationState before = state_;
  iterations += stabilize(input, result);
  iterations += verifyAndHold(input, before, result);
  // 7. joint speed limit of the legs (the arms' is part of stage 4)
  if (params_.limit_joint_speed && continues_output) limitLegJointSpeed(dt, before, result);

  recordOutput(continues_output, dt, result);
  result.ik_iterations = iterations;
  result.stabilization_ms = millisecondsSince(stabilization_start);
  result.total_ms = millisecondsSince(start);
  result.cpu_ms = threadCpuMs() - cpu_start;
  return result;
}

double ImitationPipeline::frameStep(const MocapFrame& frame, double dt) const {
  if (dt > 0.0) return dt;
  if (frame_dt_ > 0.0) return frame_dt_;
  return !first_frame_ && frame.time > last_time_ ? frame.time - last_time_ : 1.0 / 30.0;
}

int ImitationPipeline::stabilize(const StabilizerInput& input, FrameResult& result) {
  const double target = stabilizer_->updateSupportAndOffset(limbs_, state_, input);
  return foot_placement_.place(limbs_, state_, input, target, stabilizer_->plantsFeet(), result);
}

int ImitationPipeline::verifyAndHold(const StabilizerInput& input, const StabilizationState& before,
                                     FrameResult& result) {
  int iterations = 0;
  result.stability = checkSupportStability(limbs_.model(), limbs_.data(), limbs_.soles(),
                                           state_.robot_support, params_.verification());
  if (!result.stability.stable && params_.retry_unstable)
    iterations += retryFromStableLegs(input, before, result);
  if (result.stability.stable) {
    last_stable_.set(limbs_.q(), state_.robot_support, state_.robot_offset);
  } else if (params_.hold_unstable) {
    limbs_.q() = last_stable_.q;
    state_.robot_support = last_stable_.support;
    state_.robot_offset = last_stable_.offset;
    result.robot_support = state_.robot_support;
    result.robot_offset = state_.robot_offset;
    result.held = true;
    stabilizer_->onHold(state_);  // the held pose does not move
    state_.swing_down = state_.robot_support == SupportMode::Double;
    limbs_.forward();
    result.stability = checkSupportStability(limbs_.model(), limbs_.data(), limbs_.soles(),
                                             state_.robot_support, params_.verification());
  }
  return iterations;
}

// A frame whose stabilization failed the check is stabilized again from the legs of the last
// stable frame, first with the leg targets half way from the last stable feet, then with the feet
// where they were; the arms keep this frame's solution. The last stable legs had consistent
// contacts, so a small step from them usually has too, where the full step could not (a leg at
// a knee, ankle or hip-roll limit); without the retry every following frame starts from the
// held pose and fails the same way. Here, not in verification.cpp: it runs IK and stabilization.
int ImitationPipeline::retryFromStableLegs(const StabilizerInput& input,
                                           const StabilizationState& before, FrameResult& result) {
  int iterations = 0;
  const LimbPoints wanted = targets_;
  for (const double fraction : {0.5, 0.0}) {
    state_ = before;
    ++result.retries;
    for (const Limb leg : {Limb::LeftLeg, Limb::RightLeg}) {
      const auto l = static_cast<size_t>(leg);
      for (const int v : limbs_.chain(l).variables()) limbs_.q()[v] = last_stable_.q[v];
      targets_[l] = previous_tips_[l] + fraction * (wanted[l] - previous_tips_[l]);
      if (fraction > 0.0) iterations += limb_ik_.solveLimb(limbs_, l, targets_[l], params_.leg_ik);
    }
    iterations += stabilize(input, result);
    result.stability = checkSupportStability(limbs_.model(), limbs_.data(), limbs_.soles(),
                                             state_.robot_support, params_.verification());
    if (result.stability.stable) {
      result.legs_held = fraction == 0.0;
      break;
    }
  }
  return iterations;
}

// The legs' step from the last output scaled by one factor so that no leg joint exceeds its URDF
// velocity limit (one factor for both legs keeps the feet's relation), then the independent
// check; halved while it fails; the legs of the last output as the last resort (that pose passed
// with its arms, these arms moved at most at their limits). Frames whose step is within the
// limits are untouched.
void ImitationPipeline::limitLegJointSpeed(double dt, const StabilizationState& before,
                                           FrameResult& result) {
  if (!(dt > 0.0)) return;
  const Eigen::VectorXd& limits = limbs_.model().velocity_limits;
  Eigen::VectorXd& q = limbs_.q();
  double scale = 1.0;
  for (const Limb leg : {Limb::LeftLeg, Limb::RightLeg})
    scale =
        std::min(scale, jointSpeedScale(q_previous_, q, limits,
                                        limbs_.chain(static_cast<size_t>(leg)).variables(), dt));
  if (scale >= 1.0) return;
  leg_step_ = q;  // the verified legs of this frame
  result.speed_limited = true;
  for (int attempt = 0; attempt < 4; ++attempt, scale *= 0.5) {
    const double s = attempt == 3 ? 0.0 : scale;
    for (const Limb leg : {Limb::LeftLeg, Limb::RightLeg})
      for (const int v : limbs_.chain(static_cast<size_t>(leg)).variables())
        q[v] = q_previous_[v] + s * (leg_step_[v] - q_previous_[v]);
    limbs_.forward();
    result.stability = checkSupportStability(limbs_.model(), limbs_.data(), limbs_.soles(),
                                             state_.robot_support, params_.verification());
    if (result.stability.stable) {
      last_stable_.set(q, state_.robot_support, state_.robot_offset);
      return;
    }
  }
  // the arms too: the last output exactly, which passed its check in its support mode
  q = q_previous_;
  state_.robot_support = before.robot_support;
  state_.robot_offset = before.robot_offset;
  result.robot_support = state_.robot_support;
  result.robot_offset = state_.robot_offset;
  stabilizer_->onHold(state_);
  state_.swing_down = state_.robot_support == SupportMode::Double;
  last_stable_.set(q, state_.robot_support, state_.robot_offset);
  limbs_.forward();
  result.held = true;
  result.stability = checkSupportStability(limbs_.model(), limbs_.data(), limbs_.soles(),
                                           state_.robot_support, params_.verification());
}

void ImitationPipeline::steerHead(const MocapFrame& frame, double dt, bool continues_output) {
  head_target_ = human_gaze_(frame);
  const core::Model& robot = limbs_.model();
  Eigen::VectorXd& q = limbs_.q();
  const std::array<std::pair<int, double>, 2> joints{
      {{head_yaw_, head_target_.yaw}, {head_pitch_, head_target_.pitch}}};
  for (const auto& [v, wanted] : joints) {
    double value = std::clamp(wanted, robot.lower_limits[v], robot.upper_limits[v]);
    const double step = robot.velocity_limits[v] * dt;
    if (continues_output && step > 0.0)
      value = std::clamp(value, q_previous_[v] - step, q_previous_[v] + step);
    q[v] = value;
  }
}

void ImitationPipeline::recordOutput(bool continues_output, double dt, FrameResult& result) {
  state_.last_sole_centre = {limbs_.soleCentre(0), limbs_.soleCentre(1)};
  const Eigen::Vector3d d = state_.last_sole_centre[1] - state_.last_sole_centre[0];
  state_.sole_difference = d - d.dot(state_.ground_normal) * state_.ground_normal;
  for (size_t l = 0; l < kLimbCount; ++l) {
    previous_tips_[l] = limbs_.tipPose(l).translation;
    result.error[l] = (previous_tips_[l] - mapped_.mapped[l]).norm();
    result.reachable_error[l] = (previous_tips_[l] - mapped_.reachable[l]).norm();
  }
  const Eigen::VectorXd& q = limbs_.q();
  if (params_.follow_head_gaze) {
    result.head_followed = true;
    result.head_error = gazeAngleBetween(head_target_, {q[head_yaw_], q[head_pitch_]});
  }
  const Eigen::VectorXd& velocity_limits = limbs_.model().velocity_limits;
  if (continues_output && dt > 0.0)
    for (Eigen::Index v = 0; v < q.size(); ++v)
      if (velocity_limits[v] > 0.0)
        result.joint_speed_ratio = std::max(
            result.joint_speed_ratio, std::abs(q[v] - q_previous_[v]) / (velocity_limits[v] * dt));
}

}  // namespace mobimo::imitation
