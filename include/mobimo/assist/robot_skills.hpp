#pragma once
// The executor's actions carried out by the robot's real skills (issue 15 over issue 14): the
// navigation skills of `nav` (BI²RRT* on the grid map rendered from the world, tracked by the
// simulated mecanum base with its noise) and the manipulation skills of `manip` (PTRM queries,
// the task-space controller, attach / detach), over one world::WorldState. The world state is
// the ground truth the executor verifies against (WorldObserver): its facts are derived from the
// geometric state by world::pddlProblem, not from the PDDL effects the executor applies.
//
//   auto setup = std::make_shared<manip::ManipSetup>(description, "maps", params);  // PTRM
//   RobotSkills robot(domain, setup, world::WorldState(description), {});
//   KnowledgeBase kb(domain, "kb.sqlite");
//   kb.importProblem(parseProblem(robot.problemText("lab"), domain));
//   Executor executor(kb, robot, user);
//   executor.setObserver(&robot);
//   executor.run("(= (position c1) table)");
//
// Binding of the domestic domain's actions:
// | action                      | skills                                                        |
// |-----------------------------|---------------------------------------------------------------|
// | move ?r ?from ?to           | nav::moveToRoom (a free pose near the room's centroid)         |
// | approach ?r ?b              | nav::move to the work pose in front of furniture or a person   |
// | grasp ?r ?t ?f              | nav::move to the object's work pose, manip::grasp              |
// | drop ?r ?t ?f               | nav::move to the furniture's work pose, manip::drop            |
// | pour ?r ?from ?to           | nav::move to the target's work pose, manip::pour               |
// | give ?r ?t ?p / drink ?r ?v ?p | nav::move to the hand-over / mouth work pose, manip::give /
// drink | | arrange, pick (flowers)     | not bound: kBadInput "no skill" (no vase skill in
// `manip`)     | Work poses are manip::standoffBasePoseFor (the arm base `reach_m` from the work
// point, outside the furniture), moved to the nearest pose the navigation checker accepts.
//
// Faults are injected on top of the real motion at per-action rates (defaults: the seed's, as the
// simulated household): a faulty execution is stopped at a uniformly drawn point of its main arm
// motion (before the object changes hands), so the world stays consistent and the arm stays where
// it stopped. Someone else may move objects (to a free placement on other furniture) and close
// doors (the grid map is re-rendered). Simulated time is the world state's; every control step
// polls the stop hook (base: 20 Hz tracker, brakes at once; arm: 100 Hz controller).
#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "mobimo/assist/action_skills.hpp"
#include "mobimo/assist/pddl.hpp"
#include "mobimo/manip/skills.hpp"
#include "mobimo/nav/navigation.hpp"
#include "mobimo/world/world_state.hpp"

namespace mobimo::assist {

struct RobotSkillsOptions {
  std::uint64_t seed = 1;         ///< fault draws (the base noise seed is the world file's)
  double grid_resolution = 0.05;  ///< [m] of the navigation grid rendered from the world
  double reach_m = 0.70;          ///< arm base to work point at a work pose [m]
  double pour_reach_m = 0.45;     ///< the same for pour (the held bottle reaches beyond the hand)
  /// Injected fault probability per action name. Defaults: the seed's observed failure rates,
  /// grasp 10 % and drop 11 % (Table 6.2), drink 23 % (Table 6.3); others 0.
  std::map<std::string, double> failure_rates = defaultFailureRates();
  /// Simulated seconds per wall-clock second; 0 runs as fast as possible (experiments, tests).
  double real_time_factor = 0.0;
  nav::NavParams nav;
  static std::map<std::string, double> defaultFailureRates();
};

/// The domain with `pour` allowed only into a vessel standing on furniture of type
/// `furniture_type` (its precondition gains `(exists (?pour-place - TYPE) (= (at ?r)
/// ?pour-place))`). The seed's lab pours at the table only: its level camera looks down onto
/// the table "where we intend to perform pouring actions" (Section 6.6.3), and under a shelf's
/// next board the bottle cannot be held upright above a cup. With it the drinking plan from the
/// lab's start has the 16 steps the seed scheduled per run (Table 6.3: approach 8, grasp 3,
/// drop 3, pour 1, drink 1). Throws std::invalid_argument when the domain has no `pour` with a
/// robot parameter, no `at` function or no such type.
Domain restrictPourTo(Domain domain, const std::string& furniture_type);

/// What one action did, beside the executor's record.
struct RobotActionRecord {
  PlanAction action;
  world::SkillResult result;
  bool fault_injected = false;  ///< stopped by an injected fault (result.status = kFailed)
  double plan_ms = 0.0;         ///< wall time of the base and arm planning
};

class RobotSkills final : public ActionSkills, public WorldObserver {
 public:
  /// `setup` (robot model and PTRM maps, shared between runs) must describe the same world as
  /// `state`. Throws std::invalid_argument when the state's world has no robot of the domain.
  RobotSkills(const Domain& domain, std::shared_ptr<manip::ManipSetup> setup,
              world::WorldState state, RobotSkillsOptions options = {});

  world::SkillResult execute(const PlanAction& action, const world::SkillHooks& hooks) override;
  std::vector<KbFact> robotFacts() const override;
  double now() const override;
  /// The world state's facts (world::pddlProblem of the current state, parsed), plus the
  /// `drank` facts of the drinks served so far.
  std::vector<KbFact> observedFacts() const override;

  /// The current state as a PDDL problem of the domain (seeds a knowledge base).
  std::string problemText(const std::string& problem_name, const std::string& goal = "") const;

  // Disturbances by someone else; they change the world only (telling the knowledge base is
  // perception's job). Thread-safe with the fact queries.
  /// Puts `object` on a free placement of `furniture` (throws std::invalid_argument when the
  /// object is held or there is no free placement).
  void moveObject(const std::string& object, const std::string& furniture);
  /// Opens or closes the door between two rooms (re-renders the navigation grid).
  void setDoor(const std::string& room_a, const std::string& room_b, bool open);
  /// A change perception reported to the knowledge base (hosted executor): `position` changes
  /// move objects, removed / added `connected` facts close / open doors; other facts are ignored.
  /// From another thread while an action runs, it is applied at the action's next control step.
  void applyFacts(const std::vector<KbFact>& added, const std::vector<KbFact>& removed);
  /// Called at every control step with the simulated time (disturbances are scheduled here).
  void setStepCallback(std::function<void(double sim_time_s)> callback) {
    step_callback_ = std::move(callback);
  }

  const world::WorldState& state() const { return state_; }
  const std::string& robot() const { return robot_; }
  /// Path the base drove, one (x, y) per control step [m].
  const std::vector<Eigen::Vector2d>& trace() const { return trace_; }
  const std::vector<RobotActionRecord>& records() const { return records_; }
  /// Every pour's fill level against its target (manip::pour's stream and level camera).
  const std::vector<PourRecord>& pours() const { return pours_; }
  /// Drives that started with the arm out of its travel pose (its way back was not free).
  int stowsSkipped() const { return stows_skipped_; }
  /// Manipulations tried again from another work pose after the arm found no way.
  int repositionings() const { return repositionings_; }
  /// Drives out of a pose too near an obstacle for the planner (before a regular drive).
  int escapes() const { return escapes_; }
  /// Manipulations whose arm failed after the object changed hands (counted as succeeded).
  int outcomesAfterFailure() const { return outcomes_after_failure_; }
  /// Simulated time from the control step that saw the last stop request to standstill [s]
  /// (negative: none yet); the request waits at most one control step before it is seen.
  double lastStopLatency() const { return last_stop_latency_s_; }
  /// Free placements for objects on `furniture` within reach from its work poses (within 15 cm
  /// of its front edge, on a shelf's middle board), `kPlacementClearance` from anything else,
  /// drawn with `seed` (the experiments' random placements and moved objects).
  std::vector<Eigen::Vector3d> placements(const std::string& object, const std::string& furniture,
                                          int count, std::uint64_t seed) const;

 private:
  world::SkillResult dispatch(const PlanAction& action, const world::SkillHooks& hooks,
                              double* plan_ms);
  world::SkillResult moveTo(const Eigen::Vector3d& work_pose, const world::SkillHooks& hooks,
                            double* plan_ms);
  world::SkillResult workPose(const std::string& place, const std::string& object, bool at_mouth,
                              double reach, const world::SkillHooks& hooks, double* plan_ms);
  /// The arm back to the world's travel pose before the base drives (straight in joint space,
  /// checked densely with the held object; skipped when that motion is not free).
  world::SkillResult stowArm(const world::SkillHooks& hooks);
  void rebuildNavigator();
  void applyPending();
  /// nav::move with the held object carried along.
  world::SkillResult drive(const Eigen::Vector3d& goal, const nav::Navigator& nav,
                           const world::SkillHooks& hooks, double* plan_ms);
  /// Out of a pose nearer to obstacles than the planner's clearance, planned without it.
  world::SkillResult leaveTightSpot(
      const world::SkillHooks& hooks,
      double* plan_ms);  ///< changes reported while an action ran (executing thread)
  static constexpr double kStowTolerance = 1e-3;       ///< [rad]
  static constexpr double kStowSpeed = 0.5;            ///< [rad/s] of the fastest joint
  static constexpr double kPlacementClearance = 0.08;  ///< [m] free around a placed object

  const Domain& domain_;
  std::shared_ptr<manip::ManipSetup> setup_;
  world::WorldState state_;
  RobotSkillsOptions options_;
  std::string robot_;
  std::unique_ptr<nav::Navigator> nav_;
  std::unique_ptr<nav::Navigator> escape_nav_;  ///< the same map without the clearance
  std::set<KbFact> drank_;
  bool executing_ = false;  ///< under mutex_
  std::vector<std::pair<std::vector<KbFact>, std::vector<KbFact>>>
      pending_;  ///< under mutex_  ///< served drinks (geometry does not record them)
  mutable std::recursive_mutex mutex_;
  std::mt19937_64 rng_;
  double sim_now_s_ = 0.0;  ///< simulated time of the last control step
  double last_stop_latency_s_ = -1.0;
  int stows_skipped_ = 0;
  int repositionings_ = 0;
  int escapes_ = 0;
  int outcomes_after_failure_ = 0;
  double wall_start_s_ = -1.0;
  std::vector<Eigen::Vector2d> trace_;
  std::vector<RobotActionRecord> records_;
  std::vector<PourRecord> pours_;
  std::function<void(double)> step_callback_;
};

}  // namespace mobimo::assist
