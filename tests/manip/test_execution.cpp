// The task-space controller executes a PTRM path (tip on the goal, the same checks), the OMPL
// peer solves the same query (its path re-checked densely by the plan module's validator),
// placements are free by an analytic check, grasp poses sit where the object is.
#include <mobimo/core/kinematics.hpp>
#include <mobimo/manip/grasp_poses.hpp>
#include <mobimo/manip/ompl_arm_peer.hpp>
#include <mobimo/manip/ptrm_planner.hpp>
#include <mobimo/manip/task_space_controller.hpp>
#include <mobimo/plan/path_validator.hpp>

#include <gtest/gtest.h>

using namespace mobimo;

namespace {

const std::string kUrdf = std::string(MOBIMO_SOURCE_DIR) + "/models/omnirob.urdf";

struct Fixture {
  core::Model model = core::buildModelFromUrdfFile(kUrdf);
  core::Chain chain{model, "lwr_link_0", "tcp"};
  collision::CollisionWorld world = collision::CollisionWorld::fromUrdfFile(model, kUrdf);
  manip::PtrmMap map;
  Fixture() {
    manip::PtrmBuildOptions o;
    o.orientation = manip::presetOrientation(model, chain, "upright", "base_link");
    o.nodes = 300;
    o.edge_radius = 0.25;
    o.seed = 7;
    map = manip::buildPtrm(model, chain, world, o);
    // a table top in front of the robot (base front at x = 0.598)
    world.addObject("table", collision::Box{{0.6, 1.0, 0.05}},
                    {Eigen::Matrix3d::Identity(), {1.05, 0.18, 0.675}});
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

}  // namespace

TEST(TaskSpaceController, ExecutesAPtrmPathOntoTheGoal) {
  auto& f = fixture();
  manip::ArmChecker checker(f.model, f.chain, f.world);
  // start: a valid node high up; goal: a node low over the table, far away
  const Eigen::Vector3d start_world(0.8, 0.0, 1.1), goal_world(1.0, 0.35, 0.85);
  const auto nearestValid = [&](const Eigen::Vector3d& p) {
    int best = -1;
    double best_d = 1e9;
    const Eigen::Vector3d pr = checker.rootInWorld().inverse() * p;
    for (std::size_t i = 0; i < f.map.size(); ++i)
      if ((f.map.positions[i] - pr).norm() < best_d && checker.isValid(f.map.configuration(i)))
        best = static_cast<int>(i), best_d = (f.map.positions[i] - pr).norm();
    return static_cast<std::size_t>(best);
  };
  const std::size_t s = nearestValid(start_world), g = nearestValid(goal_world);
  manip::PtrmPlanner planner(f.map);
  const auto path = planner.plan(checker, f.map.configuration(s), {f.map.pose(g)});
  ASSERT_TRUE(path.solved()) << path.reason;
  Eigen::VectorXd q = f.map.configuration(s);
  int progress_calls = 0;
  world::SkillHooks hooks;
  hooks.progress = [&](double) { ++progress_calls; };
  const auto run = manip::executePath(checker, path.waypoints, path.configurations, q, {}, &hooks);
  EXPECT_EQ(run.status, manip::ExecutionStatus::Completed) << manip::toString(run.status);
  EXPECT_LT(run.final_error_m, 1e-3);
  EXPECT_LT(run.max_tracking_error_m, 0.01);
  EXPECT_GT(progress_calls, 10);
  // the reached configuration, by whole-model FK: on the goal node
  core::Data data(f.model);
  core::forwardKinematics(f.model, data, checker.fullConfiguration(q));
  const core::Transform tip = core::framePose(f.model, data, f.model.frameIndex("tcp"));
  EXPECT_LT((tip.translation - checker.rootInWorld() * f.map.positions[g]).norm(), 1e-3);
  // the duration respects the speed limit: at least the path length at full speed
  EXPECT_GE(run.duration_s, path.length_m / manip::ControllerParams{}.max_speed);
  // a stop request brakes at once
  Eigen::VectorXd q2 = f.map.configuration(s);
  hooks.stop_requested = [] { return true; };
  const auto stopped =
      manip::executePath(checker, path.waypoints, path.configurations, q2, {}, &hooks);
  EXPECT_EQ(stopped.status, manip::ExecutionStatus::Interrupted);
  EXPECT_EQ(q2, f.map.configuration(s));
}

TEST(OmplArmPeer, SolvesTheSameQueryWithAValidPath) {
  auto& f = fixture();
  manip::ArmChecker checker(f.model, f.chain, f.world);
  const core::Transform goal{f.map.orientation,
                             checker.rootInWorld().inverse() * Eigen::Vector3d(1.15, 0.3, 0.85)};
  Eigen::VectorXd q_start;
  for (std::size_t i = 0; i < f.map.size() && q_start.size() == 0; ++i)
    if (checker.isValid(f.map.configuration(i))) q_start = f.map.configuration(i);
  manip::OmplArmOptions options;
  options.time_s = 2.0;
  const auto r = manip::solveArmWithOmpl(checker, q_start, {goal}, options);
  ASSERT_TRUE(r.goal_reachable);
  ASSERT_TRUE(r.solved);
  std::vector<Eigen::VectorXd> full;
  for (const auto& q : r.path) full.push_back(checker.fullConfiguration(q));
  plan::PathValidationOptions v;
  v.resolution = 0.005;
  const auto validation =
      plan::validatePath(f.model, checker.world(), "tcp", std::nullopt, full, v);
  EXPECT_TRUE(validation.valid) << validation.reason;
  core::Data data(f.model);
  core::forwardKinematics(f.model, data, full.back());
  EXPECT_LT((core::framePose(f.model, data, f.model.frameIndex("tcp")).translation -
             checker.rootInWorld() * goal.translation)
                .norm(),
            1e-5);
}

TEST(GraspPoses, PlacementsAreFreeAndGraspsHoldTheObject) {
  const collision::Cylinder cup{0.035, 0.12};
  manip::PlacementProbe probe(cup);
  // a table top (z 0.65 .. 0.70) with a bottle standing on it
  probe.world().addObject("table", collision::Box{{0.6, 1.0, 0.05}},
                          {Eigen::Matrix3d::Identity(), {1.0, 0.0, 0.675}});
  const Eigen::Vector3d bottle(1.0, 0.0, 0.70 + 0.125);
  probe.world().addObject("bottle", collision::Cylinder{0.04, 0.25},
                          {Eigen::Matrix3d::Identity(), bottle});
  manip::Surface top{"top", "table", {Eigen::Matrix3d::Identity(), {1.0, 0.0, 0.70}}, {0.6, 1.0}};
  const auto placed = manip::samplePlacements(probe, top, 0.12, 40, 3, 0.05, "table");
  ASSERT_EQ(placed.size(), 40u);
  for (const auto& p : placed) {
    EXPECT_NEAR(p.z(), 0.70 + 0.06 + 0.002, 1e-12);
    EXPECT_LE(std::abs(p.x() - 1.0), 0.25 + 1e-12);
    EXPECT_LE(std::abs(p.y()), 0.45 + 1e-12);
    // analytic: two upright cylinders on the same plane are apart when their axes are
    EXPECT_GT((p.head<2>() - bottle.head<2>()).norm(), 0.035 + 0.04 - 1e-3);
  }
  // grasps: tip on the object axis at the sampled heights, approach behind along tip z
  const Eigen::Matrix3d tip =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
      Eigen::Matrix3d(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  const auto grasps = manip::sampleGrasps(placed[0], 0.12, tip);
  ASSERT_EQ(grasps.size(), 6u);
  for (const auto& g : grasps) {
    EXPECT_LT((g.grasp.translation - placed[0]).head<2>().norm(), 1e-12);
    EXPECT_LE(std::abs(g.grasp.translation.z() - placed[0].z()), 0.06);
    const Eigen::Vector3d back = g.grasp.translation - g.approach.translation;
    EXPECT_GT(back.normalized().dot(tip.col(2)), 1 - 1e-12);
    EXPECT_LT((g.grasp * g.object_in_tip.translation - placed[0]).norm(), 1e-12);
  }
}
