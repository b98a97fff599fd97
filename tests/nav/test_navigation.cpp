// The move skill on the apartment map and a small benchmark: every planned path and every
// executed trajectory passes the independent validator, arrival within 2 cm / 0.02 rad.
#include <mobimo/nav/nav_bench.hpp>
#include <mobimo/nav/navigation.hpp>

#include <gtest/gtest.h>

namespace mn = mobimo::nav;
namespace mw = mobimo::world;

namespace {
struct Apartment : ::testing::Test {
  static void SetUpTestSuite() {
    world = std::make_shared<const mw::WorldDescription>(mw::loadWorld(
        std::string(MOBIMO_SOURCE_DIR) + "/worlds/apartment.yaml", MOBIMO_SOURCE_DIR));
    nav = std::make_unique<mn::Navigator>(mn::Navigator::fromWorld(mw::WorldState(world), 0.05));
  }
  static void TearDownTestSuite() {
    nav.reset();
    world.reset();
  }
  static inline std::shared_ptr<const mw::WorldDescription> world;
  static inline std::unique_ptr<mn::Navigator> nav;
};
}  // namespace

TEST_F(Apartment, MoveFromTheKitchenToTheGarden) {
  mw::WorldState state(world);
  state.at = "dining-table";
  int poses = 0;
  double last_progress = 0;
  mw::SkillHooks hooks;
  hooks.pose = [&](const Eigen::Vector3d&, double) { ++poses; };
  hooks.progress = [&](double p) { last_progress = p; };
  mn::MoveReport report;
  const mw::SkillResult r = mn::moveToRoom(state, "garden", *nav, hooks, &report);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(world->roomAt(state.base_pose.head<2>())->name, "garden");
  EXPECT_TRUE(state.at.empty());
  EXPECT_GT(state.time_s, 0.0);
  EXPECT_EQ(poses, static_cast<int>(report.track.trajectory.size()) - 1);
  EXPECT_EQ(last_progress, 1.0);
  EXPECT_TRUE(report.path_check.valid);
  EXPECT_TRUE(report.trajectory_check.valid);
  EXPECT_LT(report.track.final_error_m, 0.02);
  EXPECT_LT(report.track.final_error_rad, 0.02);
  // the kitchen door or the garden door: the path leaves the kitchen through an opening
  EXPECT_GT(report.plan.path_length_m, 3.0);
}

TEST_F(Apartment, BadGoalsAndStops) {
  mw::WorldState state(world);
  const Eigen::Vector3d start = state.base_pose;
  EXPECT_EQ(mn::move(state, {25, 3, 0}, *nav).status, mw::SkillStatus::kBadInput);
  EXPECT_EQ(mn::move(state, {3.5, 11, 0}, *nav).status, mw::SkillStatus::kNoPath);  // in the table
  EXPECT_EQ(mn::moveToRoom(state, "attic", *nav).status, mw::SkillStatus::kBadInput);
  EXPECT_EQ(state.base_pose, start);  // failures before execution leave the robot where it was
  mw::SkillHooks hooks;
  int steps = 0;
  hooks.stop_requested = [&] { return ++steps > 20; };
  const mw::SkillResult r = mn::move(state, {12, 10, 0}, *nav, hooks);
  EXPECT_EQ(r.status, mw::SkillStatus::kInterrupted);
  EXPECT_NE(state.base_pose, start);  // the state follows the robot to where it braked
  EXPECT_TRUE(nav->checker().isValid(state.base_pose) ||
              !mn::footprintCollision(nav->grid(), nav->footprint().polygon, state.base_pose));
}

TEST_F(Apartment, BenchTwentyPairs) {
  mn::NavBenchParams params;
  params.pairs = 20;
  params.seed = 1;
  params.noise = world->noise;
  const mn::NavBenchResult r = mn::runNavBench(*nav, params);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GE(r.solved_rate, 0.9);
  EXPECT_GE(r.arrived_rate, r.solved_rate - 1e-12);
  EXPECT_LT(r.final_error_m_max, 0.02);
  EXPECT_LT(r.final_error_rad_max, 0.02);
  EXPECT_GT(r.poses_validated, 1000);
}
