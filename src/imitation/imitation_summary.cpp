#include <mobimo/imitation/imitation_summary.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

namespace mobimo::imitation {

ImitationSummary summarize(const std::vector<FrameResult>& frames, double rate_hz) {
  ImitationSummary s;
  s.frames = frames.size();
  s.rate_hz = rate_hz;
  if (frames.empty()) return s;
  std::vector<double> total, cpu;
  total.reserve(frames.size());
  cpu.reserve(frames.size());
  double hand = 0.0, foot = 0.0, iters = 0.0;
  double hand_reachable = 0.0, foot_reachable = 0.0, hand_unreachable = 0.0, foot_unreachable = 0.0;
  double foot_crossing = 0.0;
  double swing = 0.0, swing_reachable = 0.0, swing_unreachable = 0.0;
  double head = 0.0;
  s.min_stability_margin_cm = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameResult& f = frames[i];
    total.push_back(f.total_ms);
    cpu.push_back(f.cpu_ms);
    s.mapping_mean_ms += f.mapping_ms;
    s.stabilization_mean_ms += f.stabilization_ms;
    hand += 0.5 * (f.error[0] + f.error[1]);
    foot += 0.5 * (f.error[2] + f.error[3]);
    hand_reachable += 0.5 * (f.reachable_error[0] + f.reachable_error[1]);
    foot_reachable += 0.5 * (f.reachable_error[2] + f.reachable_error[3]);
    hand_unreachable += 0.5 * (f.unreachable[0] + f.unreachable[1]);
    foot_unreachable += 0.5 * (f.unreachable[2] + f.unreachable[3]);
    foot_crossing += f.foot_crossing;
    if (f.human_support != SupportMode::Double) {
      const auto lifted = static_cast<size_t>(f.human_support == SupportMode::Left ? Limb::RightLeg
                                                                                   : Limb::LeftLeg);
      swing += f.error[lifted];
      swing_reachable += f.reachable_error[lifted];
      swing_unreachable += f.unreachable[lifted];
      ++s.swing_foot_frames;
    }
    if (f.head_followed) {
      head += f.head_error;
      s.head_err_max_deg = std::max(s.head_err_max_deg, f.head_error * 180.0 / std::numbers::pi);
      ++s.head_frames;
    }
    iters += f.ik_iterations;
    s.ik_iters_max = std::max(s.ik_iters_max, f.ik_iterations);
    if (!f.stability.stable) ++s.unstable_frames;
    if (f.held) ++s.held_frames;
    if (f.retries > 0) ++s.retried_frames;
    if (f.legs_held) ++s.legs_held_frames;
    if (f.joint_speed_ratio > 1.0 + 1e-6) ++s.joint_speed_violation_frames;  // 1e-6: rounding
    s.max_joint_speed_ratio = std::max(s.max_joint_speed_ratio, f.joint_speed_ratio);
    s.min_stability_margin_cm = std::min(s.min_stability_margin_cm, 100.0 * f.stability.margin_m);
    if (i > 0 && f.robot_support != frames[i - 1].robot_support) ++s.support_changes;
    if (f.robot_support != SupportMode::Double) ++s.single_support_frames;
  }
  const double n = static_cast<double>(frames.size());
  s.mean_ms = std::accumulate(total.begin(), total.end(), 0.0) / n;
  s.mapping_mean_ms /= n;
  s.stabilization_mean_ms /= n;
  s.hand_err_cm = 100.0 * hand / n;
  s.foot_err_cm = 100.0 * foot / n;
  s.hand_err_reachable_cm = 100.0 * hand_reachable / n;
  s.foot_err_reachable_cm = 100.0 * foot_reachable / n;
  s.hand_unreachable_cm = 100.0 * hand_unreachable / n;
  s.foot_unreachable_cm = 100.0 * foot_unreachable / n;
  s.foot_crossing_cm = 100.0 * foot_crossing / n;
  if (s.head_frames > 0)
    s.head_err_deg = head * 180.0 / std::numbers::pi / static_cast<double>(s.head_frames);
  if (s.swing_foot_frames > 0) {
    const double m = static_cast<double>(s.swing_foot_frames);
    s.swing_foot_err_cm = 100.0 * swing / m;
    s.swing_foot_err_reachable_cm = 100.0 * swing_reachable / m;
    s.swing_foot_unreachable_cm = 100.0 * swing_unreachable / m;
  }
  s.ik_iters_mean = iters / n;
  std::sort(total.begin(), total.end());
  const auto percentile = [&](double p) {
    const auto k = static_cast<size_t>(std::ceil(p * n)) - 1;
    return total[std::min(k, total.size() - 1)];
  };
  s.cpu_mean_ms = std::accumulate(cpu.begin(), cpu.end(), 0.0) / n;
  std::sort(cpu.begin(), cpu.end());
  s.cpu_p99_ms = cpu[std::min(static_cast<size_t>(std::ceil(0.99 * n)) - 1, cpu.size() - 1)];
  s.cpu_max_ms = cpu.back();
  s.p50_ms = percentile(0.5);
  s.p99_ms = percentile(0.99);
  s.max_ms = total.back();
  return s;
}

}  // namespace mobimo::imitation
