#pragma once
// A simulated household for the executor: a deterministic discrete-event simulation of the
// domestic domain's actions over its own world state (facts in compiled predicate form, as the
// knowledge base stores them) plus the robot's base pose on a 2-D layout.
//
// Each action is simulated by hand-written rules (not by the PDDL effects the executor applies to
// the knowledge base), so comparing the world's facts with the knowledge base's is an independent
// check of the executor. Navigation durations come from path lengths at the base's speed
// (trapezoidal profile, control step `control_step_s`); manipulation durations are a perception /
// planning phase plus an arm path at the TCP speed. Faults are injected per action type at rates
// that are parameters (defaults: the failure rates of the seed's Tables 6.2 and 6.3); a failed
// action leaves the world as it was. Same seed, same layout, same calls: same results.
#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "mobimo/assist/action_skills.hpp"
#include "mobimo/assist/pddl.hpp"

namespace mobimo::assist {

/// Where things are on the floor. Poses are (x [m], y [m], theta [rad]) in the map frame.
struct HouseholdLayout {
  std::string name;
  /// Base pose from which the robot manipulates at a piece of furniture or serves a person.
  std::map<std::string, Eigen::Vector3d> approach_poses;
  /// A point inside each room the robot passes when entering or leaving it [m].
  std::map<std::string, Eigen::Vector2d> room_centres;
  /// The passage between two rooms (key: the two room names, sorted) [m].
  std::map<std::pair<std::string, std::string>, Eigen::Vector2d> doors;
  Eigen::Vector3d robot_start = Eigen::Vector3d::Zero();
};

/// Reads a layout (JSON: {name, robot_start: [x, y, theta], approach_poses: {base: [x, y,
/// theta]}, room_centres: {room: [x, y]}, doors: [[room, room, x, y]]}). Throws
/// std::invalid_argument naming the file and the member at fault.
HouseholdLayout loadHouseholdLayout(const std::filesystem::path& path);
HouseholdLayout parseHouseholdLayout(const std::string& text, const std::string& file);

/// Timing and fault model of one action type.
struct ActionModel {
  double failure_rate = 0.0;   ///< probability that one execution fails (injected fault)
  double setup_s = 0.0;        ///< perception and motion planning before moving [s]
  double arm_path_m = 0.0;     ///< manipulation: TCP path length [m]
  double jitter = 0.1;         ///< relative standard deviation of the setup and arm durations
  std::string failure_reason;  ///< what a failure says, e.g. "the grasp missed the object"
};

struct HouseholdOptions {
  std::uint64_t seed = 1;
  double control_step_s = 0.02;  ///< simulated control period (pose and stop checks) [s]
  double base_speed = 0.3;       ///< cruise speed of the base [m/s]
  double base_accel = 0.5;       ///< acceleration and normal deceleration [m/s^2]
  double brake_decel = 5.0;      ///< deceleration of an interruption (brake) [m/s^2]
  double tcp_speed = 0.1;        ///< arm TCP speed during manipulation [m/s]
  /// Simulated seconds per wall-clock second; 0 runs as fast as possible (experiments, tests).
  double real_time_factor = 0.0;
  /// Per action name. Defaults: failure rates of the seed's Table 6.2 (grasp 10 %, drop 11 %) and
  /// Table 6.3 (drink 23 %), approach / move / pour 0 %; durations calibrated to the tables'
  /// mean runtimes (grasp 37.6 s, drop 34.1 s, pour 62.9 s, drink 57.1 s).
  std::map<std::string, ActionModel> actions = defaultActionModels();
  /// Pour: desired fill level [mm], inflow [mm/s], level camera noise [mm] at `level_rate_hz`,
  /// probability that the bottle occludes the camera (noise times `occluded_noise_factor`).
  double fill_target_mm = 80.0;
  double fill_inflow_mm_s = 4.0;
  double level_noise_mm = 4.0;
  double level_rate_hz = 10.0;
  double occlusion_rate = 0.2;
  double occluded_noise_factor = 4.0;
  double pour_stop_delay_s = 0.3;  ///< from the stop signal until the flow ends [s]

  static std::map<std::string, ActionModel> defaultActionModels();
};

class SimulatedHousehold final : public ActionSkills, public WorldObserver {
 public:
  /// The world starts as `problem`'s initial state; `domain` names its predicates. Throws
  /// std::invalid_argument when a base of the problem has no approach pose or a room no centre.
  SimulatedHousehold(const Domain& domain, const Problem& problem, HouseholdLayout layout,
                     HouseholdOptions options = {});

  world::SkillResult execute(const PlanAction& action, const world::SkillHooks& hooks) override;
  std::vector<KbFact> robotFacts() const override;
  double now() const override { return time_s_; }
  std::vector<KbFact> observedFacts() const override;

  /// Disturbances by someone else (the experiments' "moved objects and closed doors"): they
  /// change the world only; telling the knowledge base is the caller's (perception's) job.
  void moveObject(const std::string& object, const std::string& holder);
  void setDoor(const std::string& room_a, const std::string& room_b, bool open);
  /// A change someone else made that perception reported to the knowledge base: the simulated
  /// world follows it (hosted executor: a client's PATCH moves the object in the world too).
  /// Thread-safe, as are the fact queries.
  void applyFacts(const std::vector<KbFact>& added, const std::vector<KbFact>& removed);
  /// Called at every control step with the simulated time (disturbances are scheduled here).
  void setStepCallback(std::function<void(double sim_time_s)> callback) {
    step_callback_ = std::move(callback);
  }

  const Eigen::Vector3d& basePose() const { return pose_; }
  double baseSpeed() const { return speed_; }
  /// Simulated time from the last stop request to standstill [s] (negative: none yet).
  double lastStopLatency() const { return last_stop_latency_s_; }
  const std::vector<PourRecord>& pours() const { return pours_; }
  /// Path the base drove, one (x, y) per control step [m].
  const std::vector<Eigen::Vector2d>& trace() const { return trace_; }
  const HouseholdLayout& layout() const { return layout_; }
  const std::string& robot() const { return robot_; }

 private:
  bool has(const KbFact& fact) const;
  void insertFact(const KbFact& fact);
  void eraseFact(const KbFact& fact);
  std::string value(const std::string& fluent, const std::string& subject) const;
  void setValue(const std::string& fluent, const std::string& subject, const std::string& value);
  void unsetValue(const std::string& fluent, const std::string& subject);
  bool step(const world::SkillHooks& hooks);  ///< advances one control step; true = stop asked
  world::SkillResult drive(const std::vector<Eigen::Vector2d>& waypoints, double final_theta,
                           double setup_s, double jitter, const world::SkillHooks& hooks);
  world::SkillResult manipulate(const std::string& action, const world::SkillHooks& hooks,
                                bool* failed);
  double jittered(double value, double jitter);
  double pourLevel();
  world::SkillResult refuse(world::SkillStatus status, std::string reason) const;

  std::string robot_;
  HouseholdLayout layout_;
  HouseholdOptions options_;
  mutable std::recursive_mutex facts_mutex_;  ///< facts_ (read by other threads when hosted)
  std::set<KbFact> facts_;
  std::mt19937_64 rng_;
  double time_s_ = 0.0;
  Eigen::Vector3d pose_;
  double speed_ = 0.0;
  double last_stop_latency_s_ = -1.0;
  std::vector<PourRecord> pours_;
  std::vector<Eigen::Vector2d> trace_;
  std::function<void(double)> step_callback_;
  double wall_start_s_ = -1.0;
};

}  // namespace mobimo::assist
