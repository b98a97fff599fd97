// The domestic domain's actions bound to the real navigation and manipulation skills.
#include "mobimo/assist/robot_skills.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "mobimo/core/kinematics.hpp"
#include "mobimo/manip/grasp_poses.hpp"
#include "mobimo/manip/ompl_arm_peer.hpp"
#include "mobimo/world/world_collision.hpp"
#include "mobimo/world/world_pddl.hpp"

namespace mobimo::assist {
namespace {

double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

world::SkillResult refuse(world::SkillStatus status, std::string reason) {
  world::SkillResult r;
  r.status = status;
  r.reason = std::move(reason);
  return r;
}

const std::string& arg(const PlanAction& a, std::size_t i) {
  if (i >= a.args.size())
    throw std::invalid_argument(a.text() + ": expected " + std::to_string(i + 1) + " arguments");
  return a.args[i];
}

// What an injected fault says, per action (the seed's failures were mostly perception).
std::string faultReason(const std::string& action) {
  if (action == "grasp") return "the grasp missed: the object was not detected well enough";
  if (action == "drop") return "the drop failed: no free placement was detected";
  if (action == "drink") return "the person did not drink: the mouth was not detected";
  return "the " + action + " failed";
}

// Where on its surface a placement is reachable from the work poses in front of furniture:
// within `depth` of the front edge (+x of the furniture) and away from the side panels.
bool nearFront(const world::Furniture& f, const Eigen::Vector3d& p, double depth) {
  const Eigen::Vector2d d = p.head<2>() - f.pose.head<2>();
  const double c = std::cos(f.pose.z()), s = std::sin(f.pose.z());
  const double x = c * d.x() + s * d.y(), y = -s * d.x() + c * d.y();
  return x > f.size.x() / 2 - depth && std::abs(y) < f.size.y() / 2 - 0.25;
}

}  // namespace

Domain restrictPourTo(Domain domain, const std::string& furniture_type) {
  const auto pour = domain.findAction("pour");
  const auto at = domain.findPredicate("at");
  const auto place = domain.findType(furniture_type);
  const auto robot = domain.findType("robot");
  if (!pour || !at || !place || !robot)
    throw std::invalid_argument("restrictPourTo: domain " + domain.name +
                                " needs a pour action, an `at` function and the types robot and " +
                                furniture_type);
  Action& a = domain.actions[static_cast<std::size_t>(*pour)];
  int r = -1;
  for (int i = 0; i < a.num_parameters && r < 0; ++i)
    for (const int t : a.variables[static_cast<std::size_t>(i)].types)
      if (domain.isSubtype(t, *robot)) r = i;
  if (r < 0) throw std::invalid_argument("restrictPourTo: pour has no robot parameter");
  const int v = static_cast<int>(a.variables.size());
  a.variables.push_back(Variable{"?pour-place", {*place}});
  Formula at_place;
  at_place.kind = Formula::Kind::Atom;
  at_place.predicate = *at;
  at_place.args = {Term::variable(r), Term::variable(v)};
  Formula exists;
  exists.kind = Formula::Kind::Exists;
  exists.variables = {v};
  exists.children = {std::move(at_place)};
  Formula both;
  both.kind = Formula::Kind::And;
  both.children = {std::move(a.precondition), std::move(exists)};
  a.precondition = std::move(both);
  return domain;
}

std::map<std::string, double> RobotSkillsOptions::defaultFailureRates() {
  return {{"grasp", 0.10}, {"drop", 0.11}, {"drink", 0.23}};
}

RobotSkills::RobotSkills(const Domain& domain, std::shared_ptr<manip::ManipSetup> setup,
                         world::WorldState state, RobotSkillsOptions options)
    : domain_(domain),
      setup_(std::move(setup)),
      state_(std::move(state)),
      options_(std::move(options)),
      rng_(options_.seed) {
  if (!setup_) throw std::invalid_argument("RobotSkills: no manipulation setup");
  robot_ = state_.description().robot.name;
  const auto robot_type = domain_.findType("robot");
  bool known = false;
  for (const auto& c : domain_.constants)
    for (const int t : c.types)
      known = known || (c.name == robot_ && robot_type && t == *robot_type);
  if (!known)
    throw std::invalid_argument("RobotSkills: the world's robot '" + robot_ +
                                "' is no robot constant of domain " + domain_.name);
  if (state_.arm.size() == 0) state_.arm = state_.description().robot.travel_pose;
  sim_now_s_ = state_.time_s;
  rebuildNavigator();
  trace_.push_back(state_.base_pose.head<2>());
}

void RobotSkills::rebuildNavigator() {
  nav_ = std::make_unique<nav::Navigator>(
      nav::Navigator::fromWorld(state_, options_.grid_resolution, options_.nav));
  nav::NavParams escape = options_.nav;
  escape.clearance = 0.0;
  escape_nav_ = std::make_unique<nav::Navigator>(
      nav::Navigator::fromWorld(state_, options_.grid_resolution, escape));
}

world::SkillResult RobotSkills::drive(const Eigen::Vector3d& goal, const nav::Navigator& nav,
                                      const world::SkillHooks& hooks, double* plan_ms) {
  const Eigen::Vector3d before = state_.base_pose;
  world::SkillResult r = nav::move(state_, goal, nav, hooks);
  *plan_ms += r.plan_ms;
  const Eigen::Vector3d reached = state_.base_pose;
  state_.base_pose = before;
  manip::moveBase(*setup_, state_, reached);  // the held object rides along with the hand
  return r;
}

world::SkillResult RobotSkills::leaveTightSpot(const world::SkillHooks& hooks, double* plan_ms) {
  if (nav_->checker().isValid(state_.base_pose)) return refuse(world::SkillStatus::kSucceeded, "");
  // closer to something than the planner's clearance (tracking error at a work pose): out to
  // the nearest pose with the clearance, planned without it
  const auto out = nav_->nearestFreePose(state_.base_pose, 0.5);
  if (!out) return refuse(world::SkillStatus::kNoPath, "the base is boxed in");
  ++escapes_;
  const std::string at = state_.at;
  world::SkillResult r = drive(*out, *escape_nav_, hooks, plan_ms);
  if (r.ok()) state_.at = at;  // still in front of what it approached
  return r;
}

double RobotSkills::now() const {
  const std::lock_guard lock(mutex_);
  return std::max(sim_now_s_, state_.time_s);
}

std::string RobotSkills::problemText(const std::string& problem_name,
                                     const std::string& goal) const {
  const std::lock_guard lock(mutex_);
  return world::pddlProblem(
      state_, problem_name, domain_.name, goal,
      [this](const std::string& type) { return domain_.findType(type).has_value(); });
}

std::vector<KbFact> RobotSkills::observedFacts() const {
  const std::lock_guard lock(mutex_);
  const Problem p = parseProblem(problemText("observed"), domain_, "<world>");
  std::set<KbFact> facts(drank_.begin(), drank_.end());
  for (const GroundAtom& a : p.init) {
    KbFact f;
    f.predicate = domain_.predicates[static_cast<std::size_t>(a.predicate)].name;
    for (const int o : a.args) f.args.push_back(p.objects[static_cast<std::size_t>(o)].name);
    facts.insert(std::move(f));
  }
  return {facts.begin(), facts.end()};
}

std::vector<KbFact> RobotSkills::robotFacts() const {
  std::vector<KbFact> out;
  for (const KbFact& f : observedFacts()) {
    const bool robot_subject = !f.args.empty() && f.args[0] == robot_;
    const bool held = f.predicate == "position" && f.args.size() == 2 && f.args[1] == robot_;
    if (robot_subject || held) out.push_back(f);
  }
  return out;
}

std::vector<Eigen::Vector3d> RobotSkills::placements(const std::string& object,
                                                     const std::string& furniture, int count,
                                                     std::uint64_t seed) const {
  const std::lock_guard lock(mutex_);
  const world::WorldDescription& d = state_.description();
  const world::Object* o = d.findObject(object);
  const world::Furniture* f = d.findFurniture(furniture);
  if (!o) throw std::invalid_argument("unknown object '" + object + "'");
  if (!f) throw std::invalid_argument("unknown furniture '" + furniture + "'");
  // room for the fingers around it: neighbours closer than that block the grasp's close-in
  collision::Shape padded = o->geometry;
  if (auto* c = std::get_if<collision::Cylinder>(&padded)) c->radius += kPlacementClearance;
  if (auto* b = std::get_if<collision::Box>(&padded))
    b->size.head<2>().array() += 2.0 * kPlacementClearance;
  manip::PlacementProbe probe(padded);
  world::CollisionParams env;
  world::WorldState others = state_;
  // the object itself is not in the way of its own placement
  others.object(object).position = Eigen::Vector3d(1e3, 1e3, -1e3);
  world::addEnvironment(probe.world(), others, env);
  std::vector<Eigen::Vector3d> out;
  for (const manip::Surface& s : manip::furnitureSurfaces(*f)) {
    // a shelf's middle board (arm height); the top of anything else
    if (f->type == "shelf" && s.pose.translation.z() < 0.6) continue;
    if (f->type == "shelf" && s.pose.translation.z() > 1.0) continue;
    for (const Eigen::Vector3d& p :
         manip::samplePlacements(probe, s, o->height, 40 * count, seed++, 0.06, furniture)) {
      if (nearFront(*f, p, 0.15)) out.push_back(p);
      if (static_cast<int>(out.size()) == count) return out;
    }
  }
  return out;
}

void RobotSkills::moveObject(const std::string& object, const std::string& furniture) {
  const std::lock_guard lock(mutex_);
  if (state_.attached() == object)
    throw std::invalid_argument("moveObject: the robot holds '" + object + "'");
  std::vector<Eigen::Vector3d> spots;
  for (int attempt = 0; attempt < 8 && spots.empty(); ++attempt)
    spots = placements(object, furniture, 1, rng_());
  if (spots.empty())
    throw std::invalid_argument("moveObject: no free placement for '" + object + "' on '" +
                                furniture + "'");
  world::ObjectState& o = state_.object(object);
  o.position = spots.front();
  o.position.z() -= 0.002;  // resting on the surface
  o.on = furniture;
  o.surface.clear();
  for (const manip::Surface& s :
       manip::furnitureSurfaces(*state_.description().findFurniture(furniture))) {
    if (std::abs(s.pose.translation.z() - (spots.front().z() - 0.002 -
                                           state_.description().findObject(object)->height / 2)) <
        0.01)
      o.surface = s.name.substr(s.name.find('/') + 1);
  }
}

void RobotSkills::setDoor(const std::string& room_a, const std::string& room_b, bool open) {
  const std::lock_guard lock(mutex_);
  for (const world::Door& d : state_.description().doors) {
    if ((d.rooms[0] == room_a && d.rooms[1] == room_b) ||
        (d.rooms[0] == room_b && d.rooms[1] == room_a)) {
      state_.setDoorOpen(d.name, open);
      rebuildNavigator();
      return;
    }
  }
  throw std::invalid_argument("setDoor: no door between '" + room_a + "' and '" + room_b + "'");
}

void RobotSkills::applyFacts(const std::vector<KbFact>& added, const std::vector<KbFact>& removed) {
  const std::lock_guard lock(mutex_);
  if (executing_) {  // the executing thread applies it at its next control step
    pending_.emplace_back(added, removed);
    return;
  }
  for (const KbFact& f : removed)
    if (f.predicate == "connected" && f.args.size() == 2) setDoor(f.args[0], f.args[1], false);
  for (const KbFact& f : added) {
    if (f.predicate == "connected" && f.args.size() == 2) setDoor(f.args[0], f.args[1], true);
    if (f.predicate == "position" && f.args.size() == 2 &&
        state_.description().findFurniture(f.args[1]) && state_.object(f.args[0]).on != f.args[1])
      moveObject(f.args[0], f.args[1]);
  }
}

void RobotSkills::applyPending() {
  std::vector<std::pair<std::vector<KbFact>, std::vector<KbFact>>> pending;
  {
    const std::lock_guard lock(mutex_);
    pending.swap(pending_);
  }
  for (const auto& [added, removed] : pending) {
    const std::lock_guard lock(mutex_);
    const bool was = executing_;
    executing_ = false;
    applyFacts(added, removed);
    executing_ = was;
  }
}

world::SkillResult RobotSkills::stowArm(const world::SkillHooks& hooks) {
  const Eigen::VectorXd& travel = state_.description().robot.travel_pose;
  if (travel.size() != state_.arm.size() ||
      (state_.arm - travel).cwiseAbs().maxCoeff() < kStowTolerance)
    return refuse(world::SkillStatus::kSucceeded, "");
  manip::ArmChecker checker = setup_->makeChecker(state_);
  // straight in joint space when that is free, else RRTConnect (the manip module's OMPL peer) to
  // the travel pose's tip pose, then straight on to the travel pose
  std::vector<Eigen::VectorXd> path{state_.arm};
  if (!checker.segmentValid(state_.arm, travel, 0.02)) {
    core::ChainData data(setup_->chain());
    const core::Transform tip = core::chainForwardKinematics(setup_->chain(), data, travel);
    manip::OmplArmOptions ompl;
    ompl.time_s = 0.5;
    ompl.seed = static_cast<std::uint32_t>(rng_());
    const manip::OmplArmResult plan = manip::solveArmWithOmpl(checker, state_.arm, {tip}, ompl);
    if (!plan.solved) {
      ++stows_skipped_;  // drive with the arm as it is (the grid footprint is the travel pose's)
      return refuse(world::SkillStatus::kSucceeded, "");
    }
    path.insert(path.end(), plan.path.begin() + 1, plan.path.end());
  }
  if (checker.segmentValid(path.back(), travel, 0.02)) path.push_back(travel);
  // executed at kStowSpeed, the held object carried along, stop polled every step
  const double dt = 0.01;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::VectorXd from = path[i - 1], to = path[i];
    const int steps = std::max(
        1, static_cast<int>(std::ceil((to - from).cwiseAbs().maxCoeff() / kStowSpeed / dt)));
    for (int k = 1; k <= steps; ++k) {
      const Eigen::VectorXd q = from + (to - from) * (static_cast<double>(k) / steps);
      manip::moveBase(*setup_, state_, state_.base_pose, &q);
      state_.time_s += dt;
      if (hooks.pose) hooks.pose(state_.base_pose, state_.time_s);
      if (hooks.stop_requested && hooks.stop_requested())
        return refuse(world::SkillStatus::kInterrupted, "stopped on request while stowing the arm");
    }
  }
  return refuse(world::SkillStatus::kSucceeded, "");
}

world::SkillResult RobotSkills::moveTo(const Eigen::Vector3d& work_pose,
                                       const world::SkillHooks& hooks, double* plan_ms) {
  const Eigen::Vector3d now = state_.base_pose;
  if ((work_pose.head<2>() - now.head<2>()).norm() < 0.02 &&
      std::abs(control::wrapAngle(work_pose.z() - now.z())) < 0.02)
    return refuse(world::SkillStatus::kSucceeded, "");
  if (world::SkillResult s = stowArm(hooks); !s.ok()) return s;
  if (world::SkillResult s = leaveTightSpot(hooks, plan_ms); !s.ok()) return s;
  // the nearest pose the navigation checker accepts (the arm base stays near its work point)
  const auto goal = nav_->nearestFreePose(work_pose, 0.5);
  if (!goal)
    return refuse(world::SkillStatus::kUnreachable, "no free base pose near the work pose");
  const std::string at = state_.at;
  world::SkillResult r = drive(*goal, *nav_, hooks, plan_ms);
  if (r.ok()) state_.at = at;  // re-positioning in front of what it approached
  return r;
}

world::SkillResult RobotSkills::workPose(const std::string& place, const std::string& object,
                                         bool at_mouth, double reach,
                                         const world::SkillHooks& hooks, double* plan_ms) {
  const Eigen::Vector3d pose =
      manip::standoffBasePoseFor(*setup_, state_, place, reach, object, at_mouth);
  return moveTo(pose, hooks, plan_ms);
}

world::SkillResult RobotSkills::execute(const PlanAction& action, const world::SkillHooks& hooks) {
  RobotActionRecord record;
  record.action = action;
  // the fault of this call is drawn before it runs (same draws whatever happens)
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto rate = options_.failure_rates.find(action.name);
  const bool fault = u(rng_) < (rate == options_.failure_rates.end() ? 0.0 : rate->second);
  const double fault_at = 0.05 + 0.9 * u(rng_);  // of the main arm motion
  bool in_arm = false, fired = false, stopped = false;
  int segment = 0;
  double last_p = 0.0;
  world::SkillHooks inner;
  inner.pose = [&](const Eigen::Vector3d& pose, double t) {
    {
      const std::lock_guard lock(mutex_);
      sim_now_s_ = t;
    }
    if (options_.real_time_factor > 0.0) {
      if (wall_start_s_ < 0.0) wall_start_s_ = wallSeconds() - t / options_.real_time_factor;
      const double wait = wall_start_s_ + t / options_.real_time_factor - wallSeconds();
      if (wait > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    }
    trace_.push_back(pose.head<2>());
    applyPending();
    if (step_callback_) step_callback_(t);
    if (hooks.pose) hooks.pose(pose, t);
  };
  inner.progress = [&](double p) {
    if (!in_arm) {
      if (hooks.progress) hooks.progress(0.2 * p);
      return;
    }
    if (p + 1e-9 < last_p) ++segment;  // the next arm motion of the skill
    last_p = p;
    if (segment == 0 && hooks.progress) hooks.progress(0.2 + 0.75 * p);
  };
  double stop_seen_s = 0.0;
  inner.stop_requested = [&] {
    if (fault && in_arm && segment == 0 && last_p >= fault_at) {
      fired = true;
      return true;
    }
    if (hooks.stop_requested && hooks.stop_requested()) {
      if (!stopped) stop_seen_s = now();
      stopped = true;
      return true;
    }
    return false;
  };
  const auto arm_phase = [&] {
    in_arm = true;
    last_p = 0.0;
    segment = 0;
  };

  const double start = now();
  world::SkillResult r;
  double plan_ms = 0.0;
  // changes from other threads wait for a control step while the action runs (RAII: also
  // when the action throws for bad input)
  struct Executing {
    RobotSkills& self;
    explicit Executing(RobotSkills& s) : self(s) {
      const std::lock_guard lock(self.mutex_);
      self.executing_ = true;
    }
    ~Executing() {
      {
        const std::lock_guard lock(self.mutex_);
        self.executing_ = false;
      }
      self.applyPending();
    }
    Executing(const Executing&) = delete;
    Executing& operator=(const Executing&) = delete;
  } executing(*this);
  {
    const std::string& verb = action.name;
    if (verb == "move") {
      r = stowArm(inner);
      if (r.ok()) r = leaveTightSpot(inner, &plan_ms);
      if (r.ok()) {
        const Eigen::Vector3d before = state_.base_pose;
        r = nav::moveToRoom(state_, arg(action, 2), *nav_, inner);
        const Eigen::Vector3d reached = state_.base_pose;
        state_.base_pose = before;
        manip::moveBase(*setup_, state_, reached);  // the held object rides along
        plan_ms += r.plan_ms;
      }
    } else if (verb == "approach") {
      const std::string& target = arg(action, 1);
      if (!state_.description().findFurniture(target) && !state_.description().findPerson(target))
        throw std::invalid_argument(action.text() + ": unknown furniture or person '" + target +
                                    "'");
      r = workPose(target, "", false, options_.reach_m, inner, &plan_ms);
      if (r.ok()) state_.at = target;
    } else if (verb == "grasp" || verb == "drop" || verb == "give" || verb == "drink" ||
               verb == "pour") {
      const std::string& object = arg(action, 1);
      const std::string& target = arg(action, 2);
      if (!state_.description().findObject(object))
        throw std::invalid_argument(action.text() + ": unknown object '" + object + "'");
      // the base pose for this object (the approach chose one for the furniture as a whole)
      const std::string place = verb == "pour" ? state_.object(target).on : target;
      const std::string at = state_.at;
      if (at.empty() || at != place) {
        r = refuse(world::SkillStatus::kUnreachable,
                   "the robot is not at '" + place + "' (it is at '" + at + "')");
      }
      // from the work pose at the nominal reach, then (when the arm found no way: unreachable,
      // no path, blocked) from nearer and farther ones, as an operator would re-position
      const bool holding_for_pour = verb == "pour";
      const std::vector<double> reaches =
          holding_for_pour ? std::vector<double>{options_.pour_reach_m, options_.pour_reach_m + 0.1,
                                                 options_.pour_reach_m - 0.1, options_.reach_m}
                           : std::vector<double>{options_.reach_m, options_.reach_m - 0.15,
                                                 options_.reach_m + 0.1};
      bool poured = false;  // liquid reached the target in this call
      for (std::size_t k = 0; k < reaches.size() && !(at.empty() || at != place); ++k) {
        const std::string work_object =
            verb == "grasp" ? object : (verb == "pour" ? target : std::string());
        in_arm = false;  // a fault is drawn for the arm motion, not the re-positioning drive
        r = workPose(place, work_object, verb == "drink", reaches[k], inner, &plan_ms);
        if (!r.ok()) break;
        arm_phase();
        manip::SkillReport report;
        if (verb == "grasp") r = manip::grasp(*setup_, state_, object, target, inner, &report);
        if (verb == "drop") r = manip::drop(*setup_, state_, object, target, inner, &report);
        if (verb == "give") r = manip::give(*setup_, state_, object, target, inner, &report);
        if (verb == "pour") {
          r = manip::pour(*setup_, state_, object, target, inner, &report, rng_());
          if (report.pour && report.pour->poured_m3 > 0.0) {
            poured = true;
            pours_.push_back({1000.0 * report.pour->target_level_m, 1000.0 * report.pour->level_m});
          }
        }
        if (verb == "drink") {
          const std::string content = state_.object(object).content;
          r = manip::drink(*setup_, state_, object, target, inner, &report);
          if (r.ok()) drank_.insert(KbFact{"drank", {target, content, object}});
        }
        plan_ms += r.plan_ms;
        state_.at = at;
        const bool arm_found_no_way = r.status == world::SkillStatus::kUnreachable ||
                                      r.status == world::SkillStatus::kNoPath ||
                                      r.status == world::SkillStatus::kCollisionAhead;
        if (r.ok() || fired || stopped || !arm_found_no_way) break;
        ++repositionings_;
      }
      // the arm failed after the object changed hands (say the retreat after letting go): the
      // action's outcome holds in the world, and that is what the knowledge base must say
      // (a stopped pour that let liquid into the target: it holds the drink, at a lower level)
      const world::ObjectState& o = state_.object(object);
      const bool outcome =
          (verb == "grasp" && state_.attached() == object) ||
          ((verb == "drop" || verb == "give") && !state_.attached() && o.on == target) ||
          (verb == "pour" && poured && state_.object(target).content == o.content);
      if (!r.ok() && !fired && outcome) {
        ++outcomes_after_failure_;
        r.status = world::SkillStatus::kSucceeded;
        r.reason.clear();
      }
    } else {
      return refuse(world::SkillStatus::kBadInput, "no robot skill for '" + verb +
                                                       "' (the robot skills bind move, approach, "
                                                       "grasp, drop, pour, give, drink)");
    }
  }
  {
    const std::lock_guard lock(mutex_);
    sim_now_s_ = state_.time_s;
  }
  if (fired) {
    r.status = world::SkillStatus::kFailed;
    r.reason = faultReason(action.name) + " (injected at " +
               std::to_string(static_cast<int>(100 * fault_at)) + " % of the arm motion)";
  } else if (stopped && r.status == world::SkillStatus::kInterrupted) {
    last_stop_latency_s_ = now() - stop_seen_s;  // the step that saw the request to standstill
  }
  r.duration_s = now() - start;
  r.plan_ms = plan_ms;
  record.result = r;
  record.fault_injected = fired;
  record.plan_ms = plan_ms;
  records_.push_back(record);
  return r;
}

}  // namespace mobimo::assist
