// The OMPL peers: every planner solves the collision_free scene and its path passes the
// independent validator; the OMPL objective is our cost; the constrained peers (projected and
// plain space) solve a constrained motion inside the task bounds.
#include <mobimo/plan/ompl_peers.hpp>
#include <mobimo/plan/path_validator.hpp>
#include <mobimo/plan/robot_problem.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace mobimo;

namespace {

scene::Scene loadPlanScene(const std::string& name) {
  const std::string repo = MOBIMO_SOURCE_DIR;
  return scene::loadScene(repo + "/scenes/plan/" + name + ".yaml", repo);
}

plan::PathValidation validate(plan::RobotPlanningContext& context,
                              const std::vector<Eigen::VectorXd>& path) {
  return plan::validatePath(context.model(), context.world(), context.scene().ee_link,
                            context.constraint(), path);
}

}  // namespace

TEST(OmplPeers, NamesRoundTrip) {
  for (plan::OmplPlanner p : {plan::OmplPlanner::RrtConnect, plan::OmplPlanner::RrtStar,
                              plan::OmplPlanner::InformedRrtStar, plan::OmplPlanner::BitStar}) {
    EXPECT_EQ(plan::omplPlannerFromString(plan::toString(p)), p);
    EXPECT_EQ(plan::omplPlannerFromString(std::string("ompl:") + plan::toString(p)), p);
  }
  EXPECT_FALSE(plan::omplPlannerFromString("ompl:PRM").has_value());
  EXPECT_EQ(plan::omplVersion(), "1.5.2");
}

TEST(OmplPeers, ObjectiveCostEqualsOurCost) {
  plan::ConfigurationSpace space;
  space.lower = Eigen::VectorXd::Constant(5, -3.0);
  space.upper = Eigen::VectorXd::Constant(5, 3.0);
  space.prismatic = {true, true, false, false, false};
  space.wraps = {false, false, false, false, false};
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<Eigen::VectorXd> path;
  for (int i = 0; i < 12; ++i) {
    Eigen::VectorXd q(5);
    for (int k = 0; k < 5; ++k) q[k] = u(rng);
    path.push_back(q);
  }
  const double ours = plan::pathCost(space, path);
  EXPECT_GT(ours, 0.0);
  EXPECT_NEAR(plan::omplObjectivePathCost(space, path), ours, 1e-9 * ours);
  // not the Euclidean length: prismatic and revolute parts add
  double euclid = 0;
  for (std::size_t i = 1; i < path.size(); ++i) euclid += (path[i] - path[i - 1]).norm();
  EXPECT_GT(ours, euclid + 1e-6);
}

TEST(OmplPeers, EveryPeerSolvesCollisionFreeScene) {
  const scene::Scene s = loadPlanScene("collision_free");
  plan::RobotPlanningContext context(s);
  for (plan::OmplPlanner p : {plan::OmplPlanner::RrtConnect, plan::OmplPlanner::RrtStar,
                              plan::OmplPlanner::InformedRrtStar, plan::OmplPlanner::BitStar}) {
    plan::OmplPeerOptions options;
    options.time_s = 3.0;
    options.seed = 2;
    const plan::OmplPeerResult r = plan::solveWithOmpl(context, p, options);
    ASSERT_EQ(r.status, plan::PlannerStatus::Solved) << plan::toString(p);
    EXPECT_FALSE(r.projected);
    ASSERT_GE(r.path.size(), 2u);
    EXPECT_LT((r.path.front() - context.start()).norm(), 1e-9) << plan::toString(p);
    EXPECT_LT((r.path.back() - context.goal()).norm(), 1e-9) << plan::toString(p);
    const plan::PathValidation v = validate(context, r.path);
    EXPECT_TRUE(v.valid) << plan::toString(p) << ": " << v.reason;
    EXPECT_GE(r.first_solution_s, 0.0);
    EXPECT_LE(r.first_solution_s, r.solve_time_s + 1e-6);
    EXPECT_NEAR(r.cost, plan::pathCost(context.space(), r.path), 1e-9);
    ASSERT_FALSE(r.cost_history.empty());
    // the objective OMPL optimized is the cost we report (up to wrap subdivision)
    EXPECT_NEAR(r.cost_history.back().second, r.cost, 1e-6 * r.cost) << plan::toString(p);
    EXPECT_GT(r.nodes, 1u);
    EXPECT_GE(r.first_solution_cpu_s, 0.0);
    EXPECT_TRUE(r.simplified_path.empty());  // only on request
  }
}

TEST(OmplPeers, SimplifiedSolutionIsValidAndNoLonger) {
  const scene::Scene s = loadPlanScene("collision_free");
  plan::RobotPlanningContext context(s);
  plan::OmplPeerOptions options;
  options.time_s = 0.5;
  options.seed = 4;
  options.simplify_s = 0.5;
  const plan::OmplPeerResult r =
      plan::solveWithOmpl(context, plan::OmplPlanner::RrtConnect, options);
  ASSERT_EQ(r.status, plan::PlannerStatus::Solved);
  ASSERT_GE(r.simplified_path.size(), 2u);
  EXPECT_LT((r.simplified_path.front() - context.start()).norm(), 1e-9);
  EXPECT_LT((r.simplified_path.back() - context.goal()).norm(), 1e-9);
  const plan::PathValidation v = validate(context, r.simplified_path);
  EXPECT_TRUE(v.valid) << v.reason;
  EXPECT_NEAR(r.simplified_cost, plan::pathCost(context.space(), r.simplified_path), 1e-9);
  EXPECT_LE(r.simplified_cost, r.cost + 1e-9);
  EXPECT_GT(r.simplify_time_s, 0.0);
}

// The constrained peers on a short constrained motion: the glass drawn 0.2 m out of the shelf
// compartment, upright (liquid_transport's start, the base moved back). Every run must be
// solved, end at the roots and pass the independent validator (5x finer than the planners, task
// bounds, base bounds): a check that cannot pass without a path. (OMPL's RRTConnect on the
// ProjectedStateSpace does not solve even this in 5 s, where RRTstar on the same space takes
// ~25 ms: docs/plan.md; it is not among the peers required here.)
TEST(OmplPeers, ConstrainedPeersSolveAndReturnValidPaths) {
  scene::Scene s = loadPlanScene("liquid_transport");
  const Eigen::VectorXd start = plan::RobotPlanningContext(s).start();
  Eigen::VectorXd goal = start;
  goal[1] -= 0.2;
  s.start = {start, std::nullopt};
  s.goal = {goal, std::nullopt};
  plan::RobotPlanningContext context(s);
  ASSERT_TRUE(context.constraint().has_value());
  plan::PathValidationOptions checks;
  checks.base_bounds = plan::sceneBaseBounds(s);
  for (const auto& [p, projected] : {std::pair{plan::OmplPlanner::RrtStar, true},
                                     std::pair{plan::OmplPlanner::RrtConnect, false},
                                     std::pair{plan::OmplPlanner::RrtStar, false}}) {
    plan::OmplPeerOptions options;
    options.time_s = 2.0;
    options.seed = 1;
    options.projected = projected;
    const plan::OmplPeerResult r = plan::solveWithOmpl(context, p, options);
    const std::string what = std::string(plan::toString(p)) + (projected ? " projected" : " plain");
    EXPECT_EQ(r.projected, projected) << what;
    ASSERT_EQ(r.status, plan::PlannerStatus::Solved) << what;
    ASSERT_GE(r.path.size(), 2u) << what;
    EXPECT_LT((r.path.front() - start).norm(), 1e-9) << what;
    EXPECT_LT((r.path.back() - context.goal()).norm(), 1e-6) << what;
    const plan::PathValidation v = plan::validatePath(context.model(), context.world(), s.ee_link,
                                                      context.constraint(), r.path, checks);
    EXPECT_TRUE(v.valid) << what << ": " << v.reason << " (max violation "
                         << v.max_constraint_violation << ")";
    EXPECT_GT(v.states_checked, 40) << what;  // at least the 0.2 m at 0.005
  }
}

TEST(OmplPeers, CulledMotionValidatorChangesNoDecisionOfRrtConnect) {
  // Our motion-culled edge check gives every motion DiscreteMotionValidator's verdict, so
  // RRTConnect (which stops at its first solution) with the same seed returns the same path.
  const scene::Scene s = loadPlanScene("collision_free");
  plan::RobotPlanningContext context(s);
  for (std::uint32_t seed : {1u, 2u, 3u, 4u, 5u}) {
    plan::OmplPeerOptions options;
    options.time_s = 5.0;
    options.seed = seed;
    const plan::OmplPeerResult plain =
        plan::solveWithOmpl(context, plan::OmplPlanner::RrtConnect, options);
    options.motion_culling = true;
    const plan::OmplPeerResult culled =
        plan::solveWithOmpl(context, plan::OmplPlanner::RrtConnect, options);
    ASSERT_EQ(plain.status, plan::PlannerStatus::Solved) << seed;
    ASSERT_EQ(culled.status, plan::PlannerStatus::Solved) << seed;
    ASSERT_EQ(culled.path.size(), plain.path.size()) << seed;
    for (std::size_t i = 0; i < plain.path.size(); ++i)
      EXPECT_EQ(culled.path[i], plain.path[i]) << "seed " << seed << " waypoint " << i;
    EXPECT_EQ(culled.nodes, plain.nodes) << seed;
    EXPECT_TRUE(validate(context, culled.path).valid) << seed;
  }
}
