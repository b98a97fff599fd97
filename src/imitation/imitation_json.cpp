#include <mobimo/imitation/imitation_json.hpp>

namespace mobimo::imitation {
namespace {

nlohmann::json summaryFields(const ImitationSummary& s) {
  return {{"frames", s.frames},
          {"rate_hz", s.rate_hz},
          {"mean_ms", s.mean_ms},
          {"p50_ms", s.p50_ms},
          {"p99_ms", s.p99_ms},
          {"max_ms", s.max_ms},
          {"mapping_mean_ms", s.mapping_mean_ms},
          {"stabilization_mean_ms", s.stabilization_mean_ms},
          {"cpu_mean_ms", s.cpu_mean_ms},
          {"cpu_p99_ms", s.cpu_p99_ms},
          {"cpu_max_ms", s.cpu_max_ms},
          {"ik_iters_mean", s.ik_iters_mean},
          {"ik_iters_max", s.ik_iters_max},
          {"hand_err_cm", s.hand_err_cm},
          {"foot_err_cm", s.foot_err_cm},
          {"hand_err_reachable_cm", s.hand_err_reachable_cm},
          {"foot_err_reachable_cm", s.foot_err_reachable_cm},
          {"hand_unreachable_cm", s.hand_unreachable_cm},
          {"foot_unreachable_cm", s.foot_unreachable_cm},
          {"foot_crossing_cm", s.foot_crossing_cm},
          {"swing_foot_err_cm", s.swing_foot_err_cm},
          {"swing_foot_err_reachable_cm", s.swing_foot_err_reachable_cm},
          {"swing_foot_unreachable_cm", s.swing_foot_unreachable_cm},
          {"swing_foot_frames", s.swing_foot_frames},
          {"unstable_frames", s.unstable_frames},
          {"held_frames", s.held_frames},
          {"retried_frames", s.retried_frames},
          {"legs_held_frames", s.legs_held_frames},
          {"min_stability_margin_cm", s.min_stability_margin_cm},
          {"support_changes", s.support_changes},
          {"single_support_frames", s.single_support_frames},
          {"joint_speed_violation_frames", s.joint_speed_violation_frames},
          {"max_joint_speed_ratio", s.max_joint_speed_ratio},
          {"head_err_deg", s.head_err_deg},
          {"head_err_max_deg", s.head_err_max_deg},
          {"head_frames", s.head_frames}};
}

nlohmann::json errorDefinitions() {
  return {{"hand_err_cm", "seed: |generated - mapped target|, mean over frames and both hands"},
          {"foot_err_cm", "seed: |generated - mapped target|, mean over frames and both feet"},
          {"hand_err_reachable_cm",
           "|generated - mapped target clamped into the arm's reachable shell|"},
          {"foot_err_reachable_cm",
           "|generated - mapped target clamped into the leg's reachable shell|"},
          {"hand_unreachable_cm",
           "|mapped - clamped target|: floor of hand_err_cm that no IK can remove"},
          {"foot_unreachable_cm", "|mapped - clamped target| for the feet"},
          {"foot_crossing_cm",
           "half the amount by which the mapped left sole is less than a sole width (SRDF "
           "rectangle) left of the right one: floor of foot_err_cm for soles that do not "
           "overlap side by side"},
          {"swing_foot_err_cm",
           "|generated - mapped target| of the lifted foot, mean over the frames in which the "
           "human stands on one leg (swing_foot_frames), whatever the robot's support"},
          {"swing_foot_err_reachable_cm",
           "the same against the target clamped into the leg's reachable shell"},
          {"swing_foot_unreachable_cm",
           "|mapped - clamped target| of the lifted foot: floor of swing_foot_err_cm"},
          {"joint_speed_violation_frames",
           "frames in which a joint moves faster than its URDF velocity limit (|dq / dt| > "
           "limit, against the previous output)"},
          {"max_joint_speed_ratio", "max over frames and joints of |dq / dt| / limit"},
          {"head_err_deg",
           "--head-gaze: angle between the human head's gaze relative to the torso and the "
           "robot head's (HeadYaw, HeadPitch), mean over head_frames (0 without --head-gaze)"}};
}

nlohmann::json variantJson(const VariantBenchmark& v, const char* variant) {
  nlohmann::json out = summaryFields(v.summary);
  out["recheck_unstable_frames"] = v.recheck_unstable_frames;
  if (v.hand_floor_cm) out["hand_floor_cm"] = *v.hand_floor_cm;
  if (v.foot_floor_cm) out["foot_floor_cm"] = *v.foot_floor_cm;
  if (v.swing_foot_floor_cm) out["swing_foot_floor_cm"] = *v.swing_foot_floor_cm;
  out["variant"] = variant;
  return out;
}

nlohmann::json liveJson(const LiveBenchmark& live) {
  nlohmann::json out = summaryFields(live.summary);
  out["file"] = live.file;
  out["faults"] = {{"loss", live.faults.loss},
                   {"reorder", live.faults.reorder},
                   {"duplicate", live.faults.duplicate},
                   {"garbage", live.faults.garbage}};
  const mxtp::SenderStats& sent = live.sent;
  out["sent"] = {
      {"frames", sent.frames},       {"datagrams", sent.datagrams},   {"lost", sent.lost},
      {"reordered", sent.reordered}, {"duplicated", sent.duplicated}, {"garbage", sent.garbage}};
  out["packets"] = live.received.packets;
  out["lost"] = live.received.lost;
  out["reordered"] = live.received.reordered;
  out["duplicated"] = live.received.duplicated;
  out["malformed"] = live.received.malformed;
  out["stalls"] = live.stalls;
  out["outputs"] = live.outputs;
  out["recheck_unstable_outputs"] = live.recheck_unstable_outputs;
  out["dropped_frames"] = live.dropped_frames;
  return out;
}

}  // namespace

nlohmann::json toJson(const ImitationSummary& summary) {
  nlohmann::json out = summaryFields(summary);
  out["error_definitions"] = errorDefinitions();
  return out;
}

nlohmann::json toJson(const ImitationBenchmark& benchmark) {
  nlohmann::json recordings = nlohmann::json::array();
  for (const RecordingBenchmark& r : benchmark.recordings) {
    nlohmann::json entry = variantJson(r.improved, "improved");
    entry["file"] = r.file;
    entry["frame_by_frame"] = variantJson(r.frame_by_frame, "frame_by_frame");
    entry["seed"] = variantJson(r.seed, "seed");
    recordings.push_back(entry);
  }
  nlohmann::json out = {
      {"data", benchmark.data_dir}, {"repeat", benchmark.repeat}, {"recordings", recordings}};
  out["timing"] =
      "per frame: median over `repeat` passes of wall-clock (mean_ms, p50_ms, p99_ms, max_ms) "
      "and thread CPU time (cpu_*); one core";
  out["error_definitions"] = errorDefinitions();
  out["error_definitions"]["variant"] =
      "improved: ImitationParams{} (capture-point stepping with planted feet, LM finish for "
      "arms, LM foot IK, workspace clamp, leg levelling, the foot that missed sets the support "
      "plane, retry from the last stable legs, gentle touch-down, hand speed limit in single "
      "support only, every joint within its URDF velocity limit); frame_by_frame: "
      "ImitationParams::frameByFrame() (the same with the seed's "
      "frame-by-frame offset control and Eq. 2.12 lean, early single-support entry); seed: "
      "ImitationParams::faithful()";
  out["error_definitions"]["hand_floor_cm"] =
      "certified joint-limit floor of hand_err_cm: mean over frames and both arms of the "
      "distance from the mapped target to the nearest tip position over the arm's joint limits "
      "(branch and bound, lower bounds within 0.02 cm); no pose does better";
  if (benchmark.live) out["live"] = liveJson(*benchmark.live);
  return out;
}

}  // namespace mobimo::imitation
