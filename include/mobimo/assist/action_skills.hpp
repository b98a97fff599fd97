#pragma once
// The executor's only view of the robot: one PDDL action in, one world::SkillResult out.
//
// An ActionSkills implementation binds the domain's actions (move, approach, grasp, drop, give,
// arrange, pick, pour, drink) to something that carries them out: the simulated household of
// simulated_household.hpp (a discrete-event simulation with fault injection) or the robot's real
// navigation and manipulation skills. The executor (executor.hpp) never knows which.
#include <string>
#include <string_view>
#include <vector>

#include "mobimo/assist/knowledge_base.hpp"
#include "mobimo/world/skill_result.hpp"

namespace mobimo::assist {

/// One plan step: a PDDL action and its arguments (object names, lowercase), e.g.
/// `(grasp omnirob c1 shelf-left)`.
struct PlanAction {
  std::string name;
  std::vector<std::string> args;

  /// "(grasp omnirob c1 shelf-left)"
  std::string text() const;
  bool operator==(const PlanAction&) const = default;
};

/// Parses "(name arg ...)" (case-insensitive, as the planner prints steps). Throws
/// std::invalid_argument naming the text when it is not one parenthesised action.
PlanAction parsePlanAction(std::string_view text);

/// The fill level one pour reached against the level it aimed at.
struct PourRecord {
  double target_mm = 0.0;
  double level_mm = 0.0;  ///< true level at the end
  double error_mm() const { return level_mm - target_mm; }
};

/// Carries out plan actions. Calls come from one thread (the executor's).
class ActionSkills {
 public:
  virtual ~ActionSkills() = default;

  /// Runs `action` until it succeeds, fails or is interrupted. Polls `hooks.stop_requested` at
  /// every control step and then brakes (kInterrupted); reports progress in [0, 1] and the base
  /// pose through the hooks. Never throws for an action that fails in the world; throws
  /// std::invalid_argument for an action it does not know.
  virtual world::SkillResult execute(const PlanAction& action, const world::SkillHooks& hooks) = 0;

  /// The robot's own state as its sensors know it (localization, gripper): in compiled form the
  /// facts whose subject is the robot (`in-room`, `at`, `arm-empty`) and the `position` facts of
  /// what it holds. After an action that did not succeed (a braked approach has left its base)
  /// the executor writes these to the knowledge base so that it stays true to the world.
  virtual std::vector<KbFact> robotFacts() const = 0;

  /// Simulated (or, on a robot, elapsed) time [s].
  virtual double now() const = 0;
};

/// Ground truth of a world the executor can check itself against (a simulation knows it; a real
/// robot would answer from perception).
class WorldObserver {
 public:
  virtual ~WorldObserver() = default;
  /// Every fact of the world in compiled predicate form (as KnowledgeBase stores them), sorted.
  virtual std::vector<KbFact> observedFacts() const = 0;
};

}  // namespace mobimo::assist
