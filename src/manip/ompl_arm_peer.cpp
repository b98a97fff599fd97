// RRTConnect on the arm, same checker as PTRM.
#include <mobimo/core/ik.hpp>
#include <mobimo/manip/ompl_arm_peer.hpp>
#include <mobimo/plan/bi2rrtstar.hpp>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>

namespace mobimo::manip {
namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace {

using Clock = std::chrono::steady_clock;

Eigen::VectorXd toVector(const ob::State* s, int n) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  return Eigen::Map<const Eigen::VectorXd>(v->values, n);
}

void fromVector(ob::State* s, const Eigen::VectorXd& q) {
  auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  for (int i = 0; i < q.size(); ++i) v->values[i] = q[i];
}

// OMPL's motions checked by ArmChecker::segmentValid: the verdict PTRM's edge steps get.
class ArmMotionValidator : public ob::MotionValidator {
 public:
  ArmMotionValidator(const ob::SpaceInformationPtr& si, ArmChecker& checker, double resolution)
      : ob::MotionValidator(si), checker_(checker), resolution_(resolution) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    const int n = checker_.chain().dof();
    const bool ok = checker_.segmentValid(toVector(a, n), toVector(b, n), resolution_);
    (ok ? valid_ : invalid_)++;
    return ok;
  }
  bool checkMotion(const ob::State* a, const ob::State* b,
                   std::pair<ob::State*, double>& last_valid) const override {
    // RRTConnect does not need the last valid state; report the start as the safe fallback
    const bool ok = checkMotion(a, b);
    if (!ok && last_valid.first) si_->copyState(last_valid.first, a), last_valid.second = 0;
    return ok;
  }

 private:
  ArmChecker& checker_;
  double resolution_;
};

}  // namespace

std::vector<Eigen::VectorXd> goalConfigurations(ArmChecker& checker,
                                                const std::vector<core::Transform>& goals,
                                                const Eigen::VectorXd& q_seed, int per_goal,
                                                int restarts, std::uint64_t seed) {
  const core::Chain& chain = checker.chain();
  core::ChainData data(chain);
  core::IkWorkspace ws(chain, seed);
  core::ExactIkParams params;
  params.max_restarts = 0;
  std::vector<Eigen::VectorXd> out;
  for (const core::Transform& goal : goals) {
    int found = 0;
    for (int attempt = 0; attempt <= restarts && found < per_goal; ++attempt) {
      Eigen::VectorXd q = q_seed;
      if (attempt > 0)
        for (int i = 0; i < q.size(); ++i)
          q[i] = chain.lowerLimits()[i] +
                 ws.uniform() * (chain.upperLimits()[i] - chain.lowerLimits()[i]);
      if (!core::solveExact(chain, data, ws, core::IkTask::pose(goal), q, params).converged() ||
          !checker.isValid(q))
        continue;
      bool distinct = true;
      for (const auto& other : out) distinct &= (other - q).cwiseAbs().maxCoeff() > 0.1;
      if (!distinct) continue;
      out.push_back(q);
      ++found;
    }
  }
  return out;
}

OmplArmResult solveArmWithOmpl(ArmChecker& checker, const Eigen::VectorXd& q_start,
                               const std::vector<core::Transform>& goals,
                               const OmplArmOptions& options) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(std::max<std::uint32_t>(1, options.seed));
  OmplArmResult result;
  const auto t0 = Clock::now();
  const double cpu0 = plan::threadCpuSeconds();
  const auto goal_q = goalConfigurations(checker, goals, q_start, options.goal_solutions,
                                         options.goal_ik_restarts, options.seed);
  result.ik_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  result.goal_reachable = !goal_q.empty();
  const auto done = [&] {
    result.query_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    result.query_cpu_ms = (plan::threadCpuSeconds() - cpu0) * 1e3;
    return result;
  };
  if (goal_q.empty() || !checker.isValid(q_start)) return done();

  const core::Chain& chain = checker.chain();
  const int n = chain.dof();
  auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(n));
  ob::RealVectorBounds bounds(static_cast<unsigned>(n));
  for (int i = 0; i < n; ++i) {
    bounds.setLow(static_cast<unsigned>(i), chain.lowerLimits()[i]);
    bounds.setHigh(static_cast<unsigned>(i), chain.upperLimits()[i]);
  }
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(
      [&checker, n](const ob::State* s) { return checker.isValid(toVector(s, n)); });
  si->setMotionValidator(
      std::make_shared<ArmMotionValidator>(si, checker, options.joint_resolution));
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(space);
  fromVector(start.get(), q_start);
  pdef->addStartState(start);
  auto goal = std::make_shared<ob::GoalStates>(si);
  for (const auto& q : goal_q) {
    ob::ScopedState<> g(space);
    fromVector(g.get(), q);
    goal->addState(g);
  }
  pdef->setGoal(goal);
  auto planner = std::make_shared<og::RRTConnect>(si);
  planner->setProblemDefinition(pdef);
  planner->setup();
  planner->solve(ob::timedPlannerTerminationCondition(options.time_s));
  if (pdef->hasExactSolution() && pdef->getSolutionPath()) {
    result.solved = true;
    for (const ob::State* s : pdef->getSolutionPath()->as<og::PathGeometric>()->getStates())
      result.path.push_back(toVector(s, n));
  }
  return done();
}

}  // namespace mobimo::manip
