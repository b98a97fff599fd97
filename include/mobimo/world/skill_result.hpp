#pragma once
// What every robot skill (navigation `move` / `approach`, manipulation `grasp` / `drop` / `pour` /
// `give` / `drink`) returns, and the hooks a caller (the executor) passes in. Plain data so that
// skills stay usable on their own, from the CLI, tests and the assistant's executor alike.
#include <Eigen/Core>

#include <functional>
#include <string>
#include <string_view>

namespace mobimo::world {

/// Why a skill ended; every failure is one a caller can act on (replan, retry, tell the user).
enum class SkillStatus {
  kSucceeded,
  kNoPath,          ///< the planner found no collision-free path within its budget
  kUnreachable,     ///< no base pose / arm configuration reaches the target
  kCollisionAhead,  ///< the path became blocked while executing (world changed)
  kObjectLost,      ///< the object is not where expected, or slipped from the gripper
  kInterrupted,     ///< the caller asked to stop; the robot braked
  kBadInput,        ///< unknown object, pose outside the map, wrong action arguments
  kFailed,          ///< an injected or simulated execution fault (e.g. a grasp that missed)
};

constexpr std::string_view toString(SkillStatus status) {
  switch (status) {
    case SkillStatus::kSucceeded: return "succeeded";
    case SkillStatus::kNoPath: return "no_path";
    case SkillStatus::kUnreachable: return "unreachable";
    case SkillStatus::kCollisionAhead: return "collision_ahead";
    case SkillStatus::kObjectLost: return "object_lost";
    case SkillStatus::kInterrupted: return "interrupted";
    case SkillStatus::kBadInput: return "bad_input";
    case SkillStatus::kFailed: return "failed";
  }
  return "unknown";
}

struct SkillResult {
  SkillStatus status = SkillStatus::kFailed;
  std::string reason;        ///< one sentence for a failure, empty on success
  double duration_s = 0.0;   ///< simulated execution time
  double plan_ms = 0.0;      ///< planning time (wall clock)
  bool ok() const { return status == SkillStatus::kSucceeded; }
};

/// Hooks from the caller. All optional; skills call them from the thread that runs them.
struct SkillHooks {
  /// Progress of the running skill in [0, 1].
  std::function<void(double)> progress;
  /// Polled at every control step; true = brake now and return kInterrupted.
  std::function<bool()> stop_requested;
  /// Robot state at every control step: base pose (x, y, theta) and simulated time.
  std::function<void(const Eigen::Vector3d& base_pose, double sim_time_s)> pose;
};

}  // namespace mobimo::world
