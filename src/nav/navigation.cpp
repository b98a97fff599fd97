#include <mobimo/nav/navigation.hpp>

#include <mobimo/core/model.hpp>
#include <mobimo/world/world_collision.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace mobimo::nav {

// ---- Navigator ----------------------------------------------------------------------------

Navigator::Navigator(world::OccupancyGrid grid, Footprint footprint, NavParams params)
    : grid_(std::make_unique<world::OccupancyGrid>(std::move(grid))), params_(std::move(params)) {
  // the pose changes by at most half an edge step between two checks: every footprint point
  // moves at most step/2 * sqrt(1 + reach^2) (x-y and theta share the C-space metric)
  const double edge_motion =
      0.5 * params_.planner.edge_resolution * std::sqrt(1.0 + footprint.reach * footprint.reach);
  checker_ =
      std::make_unique<GridChecker>(*grid_, std::move(footprint), params_.clearance + edge_motion);
}

Navigator Navigator::fromWorld(const world::WorldState& state, double resolution,
                               NavParams params) {
  const world::WorldDescription& w = state.description();
  world::OccupancyGrid grid = world::renderOccupancyGrid(w, state, resolution);
  const core::Model model = core::buildModelFromUrdfFile(w.robot.urdf);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq);
  const Eigen::Index arm = w.robot.travel_pose.size();
  if (arm > model.nq)
    throw std::invalid_argument(w.source + ": robot.travel_pose has " + std::to_string(arm) +
                                " values, the robot " + std::to_string(model.nq) + " joints");
  q.tail(arm) = w.robot.travel_pose;
  return Navigator(std::move(grid), robotFootprint(model, w.robot.urdf, q), std::move(params));
}

std::optional<Eigen::Vector3d> Navigator::nearestFreePose(const Eigen::Vector3d& near,
                                                          double radius) const {
  const double step = grid_->resolution;
  for (int ring = 0; ring * step <= radius; ++ring) {
    std::optional<Eigen::Vector3d> best;
    double best_d = 1e300;
    for (int i = -ring; i <= ring; ++i)
      for (int j = -ring; j <= ring; ++j) {
        if (std::max(std::abs(i), std::abs(j)) != ring) continue;
        for (int h = 0; h < 24; ++h) {
          const double dth = (h % 2 ? 1 : -1) * ((h + 1) / 2) * std::numbers::pi / 12;
          const Eigen::Vector3d p(near.x() + i * step, near.y() + j * step,
                                  control::wrapAngle(near.z() + dth));
          if (!checker_->isValid(p)) continue;
          const double d = std::hypot(i * step, j * step) + 0.1 * std::abs(dth);
          if (d < best_d) {
            best_d = d;
            best = p;
          }
          break;  // the smallest heading change at this cell
        }
      }
    if (best) return best;
  }
  return std::nullopt;
}

// ---- move ---------------------------------------------------------------------------------

namespace {
world::SkillResult failure(world::SkillStatus status, std::string reason, double plan_ms = 0) {
  world::SkillResult r;
  r.status = status;
  r.reason = std::move(reason);
  r.plan_ms = plan_ms;
  return r;
}

std::string poseText(const Eigen::Vector3d& p) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "(%.3f, %.3f, %.3f)", p.x(), p.y(), p.z());
  return buffer;
}
}  // namespace

world::SkillResult move(world::WorldState& state, const Eigen::Vector3d& goal, const Navigator& nav,
                        const world::SkillHooks& hooks, MoveReport* report) {
  MoveReport local;
  MoveReport& rep = report ? *report : local;
  const world::OccupancyGrid& grid = nav.grid();
  const NavParams& params = nav.params();
  if (!goal.allFinite() || !grid.containsPoint(goal.head<2>()))
    return failure(world::SkillStatus::kBadInput,
                   "goal " + poseText(goal) + " lies outside the map");
  const Eigen::Vector3d start = state.base_pose;
  if (!nav.checker().isValid(start))
    return failure(world::SkillStatus::kNoPath,
                   "the start pose " + poseText(start) + " is too close to an obstacle");
  if (!nav.checker().isValid(goal))
    return failure(world::SkillStatus::kNoPath,
                   "the goal pose " + poseText(goal) + " is blocked for the base and arm");
  rep.plan = planBasePath(nav.checker(), start, goal, params.planner);
  if (rep.plan.status != plan::PlannerStatus::Solved)
    return failure(
        world::SkillStatus::kNoPath,
        "no collision-free path within " + std::to_string(params.planner.time_limit_s) + " s",
        rep.plan.plan_ms);
  const std::vector<Eigen::Vector2d>& polygon = nav.footprint().polygon;
  rep.path_check =
      validatePath(grid, polygon, rep.plan.path, params.validate_step_m, params.validate_step_rad);
  if (!rep.path_check.valid)
    return failure(
        world::SkillStatus::kNoPath,
        "the validator rejects the planned path at " + poseText(*rep.path_check.first_collision),
        rep.plan.plan_ms);

  // execution: a seed per call, so that repeated moves see fresh noise, reproducibly
  world::NoiseParams noise = state.description().noise;
  noise.seed += static_cast<unsigned long long>(std::llround(state.time_s * 1000.0)) * 7919ULL;
  control::SimulatedBase base(noise, params.wheels, start);
  // safety monitor: brake before a pose that overlaps a blocked cell
  bool blocked = false;
  world::SkillHooks inner = hooks;
  Eigen::Vector3d last_pose = start;
  inner.pose = [&](const Eigen::Vector3d& pose, double t) {
    last_pose = pose;
    if (hooks.pose) hooks.pose(pose, state.time_s + t);
  };
  inner.stop_requested = [&] {
    if (footprintCollision(grid, polygon, base.pose())) blocked = true;
    return blocked || (hooks.stop_requested && hooks.stop_requested());
  };
  const auto waypoints = control::densifyPath(rep.plan.path, params.densify_m, params.densify_rad);
  rep.track = control::trackPath(waypoints, base, params.tracker, inner,
                                 params.time_limit_s + 3.0 * rep.plan.path_length_m);
  rep.trajectory_check = validatePath(grid, polygon, rep.track.trajectory, params.validate_step_m,
                                      params.validate_step_rad);
  // the state follows the robot whatever happened
  state.base_pose = rep.track.final_pose;
  state.time_s += rep.track.duration_s;
  if (rep.track.duration_s > 0) state.at.clear();

  world::SkillResult r;
  r.plan_ms = rep.plan.plan_ms;
  r.duration_s = rep.track.duration_s;
  if (blocked || !rep.trajectory_check.valid) {
    r.status = world::SkillStatus::kCollisionAhead;
    r.reason = "the base would touch an obstacle at " + poseText(rep.track.final_pose);
  } else if (rep.track.interrupted) {
    r.status = world::SkillStatus::kInterrupted;
    r.reason = "stopped on request at " + poseText(rep.track.final_pose);
  } else if (!rep.track.arrived) {
    r.status = world::SkillStatus::kFailed;
    r.reason = "the goal was not reached in time";
  } else {
    r.status = world::SkillStatus::kSucceeded;
  }
  return r;
}

world::SkillResult moveToRoom(world::WorldState& state, std::string_view room, const Navigator& nav,
                              const world::SkillHooks& hooks, MoveReport* report) {
  const world::Room* r = state.description().findRoom(room);
  if (!r) return failure(world::SkillStatus::kBadInput, "unknown room '" + std::string(room) + "'");
  const Eigen::Vector2d c = r->centroid();
  const auto goal = nav.nearestFreePose({c.x(), c.y(), state.base_pose.z()}, 4.0);
  if (!goal || !r->contains(goal->head<2>()))
    return failure(world::SkillStatus::kUnreachable, "no free base pose in room " + r->name);
  return move(state, *goal, nav, hooks, report);
}

// ---- approach -----------------------------------------------------------------------------

StancePlanner::StancePlanner(const reach::InverseReachabilityMap& irm) : selector_(irm) {}

void StancePlanner::setWorld(const world::WorldState& state) {
  collision::CollisionWorld& cw = selector_.robot().world();
  for (const std::string& name : added_) cw.removeObject(name);
  const std::vector<std::string> before = cw.objectNames();
  world::CollisionParams params;
  params.objects = false;  // the object to grasp sits at the tcp goal
  world::addEnvironment(cw, state, params);
  added_.clear();
  for (const std::string& name : cw.objectNames())
    if (std::find(before.begin(), before.end(), name) == before.end()) added_.push_back(name);
}

const char* toString(ApproachPurpose p) {
  switch (p) {
    case ApproachPurpose::Grasp:
      return "grasp";
    case ApproachPurpose::Drop:
      return "drop";
    case ApproachPurpose::HandOver:
      return "hand_over";
    case ApproachPurpose::Reach:
      return "reach";
  }
  return "unknown";
}

reach::StanceParams ApproachParams::defaultStance() {
  reach::StanceParams p;
  p.roll_pitch_tolerance = 0.2;
  p.refine = true;
  p.scene = true;
  return p;
}

namespace {

// tcp pose at `position` with the tool's z axis horizontal along yaw `phi` (side grasp)
core::Transform sideGrasp(const Eigen::Vector3d& position, double phi) {
  return core::transformFromXyzRpy(position, {0.0, std::numbers::pi / 2, phi});
}

double objectRadius(const world::Object& o) {
  if (const auto* c = std::get_if<collision::Cylinder>(&o.geometry)) return c->radius;
  if (const auto* s = std::get_if<collision::Sphere>(&o.geometry)) return s->radius;
  if (const auto* b = std::get_if<collision::Box>(&o.geometry)) return b->size.head<2>().norm() / 2;
  return 0.05;
}

// Free placements of `held` on the surfaces of `f`, nearest each surface's centre first.
std::vector<Eigen::Vector3d> dropSpots(const world::WorldState& state, const world::Furniture& f,
                                       const world::Object& held, const ApproachParams& params) {
  const world::WorldDescription& w = state.description();
  const double r = objectRadius(held);
  std::vector<Eigen::Vector3d> spots;
  for (const world::SupportSurface& s : f.surfaces) {
    std::vector<std::pair<double, Eigen::Vector3d>> free;
    const double hx = s.size.x() / 2 - r - params.drop_margin;
    const double hy = s.size.y() / 2 - r - params.drop_margin;
    if (hx < 0 || hy < 0) continue;
    constexpr double kStep = 0.05;
    for (double lx = -hx; lx <= hx + 1e-9; lx += kStep)
      for (double ly = -hy; ly <= hy + 1e-9; ly += kStep) {
        const Eigen::Vector3d p = f.toWorld({s.center.x() + lx, s.center.y() + ly, 0.0});
        bool clear = true;
        for (std::size_t i = 0; i < w.objects.size() && clear; ++i) {
          const world::ObjectState& o = state.objects()[i];
          if (w.objects[i].name == held.name || o.on != f.name || o.surface != s.name) continue;
          clear = (o.position.head<2>() - p.head<2>()).norm() >
                  r + objectRadius(w.objects[i]) + params.drop_margin;
        }
        if (clear)
          free.emplace_back(std::hypot(lx, ly),
                            Eigen::Vector3d(p.x(), p.y(), s.height + held.height / 2 + 0.01));
      }
    std::sort(free.begin(), free.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (int i = 0; i < std::min<int>(params.drop_spots, static_cast<int>(free.size())); ++i)
      spots.push_back(free[static_cast<std::size_t>(i)].second);
  }
  return spots;
}

}  // namespace

world::SkillResult approach(world::WorldState& state, std::string_view target, const Navigator& nav,
                            StancePlanner& stances, const world::SkillHooks& hooks,
                            std::string_view object, ApproachReport* report,
                            const ApproachParams& params) {
  ApproachReport local;
  ApproachReport& rep = report ? *report : local;
  const world::WorldDescription& w = state.description();
  // tcp goals (position, tool yaw) for the manipulation that follows
  std::vector<std::pair<Eigen::Vector3d, double>> goals;
  std::vector<double> directions;
  if (const world::Person* person = w.findPerson(target)) {
    rep.purpose = ApproachPurpose::HandOver;
    goals.emplace_back(person->toWorld(person->hand), person->pose.z() + std::numbers::pi);
  } else if (const world::Furniture* f = w.findFurniture(target)) {
    if (f->type == "shelf") {
      directions = {f->pose.z() + std::numbers::pi};
    } else {
      for (int k = 0; k < 4; ++k) directions.push_back(f->pose.z() + k * std::numbers::pi / 2);
    }
    std::vector<Eigen::Vector3d> positions;
    if (state.attached()) {
      rep.purpose = ApproachPurpose::Drop;
      positions = dropSpots(state, *f, *w.findObject(*state.attached()), params);
      if (positions.empty())
        return failure(world::SkillStatus::kUnreachable,
                       "no free place for " + *state.attached() + " on " + f->name);
    } else if (!object.empty()) {
      rep.purpose = ApproachPurpose::Grasp;
      if (!w.findObject(object))
        return failure(world::SkillStatus::kBadInput,
                       "unknown object '" + std::string(object) + "'");
      const world::ObjectState& o = state.object(object);
      if (o.on != f->name)
        return failure(world::SkillStatus::kObjectLost,
                       std::string(object) + " is not on " + f->name + " (it is on " + o.on + ")");
      positions.push_back(o.position);
    } else {
      rep.purpose = ApproachPurpose::Reach;
      const world::SupportSurface& s = f->surfaces.front();
      positions.push_back(f->toWorld({s.center.x(), s.center.y(), s.height + 0.1}));
    }
    for (const auto& p : positions)
      for (double phi : directions) goals.emplace_back(p, phi);
  } else {
    return failure(world::SkillStatus::kBadInput,
                   "unknown target '" + std::string(target) + "' (furniture or person)");
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::optional<reach::StanceResult> best;
  core::Transform best_goal;
  double best_distance = 1e300;
  rep.candidates_tried = 0;
  for (const auto& [position, phi] : goals) {
    const core::Transform tcp = sideGrasp(position, phi);
    ++rep.candidates_tried;
    const reach::StanceResult s = stances.selector().select(tcp, params.stance);
    if (!s.found) continue;
    const Eigen::Vector3d stance(s.x, s.y, control::wrapAngle(s.yaw));
    if (!nav.checker().isValid(stance)) continue;
    const double d = (stance.head<2>() - state.base_pose.head<2>()).norm() +
                     0.3 * std::abs(control::wrapAngle(stance.z() - state.base_pose.z()));
    if (d < best_distance) {
      best_distance = d;
      best = s;
      best_goal = tcp;
    }
    // grasp and hand-over: the first reachable direction of the nearest placement will do for
    // drops too; keep looking only among the directions of the same tcp position
  }
  const double select_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!best)
    return failure(world::SkillStatus::kUnreachable,
                   "no base pose from the inverse reachability map reaches the " +
                       std::string(toString(rep.purpose)) + " pose at " + std::string(target),
                   select_ms);
  rep.tcp_goal = best_goal;
  rep.stance = {best->x, best->y, control::wrapAngle(best->yaw)};
  rep.arm = best->q;
  rep.manipulability = best->manipulability;
  world::SkillResult r = move(state, rep.stance, nav, hooks, &rep.move);
  r.plan_ms += select_ms;
  if (r.ok()) state.at = std::string(target);
  return r;
}

}  // namespace mobimo::nav
