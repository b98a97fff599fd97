// Scene -> planning problem for the tree planners.
#include <mobimo/core/ik.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/plan/robot_problem.hpp>

#include <cmath>
#include <iomanip>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace mobimo::plan {

const char* collisionCheckerName(CollisionCheckerKind kind) {
  return kind == CollisionCheckerKind::Spheres ? "spheres" : "fcl";
}

CollisionCheckerKind parseCollisionChecker(const std::string& name) {
  if (name == "fcl") return CollisionCheckerKind::Fcl;
  if (name == "spheres") return CollisionCheckerKind::Spheres;
  throw std::invalid_argument("unknown collision checker '" + name + "' (fcl or spheres)");
}

collision::SphereEnvironment sphereEnvironment(const scene::Scene& scene) {
  if (scene.octomap)
    throw ProblemError(scene.source +
                       ": the sphere checker takes primitive obstacles only, not an OctoMap");
  collision::SphereEnvironment env;
  for (const scene::Obstacle& o : scene.obstacles) {
    if (!std::holds_alternative<collision::Box>(o.shape) &&
        !std::holds_alternative<collision::Sphere>(o.shape) &&
        !std::holds_alternative<collision::Cylinder>(o.shape) &&
        !std::holds_alternative<collision::Capsule>(o.shape))
      throw ProblemError(scene.source + ": obstacle '" + o.name + "' is a " +
                         collision::shapeKind(o.shape) +
                         "; the sphere checker takes boxes, spheres, cylinders and capsules");
    env.obstacles.push_back({o.name, {o.shape, o.pose}});
  }
  for (const scene::AttachedObject& a : scene.attached)
    env.attached.push_back({a.name, a.link, {a.shape, a.pose}});
  return env;
}

ConfigurationSpace sceneConfigurationSpace(const core::Model& model, const scene::Scene& scene,
                                           bool improved) {
  // joint limits, world bounds on world-aligned prismatic root joints
  const int nq = model.nq;
  ConfigurationSpace space;
  space.lower = model.lower_limits;
  space.upper = model.upper_limits;
  space.prismatic.assign(static_cast<std::size_t>(nq), false);
  space.wraps.assign(static_cast<std::size_t>(nq), false);
  core::Data data(model);
  core::forwardKinematics(model, data, model.neutralConfiguration());
  for (std::size_t bi = 1; bi < model.bodies.size(); ++bi) {
    const core::Body& body = model.bodies[bi];
    const int v = body.variable;
    if (v < 0) continue;
    bool root_fixed = true;  // every ancestor joint prismatic: the axis is fixed in the world
    for (int p = body.parent; p > 0; p = model.bodies[static_cast<std::size_t>(p)].parent)
      if (model.bodies[static_cast<std::size_t>(p)].type != core::JointType::Prismatic)
        root_fixed = false;
    if (body.type == core::JointType::Prismatic) {
      space.prismatic[static_cast<std::size_t>(v)] = true;
      if (!root_fixed) continue;
      const Eigen::Vector3d axis = data.body_poses[bi].rotation.col(2);
      for (int k = 0; k < 3; ++k) {
        if (std::abs(std::abs(axis[k]) - 1.0) > 1e-9) continue;
        space.lower[v] = std::max(space.lower[v], scene.bounds_min[k]);
        space.upper[v] = std::min(space.upper[v], scene.bounds_max[k]);
      }
    } else if (improved && space.upper[v] - space.lower[v] >= 2 * std::numbers::pi - 1e-6) {
      space.wraps[static_cast<std::size_t>(v)] = true;
    }
  }
  for (int k = 0; k < nq; ++k)
    if (!std::isfinite(space.lower[k]) || !std::isfinite(space.upper[k])) {
      space.lower[k] = -std::numbers::pi, space.upper[k] = std::numbers::pi;
      space.wraps[static_cast<std::size_t>(k)] = improved;
    }
  return space;
}

RobotPlanningContext::RobotPlanningContext(const scene::Scene& scene, RobotProblemOptions options)
    : scene_(scene),
      options_(options),
      model_(core::buildModelFromUrdfFile(scene.robot_path)),
      data_(model_),
      world_(scene::buildCollisionWorld(scene_, model_)) {
  options_.retraction.improved = options_.improved;
  if (options_.checker == CollisionCheckerKind::Spheres) {
    const collision::SphereModel spheres = collision::loadOrGenerateSphereModel(scene_.robot_path);
    sphere_checker_.emplace(model_, spheres, sphereEnvironment(scene_));
    sphere_data_.emplace(*sphere_checker_);
    if (!spheres.exact_pairs.empty())
      exact_world_.emplace(collision::exactPairsWorld(model_, scene_.robot_path, spheres));
  }
  ee_frame_ = model_.frameIndex(scene_.ee_link);
  space_ = sceneConfigurationSpace(model_, scene_, options_.improved);
  // roots and constraint
  start_ = solveRoot(scene_.start, "start", false);
  if (scene_.constraint) {
    TaskConstraint c;
    c.frame = scene_.constraint->frame_is_start ? eePose(start_) : scene_.constraint->frame;
    c.t_cc = scene_.constraint->t_cc;
    for (int i = 0; i < 6; ++i) {
      c.lower[i] = scene_.constraint->bounds[static_cast<std::size_t>(i)][0];
      c.upper[i] = scene_.constraint->bounds[static_cast<std::size_t>(i)][1];
    }
    if (c.any()) {
      constraint_ = c;
      retraction_.emplace(model_, ee_frame_, c, options_.retraction);
    }
  }
  if (!isValid(start_))
    throw ProblemError(scene_.source +
                       ": the start configuration is invalid: " + invalidityReason(start_));
  goal_ = solveRoot(scene_.goal, "goal", true);
  if (!isValid(goal_))
    throw ProblemError(scene_.source +
                       ": the goal configuration is invalid: " + invalidityReason(goal_));
}

std::string RobotPlanningContext::invalidityReason(const Eigen::VectorXd& q) {
  std::vector<std::string> causes;
  const auto number = [](double value) {
    std::ostringstream text;
    text << std::setprecision(4) << value;
    return text.str();
  };
  if (q.size() != model_.nq)
    return "it has " + std::to_string(q.size()) + " values, the robot has " +
           std::to_string(model_.nq) + " joints";
  for (int k = 0; k < model_.nq; ++k) {
    const double lower = space_.lower[k], upper = space_.upper[k];
    if (q[k] >= lower && q[k] <= upper) continue;
    const bool below = !(q[k] >= lower);
    const double bound = below ? lower : upper;
    const double model_bound = below ? model_.lower_limits[k] : model_.upper_limits[k];
    const char* origin = bound == model_bound ? "joint limit" : "scene bounds";
    causes.push_back("joint '" + model_.variable_names[static_cast<std::size_t>(k)] +
                     "' = " + number(q[k]) + " is " + (below ? "below" : "above") + " its " +
                     origin + " " + number(bound) + " by " + number(std::abs(q[k] - bound)));
  }
  if (constraint_) {
    static constexpr const char* kCoordinate[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
    const core::Vector6d dx = taskDisplacement(constraint_->frame, eePose(q));
    for (int i = 0; i < 6; ++i) {
      if (!constraint_->t_cc[static_cast<std::size_t>(i)]) continue;
      const double excess = std::max(constraint_->lower[i] - dx[i], dx[i] - constraint_->upper[i]);
      if (!(excess > options_.constraint_tolerance)) continue;
      const bool below = dx[i] < constraint_->lower[i];
      causes.push_back("task coordinate " + std::string(kCoordinate[i]) + " = " + number(dx[i]) +
                       (i < 3 ? " m" : " rad") + " exceeds its " + (below ? "lower" : "upper") +
                       " bound " + number(below ? constraint_->lower[i] : constraint_->upper[i]) +
                       " by " + number(excess) + " (tolerance " +
                       number(options_.constraint_tolerance) + ")");
    }
  }
  core::forwardKinematics(model_, data_, q);
  world_.update(data_);
  for (const collision::CollisionPair& pair : world_.collidingPairs())
    causes.push_back("'" + pair.first + "' collides with " +
                     (pair.environment ? "obstacle '" : "'") + pair.second + "'");
  if (causes.empty() && sphere_checker_ &&
      !collision::isStateFree(*sphere_checker_, *sphere_data_, q))
    causes.push_back("its collision spheres touch something though the shapes do not (" +
                     number(-collision::stateClearance(*sphere_checker_, *sphere_data_, q)) +
                     " m of overlap): a sphere model with a smaller max_overshoot may free it");
  std::string reason;
  for (const std::string& cause : causes) reason += (reason.empty() ? "" : "; ") + cause;
  return reason;
}

core::Transform RobotPlanningContext::eePose(const Eigen::VectorXd& q) {
  core::forwardKinematics(model_, data_, q);
  return core::framePose(model_, data_, ee_frame_);
}

double RobotPlanningContext::violation(const Eigen::VectorXd& q) {
  if (!constraint_) return 0.0;
  return constraintViolation(*constraint_, taskDisplacement(constraint_->frame, eePose(q)));
}

bool RobotPlanningContext::isValid(const Eigen::VectorXd& q) {
  if (sphere_checker_) return validBeforeSpheres(q) && spheresFree(q);
  return validBeforeCollision(q) && !world_.inCollision();
}

bool RobotPlanningContext::validBeforeSpheres(const Eigen::VectorXd& q) {
  if (!space_.inBounds(q)) return false;
  if (!constraint_) return true;
  core::forwardKinematics(model_, data_, q);
  return constraintViolation(
             *constraint_,
             taskDisplacement(constraint_->frame, core::framePose(model_, data_, ee_frame_))) <=
         options_.constraint_tolerance;
}

bool RobotPlanningContext::exactPairsFree(const Eigen::VectorXd& q) {
  if (!exact_world_) return true;
  core::forwardKinematics(model_, data_, q);
  exact_world_->update(data_);
  return !exact_world_->inCollision(collision::CheckScope::Self);
}

bool RobotPlanningContext::spheresFree(const Eigen::VectorXd& q) {
  if (collision::isStateFree(*sphere_checker_, *sphere_data_, q)) return exactPairsFree(q);
  if (!options_.exact_states) return false;
  core::forwardKinematics(model_, data_, q);
  world_.update(data_);
  return !world_.inCollision();
}

bool RobotPlanningContext::sphereEdgeValid(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                                           int steps, std::int64_t& checks) {
  edge_difference_ = space_.difference(a, b);
  // the planner's interior states in its bisection order (breadth first), `valid` at each
  const auto bisection = [&](auto&& valid) {
    edge_queue_.clear();
    edge_queue_.emplace_back(0, steps);
    for (std::size_t head = 0; head < edge_queue_.size(); ++head) {
      const auto [lo, hi] = edge_queue_[head];
      if (hi - lo < 2) continue;
      const int m = lo + (hi - lo) / 2;
      ++checks;
      if (!valid(stateAt(a, steps, m))) return false;
      edge_queue_.emplace_back(lo, m);
      edge_queue_.emplace_back(m, hi);
    }
    return true;
  };
  // the task bounds hold at the planner's states (as with FCL)
  if (constraint_ && steps >= 2 &&
      !bisection([&](const Eigen::VectorXd& q) { return validBeforeSpheres(q); }))
    return false;
  // a straight edge stays in the (convex) joint box; the spheres certify it between samples
  const collision::SphereEdgeResult r =
      collision::checkEdge(*sphere_checker_, *sphere_data_, a, edge_difference_);
  checks += r.states;
  if (!r.free) return false;
  if (!exact_world_ || steps < 2) return true;
  // the exact pairs (FCL) at the planner's states
  return bisection([&](const Eigen::VectorXd& q) { return exactPairsFree(q); });
}

bool RobotPlanningContext::validBeforeCollision(const Eigen::VectorXd& q) {
  if (!space_.inBounds(q)) return false;
  core::forwardKinematics(model_, data_, q);
  if (constraint_ &&
      constraintViolation(
          *constraint_,
          taskDisplacement(constraint_->frame, core::framePose(model_, data_, ee_frame_))) >
          options_.constraint_tolerance)
    return false;
  world_.update(data_);
  return true;
}

Eigen::VectorXd RobotPlanningContext::solveRoot(const scene::Endpoint& e, const char* what,
                                                bool around_start) {
  if (e.config) {
    Eigen::VectorXd q = *e.config;
    return q;
  }
  const core::Chain chain(model_, model_.frames.front().name, scene_.ee_link);
  core::ChainData cdata(chain);
  core::IkWorkspace ws(chain, options_.seed + (around_start ? 7 : 3));
  std::mt19937_64 rng(options_.seed * 7919 + (around_start ? 1 : 0));
  std::normal_distribution<double> gauss(0.0, options_.goal_seed_sigma);
  core::ExactIkParams params;
  params.max_restarts = 0;
  const core::IkTask task = core::IkTask::pose(*e.ee_pose);
  core::Vector6d start_ee_shift = core::Vector6d::Zero();
  if (around_start) {
    const core::Transform s = eePose(start_);
    start_ee_shift.head<3>() = e.ee_pose->translation - s.translation;
  }
  for (int attempt = 0; attempt < options_.ik_attempts; ++attempt) {
    Eigen::VectorXd q_model;
    if (around_start) {
      // seed Section 5.2.2: Gaussian seeds around the start (base shifted with the end effector)
      q_model = start_;
      for (int k = 0; k < model_.nq; ++k) q_model[k] += gauss(rng);
      // world-aligned prismatic joints follow the end-effector displacement
      for (std::size_t bi = 1; bi < model_.bodies.size(); ++bi) {
        const core::Body& body = model_.bodies[bi];
        if (body.type != core::JointType::Prismatic || body.parent != 0 || body.variable < 0)
          continue;
        core::forwardKinematics(model_, data_, start_);
        const Eigen::Vector3d axis = data_.body_poses[bi].rotation.col(2);
        q_model[body.variable] += axis.dot(start_ee_shift.head<3>());
      }
    } else {
      std::uniform_real_distribution<double> u(0.0, 1.0);
      q_model = Eigen::VectorXd(model_.nq);
      for (int k = 0; k < model_.nq; ++k)
        q_model[k] = space_.lower[k] + u(rng) * (space_.upper[k] - space_.lower[k]);
    }
    q_model = model_.clampToLimits(q_model);
    Eigen::VectorXd qc = chain.gather(q_model);
    const core::IkResult r = core::solveExact(chain, cdata, ws, task, qc, params);
    if (!r.converged()) continue;
    chain.scatter(qc, q_model);
    if (around_start || !constraint_) {
      if (isValid(q_model)) return q_model;
    } else {
      if (space_.inBounds(q_model)) {
        core::forwardKinematics(model_, data_, q_model);
        world_.update(data_);
        if (!world_.inCollision()) return q_model;
      }
    }
  }
  throw ProblemError(scene_.source + ": no valid IK solution for the " + what +
                     " end-effector pose");
}

namespace {
/// Pops the restriction pushed for one part of an edge, also when a check throws.
struct MotionRestrictionScope {
  collision::CollisionWorld& world;
  ~MotionRestrictionScope() { world.popMotionRestriction(); }
};
}  // namespace

bool RobotPlanningContext::edgeValid(const Eigen::VectorXd& a, const Eigen::VectorXd& b, int steps,
                                     std::int64_t& checks) {
  if (sphere_checker_) return sphereEdgeValid(a, b, steps, checks);
  if (steps < 2) return true;
  edge_difference_ = space_.difference(a, b);
  edge_delta_ = edge_difference_.cwiseAbs();
  if (!constraint_) return intervalValid(a, steps, 0, steps, checks);
  // every state needs its task-bound check anyway: the planner's own bisection order (breadth
  // first, so a bad edge is rejected early), all of it under one restriction for the edge
  const int mid = steps / 2;
  ++checks;
  if (!validBeforeCollision(stateAt(a, steps, mid))) return false;
  edge_motion_ = edge_delta_ * (static_cast<double>(std::max(mid - 1, steps - 1 - mid)) / steps);
  world_.pushMotionRestriction(edge_motion_);
  const MotionRestrictionScope scope{world_};
  if (world_.inCollision()) return false;
  edge_queue_.clear();
  edge_queue_.emplace_back(0, mid);
  edge_queue_.emplace_back(mid, steps);
  for (std::size_t head = 0; head < edge_queue_.size(); ++head) {
    const auto [lo, hi] = edge_queue_[head];
    if (hi - lo < 2) continue;
    const int m = lo + (hi - lo) / 2;
    ++checks;
    if (!validBeforeCollision(stateAt(a, steps, m)) || world_.inCollision()) return false;
    edge_queue_.emplace_back(lo, m);
    edge_queue_.emplace_back(m, hi);
  }
  return true;
}

const Eigen::VectorXd& RobotPlanningContext::stateAt(const Eigen::VectorXd& a, int steps, int s) {
  // the planner's state s / steps (space_.interpolate), with the difference computed once
  edge_state_ = a + (static_cast<double>(s) / steps) * edge_difference_;
  space_.normalize(edge_state_);
  return edge_state_;
}

bool RobotPlanningContext::intervalValid(const Eigen::VectorXd& a, int steps, int lo, int hi,
                                         std::int64_t& checks) {
  if (hi - lo < 2) return true;
  const int mid = lo + (hi - lo) / 2;
  ++checks;
  if (!validBeforeCollision(stateAt(a, steps, mid))) return false;
  // the only interior point: a restriction would cost more than it saves
  if (hi - lo == 2) return !world_.inCollision();
  // every interior point lo+1 .. hi-1 lies within this many steps of `mid`, per coordinate
  const int reach = std::max(mid - lo - 1, hi - 1 - mid);
  edge_motion_ = edge_delta_ * (static_cast<double>(reach) / steps);
  const std::size_t pairs_left = world_.pushMotionRestriction(edge_motion_);
  const MotionRestrictionScope scope{world_};
  if (world_.inCollision()) return false;
  // no pair can touch anywhere in (lo, hi): collision free there; the joint box is convex, so
  // the limits hold too
  if (pairs_left == 0) return true;
  return intervalValid(a, steps, lo, mid, checks) && intervalValid(a, steps, mid, hi, checks);
}

PlanningProblem RobotPlanningContext::problem() {
  PlanningProblem p;
  p.space = space_;
  p.start = start_;
  p.goal = goal_;
  p.edge_resolution = options_.edge_resolution;
  p.is_valid = [this](const Eigen::VectorXd& q) { return isValid(q); };
  p.edge_valid = [this](const Eigen::VectorXd& a, const Eigen::VectorXd& b, int steps,
                        std::int64_t& checks) { return edgeValid(a, b, steps, checks); };
  p.violation = [this](const Eigen::VectorXd& q) { return violation(q); };
  if (retraction_)
    p.project = [this](Eigen::VectorXd& q) {
      return retraction_->project(q) == RetractionStatus::Converged;
    };
  return p;
}

}  // namespace mobimo::plan
