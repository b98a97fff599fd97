#pragma once
// The navigation skills `move` and `approach` (seed Section 6.4.1) as free functions over a world
// state: plan the base path on the grid map with BI²RRT*, shortcut it, check it with the
// independent validator, execute it with the closed-loop waypoint tracker on the simulated base,
// and leave the state consistent (base pose, time, what the robot is at) whatever happens.
//
//   auto nav = nav::Navigator::fromWorld(state, 0.05);       // grid, footprint, checker
//   world::SkillResult r = nav::move(state, {10, 12, 0}, nav);
//   nav::StancePlanner stances(irm);                         // omniRob inverse reachability map
//   stances.setWorld(state);
//   r = nav::approach(state, "couch-table", nav, stances, {}, "g5");   // to grasp g5 next
#include <mobimo/control/waypoint_tracker.hpp>
#include <mobimo/nav/base_planner.hpp>
#include <mobimo/nav/footprint_validator.hpp>
#include <mobimo/reach/inverse_reachability_map.hpp>
#include <mobimo/world/skill_result.hpp>

#include <memory>
#include <string_view>

namespace mobimo::nav {

struct NavParams {
  /// [m] kept between the footprint's disc cover and blocked cells by the planner: absorbs
  /// tracking errors and the pose change between two edge checks.
  double clearance = 0.04;
  BasePlannerParams planner;
  control::TrackerParams tracker;
  control::MecanumParams wheels;
  double densify_m = 0.1, densify_rad = 0.1;  ///< waypoint spacing handed to the tracker
  double validate_step_m = 0.01, validate_step_rad = 0.01;  ///< independent validator steps
  /// Execution time limit: this many seconds plus 3 s per metre of path.
  double time_limit_s = 30.0;
};

/// One map and robot footprint for the navigation skills (immutable; share it).
class Navigator {
 public:
  Navigator(world::OccupancyGrid grid, Footprint footprint, NavParams params = {});
  /// Grid rendered from the state at `resolution`; footprint of the world's robot (URDF) in its
  /// travel pose.
  static Navigator fromWorld(const world::WorldState& state, double resolution,
                             NavParams params = {});
  const world::OccupancyGrid& grid() const { return *grid_; }
  const GridChecker& checker() const { return *checker_; }
  const Footprint& footprint() const { return checker_->footprint(); }
  const NavParams& params() const { return params_; }
  /// Free pose closest to `near` (x-y spiral search, headings every 15 deg), if any within
  /// `radius` [m].
  std::optional<Eigen::Vector3d> nearestFreePose(const Eigen::Vector3d& near,
                                                 double radius = 2.0) const;

 private:
  std::unique_ptr<world::OccupancyGrid> grid_;  // stable address for the checker
  std::unique_ptr<GridChecker> checker_;
  NavParams params_;
};

struct MoveReport {
  BasePlan plan;
  control::TrackResult track;
  ValidationResult path_check;        ///< the planned (shortcut) path
  ValidationResult trajectory_check;  ///< the executed (true) trajectory
};

/// Move the base to `goal` (x, y, theta). Failures: kBadInput (goal outside the map), kNoPath
/// (start or goal blocked, planner budget spent, or the validator rejects the plan),
/// kCollisionAhead (the executed pose would overlap a blocked cell: braked), kInterrupted (stop
/// hook), kFailed (goal not reached in time). The state's base pose and time follow the
/// simulated robot in every case; `at` is cleared once the robot moved.
world::SkillResult move(world::WorldState& state, const Eigen::Vector3d& goal, const Navigator& nav,
                        const world::SkillHooks& hooks = {}, MoveReport* report = nullptr);

/// The PDDL action `move ?r ?from ?to`: to a free pose near the centroid of room `room`
/// (kBadInput for an unknown room).
world::SkillResult moveToRoom(world::WorldState& state, std::string_view room, const Navigator& nav,
                              const world::SkillHooks& hooks = {}, MoveReport* report = nullptr);

/// Stance queries on the omniRob inverse reachability map with the world's furniture, walls and
/// persons as obstacles (so that the arm configuration at the stance is collision free).
class StancePlanner {
 public:
  explicit StancePlanner(const reach::InverseReachabilityMap& irm);
  /// Put the furniture, walls, closed doors and persons of `state` into the stance checks
  /// (replaces what an earlier call added).
  void setWorld(const world::WorldState& state);
  reach::StanceSelector& selector() { return selector_; }

 private:
  reach::StanceSelector selector_;
  std::vector<std::string> added_;
};

enum class ApproachPurpose { Grasp, Drop, HandOver, Reach };
const char* toString(ApproachPurpose purpose);

struct ApproachParams {
  reach::StanceParams stance = defaultStance();
  int drop_spots = 6;         ///< free placements tried per surface, nearest the centre first
  double drop_margin = 0.03;  ///< [m] kept between the dropped object and others / the edge
  static reach::StanceParams defaultStance();
};

struct ApproachReport {
  ApproachPurpose purpose = ApproachPurpose::Reach;
  core::Transform tcp_goal;  ///< the grasp / drop / hand-over pose the stance was chosen for
  Eigen::Vector3d stance = Eigen::Vector3d::Zero();  ///< chosen base pose (x, y, yaw)
  Eigen::VectorXd arm;  ///< whole-body configuration of the IRM entry (dim nq)
  double manipulability = 0.0;
  int candidates_tried = 0;  ///< tcp poses queried
  MoveReport move;
};

/// Approach furniture or a person for the manipulation that comes next: the base pose is chosen
/// from the inverse reachability map for the tcp pose that manipulation needs:
///  - a person: the hand-over pose (hand point, tool pointing at the person);
///  - furniture, gripper full: a free placement of the held object on a support surface (drop);
///  - furniture and `object` given: the object's grasp pose (side grasp, tool horizontal);
///  - furniture otherwise: the centre of its first support surface.
/// Tool directions tried: into a shelf from its front; from the four sides of other furniture.
/// Among the stances found whose base pose is free, the nearest to the robot is driven to (move).
/// kBadInput: unknown target, object not on that furniture; kUnreachable: no stance.
world::SkillResult approach(world::WorldState& state, std::string_view target, const Navigator& nav,
                            StancePlanner& stances, const world::SkillHooks& hooks = {},
                            std::string_view object = "", ApproachReport* report = nullptr,
                            const ApproachParams& params = {});

}  // namespace mobimo::nav
