// The simulated household: hand-written action rules over a fact set, a 2-D base, faults.
#include "mobimo/assist/simulated_household.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

namespace mobimo::assist {
namespace {

using nlohmann::json;

std::pair<std::string, std::string> roomPair(const std::string& a, const std::string& b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

double wrapAngle(double a) {
  return std::atan2(std::sin(a), std::cos(a));
}

double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

Eigen::Vector3d pose3(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() ||
      !j[2].is_number()) {
    throw std::invalid_argument(where + ": expected [x, y, theta]");
  }
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

}  // namespace

HouseholdLayout parseHouseholdLayout(const std::string& text, const std::string& file) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::invalid_argument(file + ": malformed JSON: " + e.what());
  }
  if (!j.is_object()) throw std::invalid_argument(file + ": expected a JSON object");
  HouseholdLayout layout;
  for (const auto& [key, value] : j.items()) {
    const std::string where = file + ": " + key;
    if (key == "name") {
      layout.name = value.get<std::string>();
    } else if (key == "robot_start") {
      layout.robot_start = pose3(value, where);
    } else if (key == "approach_poses") {
      if (!value.is_object()) throw std::invalid_argument(where + ": expected an object");
      for (const auto& [base, pose] : value.items()) {
        layout.approach_poses[base] = pose3(pose, where + "." + base);
      }
    } else if (key == "room_centres") {
      if (!value.is_object()) throw std::invalid_argument(where + ": expected an object");
      for (const auto& [room, p] : value.items()) {
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
          throw std::invalid_argument(where + "." + room + ": expected [x, y]");
        layout.room_centres[room] = {p[0].get<double>(), p[1].get<double>()};
      }
    } else if (key == "doors") {
      if (!value.is_array()) throw std::invalid_argument(where + ": expected an array");
      for (const json& d : value) {
        if (!d.is_array() || d.size() != 4 || !d[0].is_string() || !d[1].is_string() ||
            !d[2].is_number() || !d[3].is_number())
          throw std::invalid_argument(where + ": each door is [room, room, x, y]");
        layout.doors[roomPair(d[0].get<std::string>(), d[1].get<std::string>())] = {
            d[2].get<double>(), d[3].get<double>()};
      }
    } else {
      throw std::invalid_argument(file + ": unknown member '" + key +
                                  "' (name, robot_start, approach_poses, room_centres, doors)");
    }
  }
  return layout;
}

HouseholdLayout loadHouseholdLayout(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot open layout file '" + path.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return parseHouseholdLayout(text.str(), path.filename().string());
}

std::map<std::string, ActionModel> HouseholdOptions::defaultActionModels() {
  // failure rates: 1 - the success rates of Tables 6.2 (grasp 90.0 %, drop 89.0 %) and 6.3
  // (drink 77.0 %); the others were 100 %. setup + arm_path / tcp_speed (0.1 m/s) gives the
  // tables' mean runtimes.
  std::map<std::string, ActionModel> m;
  m["move"] = {0.0, 4.0, 0.0, 0.1, "the base could not reach the room"};
  m["approach"] = {0.0, 4.0, 0.0, 0.1, "the base could not reach its target"};
  m["grasp"] = {0.10, 13.6, 2.4, 0.1, "the grasp missed: the object was not detected well enough"};
  m["drop"] = {0.11, 12.1, 2.2, 0.1, "the object could not be placed: its pose estimate was off"};
  m["give"] = {0.0, 12.0, 2.2, 0.1, "the person did not take the object"};
  m["arrange"] = {0.0, 12.0, 2.2, 0.1, "the flower could not be put into the vase"};
  m["pick"] = {0.0, 13.6, 2.4, 0.1, "the flower could not be picked"};
  m["pour"] = {0.0, 12.9, 0.0, 0.1, "the pour did not reach the fill level"};
  m["drink"] = {0.23, 21.1, 3.6, 0.1, "the user's mouth was not detected"};
  return m;
}

SimulatedHousehold::SimulatedHousehold(const Domain& domain, const Problem& problem,
                                       HouseholdLayout layout, HouseholdOptions options)
    : layout_(std::move(layout)), options_(std::move(options)), rng_(options_.seed) {
  if (options_.control_step_s <= 0.0)
    throw std::invalid_argument("control_step_s must be positive");
  for (const GroundAtom& a : problem.init) {
    KbFact f;
    f.predicate = domain.predicates[static_cast<std::size_t>(a.predicate)].name;
    for (const int o : a.args) f.args.push_back(problem.objects[static_cast<std::size_t>(o)].name);
    facts_.insert(std::move(f));
  }
  const auto robot_type = domain.findType("robot");
  for (std::size_t o = 0; robot_type && o < problem.objects.size(); ++o) {
    if (problem.isOfType(domain, static_cast<int>(o), *robot_type)) {
      robot_ = problem.objects[o].name;
      break;
    }
  }
  if (robot_.empty()) throw std::invalid_argument("the problem has no robot");
  // every base the robot may approach needs a pose, every room a centre
  for (const KbFact& f : facts_) {
    if (f.predicate != "in-room") continue;
    if (f.args[0] != robot_ && layout_.approach_poses.count(f.args[0]) == 0)
      throw std::invalid_argument("layout '" + layout_.name + "' has no approach pose for '" +
                                  f.args[0] + "'");
    if (layout_.room_centres.count(f.args[1]) == 0)
      throw std::invalid_argument("layout '" + layout_.name + "' has no centre for room '" +
                                  f.args[1] + "'");
  }
  pose_ = layout_.robot_start;
  trace_.push_back(pose_.head<2>());
}

bool SimulatedHousehold::has(const KbFact& fact) const {
  const std::lock_guard lock(facts_mutex_);
  return facts_.count(fact) != 0;
}

void SimulatedHousehold::insertFact(const KbFact& fact) {
  const std::lock_guard lock(facts_mutex_);
  facts_.insert(fact);
}

void SimulatedHousehold::eraseFact(const KbFact& fact) {
  const std::lock_guard lock(facts_mutex_);
  facts_.erase(fact);
}

void SimulatedHousehold::applyFacts(const std::vector<KbFact>& added,
                                    const std::vector<KbFact>& removed) {
  const std::lock_guard lock(facts_mutex_);
  for (const KbFact& f : removed) facts_.erase(f);
  for (const KbFact& f : added) facts_.insert(f);
}

std::string SimulatedHousehold::value(const std::string& fluent, const std::string& subject) const {
  const std::lock_guard lock(facts_mutex_);
  const auto it = facts_.lower_bound(KbFact{fluent, {subject}});
  if (it != facts_.end() && it->predicate == fluent && it->args.size() == 2 &&
      it->args[0] == subject)
    return it->args[1];
  return {};
}

void SimulatedHousehold::unsetValue(const std::string& fluent, const std::string& subject) {
  const std::lock_guard lock(facts_mutex_);
  const std::string v = value(fluent, subject);
  if (!v.empty()) facts_.erase(KbFact{fluent, {subject, v}});
}

void SimulatedHousehold::setValue(const std::string& fluent, const std::string& subject,
                                  const std::string& v) {
  const std::lock_guard lock(facts_mutex_);
  unsetValue(fluent, subject);
  facts_.insert(KbFact{fluent, {subject, v}});
}

std::vector<KbFact> SimulatedHousehold::observedFacts() const {
  const std::lock_guard lock(facts_mutex_);
  return {facts_.begin(), facts_.end()};
}

std::vector<KbFact> SimulatedHousehold::robotFacts() const {
  const std::lock_guard lock(facts_mutex_);
  std::vector<KbFact> out;
  for (const KbFact& f : facts_) {
    const bool robot_subject = !f.args.empty() && f.args[0] == robot_;
    const bool held = f.predicate == "position" && f.args.size() == 2 && f.args[1] == robot_;
    if (robot_subject || held) out.push_back(f);
  }
  return out;
}

void SimulatedHousehold::moveObject(const std::string& object, const std::string& holder) {
  const std::lock_guard lock(facts_mutex_);
  if (value("position", object).empty())
    throw std::invalid_argument("moveObject: '" + object + "' has no position");
  setValue("position", object, holder);
}

void SimulatedHousehold::setDoor(const std::string& a, const std::string& b, bool open) {
  for (const auto& [from, to] : {std::make_pair(a, b), std::make_pair(b, a)}) {
    const KbFact f{"connected", {from, to}};
    if (open)
      insertFact(f);
    else
      eraseFact(f);
  }
}

double SimulatedHousehold::jittered(double v, double jitter) {
  if (v <= 0.0 || jitter <= 0.0) return v;
  std::normal_distribution<double> n(1.0, jitter);
  return v * std::clamp(n(rng_), 0.5, 1.5);
}

bool SimulatedHousehold::step(const world::SkillHooks& hooks) {
  time_s_ += options_.control_step_s;
  if (options_.real_time_factor > 0.0) {
    if (wall_start_s_ < 0.0) wall_start_s_ = wallSeconds() - time_s_ / options_.real_time_factor;
    const double wait = wall_start_s_ + time_s_ / options_.real_time_factor - wallSeconds();
    if (wait > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
  }
  if (step_callback_) step_callback_(time_s_);
  if (hooks.pose) hooks.pose(pose_, time_s_);
  return hooks.stop_requested && hooks.stop_requested();
}

world::SkillResult SimulatedHousehold::refuse(world::SkillStatus status, std::string reason) const {
  world::SkillResult r;
  r.status = status;
  r.reason = std::move(reason);
  return r;
}

// Follows `waypoints` with a trapezoidal speed profile, then turns to `final_theta`; brakes at
// brake_decel when a stop is requested.
world::SkillResult SimulatedHousehold::drive(const std::vector<Eigen::Vector2d>& waypoints,
                                             double final_theta, double setup_s, double jitter,
                                             const world::SkillHooks& hooks) {
  const double dt = options_.control_step_s;
  const double start = time_s_;
  double total = 0.0;
  Eigen::Vector2d from = pose_.head<2>();
  for (const auto& w : waypoints) {
    total += (w - from).norm();
    from = w;
  }
  world::SkillResult r;
  r.status = world::SkillStatus::kSucceeded;
  // planning phase: the base stands still
  const double plan_s = jittered(setup_s, jitter);
  for (double t = 0.0; t < plan_s; t += dt) {
    if (hooks.progress) hooks.progress(0.1 * t / plan_s);
    if (step(hooks)) {
      last_stop_latency_s_ = 0.0;
      r.status = world::SkillStatus::kInterrupted;
      r.reason = "interrupted while planning";
      r.duration_s = time_s_ - start;
      return r;
    }
  }
  double travelled = 0.0;
  std::size_t next = 0;
  while (next < waypoints.size()) {
    const double remaining = total - travelled;
    bool stop = step(hooks);
    if (stop) {
      // brake: decelerate to standstill, still along the path
      const double requested = time_s_ - dt;
      while (speed_ > 0.0) {
        speed_ = std::max(0.0, speed_ - options_.brake_decel * dt);
        double d = speed_ * dt;
        while (d > 0.0 && next < waypoints.size()) {
          const Eigen::Vector2d to = waypoints[next] - pose_.head<2>();
          const double n = to.norm();
          if (n <= d) {
            pose_.head<2>() = waypoints[next++];
            d -= n;
          } else {
            pose_.head<2>() += to / n * d;
            d = 0.0;
          }
        }
        time_s_ += dt;
        trace_.push_back(pose_.head<2>());
        if (hooks.pose) hooks.pose(pose_, time_s_);
      }
      last_stop_latency_s_ = time_s_ - requested;
      r.status = world::SkillStatus::kInterrupted;
      r.reason = "interrupted; the base braked";
      r.duration_s = time_s_ - start;
      return r;
    }
    const double v_brake = std::sqrt(2.0 * options_.base_accel * std::max(0.0, remaining));
    speed_ = std::min({speed_ + options_.base_accel * dt, options_.base_speed,
                       std::max(v_brake, options_.base_accel * dt)});
    double d = speed_ * dt;
    while (d > 0.0 && next < waypoints.size()) {
      const Eigen::Vector2d to = waypoints[next] - pose_.head<2>();
      const double n = to.norm();
      if (n > 1e-9) pose_.z() = std::atan2(to.y(), to.x());
      if (n <= d) {
        pose_.head<2>() = waypoints[next++];
        travelled += n;
        d -= n;
      } else {
        pose_.head<2>() += to / n * d;
        travelled += d;
        d = 0.0;
      }
    }
    trace_.push_back(pose_.head<2>());
    if (hooks.progress && total > 0.0) hooks.progress(0.1 + 0.9 * std::min(1.0, travelled / total));
  }
  speed_ = 0.0;
  pose_.z() = wrapAngle(final_theta);
  if (hooks.progress) hooks.progress(1.0);
  r.duration_s = time_s_ - start;
  return r;
}

// Runs a manipulation's perception and arm phases; a fault (failure_rate) ends it at a random
// point of the arm phase with the action's failure reason.
world::SkillResult SimulatedHousehold::manipulate(const std::string& action,
                                                  const world::SkillHooks& hooks, bool* failed) {
  const auto it = options_.actions.find(action);
  const ActionModel model = it == options_.actions.end() ? ActionModel{} : it->second;
  const double setup = jittered(model.setup_s, model.jitter);
  const double arm = jittered(model.arm_path_m / options_.tcp_speed, model.jitter);
  const double duration = std::max(options_.control_step_s, setup + arm);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  *failed = u(rng_) < model.failure_rate;
  const double fail_at = *failed ? setup + arm * (0.3 + 0.6 * u(rng_)) : duration;
  const double start = time_s_;
  world::SkillResult r;
  while (time_s_ - start < std::min(duration, fail_at)) {
    if (step(hooks)) {
      // the arm brakes within one control step
      time_s_ += options_.control_step_s;
      last_stop_latency_s_ = 2 * options_.control_step_s;
      r.status = world::SkillStatus::kInterrupted;
      r.reason = "interrupted; the arm braked";
      r.duration_s = time_s_ - start;
      *failed = false;
      return r;
    }
    if (hooks.progress) hooks.progress(std::min(1.0, (time_s_ - start) / duration));
  }
  r.duration_s = time_s_ - start;
  if (*failed) {
    r.status = world::SkillStatus::kFailed;
    r.reason = model.failure_reason;
  } else {
    r.status = world::SkillStatus::kSucceeded;
  }
  return r;
}

// A pour controlled by a level camera: the true level rises at the inflow rate; noisy
// measurements at level_rate_hz feed a scalar Kalman filter with the known inflow; the flow
// stops pour_stop_delay_s after the estimate reached the target. Returns the final true level.
double SimulatedHousehold::pourLevel() {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const bool occluded = u(rng_) < options_.occlusion_rate;
  const double sigma = options_.level_noise_mm * (occluded ? options_.occluded_noise_factor : 1.0);
  std::normal_distribution<double> noise(0.0, sigma);
  const double dt = 1.0 / options_.level_rate_hz;
  const double q = options_.fill_inflow_mm_s;
  double level = 0.0;
  double estimate = 0.0;
  double variance = 1.0;
  const double process = 0.25 * q * q * dt * dt;  // inflow varies by about half its rate
  const double measurement = options_.level_noise_mm * options_.level_noise_mm;  // assumed
  for (int k = 0; k < 100000 && estimate < options_.fill_target_mm; ++k) {
    level += q * dt;
    estimate += q * dt;
    variance += process;
    const double z = level + noise(rng_);
    const double gain = variance / (variance + measurement);
    estimate += gain * (z - estimate);
    variance *= 1.0 - gain;
  }
  return level + q * options_.pour_stop_delay_s;
}

world::SkillResult SimulatedHousehold::execute(const PlanAction& a,
                                               const world::SkillHooks& hooks) {
  using world::SkillStatus;
  const auto need = [&](std::size_t n) {
    if (a.args.size() != n)
      throw std::invalid_argument(a.text() + ": '" + a.name + "' takes " + std::to_string(n) +
                                  " arguments");
  };
  const auto arrived = [&](world::SkillResult r, const std::function<void()>& effects) {
    if (r.ok()) effects();
    return r;
  };
  if (a.name == "move") {
    need(3);
    const std::string& from = a.args[1];
    const std::string& to = a.args[2];
    if (value("in-room", robot_) != from)
      return refuse(SkillStatus::kBadInput, "the robot is not in the " + from);
    if (!has(KbFact{"connected", {from, to}}))
      return refuse(SkillStatus::kNoPath,
                    "the way from the " + from + " to the " + to + " is closed");
    unsetValue("at", robot_);  // leaves whatever it had approached
    std::vector<Eigen::Vector2d> path = {layout_.room_centres.at(from)};
    const auto door = layout_.doors.find(roomPair(from, to));
    if (door != layout_.doors.end()) path.push_back(door->second);
    path.push_back(layout_.room_centres.at(to));
    const Eigen::Vector2d heading = path.back() - path[path.size() - 2];
    const ActionModel& model = options_.actions["move"];
    return arrived(
        drive(path, std::atan2(heading.y(), heading.x()), model.setup_s, model.jitter, hooks),
        [&] { setValue("in-room", robot_, to); });
  }
  if (a.name == "approach") {
    need(2);
    const std::string& base = a.args[1];
    const std::string room = value("in-room", robot_);
    if (value("in-room", base) != room)
      return refuse(SkillStatus::kUnreachable, base + " is not in the robot's room");
    const auto pose = layout_.approach_poses.find(base);
    if (pose == layout_.approach_poses.end())
      return refuse(SkillStatus::kBadInput, "no approach pose for " + base);
    unsetValue("at", robot_);
    const ActionModel& model = options_.actions["approach"];
    return arrived(
        drive({pose->second.head<2>()}, pose->second.z(), model.setup_s, model.jitter, hooks),
        [&] { setValue("at", robot_, base); });
  }
  // manipulation: check the world as the robot's perception would, then act
  const std::string at = value("at", robot_);
  const bool arm_empty = has(KbFact{"arm-empty", {robot_}});
  bool failed = false;
  if (a.name == "grasp" || a.name == "pick") {
    need(3);
    const std::string& object = a.args[1];
    const std::string& holder = a.args[2];
    if (!arm_empty) return refuse(SkillStatus::kBadInput, "the gripper is not empty");
    if (value("position", object) != holder)
      return refuse(SkillStatus::kObjectLost, object + " is not at " + holder);
    if (a.name == "grasp" ? at != holder : value("position", holder) != at || at.empty())
      return refuse(SkillStatus::kUnreachable, "the robot is not at " + holder);
    return arrived(manipulate(a.name, hooks, &failed), [&] {
      eraseFact(KbFact{"arm-empty", {robot_}});
      setValue("position", object, robot_);
    });
  }
  if (a.name == "drop" || a.name == "give" || a.name == "arrange") {
    need(3);
    const std::string& object = a.args[1];
    const std::string& target = a.args[2];
    if (value("position", object) != robot_)
      return refuse(SkillStatus::kObjectLost, "the robot does not hold " + object);
    const bool there =
        a.name == "arrange" ? (!at.empty() && value("position", target) == at) : at == target;
    if (!there) return refuse(SkillStatus::kUnreachable, "the robot is not at " + target);
    return arrived(manipulate(a.name, hooks, &failed), [&] {
      insertFact(KbFact{"arm-empty", {robot_}});
      setValue("position", object, target);
    });
  }
  if (a.name == "pour") {
    need(3);
    const std::string& from = a.args[1];
    const std::string& to = a.args[2];
    if (value("position", from) != robot_)
      return refuse(SkillStatus::kObjectLost, "the robot does not hold " + from);
    if (at.empty() || value("position", to) != at)
      return refuse(SkillStatus::kObjectLost, to + " is not where the robot is");
    const std::string drink = value("content", from);
    if (drink.empty()) return refuse(SkillStatus::kBadInput, from + " is empty");
    world::SkillResult r = manipulate("pour", hooks, &failed);
    if (!r.ok()) return r;
    // the pour itself: the camera-controlled fill
    const double level = pourLevel();
    const double flow_s = level / options_.fill_inflow_mm_s;
    for (double t = 0.0; t < flow_s; t += options_.control_step_s) {
      if (step(hooks)) {
        time_s_ += options_.control_step_s;
        last_stop_latency_s_ = 2 * options_.control_step_s;
        r.status = world::SkillStatus::kInterrupted;
        r.reason = "interrupted while pouring; the bottle was tilted back";
        r.duration_s += t;
        return r;
      }
    }
    r.duration_s += flow_s;
    pours_.push_back({options_.fill_target_mm, level});
    setValue("content", to, drink);
    return r;
  }
  if (a.name == "drink") {
    need(3);
    const std::string& vessel = a.args[1];
    const std::string& person = a.args[2];
    if (value("position", vessel) != robot_)
      return refuse(SkillStatus::kObjectLost, "the robot does not hold " + vessel);
    if (at != person) return refuse(SkillStatus::kUnreachable, "the robot is not at " + person);
    const std::string drink = value("content", vessel);
    if (drink.empty()) return refuse(SkillStatus::kBadInput, vessel + " is empty");
    return arrived(manipulate("drink", hooks, &failed), [&] {
      insertFact(KbFact{"drank", {person, drink, vessel}});
      unsetValue("content", vessel);
    });
  }
  throw std::invalid_argument("the simulated household has no skill for '" + a.name + "'");
}

}  // namespace mobimo::assist
