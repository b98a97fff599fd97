// OMPL 1.5 peers on the scene's planning problem (same validity check and edge resolution).
#include <mobimo/plan/ompl_peers.hpp>
#include <mobimo/plan/retraction.hpp>

#include <ompl/base/ConstrainedSpaceInformation.h>
#include <ompl/base/Constraint.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/constraint/ProjectedStateSpace.h>
#include <ompl/config.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

namespace mobimo::plan {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using Clock = std::chrono::steady_clock;

/// Target the constraint projection this far inside the bounds [m or rad] (our retraction's
/// improved margin), so projected states pass the planner's strict bound check.
constexpr double kBoundMargin = 2e-3;

/// Ambient coordinates of a state of the RealVector space or of the projected space over it.
struct StateAccess {
  bool projected = false;
  int n = 0;
  const double* data(const ob::State* s) const {
    const ob::State* inner =
        projected ? s->as<ob::ConstrainedStateSpace::StateType>()->getState() : s;
    return inner->as<ob::RealVectorStateSpace::StateType>()->values;
  }
  double* data(ob::State* s) const {
    ob::State* inner = projected ? s->as<ob::ConstrainedStateSpace::StateType>()->getState() : s;
    return inner->as<ob::RealVectorStateSpace::StateType>()->values;
  }
  Eigen::VectorXd vector(const ob::State* s) const {
    return Eigen::Map<const Eigen::VectorXd>(data(s), n);
  }
  void set(ob::State* s, const Eigen::VectorXd& q) const {
    Eigen::Map<Eigen::VectorXd>(data(s), n) = q;
  }
};

/// DiscreteMotionValidator's verdicts with our motion-culled edge check: the end state, then the
/// interior states j / n (n = OMPL's validSegmentCount, the same interpolation) of the straight
/// motion through RobotPlanningContext::edgeValid. Motions on which our space would go the other
/// way round a wrapping joint are checked state by state.
class CulledMotionValidator : public ob::MotionValidator {
 public:
  CulledMotionValidator(const ob::SpaceInformationPtr& si, RobotPlanningContext& context,
                        StateAccess access)
      : ob::MotionValidator(si), context_(context), access_(access) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    if (!si_->isValid(s2)) {
      ++invalid_;
      return false;
    }
    const Eigen::VectorXd a = access_.vector(s1), b = access_.vector(s2);
    const int n = static_cast<int>(si_->getStateSpace()->validSegmentCount(s1, s2));
    bool ok = true;
    if ((context_.space().difference(a, b) - (b - a)).cwiseAbs().maxCoeff() == 0.0) {
      std::int64_t checks = 0;
      ok = context_.edgeValid(a, b, n, checks);
    } else {
      for (int j = 1; j < n && ok; ++j)
        ok = context_.isValid(a + (static_cast<double>(j) / n) * (b - a));
    }
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  /// DiscreteMotionValidator's own order (from s1), for the last valid state
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const unsigned int n = si_->getStateSpace()->validSegmentCount(s1, s2);
    bool ok = true;
    if (n > 1) {
      ob::State* test = si_->allocState();
      for (unsigned int j = 1; j < n && ok; ++j) {
        si_->getStateSpace()->interpolate(s1, s2, static_cast<double>(j) / n, test);
        if (!si_->isValid(test)) {
          last_valid.second = static_cast<double>(j - 1) / n;
          if (last_valid.first)
            si_->getStateSpace()->interpolate(s1, s2, last_valid.second, last_valid.first);
          ok = false;
        }
      }
      si_->freeState(test);
    }
    if (ok && !si_->isValid(s2)) {
      last_valid.second = static_cast<double>(n - 1) / n;
      if (last_valid.first)
        si_->getStateSpace()->interpolate(s1, s2, last_valid.second, last_valid.first);
      ok = false;
    }
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

 private:
  RobotPlanningContext& context_;
  StateAccess access_;
};

/// Our cost: prismatic path length + revolute path length of the straight (non-wrapping)
/// motion in the ambient RealVector space. Both parts are norms, so their sum is a norm: the
/// straight-line cost is an admissible motion heuristic, and the Euclidean goal distance
/// (goalRegionCostToGo) is an admissible cost-to-go (|d|_2 <= |d_p|_2 + |d_r|_2).
class PrismaticRevoluteLength : public ob::OptimizationObjective {
 public:
  PrismaticRevoluteLength(const ob::SpaceInformationPtr& si, std::vector<bool> prismatic,
                          StateAccess access)
      : ob::OptimizationObjective(si), prismatic_(std::move(prismatic)), access_(access) {
    description_ = "mobimo path length (prismatic + revolute)";
    setCostToGoHeuristic(&ob::goalRegionCostToGo);
  }
  ob::Cost stateCost(const ob::State*) const override { return identityCost(); }
  ob::Cost motionCost(const ob::State* a, const ob::State* b) const override {
    const double* x = access_.data(a);
    const double* y = access_.data(b);
    double p = 0, r = 0;
    for (int i = 0; i < access_.n; ++i) {
      const double d = y[i] - x[i];
      (prismatic_[static_cast<std::size_t>(i)] ? p : r) += d * d;
    }
    return ob::Cost(std::sqrt(p) + std::sqrt(r));
  }
  ob::Cost motionCostHeuristic(const ob::State* a, const ob::State* b) const override {
    return motionCost(a, b);
  }

 private:
  std::vector<bool> prismatic_;
  StateAccess access_;
};

int constrainedRows(const TaskConstraint& c) {
  int rows = 0;
  for (bool b : c.t_cc) rows += b ? 1 : 0;
  return rows;
}

/// The bounded task error as an OMPL constraint: one row per constrained task coordinate, zero
/// inside the bounds shrunk by kBoundMargin (a dead zone, Eq. 5.12 with the nearest bound as
/// target), dx_i minus the nearest point of the shrunk interval outside; analytic Jacobian =
/// the task Jacobian row (Eq. 5.16) outside the dead zone, zero inside.
class TaskBoundConstraint : public ob::Constraint {
 public:
  TaskBoundConstraint(const core::Model& model, int ee_frame, const TaskConstraint& c)
      : ob::Constraint(static_cast<unsigned>(model.nq), static_cast<unsigned>(constrainedRows(c))),
        constraint_(c),
        retraction_(model, ee_frame, c) {}

  void function(const Eigen::Ref<const Eigen::VectorXd>& x,
                Eigen::Ref<Eigen::VectorXd> out) const override {
    const core::Vector6d e = error(retraction_.displacement(x));
    for (int i = 0, r = 0; i < 6; ++i)
      if (constraint_.t_cc[static_cast<std::size_t>(i)]) out[r++] = e[i];
  }
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& x,
                Eigen::Ref<Eigen::MatrixXd> out) const override {
    const Eigen::MatrixXd& j = retraction_.taskJacobian(x);
    const core::Vector6d e = error(retraction_.displacement(x));
    for (int i = 0, r = 0; i < 6; ++i) {
      if (!constraint_.t_cc[static_cast<std::size_t>(i)]) continue;
      if (e[i] != 0.0) {
        out.row(r) = j.row(i);
      } else {
        out.row(r).setZero();
      }
      ++r;
    }
  }

  /// OMPL's Newton projection (Constraint::project) with the pseudo-inverse from a thin SVD.
  /// Overridden because Debian's libompl 1.5.2 trips an Eigen 3.4 assertion in its own
  /// Constraint::project (SVD::solve without unitaries) when assertions are on.
  bool project(Eigen::Ref<Eigen::VectorXd> x) const override {
    const int rows = static_cast<int>(getCoDimension());
    Eigen::VectorXd f(rows);
    Eigen::MatrixXd j(rows, x.size());
    function(x, f);
    for (unsigned iter = 0; f.norm() > tolerance_ && iter < maxIterations_; ++iter) {
      jacobian(x, j);
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeThinU | Eigen::ComputeThinV);
      x -= svd.solve(f);
      function(x, f);
    }
    return f.norm() <= tolerance_;
  }

 private:
  core::Vector6d error(const core::Vector6d& dx) const {
    core::Vector6d e = core::Vector6d::Zero();
    for (int i = 0; i < 6; ++i) {
      if (!constraint_.t_cc[static_cast<std::size_t>(i)]) continue;
      const double m = std::min(kBoundMargin, 0.5 * (constraint_.upper[i] - constraint_.lower[i]));
      e[i] = dx[i] - std::clamp(dx[i], constraint_.lower[i] + m, constraint_.upper[i] - m);
    }
    return e;
  }

  TaskConstraint constraint_;
  mutable FirstOrderRetraction retraction_;  // FK / Jacobian workspace
};

std::shared_ptr<ob::RealVectorStateSpace> ambientSpace(const ConfigurationSpace& cs) {
  auto rv = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(cs.dim()));
  ob::RealVectorBounds bounds(static_cast<unsigned>(cs.dim()));
  for (int i = 0; i < cs.dim(); ++i) {
    bounds.setLow(static_cast<unsigned>(i), cs.lower[i]);
    bounds.setHigh(static_cast<unsigned>(i), cs.upper[i]);
  }
  rv->setBounds(bounds);
  return rv;
}

/// Append a -> b subdivided so that no wrapping coordinate changes by pi / 2 or more per piece:
/// the short-way interpolation of our validator is then the straight RealVector motion.
void appendStraight(const ConfigurationSpace& cs, const Eigen::VectorXd& a,
                    const Eigen::VectorXd& b, std::vector<Eigen::VectorXd>& out) {
  double wrap_delta = 0;
  for (int i = 0; i < cs.dim(); ++i)
    if (cs.wraps[static_cast<std::size_t>(i)])
      wrap_delta = std::max(wrap_delta, std::abs(b[i] - a[i]));
  const int pieces = std::max(1, static_cast<int>(std::ceil(wrap_delta / (std::numbers::pi / 2))));
  for (int s = 1; s <= pieces; ++s) out.push_back(a + (b - a) * (static_cast<double>(s) / pieces));
}

}  // namespace

const char* toString(OmplPlanner planner) {
  switch (planner) {
    case OmplPlanner::RrtConnect:
      return "RRTConnect";
    case OmplPlanner::RrtStar:
      return "RRTstar";
    case OmplPlanner::InformedRrtStar:
      return "InformedRRTstar";
    case OmplPlanner::BitStar:
      return "BITstar";
  }
  return "?";
}

std::optional<OmplPlanner> omplPlannerFromString(const std::string& name) {
  const std::string n = name.rfind("ompl:", 0) == 0 ? name.substr(5) : name;
  for (OmplPlanner p : {OmplPlanner::RrtConnect, OmplPlanner::RrtStar, OmplPlanner::InformedRrtStar,
                        OmplPlanner::BitStar})
    if (n == toString(p)) return p;
  return std::nullopt;
}

std::string omplVersion() {
  return std::to_string(OMPL_MAJOR_VERSION) + "." + std::to_string(OMPL_MINOR_VERSION) + "." +
         std::to_string(OMPL_PATCH_VERSION);
}

OmplPeerResult solveWithOmpl(RobotPlanningContext& context, OmplPlanner planner,
                             const OmplPeerOptions& options) {
  // OMPL informs on every setup; errors (e.g. "seed changed after generation started", which is
  // what reseeding per run does on purpose) must not clutter our stderr.
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  // Global in OMPL: every RNG created from here on (samplers of this planner) derives from it.
  ompl::RNG::setSeed(std::max<std::uint32_t>(1, options.seed));

  const PlanningProblem problem = context.problem();
  const ConfigurationSpace& cs = problem.space;
  const int n = cs.dim();
  auto rv = ambientSpace(cs);
  const bool projected = options.projected && context.constraint().has_value() &&
                         (planner == OmplPlanner::RrtConnect || planner == OmplPlanner::RrtStar);
  const StateAccess access{projected, n};

  ob::SpaceInformationPtr si;
  std::shared_ptr<ob::ProjectedStateSpace> css;
  std::shared_ptr<TaskBoundConstraint> constraint;
  if (projected) {
    constraint = std::make_shared<TaskBoundConstraint>(context.model(), context.eeFrame(),
                                                       *context.constraint());
    css = std::make_shared<ob::ProjectedStateSpace>(rv, constraint);
    css->setDelta(problem.edge_resolution);  // geodesic steps = our edge resolution
    si = std::make_shared<ob::ConstrainedSpaceInformation>(css);
  } else {
    si = std::make_shared<ob::SpaceInformation>(rv);
    // longest unchecked segment = fraction * maximum extent = our edge resolution
    si->setStateValidityCheckingResolution(problem.edge_resolution / rv->getMaximumExtent());
  }
  si->setStateValidityChecker(
      [&context, access](const ob::State* s) { return context.isValid(access.vector(s)); });
  if (options.motion_culling && !projected)
    si->setMotionValidator(std::make_shared<CulledMotionValidator>(si, context, access));
  si->setup();

  OmplPeerResult result;
  result.projected = projected;
  result.cost = std::numeric_limits<double>::infinity();

  ob::ScopedState<> start(si->getStateSpace()), goal(si->getStateSpace());
  access.set(start.get(), problem.start);
  Eigen::VectorXd goal_q = problem.goal;
  if (constraint && !constraint->isSatisfied(goal_q)) {
    Eigen::VectorXd projected_goal = goal_q;
    if (constraint->project(projected_goal) && context.isValid(projected_goal))
      goal_q = projected_goal;
  }
  access.set(goal.get(), goal_q);

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal);
  const auto objective = std::make_shared<PrismaticRevoluteLength>(si, cs.prismatic, access);
  pdef->setOptimizationObjective(objective);
  Clock::time_point t0 = Clock::now();
  double cpu0 = 0;
  pdef->setIntermediateSolutionCallback([&result, &t0, &cpu0](const ob::Planner*,
                                                              const std::vector<const ob::State*>&,
                                                              const ob::Cost c) {
    if (result.cost_history.empty()) result.first_solution_cpu_s = threadCpuSeconds() - cpu0;
    result.cost_history.emplace_back(std::chrono::duration<double>(Clock::now() - t0).count(),
                                     c.value());
  });

  ob::PlannerPtr p;
  switch (planner) {
    case OmplPlanner::RrtConnect: {
      auto q = std::make_shared<og::RRTConnect>(si);
      if (options.range > 0) q->setRange(options.range);
      p = q;
      break;
    }
    case OmplPlanner::RrtStar: {
      auto q = std::make_shared<og::RRTstar>(si);
      if (options.range > 0) q->setRange(options.range);
      p = q;
      break;
    }
    case OmplPlanner::InformedRrtStar: {
      auto q = std::make_shared<og::InformedRRTstar>(si);
      if (options.range > 0) q->setRange(options.range);
      p = q;
      break;
    }
    case OmplPlanner::BitStar:
      p = std::make_shared<og::BITstar>(si);
      break;
  }
  p->setProblemDefinition(pdef);
  p->setup();
  if (auto* q = dynamic_cast<og::RRTConnect*>(p.get())) result.range = q->getRange();
  if (auto* q = dynamic_cast<og::RRTstar*>(p.get())) result.range = q->getRange();

  t0 = Clock::now();
  cpu0 = threadCpuSeconds();
  const ob::PlannerStatus status = p->solve(ob::timedPlannerTerminationCondition(options.time_s));
  result.solve_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const double solve_cpu_s = threadCpuSeconds() - cpu0;
  {
    ob::PlannerData data(si);
    p->getPlannerData(data);
    result.nodes = data.numVertices();
  }

  switch (static_cast<ob::PlannerStatus::StatusType>(status)) {
    case ob::PlannerStatus::INVALID_START:
      result.status = PlannerStatus::InvalidStart;
      break;
    case ob::PlannerStatus::INVALID_GOAL:
      result.status = PlannerStatus::InvalidGoal;
      break;
    default:
      result.status = PlannerStatus::Timeout;
  }
  if (!pdef->hasExactSolution() || !pdef->getSolutionPath()) return result;
  result.status = PlannerStatus::Solved;
  const ob::PathPtr solution = pdef->getSolutionPath();
  const std::vector<ob::State*>& states = solution->as<og::PathGeometric>()->getStates();
  result.path.push_back(access.vector(states.front()));
  for (std::size_t i = 1; i < states.size(); ++i) {
    if (css) {
      // the states the constrained motion validator checked along the geodesic
      std::vector<ob::State*> geodesic;
      css->discreteGeodesic(states[i - 1], states[i], false, &geodesic);
      for (std::size_t k = 1; k < geodesic.size(); ++k)
        result.path.push_back(access.vector(geodesic[k]));
      for (ob::State* s : geodesic) css->freeState(s);
      const Eigen::VectorXd end = access.vector(states[i]);
      if ((result.path.back() - end).norm() > 1e-12) result.path.push_back(end);
    } else {
      appendStraight(cs, access.vector(states[i - 1]), access.vector(states[i]), result.path);
    }
  }
  result.cost = pathCost(cs, result.path);
  if (options.simplify_s > 0 && !css) {
    og::PathGeometric copy(*solution->as<og::PathGeometric>());
    og::PathSimplifier simplifier(si, pdef->getGoal(), objective);
    const Clock::time_point ts = Clock::now();
    simplifier.simplify(copy, options.simplify_s);
    result.simplify_time_s = std::chrono::duration<double>(Clock::now() - ts).count();
    const std::vector<ob::State*>& simple = copy.getStates();
    result.simplified_path.push_back(access.vector(simple.front()));
    for (std::size_t i = 1; i < simple.size(); ++i)
      appendStraight(cs, access.vector(simple[i - 1]), access.vector(simple[i]),
                     result.simplified_path);
    result.simplified_cost = pathCost(cs, result.simplified_path);
  }
  if (result.cost_history.empty()) {  // RRTConnect: its one solution ends the solve call
    result.cost_history.emplace_back(result.solve_time_s, result.cost);
    result.first_solution_cpu_s = solve_cpu_s;
  }
  result.first_solution_s = result.cost_history.front().first;
  return result;
}

double omplObjectivePathCost(const ConfigurationSpace& space,
                             const std::vector<Eigen::VectorXd>& path) {
  auto rv = ambientSpace(space);
  auto si = std::make_shared<ob::SpaceInformation>(rv);
  si->setStateValidityChecker([](const ob::State*) { return true; });
  si->setup();
  const StateAccess access{false, space.dim()};
  auto objective = std::make_shared<PrismaticRevoluteLength>(si, space.prismatic, access);
  og::PathGeometric p(si);
  ob::ScopedState<> s(rv);
  for (const Eigen::VectorXd& q : path) {
    access.set(s.get(), q);
    p.append(s.get());
  }
  return p.cost(objective).value();
}

}  // namespace mobimo::plan
