// The skills on a small world: each one's effect checked against the physics it claims (the
// object rests on the surface, follows the hand, liquid volume is conserved by pour, the
// hand-over point and the mouth are reached), and failures leave the state as it was.
#ifdef MOBIMO_MANIP_HAS_WORLD
#include <mobimo/manip/skills.hpp>

#include <gtest/gtest.h>

#include <numbers>

using namespace mobimo;

namespace {

const char* kWorld = R"(
name: skills-test
bounds: {min: [0, 0], max: [6, 5]}
rooms:
  - {name: lab, polygon: [[0, 0], [6, 0], [6, 5], [0, 5]]}
furniture:
  - {name: table, type: table, room: lab, pose: [3.0, 2.5, 3.1415927], size: [0.6, 1.2, 0.72]}
  - {name: far-table, type: table, room: lab, pose: [5.5, 0.5, 0], size: [0.4, 0.4, 0.72]}
persons:
  - {name: me, room: lab, pose: [1.0, 4.0, 0], seated: true}
robot:
  name: omnirob
  urdf: models/omnirob.urdf
  room: lab
  pose: [2.5, 1.5, 0]
  travel_pose: [0, -0.3, 0, 1.9, 0, -1.2, 0]
objects:
  - {name: c1, type: cup, on: table, xy: [2.85, 2.55], color: red, geometry: {type: cylinder, radius: 0.04, length: 0.1}}
  - {name: b1, type: bottle, on: table, xy: [2.85, 2.3], content: water, fill: 0.9, geometry: {type: cylinder, radius: 0.035, length: 0.2}}
  - {name: g1, type: glass, on: table, xy: [2.85, 2.75], content: water, fill: 0.2, geometry: {type: cylinder, radius: 0.035, length: 0.12}}
  - {name: c9, type: cup, on: far-table, xy: [5.5, 0.5], geometry: {type: cylinder, radius: 0.04, length: 0.1}}
)";

manip::ManipSetup& setup() {
  static manip::ManipSetup s = [] {
    manip::ManipParams p;
    p.map_nodes = 1500;
    p.map_radius = 0.12;
    return manip::ManipSetup(std::make_shared<const world::WorldDescription>(world::parseWorld(
                                 kWorld, "<skills test>", ".", MOBIMO_SOURCE_DIR)),
                             "", p);
  }();
  return s;
}

world::WorldState atTable(const std::string& object) {
  world::WorldState state = setup().initialState();
  state.base_pose = manip::standoffBasePoseFor(setup(), state, "table", 0.70, object);
  state.at = "table";
  return state;
}

double volumeOf(const world::WorldState& state, const std::string& name) {
  const auto& g = std::get<collision::Cylinder>(state.description().findObject(name)->geometry);
  return std::numbers::pi * g.radius * g.radius * g.length;
}

}  // namespace

TEST(Skills, GraspLiftsTheCupAndDropPutsItBackOnTheTable) {
  world::WorldState state = atTable("c1");
  const Eigen::Vector3d before = state.object("c1").position;
  const world::SkillResult g = manip::grasp(setup(), state, "c1", "table");
  ASSERT_TRUE(g.ok()) << world::toString(g.status) << ": " << g.reason;
  EXPECT_EQ(state.attached(), std::optional<std::string>("c1"));
  EXPECT_EQ(state.object("c1").on, "omnirob");
  // lifted straight up by the lift height, where the fingers closed
  const Eigen::Vector3d lifted = state.object("c1").position;
  EXPECT_NEAR(lifted.z() - before.z(), setup().params().lift_m, 2e-3);
  EXPECT_LT((lifted - before).head<2>().norm(), 2e-3);
  EXPECT_GT(g.duration_s, 0.5);
  EXPECT_GT(state.time_s, 0.5);
  const world::SkillResult d = manip::drop(setup(), state, "c1", "table");
  ASSERT_TRUE(d.ok()) << world::toString(d.status) << ": " << d.reason;
  EXPECT_FALSE(state.attached());
  const auto& c1 = state.object("c1");
  EXPECT_EQ(c1.on, "table");
  // resting on the table top (0.72) within its rectangle
  EXPECT_NEAR(c1.position.z(), 0.72 + 0.05, 1e-9);
  EXPECT_LE(std::abs(c1.position.x() - 3.0), 0.3);
  EXPECT_LE(std::abs(c1.position.y() - 2.5), 0.6);
}

TEST(Skills, PourConservesTheLiquidAndFillsTheCup) {
  world::WorldState state = atTable("b1");
  ASSERT_TRUE(manip::grasp(setup(), state, "b1", "table").ok());
  const double total = state.object("b1").fill * volumeOf(state, "b1") +
                       state.object("g1").fill * volumeOf(state, "g1");
  manip::SkillReport report;
  const world::SkillResult p = manip::pour(setup(), state, "b1", "g1", {}, &report);
  ASSERT_TRUE(p.ok()) << world::toString(p.status) << ": " << p.reason;
  EXPECT_EQ(state.object("g1").content, "water");
  // the level camera stopped the stream near the target level (the camera's 4 mm noise, the
  // stream's unknown discharge coefficient), nothing over the brim
  ASSERT_TRUE(report.pour);
  const double level = state.object("g1").fill * 0.12;  // g1 is 0.12 m high
  EXPECT_NEAR(level, setup().params().pour_flow.target_level_m, 0.012);
  EXPECT_NEAR(report.pour->level_m, level, 1e-12);
  EXPECT_EQ(report.pour->spilled_m3, 0.0);
  EXPECT_NEAR(state.object("b1").fill * volumeOf(state, "b1") +
                  state.object("g1").fill * volumeOf(state, "g1"),
              total, 1e-12);
  EXPECT_EQ(state.attached(), std::optional<std::string>("b1"));
}

TEST(Skills, GiveAndDrinkReachThePerson) {
  world::WorldState state = atTable("g1");
  ASSERT_TRUE(manip::grasp(setup(), state, "g1", "table").ok());
  const world::Person& me = *state.description().findPerson("me");
  // drive to the person with the arm in its travel pose (as `approach` would)
  const Eigen::VectorXd travel = state.description().robot.travel_pose;
  manip::moveBase(setup(), state, manip::standoffBasePoseFor(setup(), state, "me", 0.65, "", true),
                  &travel);
  state.at = "me";
  const world::SkillResult k = manip::drink(setup(), state, "g1", "me");
  ASSERT_TRUE(k.ok()) << world::toString(k.status) << ": " << k.reason;
  EXPECT_TRUE(state.object("g1").content.empty());
  // the glass's rim (centre + half its height) at the mouth, within the goal offsets
  const Eigen::Vector3d rim = state.object("g1").position + Eigen::Vector3d(0, 0, 0.06);
  EXPECT_LT((rim - me.toWorld(me.mouth)).norm(), 0.12);
  manip::moveBase(setup(), state, manip::standoffBasePoseFor(setup(), state, "me", 0.65), &travel);
  const world::SkillResult g = manip::give(setup(), state, "g1", "me");
  ASSERT_TRUE(g.ok()) << world::toString(g.status) << ": " << g.reason;
  EXPECT_EQ(state.object("g1").on, "me");
  EXPECT_FALSE(state.attached());
  EXPECT_LT((state.object("g1").position - me.toWorld(me.hand)).norm(), 0.07);
}

TEST(Skills, FailuresLeaveTheStateAsItWas) {
  world::WorldState state = atTable("c1");
  const auto objects_before = state.objects();
  const Eigen::VectorXd arm_before = state.arm;
  // wrong holder, unknown names, nothing held
  EXPECT_EQ(manip::grasp(setup(), state, "c9", "table").status, world::SkillStatus::kObjectLost);
  EXPECT_EQ(manip::grasp(setup(), state, "nope", "table").status, world::SkillStatus::kBadInput);
  EXPECT_EQ(manip::drop(setup(), state, "c1", "table").status, world::SkillStatus::kObjectLost);
  EXPECT_EQ(manip::pour(setup(), state, "b1", "g1").status, world::SkillStatus::kObjectLost);
  // out of reach from here: the cup on the far table
  world::WorldState far = state;
  far.object("c9");
  const world::SkillResult r = manip::grasp(setup(), far, "c9", "far-table");
  EXPECT_EQ(r.status, world::SkillStatus::kUnreachable) << r.reason;
  EXPECT_EQ(far.arm, arm_before);
  // interrupted while moving: the arm stops, the cup stays on the table
  world::SkillHooks hooks;
  int polls = 0;
  hooks.stop_requested = [&] { return ++polls > 20; };
  const world::SkillResult i = manip::grasp(setup(), state, "c1", "table", hooks);
  EXPECT_EQ(i.status, world::SkillStatus::kInterrupted);
  EXPECT_FALSE(state.attached());
  EXPECT_EQ(state.object("c1").on, "table");
  EXPECT_EQ(
      state.object("c1").position,
      objects_before[static_cast<std::size_t>(state.description().objectIndex("c1"))].position);
  EXPECT_NE(state.arm, arm_before);  // it moved, then stopped where it was
  // parseAction names the bad input
  EXPECT_THROW(manip::parseAction("grasp omnirob zz table", state), std::invalid_argument);
  EXPECT_THROW(manip::parseAction("fly omnirob c1 table", state), std::invalid_argument);
  EXPECT_NO_THROW(manip::parseAction("(grasp omnirob c1 table)", state));
}
#endif
