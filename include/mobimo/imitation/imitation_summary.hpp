#pragma once
// Aggregate numbers over an imitation run (the `mobimo imitate --json` fields) and their JSON
// form, shared by the CLI, the benchmark and the bindings.
#include <mobimo/imitation/frame_result.hpp>

#include <cstddef>
#include <vector>

namespace mobimo::imitation {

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
  /// The lifted foot while the human stands on one leg (human_support not Double; the foot of
  /// the other leg), whatever the robot does meanwhile: its mean error against the mapped target
  /// (seed's definition), against the reachable target, and the shell floor of the first.
  /// 0 when the human never stands on one leg.
  double swing_foot_err_cm = 0.0, swing_foot_err_reachable_cm = 0.0,
         swing_foot_unreachable_cm = 0.0;
  std::size_t swing_foot_frames = 0;  ///< frames with the human in single support
  std::size_t unstable_frames = 0;    ///< emitted frames failing the check
  std::size_t held_frames = 0;        ///< frames replaced by the last stable pose
  std::size_t retried_frames = 0;     ///< frames stabilized again from the last stable legs
  std::size_t legs_held_frames = 0;   ///< of those, frames that kept the last stable feet
  double min_stability_margin_cm = 0.0;
  std::size_t support_changes = 0;               ///< robot support-mode changes
  std::size_t single_support_frames = 0;         ///< robot frames in single support
  std::size_t joint_speed_violation_frames = 0;  ///< frames with joint_speed_ratio > 1 (+1e-6)
  double max_joint_speed_ratio = 0.0;            ///< max FrameResult::joint_speed_ratio
  /// follow_head_gaze: mean and max FrameResult::head_error [deg] over head_frames (0 without)
  double head_err_deg = 0.0, head_err_max_deg = 0.0;
  std::size_t head_frames = 0;
};
ImitationSummary summarize(const std::vector<FrameResult>& frames, double rate_hz);

}  // namespace mobimo::imitation
