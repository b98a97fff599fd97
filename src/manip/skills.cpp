// The manipulation skills over a world state (built only with the world module).
#ifdef MOBIMO_MANIP_HAS_WORLD
#include <mobimo/core/kinematics.hpp>
#include <mobimo/manip/pour_flow.hpp>
#include <mobimo/manip/ptrm_io.hpp>
#include <mobimo/manip/skills.hpp>
#include <mobimo/world/world_collision.hpp>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <numeric>
#include <optional>
#include <sstream>

namespace mobimo::manip {

using world::SkillResult;
using world::SkillStatus;

struct ManipSetup::Impl {
  std::shared_ptr<const world::WorldDescription> description;
  std::string map_dir;
  core::Model model;
  std::unique_ptr<core::Chain> chain;
  std::map<std::string, std::unique_ptr<PtrmMap>> maps;
  std::map<std::string, std::unique_ptr<PtrmPlanner>> planners;
};

ManipSetup::ManipSetup(std::shared_ptr<const world::WorldDescription> description,
                       std::string map_dir, ManipParams params)
    : impl_(std::make_unique<Impl>()), params_(std::move(params)) {
  if (!description) throw std::invalid_argument("ManipSetup: no world description");
  impl_->description = std::move(description);
  impl_->map_dir = std::move(map_dir);
  impl_->model = core::buildModelFromUrdfFile(impl_->description->robot.urdf);
  impl_->chain = std::make_unique<core::Chain>(impl_->model, params_.chain_root, params_.chain_tip);
}

ManipSetup ManipSetup::fromWorldFile(const std::string& path, const std::string& map_dir,
                                     ManipParams params) {
  return ManipSetup(std::make_shared<const world::WorldDescription>(world::loadWorld(path)),
                    map_dir, std::move(params));
}

ManipSetup::~ManipSetup() = default;
ManipSetup::ManipSetup(ManipSetup&&) noexcept = default;
ManipSetup& ManipSetup::operator=(ManipSetup&&) noexcept = default;

const core::Model& ManipSetup::model() const {
  return impl_->model;
}
const core::Chain& ManipSetup::chain() const {
  return *impl_->chain;
}
const world::WorldDescription& ManipSetup::description() const {
  return *impl_->description;
}
world::WorldState ManipSetup::initialState() const {
  return world::WorldState(impl_->description);
}

const PtrmMap& ManipSetup::map(const std::string& orientation) {
  auto& slot = impl_->maps[orientation];
  if (slot) return *slot;
  const std::string file =
      impl_->map_dir.empty()
          ? ""
          : (std::filesystem::path(impl_->map_dir) / (orientation + ".h5")).string();
  if (!file.empty() && std::filesystem::exists(file)) {
    auto loaded = std::make_unique<PtrmMap>(loadPtrm(file));
    checkPtrmFitsChain(*loaded, model(), chain());
    slot = std::move(loaded);
    return *slot;
  }
  PtrmBuildOptions o;
  o.orientation_name = orientation;
  o.orientation = presetOrientation(model(), chain(), orientation,
                                    model().findFrame(params_.reference) ? params_.reference : "");
  o.nodes = params_.map_nodes;
  o.edge_radius = params_.map_radius;
  const auto self = collision::CollisionWorld::fromUrdfFile(model(), description().robot.urdf);
  slot = std::make_unique<PtrmMap>(buildPtrm(model(), chain(), self, o));
  if (!file.empty()) {
    std::filesystem::create_directories(impl_->map_dir);
    savePtrm(*slot, file);
  }
  return *slot;
}

PtrmPlanner& ManipSetup::planner(const std::string& orientation) {
  auto& slot = impl_->planners[orientation];
  if (!slot) slot = std::make_unique<PtrmPlanner>(map(orientation));
  return *slot;
}

Eigen::VectorXd ManipSetup::configuration(const world::WorldState& state) const {
  const core::Model& m = model();
  Eigen::VectorXd q = m.clampToLimits(Eigen::VectorXd::Zero(m.nq));
  // base joints: the prismatic x, y and revolute yaw joints before the arm (URDF order)
  const auto set = [&](const char* joint, double value) {
    if (const auto v = m.findVariable(joint)) q[*v] = value;
  };
  set("base_x", state.base_pose.x());
  set("base_y", state.base_pose.y());
  set("base_theta", state.base_pose.z());
  if (state.arm.size() == chain().dof()) chain().scatter(state.arm, q);
  return q;
}

namespace {

core::Transform objectPose(const world::ObjectState& o) {
  return {Eigen::AngleAxisd(o.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(), o.position};
}

core::Transform tipInWorld(const ManipSetup& setup, const world::WorldState& state) {
  core::Data data(setup.model());
  core::forwardKinematics(setup.model(), data, setup.configuration(state));
  return core::framePose(setup.model(), data, setup.model().frameIndex(setup.chain().tipName()));
}

}  // namespace

ArmChecker ManipSetup::makeChecker(const world::WorldState& state) const {
  return makeChecker(state, state.attached() ? tipInWorld(*this, state).inverse() *
                                                   objectPose(state.object(*state.attached()))
                                             : core::Transform{});
}

ArmChecker ManipSetup::makeChecker(const world::WorldState& state,
                                   const core::Transform& held_in_tip) const {
  world::CollisionParams params;
  params.tool_link = chain().tipName();
  if (state.attached()) params.attached_in_tool = held_in_tip;
  ArmChecker checker(model(), chain(), world::buildCollisionWorld(state, model(), params));
  checker.setBaseConfiguration(configuration(state));
  return checker;
}

const world::Furniture& ManipSetup::furnitureForBench(const std::string& name) const {
  if (!name.empty()) {
    const world::Furniture* f = description().findFurniture(name);
    if (!f) throw std::invalid_argument("unknown furniture '" + name + "'");
    return *f;
  }
  for (const auto& f : description().furniture)
    if (!f.surfaces.empty()) return f;
  throw std::invalid_argument(description().source + ": no furniture with a support surface");
}

std::vector<Surface> furnitureSurfaces(const world::Furniture& furniture) {
  std::vector<Surface> out;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(furniture.pose.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (const auto& s : furniture.surfaces)
    out.push_back({furniture.name + "/" + s.name,
                   furniture.name,
                   {r, furniture.toWorld({s.center.x(), s.center.y(), s.height})},
                   s.size});
  return out;
}

namespace {

// Base pose with the arm root `standoff` in front of the world point `front` (on the floor
// plane) facing along `facing` (unit, xy), the arm in line with `front`.
Eigen::Vector3d faceFrom(const ManipSetup& setup, const Eigen::Vector2d& front,
                         const Eigen::Vector2d& facing, double standoff) {
  const double yaw = std::atan2(facing.y(), facing.x());
  core::Data data(setup.model());
  core::forwardKinematics(setup.model(), data,
                          setup.model().clampToLimits(Eigen::VectorXd::Zero(setup.model().nq)));
  const core::Transform base = core::framePose(setup.model(), data, 0);
  const core::Transform root =
      core::framePose(setup.model(), data, setup.model().frameIndex(setup.chain().rootName()));
  const Eigen::Vector3d root_in_base = base.inverse() * root.translation;
  const Eigen::Vector2d root_world = front - standoff * facing;
  const Eigen::Rotation2Dd rot(yaw);
  const Eigen::Vector2d base_xy = root_world - rot * root_in_base.head<2>();
  return {base_xy.x(), base_xy.y(), yaw};
}

}  // namespace

namespace {

// Base poses facing each edge of the furniture (nearest edge to the work point first).
std::vector<Eigen::Vector3d> edgeBasePoses(const ManipSetup& setup,
                                           const world::Furniture& furniture, double reach,
                                           const std::optional<Eigen::Vector3d>& toward) {
  const double c = std::cos(furniture.pose.z()), sn = std::sin(furniture.pose.z());
  const Eigen::Matrix2d r = (Eigen::Matrix2d() << c, -sn, sn, c).finished();
  const Eigen::Vector2d half = furniture.size.head<2>() / 2;
  // the work point (furniture frame): `toward`, else 0.15 m inside the front edge at the
  // surfaces' centre line
  Eigen::Vector2d local(half.x() - 0.15, 0);
  if (toward) {
    local = r.transpose() * (toward->head<2>() - furniture.pose.head<2>());
  } else if (!furniture.surfaces.empty()) {
    double y = 0;
    for (const auto& surface : furniture.surfaces) y += surface.center.y();
    local.y() = y / static_cast<double>(furniture.surfaces.size());
  }
  const double gaps[4] = {half.x() - local.x(), half.x() + local.x(), half.y() - local.y(),
                          half.y() + local.y()};
  std::vector<int> order{0, 1, 2, 3};
  if (toward)
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return gaps[a] < gaps[b]; });
  else
    order.resize(1);  // the front
  const Eigen::Vector2d normals[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  std::vector<Eigen::Vector3d> out;
  for (const int best : order) {
    const Eigen::Vector2d normal = normals[best];
    const Eigen::Vector2d edge = best < 2 ? Eigen::Vector2d(normal.x() * half.x(), local.y())
                                          : Eigen::Vector2d(local.x(), normal.y() * half.y());
    // the arm base `reach` from the work point, but at least 0.40 m outside the edge (the
    // base's front and the arm in its travel pose stay clear of the furniture)
    const double outside = std::max(0.40, reach - std::max(0.0, gaps[best]));
    out.push_back(faceFrom(setup, furniture.pose.head<2>() + r * edge, -(r * normal), outside));
  }
  return out;
}

}  // namespace

Eigen::Vector3d standoffBasePose(const ManipSetup& setup, const world::Furniture& furniture,
                                 double reach, const std::optional<Eigen::Vector3d>& toward) {
  return edgeBasePoses(setup, furniture, reach, toward).front();
}

Eigen::Vector3d standoffBasePoseFor(const ManipSetup& setup, const world::WorldState& state,
                                    const std::string& place, double reach,
                                    const std::string& object, bool at_mouth) {
  if (const auto* f = state.description().findFurniture(place)) {
    std::optional<Eigen::Vector3d> toward;
    if (!object.empty() && state.object(object).on == place) toward = state.object(object).position;
    // the nearest edge whose base pose is free with the arm as it is (walls, other furniture)
    const auto candidates = edgeBasePoses(setup, *f, reach, toward);
    for (const auto& base : candidates) {
      world::WorldState trial = state;
      moveBase(setup, trial, base);
      ArmChecker checker = setup.makeChecker(trial);
      if (trial.arm.size() != setup.chain().dof() || checker.isValid(trial.arm)) return base;
    }
    return candidates.front();
  }
  if (const auto* p = state.description().findPerson(place)) {
    const Eigen::Vector3d point = p->toWorld(at_mouth ? p->mouth : p->hand);
    const Eigen::Vector2d facing(-std::cos(p->pose.z()), -std::sin(p->pose.z()));
    return faceFrom(setup, point.head<2>(), facing, reach);
  }
  throw std::invalid_argument("unknown place '" + place +
                              "' (no furniture or person of that name)");
}

void moveBase(const ManipSetup& setup, world::WorldState& state, const Eigen::Vector3d& base_pose,
              const Eigen::VectorXd* arm) {
  if (arm && arm->size() != setup.chain().dof())
    throw std::invalid_argument("moveBase: the arm configuration has the wrong size");
  if (!state.attached()) {
    state.base_pose = base_pose;
    if (arm) state.arm = *arm;
    return;
  }
  const core::Transform held =
      tipInWorld(setup, state).inverse() * objectPose(state.object(*state.attached()));
  state.base_pose = base_pose;
  if (arm) state.arm = *arm;
  const core::Transform moved = tipInWorld(setup, state) * held;
  auto& o = state.object(*state.attached());
  o.position = moved.translation;
  o.yaw = std::atan2(moved.rotation(1, 0), moved.rotation(0, 0));
}

ManipAction parseAction(const std::string& text, const world::WorldState& state) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  for (auto& w : words) {  // accept "(grasp omnirob g6 couch-table)"
    if (!w.empty() && w.front() == '(') w.erase(0, 1);
    if (!w.empty() && w.back() == ')') w.pop_back();
  }
  if (words.size() != 4)
    throw std::invalid_argument("action '" + text + "': expected VERB ROBOT OBJECT TARGET");
  ManipAction a{words[0], words[1], words[2], words[3], ""};
  const auto& d = state.description();
  if (a.robot != d.robot.name) throw std::invalid_argument("unknown robot '" + a.robot + "'");
  if (!d.findObject(a.object)) throw std::invalid_argument("unknown object '" + a.object + "'");
  if (a.verb == "grasp" || a.verb == "drop") {
    if (!d.findFurniture(a.target))
      throw std::invalid_argument("unknown furniture '" + a.target + "'");
    a.place = a.target;
  } else if (a.verb == "give" || a.verb == "drink") {
    if (!d.findPerson(a.target)) throw std::invalid_argument("unknown person '" + a.target + "'");
    a.place = a.target;
  } else if (a.verb == "pour") {
    if (!d.findObject(a.target)) throw std::invalid_argument("unknown object '" + a.target + "'");
    const auto& on = state.object(a.target).on;
    a.place = state.at.empty() ? on : state.at;
  } else {
    throw std::invalid_argument("unknown action '" + a.verb + "' (grasp, drop, pour, give, drink)");
  }
  return a;
}

namespace {

using Clock = std::chrono::steady_clock;

SkillResult failure(SkillStatus status, std::string reason) {
  SkillResult r;
  r.status = status;
  r.reason = std::move(reason);
  return r;
}

SkillResult succeeded() {
  SkillResult r;
  r.status = SkillStatus::kSucceeded;
  return r;
}

// The checks of a skill that hands a held object to a person: a failure, or nothing.
std::optional<SkillResult> checkHandOver(const world::WorldState& state, const std::string& object,
                                         const std::string& person) {
  const auto& d = state.description();
  if (!d.findObject(object))
    return failure(SkillStatus::kBadInput, "unknown object '" + object + "'");
  if (!d.findPerson(person))
    return failure(SkillStatus::kBadInput, "unknown person '" + person + "'");
  if (state.attached() != object)
    return failure(SkillStatus::kObjectLost, "the gripper does not hold '" + object + "'");
  return std::nullopt;
}

double objectHeight(const world::WorldDescription& d, const std::string& name) {
  return d.findObject(name)->height;
}

// One skill run: the checker of the state, the arm configuration, the held object's grasp.
class Session {
 public:
  /// `as_grasped`: the held object keeps the relation to the tip it was grasped with (upright
  /// when the tip has the upright road-map's orientation). The world state stores a held
  /// object's yaw only, so without it the object counts as upright wherever the arm is now
  /// (the travel pose), and at the road-map's orientation it would be tilted by the difference.
  Session(ManipSetup& setup, world::WorldState& state, const world::SkillHooks& hooks,
          SkillReport* report, bool as_grasped = false)
      : setup_(setup),
        state_(state),
        hooks_(&hooks),
        report_(report),
        checker_(setup.makeChecker(state)) {
    q_ = state.arm.size() == setup.chain().dof() ? state.arm
                                                 : Eigen::VectorXd(setup.chain().lowerLimits() * 0);
    if (!state.attached()) return;
    const core::Transform held = objectPose(state.object(*state.attached()));
    object_in_tip_ = tipWorld().inverse() * held;
    if (!as_grasped) return;
    object_in_tip_.rotation = mapRotationWorld("upright").transpose() * held.rotation;
    checker_ = setup.makeChecker(state, object_in_tip_);
  }
  ArmChecker& checker() { return checker_; }
  const Eigen::VectorXd& arm() const { return q_; }
  core::Transform tipWorld() {
    core::ChainData data(setup_.chain());
    return checker_.rootInWorld() * core::chainForwardKinematics(setup_.chain(), data, q_);
  }
  Eigen::Matrix3d mapRotationWorld(const std::string& orientation) {
    return checker_.rootInWorld().rotation * setup_.map(orientation).orientation;
  }
  const core::Transform& objectInTip() const { return object_in_tip_; }
  /// Rotation of the held object when the tip has the road-map's orientation.
  Eigen::Matrix3d heldOnMap(const std::string& orientation) {
    return mapRotationWorld(orientation) * object_in_tip_.rotation;
  }
  void setObjectInTip(const core::Transform& t) { object_in_tip_ = t; }
  /// The hooks of the motions from here on (`hooks` must outlive them).
  void setHooks(const world::SkillHooks& hooks) { hooks_ = &hooks; }
  const world::SkillHooks& hooks() const { return *hooks_; }
  /// Simulated time of the next motion's start.
  double now() const { return state_.time_s + duration_s_; }
  /// Hold still for one control step; true when a stop was requested.
  bool holdStep(double dt) {
    duration_s_ += dt;
    if (hooks_->pose) hooks_->pose(state_.base_pose, now());
    return hooks_->stop_requested && hooks_->stop_requested();
  }

  // Plan to the first reachable of the world goals; false with `result` set on failure.
  bool planTo(const std::vector<core::Transform>& goals_world, const std::string& orientation,
              PtrmPath& path, SkillResult& result) {
    std::vector<core::Transform> goals;
    for (const auto& g : goals_world) goals.push_back(checker_.rootInWorld().inverse() * g);
    path = setup_.planner(orientation).plan(checker_, q_, goals, setup_.params().query);
    plan_ms_ += path.plan_ms;
    if (path.solved()) return true;
    if (path.status == PtrmStatus::StartInvalid) {
      result = failure(SkillStatus::kCollisionAhead, "the arm starts in collision: " + path.reason);
      return false;
    }
    // no path: unreachable when no goal pose has a valid IK solution at all
    core::ChainData data(setup_.chain());
    core::IkWorkspace ws(setup_.chain());
    core::ExactIkParams p;
    p.max_restarts = 20;
    bool any = false;
    for (const auto& g : goals) {
      Eigen::VectorXd q = q_;
      any = any ||
            (core::solveExact(setup_.chain(), data, ws, core::IkTask::pose(g), q, p).converged() &&
             checker_.isValid(q));
      if (any) break;
    }
    result =
        any ? failure(SkillStatus::kNoPath, "no collision-free road-map path: " + path.reason)
            : failure(SkillStatus::kUnreachable, "no goal pose is reachable from this base pose");
    return false;
  }
  // Straight tip line to a world pose, checked, then executed; false with `result` on failure.
  bool line(const core::Transform& to_world, SkillResult& result) {
    PtrmPath p;
    Eigen::VectorXd q = q_;
    std::vector<Eigen::VectorXd> configs{q_};
    LineStepper stepper(setup_.chain());
    const core::Transform to = checker_.rootInWorld().inverse() * to_world;
    const auto t0 = Clock::now();
    const LineFailure f = stepLine(checker_, stepper, q, to, setup_.params().query.step, &configs);
    plan_ms_ += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (f != LineFailure::None) {
      result =
          failure(f == LineFailure::Collision ? SkillStatus::kNoPath : SkillStatus::kUnreachable,
                  std::string("straight move failed: ") + toString(f));
      return false;
    }
    core::ChainData data(setup_.chain());
    const core::Transform from = core::chainForwardKinematics(setup_.chain(), data, q_);
    return execute({from, to}, configs, result);
  }
  /// Would a straight tip move by `offset` (world) pass from configuration q?
  bool lineFeasible(const Eigen::VectorXd& q, const Eigen::Vector3d& offset) {
    return lineFeasible(q, offset, Eigen::Matrix3d::Identity());
  }
  /// The same with the tip also turned by `turn` (tip frame) at the end.
  bool lineFeasible(const Eigen::VectorXd& q, const Eigen::Vector3d& offset,
                    const Eigen::Matrix3d& turn) {
    core::ChainData data(setup_.chain());
    core::Transform to = core::chainForwardKinematics(setup_.chain(), data, q);
    to.translation += checker_.rootInWorld().rotation.transpose() * offset;
    to.rotation = to.rotation * turn;
    Eigen::VectorXd qq = q;
    LineStepper stepper(setup_.chain());
    return stepLine(checker_, stepper, qq, to, setup_.params().query.step, nullptr) ==
           LineFailure::None;
  }
  bool execute(const std::vector<core::Transform>& waypoints,
               const std::vector<Eigen::VectorXd>& plan, SkillResult& result) {
    const ExecutionResult r = executePath(checker_, waypoints, plan, q_, setup_.params().controller,
                                          hooks_, state_.base_pose, state_.time_s + duration_s_);
    duration_s_ += r.duration_s;
    max_error_ = std::max(max_error_, r.max_tracking_error_m);
    syncState();
    if (r.status == ExecutionStatus::Collision) {
      result = failure(SkillStatus::kCollisionAhead, "the arm stopped before a collision");
      return false;
    }
    if (r.status == ExecutionStatus::Interrupted) {
      result = failure(SkillStatus::kInterrupted, "stopped on request");
      return false;
    }
    return true;
  }
  // arm and held object into the state
  void syncState() {
    state_.arm = q_;
    if (state_.attached()) {
      auto& o = state_.object(*state_.attached());
      const core::Transform pose = tipWorld() * object_in_tip_;
      o.position = pose.translation;
      o.yaw = std::atan2(pose.rotation(1, 0), pose.rotation(0, 0));
    }
  }
  SkillResult finish(SkillResult r) {
    r.plan_ms = plan_ms_;
    r.duration_s = duration_s_;
    state_.time_s += duration_s_;
    if (report_) report_->max_tracking_error_m = max_error_;
    if (hooks_->progress && r.ok()) hooks_->progress(1.0);
    return r;
  }
  std::vector<std::string> handLinks() const {
    std::vector<std::string> out;
    const auto& m = setup_.model();
    const int tip_body =
        m.frames[static_cast<std::size_t>(m.frameIndex(setup_.chain().tipName()))].body;
    for (const auto& name : checker_.world().linkNames())
      if (m.frames[static_cast<std::size_t>(m.frameIndex(name))].body == tip_body)
        out.push_back(name);
    return out;
  }
  void allowHand(const std::string& entity, bool allowed) {
    for (const auto& link : handLinks()) checker_.world().allowCollision(link, entity, allowed);
  }
  /// Rebuild the checker from the state (after attach / detach).
  void rebuild() { checker_ = setup_.makeChecker(state_); }
  void record(const PtrmPath& path) {
    if (!report_) return;
    report_->path = path;
    report_->path_length_m = path.length_m;
  }
  void change(const std::string& key, const std::string& value) {
    if (report_) report_->changes[key] = value;
  }

 private:
  ManipSetup& setup_;
  world::WorldState& state_;
  const world::SkillHooks* hooks_;
  SkillReport* report_;
  ArmChecker checker_;
  Eigen::VectorXd q_;
  core::Transform object_in_tip_;
  double plan_ms_ = 0, duration_s_ = 0, max_error_ = 0;
};

const char* kUpright = "upright";

// Carry the held object to one of the object-pose goals and execute. With `accept` (the
// arrival configuration and the goal's index; e.g. the final move onto a surface or the pour
// tilt must pass from there), a goal counts only when it accepts; others are dropped and the
// query repeated.
using ArrivalCheck = std::function<bool(const Eigen::VectorXd& arrival, int goal)>;
bool carryTo(Session& s, std::vector<core::Transform> object_goals, SkillResult& result,
             PtrmPath& path, std::vector<int>* chosen = nullptr, const ArrivalCheck& accept = {}) {
  std::vector<int> index(object_goals.size());
  std::iota(index.begin(), index.end(), 0);
  for (int attempt = 0; attempt < 8 && !object_goals.empty(); ++attempt) {
    std::vector<core::Transform> tips;
    for (const auto& g : object_goals) tips.push_back(g * s.objectInTip().inverse());
    if (!s.planTo(tips, kUpright, path, result)) return false;
    const auto k = static_cast<std::size_t>(path.goal);
    if (accept && !accept(path.configurations.back(), index[k])) {
      object_goals.erase(object_goals.begin() + static_cast<std::ptrdiff_t>(k));
      index.erase(index.begin() + static_cast<std::ptrdiff_t>(k));
      continue;
    }
    if (chosen) chosen->assign(1, index[k]);
    s.record(path);
    return s.execute(path.waypoints, path.configurations, result);
  }
  result = failure(SkillStatus::kUnreachable, "no goal pose from which the final move passes");
  return false;
}

// Let go: back off along the approach, else straight up (fingers open), whichever passes.
bool retreat(Session& s, const ManipParams& params, SkillResult& result) {
  const core::Transform tip = s.tipWorld();
  for (const Eigen::Vector3d& offset : {Eigen::Vector3d(-params.retreat_m * tip.rotation.col(2)),
                                        Eigen::Vector3d(0, 0, params.lift_m)}) {
    core::ChainData data(s.checker().chain());
    if (!s.lineFeasible(s.arm(), offset)) continue;
    core::Transform to = tip;
    to.translation += offset;
    return s.line(to, result);
  }
  result = failure(SkillStatus::kNoPath, "the hand cannot back off from the object");
  return false;
}

}  // namespace

SkillResult grasp(ManipSetup& setup, world::WorldState& state, const std::string& object,
                  const std::string& furniture, const world::SkillHooks& hooks,
                  SkillReport* report) {
  const auto& d = state.description();
  if (!d.findObject(object))
    return failure(SkillStatus::kBadInput, "unknown object '" + object + "'");
  if (!d.findFurniture(furniture))
    return failure(SkillStatus::kBadInput, "unknown furniture '" + furniture + "'");
  if (state.attached())
    return failure(SkillStatus::kBadInput, "the gripper already holds '" + *state.attached() + "'");
  if (state.object(object).on != furniture)
    return failure(SkillStatus::kObjectLost, "'" + object + "' is not on '" + furniture + "'");
  Session s(setup, state, hooks, report);
  SkillResult result;
  const auto& o = state.object(object);
  const auto grasps = sampleGrasps(o.position, objectHeight(d, object),
                                   s.mapRotationWorld(kUpright), setup.params().grasps);
  std::vector<core::Transform> approaches;
  for (const auto& g : grasps) approaches.push_back(g.approach);
  PtrmPath path;
  if (!s.planTo(approaches, kUpright, path, result)) return s.finish(result);
  s.record(path);
  if (!s.execute(path.waypoints, path.configurations, result)) return s.finish(result);
  const GraspPose& chosen = grasps[static_cast<std::size_t>(path.goal)];
  // close in: the fingers go around the object (hand-object contact allowed)
  s.allowHand(object, true);
  if (!s.line(chosen.grasp, result)) return s.finish(result);
  state.attach(object);
  s.setObjectInTip(s.tipWorld().inverse() * objectPose(state.object(object)));
  s.change(object + ".on", state.object(object).on);
  s.rebuild();
  // lift off the surface (contact with the furniture allowed for this move)
  s.checker().world().allowCollision(object, furniture, true);
  core::Transform lift = s.tipWorld();
  lift.translation.z() += setup.params().lift_m;
  if (!s.line(lift, result)) return s.finish(result);
  return s.finish(succeeded());
}

SkillResult drop(ManipSetup& setup, world::WorldState& state, const std::string& object,
                 const std::string& furniture, const world::SkillHooks& hooks,
                 SkillReport* report) {
  const auto& d = state.description();
  const world::Furniture* f = d.findFurniture(furniture);
  if (!d.findObject(object))
    return failure(SkillStatus::kBadInput, "unknown object '" + object + "'");
  if (!f) return failure(SkillStatus::kBadInput, "unknown furniture '" + furniture + "'");
  if (state.attached() != object)
    return failure(SkillStatus::kObjectLost, "the gripper does not hold '" + object + "'");
  Session s(setup, state, hooks, report, true);
  SkillResult result;
  const double h = objectHeight(d, object);
  PlacementProbe probe(d.findObject(object)->geometry);
  world::CollisionParams env;
  world::addEnvironment(probe.world(), state, env);
  std::vector<core::Transform> above;
  std::vector<std::pair<Eigen::Vector3d, std::string>> spots;
  std::uint64_t seed = 11;
  for (const auto& surface : furnitureSurfaces(*f))
    for (const auto& p : samplePlacements(probe, surface, h, 12, seed++, 0.05, furniture)) {
      const core::Transform placed{s.heldOnMap(kUpright), p};
      core::Transform high = placed;
      high.translation.z() += setup.params().lift_m;
      above.push_back(high);
      spots.emplace_back(p, surface.name.substr(surface.name.find('/') + 1));
    }
  if (above.empty())
    return s.finish(failure(SkillStatus::kUnreachable, "no free placement on '" + furniture + "'"));
  // the planner tries the placements nearest to the hand (above the pick spot) first
  PtrmPath path;
  std::vector<int> chosen;
  s.checker().world().allowCollision(object, furniture, true);  // touching down on it
  const Eigen::Vector3d down_by(0, 0, -setup.params().lift_m);
  if (!carryTo(s, above, result, path, &chosen,
               [&](const Eigen::VectorXd& q, int) { return s.lineFeasible(q, down_by); }))
    return s.finish(result);
  const auto& [spot, surface_name] = spots[static_cast<std::size_t>(chosen.front())];
  // lower onto the surface (contact with the furniture allowed), let go, back off
  core::Transform down = s.tipWorld();
  down.translation.z() -= setup.params().lift_m;
  if (!s.line(down, result)) return s.finish(result);
  const core::Transform placed = s.tipWorld() * s.objectInTip();
  // resting on the surface (the placement was lifted 2 mm to be free of it)
  const Eigen::Vector3d rest(placed.translation.x(), placed.translation.y(), spot.z() - 0.002);
  state.detach(rest, std::atan2(placed.rotation(1, 0), placed.rotation(0, 0)), furniture,
               surface_name);
  s.change(object + ".on", furniture);
  s.rebuild();
  s.allowHand(object, true);
  if (!retreat(s, setup.params(), result)) return s.finish(result);
  return s.finish(succeeded());
}

namespace {

// Tilt the held vessel about the tip's approach axis by `angle` and back.
bool tilt(Session& s, double angle, SkillResult& result) {
  const core::Transform start = s.tipWorld();
  core::Transform tilted = start;
  tilted.rotation =
      start.rotation * Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return s.line(tilted, result) && s.line(start, result);
}

std::optional<CylinderVessel> cylinderOf(const world::WorldDescription& d,
                                         const std::string& name) {
  if (const auto* c = std::get_if<collision::Cylinder>(&d.findObject(name)->geometry))
    return CylinderVessel{c->radius, c->length};
  return std::nullopt;
}

// The held vessel's axis tilt from upright [rad] when the tip is `start` turned by `turn` about
// its approach axis.
double vesselTilt(const core::Transform& start, const core::Transform& object_in_tip, double turn) {
  const Eigen::Matrix3d r = start.rotation *
                            Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                            object_in_tip.rotation;
  return std::acos(std::clamp(r(2, 2), -1.0, 1.0));
}

// The turn (of sign `sign`) about the approach axis that tilts the held vessel by `tilt`
// (bisection; the tilt grows with the turn up to `max_turn` for the upright grasps' horizontal
// approach axis).
double turnForTilt(const core::Transform& start, const core::Transform& object_in_tip, double tilt,
                   double max_turn, double sign) {
  double lo = 0.0, hi = max_turn;
  if (vesselTilt(start, object_in_tip, sign * hi) <= tilt) return sign * hi;
  while (hi - lo > 1e-5) {
    const double mid = 0.5 * (lo + hi);
    (vesselTilt(start, object_in_tip, sign * mid) < tilt ? lo : hi) = mid;
  }
  return sign * hi;
}

// The stream of one pour along the arm's motions: the controller's turn about the approach axis
// is followed through the progress of each straight rotation, the liquid advanced at every
// control step. While liquid flows a stop request waits until the bottle is tilted back far
// enough for the stream to end (stopping the arm mid-stream would keep pouring).
class PourMotion {
 public:
  PourMotion(Session& s, const world::SkillHooks& outer, PourStream& stream,
             const CylinderVessel& source, double max_turn, double sign)
      : s_(s),
        outer_(outer),
        stream_(stream),
        source_(source),
        start_(s.tipWorld()),
        object_in_tip_(s.objectInTip()),
        max_turn_(max_turn),
        sign_(sign),
        last_t_(s.now()) {
    hooks_.progress = [this](double p) {
      turn_ = from_ + p * (to_ - from_);
      if (outer_.progress) outer_.progress(p);
    };
    hooks_.pose = [this](const Eigen::Vector3d& pose, double t) {
      advance(t);
      if (outer_.pose) outer_.pose(pose, t);
    };
    hooks_.stop_requested = [this] {
      if (watch_level_ && enough_ && enough_()) {
        level_reached_ = true;
        return true;
      }
      if (!interruptible_) return false;
      stop_ = stop_ || (outer_.stop_requested && outer_.stop_requested());
      return stop_;
    };
    s_.setHooks(hooks_);
  }
  ~PourMotion() { s_.setHooks(outer_); }
  PourMotion(const PourMotion&) = delete;
  PourMotion& operator=(const PourMotion&) = delete;

  double tilt() const { return vesselTilt(start_, object_in_tip_, turn_); }
  double turnFor(double tilt) const {
    return turnForTilt(start_, object_in_tip_, tilt, max_turn_, sign_);
  }
  bool stopRequested() const { return stop_; }
  /// While the tilt grows: stop the turn as soon as `enough` says the level will be reached.
  void watchLevel(std::function<bool()> enough) {
    enough_ = std::move(enough);
    watch_level_ = true;
  }
  void stopWatchingLevel() { watch_level_ = false; }
  bool levelReached() const { return level_reached_; }
  bool flowing() const { return flowing_; }
  /// Turn to `turn` about the approach axis (stop requests honoured when `interruptible`).
  bool turnTo(double turn, bool interruptible, SkillResult& result) {
    from_ = turn_;
    to_ = turn;
    interruptible_ = interruptible;
    core::Transform goal = start_;
    goal.rotation =
        start_.rotation * Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const bool ok = s_.line(goal, result);
    interruptible_ = true;
    return ok;
  }
  /// Hold the tilt for one control step; false when a stop was requested.
  bool hold(double dt) { return !s_.holdStep(dt); }
  /// Back until the stream ends, not interruptible (an interrupted pour stops the stream first).
  bool endStream(SkillResult& result) {
    if (!flowing_) return true;
    const double dry = tiltForHead(source_, stream_.sourceVolume(), 0.0);
    return turnTo(sign_ * std::max(0.0, std::abs(turnFor(dry)) - 0.05), false, result);
  }

 private:
  void advance(double t) {
    const double dt = t - last_t_;
    last_t_ = t;
    const double before = stream_.sourceVolume();
    stream_.step(tilt(), dt);
    flowing_ = stream_.sourceVolume() < before;
  }

  Session& s_;
  const world::SkillHooks& outer_;
  PourStream& stream_;
  CylinderVessel source_;
  core::Transform start_, object_in_tip_;
  double max_turn_, sign_;
  double last_t_;
  world::SkillHooks hooks_;
  std::function<bool()> enough_;
  double turn_ = 0.0, from_ = 0.0, to_ = 0.0;
  bool interruptible_ = true, stop_ = false, flowing_ = false;
  bool watch_level_ = false, level_reached_ = false;
};

}  // namespace

SkillResult pour(ManipSetup& setup, world::WorldState& state, const std::string& source,
                 const std::string& target, const world::SkillHooks& hooks, SkillReport* report,
                 std::uint64_t seed) {
  const auto& d = state.description();
  if (!d.findObject(source) || !d.findObject(target))
    return failure(SkillStatus::kBadInput,
                   "unknown object '" + (d.findObject(source) ? target : source) + "'");
  if (source == target) return failure(SkillStatus::kBadInput, "cannot pour a vessel into itself");
  if (state.attached() != source)
    return failure(SkillStatus::kObjectLost, "the gripper does not hold '" + source + "'");
  if (state.object(source).content.empty() || state.object(source).fill <= 0)
    return failure(SkillStatus::kBadInput, "'" + source + "' is empty");
  const auto bottle = cylinderOf(d, source), cup = cylinderOf(d, target);
  if (!bottle || !cup)
    return failure(SkillStatus::kBadInput, "pour models cylindrical vessels only ('" +
                                               (bottle ? target : source) + "' is not a cylinder)");
  Session s(setup, state, hooks, report, true);
  SkillResult result;
  const PourFlowParams& flow = setup.params().pour_flow;
  auto& src = state.object(source);
  auto& dst = state.object(target);
  PourStream stream(*bottle, src.fill * bottle->capacity(), *cup, dst.fill * cup->capacity(), flow,
                    seed);
  // the pour tilt: the liquid left after the pour still stands pour_head_m over the mouth
  const double target_level = std::min(flow.target_level_m, cup->height);
  const double needed = std::max(
      0.0, (target_level - stream.trueLevel()) * std::numbers::pi * cup->radius * cup->radius);
  const double pour_tilt =
      tiltForHead(*bottle, std::max(0.0, stream.sourceVolume() - needed), flow.pour_head_m);
  // the source's centre above the target, shifted so that its mouth comes over the target's
  // centre when tilted: a turn about the tip's z swings the vessel's top (tip x) towards tip y
  // (positive turn) or away from it; goals of both turns, each kept only when its whole tilt
  // passes from the arrival (joint limits, reach, collisions)
  const auto& t = state.object(target);
  const double hs = bottle->height, ht = cup->height;
  const Eigen::Vector3d side = s.mapRotationWorld(kUpright).col(1);
  std::vector<core::Transform> goals;
  std::vector<double> signs;
  for (const double sign : {1.0, -1.0})
    for (const double lift : {0.03, 0.06})
      for (const double shift : {hs / 2, hs / 2 + 0.02}) {
        goals.push_back(
            {s.heldOnMap(kUpright),
             t.position + Eigen::Vector3d(0, 0, ht / 2 + hs / 2 + lift) - sign * shift * side});
        signs.push_back(sign);
      }
  const auto tilt_passes = [&](const Eigen::VectorXd& q, int goal) {
    core::ChainData data(setup.chain());
    const core::Transform tip =
        s.checker().rootInWorld() * core::chainForwardKinematics(setup.chain(), data, q);
    const double turn = turnForTilt(tip, s.objectInTip(), pour_tilt, setup.params().pour_angle,
                                    signs[static_cast<std::size_t>(goal)]);
    s.checker().world().allowCollision(source, target, true);  // the stream's end may touch
    const bool passes =
        s.lineFeasible(q, Eigen::Vector3d::Zero(),
                       Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix());
    s.checker().world().allowCollision(source, target, false);
    return passes;
  };
  PtrmPath path;
  std::vector<int> chosen;
  if (!carryTo(s, goals, result, path, &chosen, tilt_passes)) return s.finish(result);
  s.checker().world().allowCollision(source, target, true);
  const double sign = signs[static_cast<std::size_t>(chosen.front())];

  // the stream, controlled by the level camera: tilt, hold until the estimate with the
  // after-flow of tilting back reaches the target level, tilt back
  // the controller's rotation limits (rotations count at max_speed / max_angular_speed m/rad)
  const ControllerParams& control = setup.params().controller;
  const double angular_speed = control.max_angular_speed;
  const double angular_acceleration =
      control.max_acceleration * control.max_angular_speed / control.max_speed;
  bool ok = true, interrupted = false;
  {
    PourMotion motion(s, hooks, stream, *bottle, setup.params().pour_angle, sign);
    const auto enough = [&] {
      return stream.predictedFinalLevel(motion.tilt(), angular_speed, angular_acceleration) >=
             target_level;
    };
    // the stream starts on the way: the level is watched at every control step of the tilt
    motion.watchLevel(enough);
    ok = motion.turnTo(motion.turnFor(pour_tilt), true, result);
    motion.stopWatchingLevel();
    if (!ok && motion.levelReached()) ok = true;
    interrupted = !ok && result.status == SkillStatus::kInterrupted;
    const double dt = 1.0 / setup.params().controller.rate_hz;
    for (double held = 0.0; ok && !motion.levelReached() && held < flow.max_pour_s; held += dt) {
      if (enough()) break;
      if (stream.sourceVolume() <= 0.0) break;
      if (!motion.hold(dt)) {
        interrupted = true;
        break;
      }
    }
    // end the stream whatever happened (not interruptible), then upright again: stops are
    // honoured once nothing flows
    SkillResult back;
    if (!motion.endStream(back) && ok && !interrupted) {
      result = back;
      ok = false;
    }
    if (ok && !interrupted && !motion.turnTo(0.0, true, result)) ok = false;
  }
  if (interrupted) result = failure(SkillStatus::kInterrupted, "stopped on request while pouring");
  // what flowed is in the target, whatever stopped the pour
  const double before = dst.fill * cup->capacity();
  dst.fill = stream.targetVolume() / cup->capacity();
  src.fill = stream.sourceVolume() / bottle->capacity();
  if (stream.targetVolume() > before) dst.content = src.content;
  if (report) {
    report->pour = PourOutcome{target_level,
                               stream.trueLevel(),
                               stream.estimatedLevel(),
                               stream.targetVolume() - before,
                               stream.spilled(),
                               stream.trueDischarge(),
                               stream.occluded()};
  }
  s.change(target + ".content", dst.content);
  s.change(target + ".fill", std::to_string(dst.fill));
  s.change(source + ".fill", std::to_string(src.fill));
  if (interrupted || !ok) return s.finish(result);
  return s.finish(succeeded());
}

SkillResult give(ManipSetup& setup, world::WorldState& state, const std::string& object,
                 const std::string& person, const world::SkillHooks& hooks, SkillReport* report) {
  if (auto bad = checkHandOver(state, object, person)) return *bad;
  const world::Person* p = state.description().findPerson(person);
  Session s(setup, state, hooks, report, true);
  SkillResult result;
  const Eigen::Vector3d hand = p->toWorld(p->hand);
  std::vector<core::Transform> goals;
  const Eigen::Matrix3d r = s.heldOnMap(kUpright);
  for (const double dz : {0.0, 0.04, -0.04})
    for (const double dx : {0.0, -0.04}) goals.push_back({r, hand + Eigen::Vector3d(dx, 0, dz)});
  PtrmPath path;
  // the person's hand takes it: the object and the robot's hand may touch the person's bound
  s.checker().world().allowCollision(object, person, true);
  s.allowHand(person, true);
  if (!carryTo(s, goals, result, path)) return s.finish(result);
  const core::Transform held = s.tipWorld() * s.objectInTip();
  state.detach(held.translation, std::atan2(held.rotation(1, 0), held.rotation(0, 0)), person);
  s.change(object + ".on", person);
  s.rebuild();
  s.allowHand(object, true);
  s.allowHand(person, true);
  if (!retreat(s, setup.params(), result)) return s.finish(result);
  return s.finish(succeeded());
}

SkillResult drink(ManipSetup& setup, world::WorldState& state, const std::string& vessel,
                  const std::string& person, const world::SkillHooks& hooks, SkillReport* report) {
  if (auto bad = checkHandOver(state, vessel, person)) return *bad;
  const auto& d = state.description();
  const world::Person* p = d.findPerson(person);
  if (state.object(vessel).content.empty())
    return failure(SkillStatus::kBadInput, "'" + vessel + "' is empty");
  Session s(setup, state, hooks, report, true);
  SkillResult result;
  // the rim at the mouth: vessel centre half its height below and a little in front
  const double h = objectHeight(d, vessel);
  const Eigen::Vector3d mouth = p->toWorld(p->mouth);
  const Eigen::Vector3d forward(std::cos(p->pose.z()), std::sin(p->pose.z()), 0);
  std::vector<core::Transform> goals;
  const Eigen::Matrix3d r = s.heldOnMap(kUpright);
  for (const double ahead : {0.05, 0.08})
    for (const double dz : {0.0, 0.03})
      goals.push_back({r, mouth + ahead * forward - Eigen::Vector3d(0, 0, h / 2 - dz)});
  // the lips touch the rim; the person's collision cylinder (a seated body's bound) reaches
  // beyond the face, so the hand holding the vessel may enter it too (not the rest of the arm)
  s.checker().world().allowCollision(vessel, person, true);
  s.allowHand(person, true);
  PtrmPath path;
  if (!carryTo(s, goals, result, path)) return s.finish(result);
  if (!tilt(s, setup.params().sip_angle, result)) return s.finish(result);
  auto& v = state.object(vessel);
  s.change(person + ".drank", v.content);
  v.content.clear();  // the knowledge base: (assign (content ?v) undefined)
  v.fill = 0.0;
  s.change(vessel + ".content", "");
  return s.finish(succeeded());
}

SkillResult runAction(ManipSetup& setup, world::WorldState& state, const ManipAction& a,
                      const world::SkillHooks& hooks, SkillReport* report) {
  if (a.verb == "grasp") return grasp(setup, state, a.object, a.target, hooks, report);
  if (a.verb == "drop") return drop(setup, state, a.object, a.target, hooks, report);
  if (a.verb == "pour") return pour(setup, state, a.object, a.target, hooks, report);
  if (a.verb == "give") return give(setup, state, a.object, a.target, hooks, report);
  if (a.verb == "drink") return drink(setup, state, a.object, a.target, hooks, report);
  return failure(SkillStatus::kBadInput, "unknown action '" + a.verb + "'");
}

}  // namespace mobimo::manip
#endif
