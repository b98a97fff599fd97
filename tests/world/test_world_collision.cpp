// The collision world of a world state: the robot at its start is free, inside furniture it is
// not; the attached object moves with the gripper.
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/model.hpp>
#include <mobimo/world/world_collision.hpp>

#include <gtest/gtest.h>

namespace mw = mobimo::world;
namespace mc = mobimo::core;

namespace {
struct Fixture : ::testing::Test {
  std::shared_ptr<const mw::WorldDescription> world = std::make_shared<const mw::WorldDescription>(
      mw::loadWorld(std::string(MOBIMO_SOURCE_DIR) + "/worlds/apartment.yaml", MOBIMO_SOURCE_DIR));
  mc::Model model = mc::buildModelFromUrdfFile(world->robot.urdf);
  mc::Data data{model};

  Eigen::VectorXd config(const Eigen::Vector3d& base, const Eigen::VectorXd& arm) const {
    Eigen::VectorXd q(model.nq);
    q << base, arm;
    return q;
  }
};
}  // namespace

TEST_F(Fixture, StartIsFreeFurnitureIsNot) {
  mw::WorldState state(world);
  auto cw = mw::buildCollisionWorld(state, model);
  mc::forwardKinematics(model, data, config(state.base_pose, state.arm));
  cw.update(data);
  EXPECT_FALSE(cw.inCollision()) << "the travel pose must be collision free at the start";
  mc::forwardKinematics(model, data, config({3.5, 11.0, 0.0}, state.arm));  // in the table
  cw.update(data);
  EXPECT_TRUE(cw.inEnvironmentCollision());
  const auto pairs = cw.collidingPairs(mobimo::collision::CheckScope::Environment);
  ASSERT_FALSE(pairs.empty());
  bool table = false;
  for (const auto& p : pairs) table |= p.second == "dining-table";
  EXPECT_TRUE(table);
  EXPECT_TRUE(cw.hasObject("c1"));
  EXPECT_TRUE(cw.hasObject("me"));
}

TEST_F(Fixture, AttachedObjectLeavesTheEnvironment) {
  mw::WorldState state(world);
  state.attach("c1");
  auto cw = mw::buildCollisionWorld(state, model);
  EXPECT_FALSE(cw.hasObject("c1"));
  EXPECT_TRUE(cw.hasAttachedObject("c1"));
}
