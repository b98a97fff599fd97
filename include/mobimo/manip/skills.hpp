#pragma once
// The manipulation skills grasp, drop, pour, give and drink (seed Section 6.4.2) as free
// functions over a mutable world::WorldState. Each plans with the PTRM of its orientation,
// executes with the task-space controller, moves the object in the state (attached to the
// tip while held) and returns a world::SkillResult. A failure leaves the state consistent:
// the arm where the controller stopped it, the object on its holder or in the gripper, never
// half-way.
//
//   manip::ManipSetup setup = manip::ManipSetup::fromWorldFile("worlds/apartment.yaml", "maps");
//   world::WorldState state = setup.initialState();
//   world::SkillResult r = manip::grasp(setup, state, "g6", "couch-table", hooks);
#include <mobimo/manip/arm_checker.hpp>
#include <mobimo/manip/grasp_poses.hpp>
#include <mobimo/manip/pour_flow.hpp>
#include <mobimo/manip/ptrm_planner.hpp>
#include <mobimo/manip/task_space_controller.hpp>
#include <mobimo/world/skill_result.hpp>
#include <mobimo/world/world.hpp>
#include <mobimo/world/world_state.hpp>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace mobimo::manip {

struct ManipParams {
  std::string chain_root = "lwr_link_0", chain_tip = "tcp", reference = "base_link";
  int map_nodes = 5000;      ///< road-maps built when no file is found
  double map_radius = 0.10;  ///< [m]
  double lift_m = 0.06;      ///< lift after a grasp, height above the surface before a drop
  double retreat_m = 0.10;   ///< back off along the approach after letting go
  double pour_angle = 2.6;   ///< [rad] largest turn about the approach axis while pouring
  PourFlowParams pour_flow;  ///< the stream and the level camera (pour_flow.hpp)
  double sip_angle = 0.5;    ///< [rad] tilt at the mouth
  PtrmQueryOptions query;
  ControllerParams controller;
  GraspSampling grasps;
};

/// The robot, its road-maps and the world description the skills work in. Owns everything it
/// refers to (heap members: safe to move).
class ManipSetup {
 public:
  ManipSetup(std::shared_ptr<const world::WorldDescription> description, std::string map_dir,
             ManipParams params = {});
  /// Throws world::WorldError on a bad file.
  static ManipSetup fromWorldFile(const std::string& path, const std::string& map_dir,
                                  ManipParams params = {});
  ~ManipSetup();
  ManipSetup(ManipSetup&&) noexcept;
  ManipSetup& operator=(ManipSetup&&) noexcept;

  const core::Model& model() const;
  const core::Chain& chain() const;
  const world::WorldDescription& description() const;
  const ManipParams& params() const { return params_; }
  world::WorldState initialState() const;
  /// The road-map of an orientation preset: map_dir/<name>.h5 when it exists and fits, else
  /// built (and saved there when map_dir is set). Throws PtrmFileError on a corrupt file.
  const PtrmMap& map(const std::string& orientation);
  PtrmPlanner& planner(const std::string& orientation);
  /// The arm checker of a state: the world's environment, the held object attached to the
  /// tip where the state has it, the base and arm of the state.
  ArmChecker makeChecker(const world::WorldState& state) const;
  /// The same with the held object at `held_in_tip` (tip frame) instead of where the state has it.
  ArmChecker makeChecker(const world::WorldState& state, const core::Transform& held_in_tip) const;
  /// Furniture by name or, for an empty name, the first with a support surface. Throws
  /// std::invalid_argument naming an unknown furniture.
  const world::Furniture& furnitureForBench(const std::string& name) const;
  /// Full robot configuration of a state (base pose and arm).
  Eigen::VectorXd configuration(const world::WorldState& state) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  ManipParams params_;
};

/// The support surfaces of a piece of furniture, in the world.
std::vector<Surface> furnitureSurfaces(const world::Furniture& furniture);
/// Base pose (x, y, yaw) facing an edge of the furniture with the arm base `reach` [m]
/// (horizontally) from the work point and at least 0.40 m outside the edge: the work point is
/// `toward` (world) with the edge nearest to it, or 0.15 m inside the front edge (+x of the
/// furniture) on the surfaces' centre line. A stand-in for `approach` (which uses the inverse
/// reachability map) when a skill runs on its own.
Eigen::Vector3d standoffBasePose(const ManipSetup& setup, const world::Furniture& furniture,
                                 double reach,
                                 const std::optional<Eigen::Vector3d>& toward = std::nullopt);
/// Same for a place name: furniture (working at `object` when it stands there, from the
/// nearest edge where the base with the arm as it is collides with nothing), or a person
/// (the arm base `reach` from their hand-over point, or from the mouth with `at_mouth`).
/// Throws std::invalid_argument on an unknown place.
Eigen::Vector3d standoffBasePoseFor(const ManipSetup& setup, const world::WorldState& state,
                                    const std::string& place, double reach,
                                    const std::string& object = "", bool at_mouth = false);
/// Put the base at `base_pose` (x, y, yaw) (and the arm at `arm`, dim chain dof, when given) and
/// carry the held object along, keeping the state consistent. A teleport without checks, for
/// running a skill on its own (the navigation skills do the real motion).
void moveBase(const ManipSetup& setup, world::WorldState& state, const Eigen::Vector3d& base_pose,
              const Eigen::VectorXd* arm = nullptr);

/// One action of the knowledge base: verb and arguments.
struct ManipAction {
  std::string verb, robot, object, target;  ///< target: furniture, vessel or person
  std::string place;  ///< where the robot must be: furniture of the object, or the person
};
/// Parse "grasp omnirob g6 couch-table" etc.; throws std::invalid_argument naming the unknown
/// verb, object, furniture or person, or the wrong argument count.
ManipAction parseAction(const std::string& text, const world::WorldState& state);

/// What a pour did to the liquid.
struct PourOutcome {
  double target_level_m = 0.0;
  double level_m = 0.0;     ///< true level in the target at the end
  double estimate_m = 0.0;  ///< the level camera's Kalman estimate at the end
  double poured_m3 = 0.0, spilled_m3 = 0.0;
  double discharge = 0.0;  ///< the pour's true C_d (the controller assumed the nominal one)
  bool occluded = false;   ///< the bottle hid the cup from the level camera
};

/// What a skill did, for reports and pictures.
struct SkillReport {
  std::string orientation = "upright";
  PtrmPath path;  ///< the main road-map query
  double path_length_m = 0.0, max_tracking_error_m = 0.0;
  std::map<std::string, std::string> changes;  ///< state changes, e.g. "g6.on": "omnirob"
  std::optional<PourOutcome> pour;             ///< pour only
};

world::SkillResult grasp(ManipSetup& setup, world::WorldState& state, const std::string& object,
                         const std::string& furniture, const world::SkillHooks& hooks = {},
                         SkillReport* report = nullptr);
world::SkillResult drop(ManipSetup& setup, world::WorldState& state, const std::string& object,
                        const std::string& furniture, const world::SkillHooks& hooks = {},
                        SkillReport* report = nullptr);
/// Carries the held `source` over `target`, tilts it until the level camera's estimate (with
/// the after-flow of tilting back) reaches ManipParams::pour_flow.target_level_m, tilts back.
/// The liquid follows pour_flow.hpp's model along the executed tilt; `seed` draws the pour's
/// true discharge coefficient, the camera's occlusion and noise. Stopped while liquid flows, the
/// bottle first turns back until the stream ends (a few degrees); what flowed stays poured.
world::SkillResult pour(ManipSetup& setup, world::WorldState& state, const std::string& source,
                        const std::string& target, const world::SkillHooks& hooks = {},
                        SkillReport* report = nullptr, std::uint64_t seed = 1);
world::SkillResult give(ManipSetup& setup, world::WorldState& state, const std::string& object,
                        const std::string& person, const world::SkillHooks& hooks = {},
                        SkillReport* report = nullptr);
world::SkillResult drink(ManipSetup& setup, world::WorldState& state, const std::string& vessel,
                         const std::string& person, const world::SkillHooks& hooks = {},
                         SkillReport* report = nullptr);
/// Dispatch a parsed action to its skill.
world::SkillResult runAction(ManipSetup& setup, world::WorldState& state, const ManipAction& action,
                             const world::SkillHooks& hooks = {}, SkillReport* report = nullptr);

}  // namespace mobimo::manip
