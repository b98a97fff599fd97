// CollisionWorld checked against FCL called directly on shapes read independently from the URDF
// (urdfdom) at link poses from KDL, against analytic cases (spheres, boxes), and for its
// allowed-collision matrix, attached objects, OctoMaps, meshes and allocation-free hot path.
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/core/kinematics.hpp>

#include <octomap/octomap.h>

#include "fcl_peer.hpp"

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <new>

#include "../support/counting_allocator.hpp"

using namespace mobimo;
using collision::CheckScope;
using collision::CollisionWorld;
using peer::LinkPair;

namespace {

namespace fs = std::filesystem;

// A 4-link arm with two shapes on l2, a fixed cover overlapping l2 (same body) and a prismatic tip.
// Adjacent links touch at their joints, so without disabled pairs they always collide.
const char* kArm = R"(<?xml version="1.0"?>
<robot name="arm">
  <link name="base"><collision><origin xyz="0 0 0.05"/><geometry><box size="0.4 0.4 0.1"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>
  <link name="l1"><collision><origin xyz="0 0 0.14"/><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-2.6" upper="2.6" effort="1" velocity="1"/></joint>
  <link name="l2">
    <collision><origin xyz="0.15 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision>
    <collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="cover_joint" type="fixed"><parent link="l2"/><child link="l2_cover"/><origin xyz="0.1 0 0" rpy="0.3 0 0"/></joint>
  <link name="l2_cover"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0.3 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.9" upper="2.9" effort="1" velocity="1"/></joint>
  <link name="l3"><collision><origin xyz="0.15 0 0"/><geometry><box size="0.3 0.05 0.05"/></geometry></collision></link>
  <joint name="j4" type="prismatic"><parent link="l3"/><child link="l4"/><origin xyz="0.3 0 0"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.2" effort="1" velocity="1"/></joint>
  <link name="l4"><collision><origin xyz="0.05 0 0" rpy="0.2 0.4 0"/><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="tip_joint" type="fixed"><parent link="l4"/><child link="tip"/><origin xyz="0.1 0 0"/></joint>
  <link name="tip"/>
</robot>)";

core::SemanticDescription armSemantic() {
  core::SemanticDescription s;
  for (auto [a, b] : {std::pair{"base", "l1"}, {"l1", "l2"}, {"l2", "l3"}, {"l3", "l4"}}) {
    s.disabled_collisions.push_back({a, b, "Adjacent"});
  }
  return s;
}

std::set<LinkPair> disabledSet(const core::SemanticDescription& s) {
  std::set<LinkPair> out;
  for (const auto& d : s.disabled_collisions) out.insert(peer::ordered(d.link1, d.link2));
  return out;
}

std::set<LinkPair> toSet(const std::vector<std::pair<std::string, std::string>>& pairs) {
  std::set<LinkPair> out;
  for (const auto& [a, b] : pairs) out.insert(peer::ordered(a, b));
  return out;
}

std::set<LinkPair> toSet(const std::vector<collision::CollisionPair>& pairs) {
  std::set<LinkPair> out;
  for (const auto& p : pairs) out.insert(peer::ordered(p.first, p.second));
  return out;
}

/// An obstacle as the test sees it: FCL geometry and world pose, built by hand.
struct PeerObject {
  std::string name;
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  fcl::Transform3d pose;
};

fcl::Transform3d toFcl(const core::Transform& t) {
  fcl::Transform3d out = fcl::Transform3d::Identity();
  out.linear() = t.rotation;
  out.translation() = t.translation;
  return out;
}

/// FCL on every checked pair: colliding link pairs and the smallest distance per pair.
struct Truth {
  std::set<LinkPair> colliding;
  std::map<LinkPair, double> distance;
  double min_distance = std::numeric_limits<double>::infinity();
  void add(const std::string& a, const std::string& b, const fcl::CollisionGeometryd* ga,
           const fcl::Transform3d& ta, const fcl::CollisionGeometryd* gb,
           const fcl::Transform3d& tb) {
    const LinkPair key = peer::ordered(a, b);
    if (peer::fclCollide(ga, ta, gb, tb)) colliding.insert(key);
    const double d = peer::fclDistance(ga, ta, gb, tb);
    auto [it, inserted] = distance.emplace(key, d);
    if (!inserted) it->second = std::min(it->second, d);
    min_distance = std::min(min_distance, d);
  }
};

/// FCL's GJK distance depends on the argument order (millimetres for boxes and cylinders), so
/// pairs are passed as CollisionWorld documents it: links in model frame order, links before
/// attached objects, robot before environment.
Truth selfTruth(const peer::UrdfPeer& p, const core::Model& model,
                const std::set<LinkPair>& checked, const std::vector<fcl::Transform3d>& tf) {
  Truth t;
  const auto& s = p.shapes();
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      if (!checked.count(peer::ordered(s[i].link, s[j].link))) continue;
      std::size_t a = i, b = j;
      if (model.frameIndex(s[a].link) > model.frameIndex(s[b].link)) std::swap(a, b);
      t.add(s[a].link, s[b].link, s[a].geometry.get(), tf[a], s[b].geometry.get(), tf[b]);
    }
  }
  return t;
}

Truth environmentTruth(const peer::UrdfPeer& p, const std::vector<fcl::Transform3d>& tf,
                       const std::vector<PeerObject>& objects) {
  Truth t;
  const auto& s = p.shapes();
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (const auto& o : objects) {
      t.add(s[i].link, o.name, s[i].geometry.get(), tf[i], o.geometry.get(), o.pose);
    }
  }
  return t;
}

/// FCL 0.7's libccd GJK distance between boxes and cylinders moves by up to 1e-4 m when a pose
/// moves by 1e-15 m (measured), and the link poses here come from KDL, not from mobimo's FK; so
/// distances agree to this tolerance only. Collision booleans and pairs agree exactly.
constexpr double kDistanceTolerance = 5e-4;

/// Compare every query of the world with the truth for one scope.
void expectMatches(CollisionWorld& world, CheckScope scope, const Truth& truth,
                   const std::string& where) {
  const bool any = !truth.colliding.empty();
  ASSERT_EQ(world.inCollision(scope), any) << where;
  ASSERT_EQ(toSet(world.collidingPairs(scope)), truth.colliding) << where;
  const collision::DistanceResult d = world.minimumDistance(scope);
  ASSERT_NEAR(d.distance, truth.min_distance, kDistanceTolerance) << where;
  if (std::isfinite(truth.min_distance)) {
    ASSERT_NEAR(truth.distance.at(peer::ordered(d.first, d.second)), d.distance, kDistanceTolerance)
        << where;
  }
}

std::vector<std::pair<std::string, collision::PlacedShape>> armObstacles(
    std::vector<PeerObject>& peers) {
  const auto pose = [](double x, double y, double z, double r, double p, double yaw) {
    return core::transformFromXyzRpy({x, y, z}, {r, p, yaw});
  };
  std::vector<std::pair<std::string, collision::PlacedShape>> out = {
      {"crate", {collision::Box{{0.2, 0.3, 0.2}}, pose(0.35, 0.2, 0.45, 0.1, 0.2, 0.3)}},
      {"ball", {collision::Sphere{0.15}, pose(-0.3, -0.3, 0.6, 0, 0, 0)}},
      {"post", {collision::Cylinder{0.1, 0.6}, pose(0.0, 0.45, 0.3, 0, 0, 0)}},
      {"pill", {collision::Capsule{0.08, 0.3}, pose(-0.35, 0.25, 0.8, 1.0, 0, 0)}},
  };
  peers = {{"crate", std::make_shared<fcl::Boxd>(0.2, 0.3, 0.2), toFcl(out[0].second.pose)},
           {"ball", std::make_shared<fcl::Sphered>(0.15), toFcl(out[1].second.pose)},
           {"post", std::make_shared<fcl::Cylinderd>(0.1, 0.6), toFcl(out[2].second.pose)},
           {"pill", std::make_shared<fcl::Capsuled>(0.08, 0.3), toFcl(out[3].second.pose)}};
  return out;
}

struct Arm {
  core::Model model = core::buildModelFromUrdfString(kArm, "arm");
  core::Data data{model};
  peer::UrdfPeer peer{kArm};
  CollisionWorld world{model, collision::readUrdfCollisionGeometryFromString(kArm), armSemantic()};
  void move(const Eigen::VectorXd& q) {
    core::forwardKinematics(model, data, q);
    world.update(data);
  }
};

fs::path tempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("mobimo_collision_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// ---- random configurations against FCL called directly ------------------------------------------

TEST(CollisionWorld, ArmSelfAndEnvironmentEqualFclDirectAt2000Configurations) {
  Arm arm;
  std::vector<PeerObject> objects;
  for (const auto& [name, placed] : armObstacles(objects)) {
    arm.world.addObject(name, placed.shape, placed.pose);
  }
  const std::set<LinkPair> checked = arm.peer.checkedPairs(disabledSet(armSemantic()));
  ASSERT_EQ(toSet(arm.world.checkedPairs(CheckScope::Self)), checked);
  std::mt19937_64 rng(7);
  int self_hits = 0, env_hits = 0;
  const int trials = 2000;
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::VectorXd q = peer::randomConfiguration(arm.model, rng);
    arm.move(q);
    const auto tf = arm.peer.shapePoses(arm.peer.linkPoses(arm.model, q));
    const Truth self = selfTruth(arm.peer, arm.model, checked, tf);
    const Truth env = environmentTruth(arm.peer, tf, objects);
    const std::string where = "trial " + std::to_string(trial);
    expectMatches(arm.world, CheckScope::Self, self, where);
    expectMatches(arm.world, CheckScope::Environment, env, where);
    ASSERT_EQ(arm.world.inCollision(), !self.colliding.empty() || !env.colliding.empty());
    ASSERT_NEAR(arm.world.minimumDistance().distance, std::min(self.min_distance, env.min_distance),
                kDistanceTolerance);
    self_hits += !self.colliding.empty();
    env_hits += !env.colliding.empty();
  }
  // both outcomes must be well represented for the comparison to mean something
  EXPECT_GT(self_hits, trials / 20);
  EXPECT_LT(self_hits, trials - trials / 20);
  EXPECT_GT(env_hits, trials / 20);
  EXPECT_LT(env_hits, trials - trials / 20);
  std::cerr << "arm: " << self_hits << " self and " << env_hits << " environment collisions in "
            << trials << " configurations\n";
}

// ---- allowed-collision matrix -------------------------------------------------------------------

TEST(CollisionWorld, AdjacentLinksAreCheckedUnlessTheSrdfDisablesThem) {
  Arm arm;
  const auto geometry = collision::readUrdfCollisionGeometryFromString(kArm);
  CollisionWorld bare(arm.model, geometry);  // no SRDF
  EXPECT_EQ(toSet(bare.checkedPairs(CheckScope::Self)), arm.peer.checkedPairs({}));
  core::forwardKinematics(arm.model, arm.data, Eigen::VectorXd::Zero(arm.model.nq));
  bare.update(arm.data);
  const auto pairs = toSet(bare.collidingPairs(CheckScope::Self));
  EXPECT_TRUE(pairs.count({"base", "l1"}));  // touching at their joint
  EXPECT_TRUE(pairs.count({"l1", "l2"}));
  // links on one body are never checked, whatever the SRDF or the user says
  for (const auto& [a, b] : pairs) EXPECT_FALSE(a == "l2" && b == "l2_cover");
  EXPECT_TRUE(bare.isCollisionAllowed("l2", "l2_cover"));
  bare.allowCollision("l2", "l2_cover", false);
  EXPECT_TRUE(bare.isCollisionAllowed("l2", "l2_cover"));
  EXPECT_FALSE(toSet(bare.checkedPairs(CheckScope::Self)).count({"l2", "l2_cover"}));

  arm.move(Eigen::VectorXd::Zero(arm.model.nq));
  EXPECT_FALSE(arm.world.inSelfCollision());
  EXPECT_TRUE(arm.world.isCollisionAllowed("l1", "base"));
  EXPECT_FALSE(arm.world.isCollisionAllowed("l1", "l3"));
}

TEST(CollisionWorld, AllowCollisionOverridesTheSrdfAndRejectsUnknownNames) {
  Arm arm;
  arm.move(Eigen::VectorXd::Zero(arm.model.nq));
  ASSERT_FALSE(arm.world.inSelfCollision());
  const std::size_t n = arm.world.numShapePairs(CheckScope::Self);
  arm.world.allowCollision("l1", "l2", false);  // re-enable an SRDF pair
  EXPECT_FALSE(arm.world.isCollisionAllowed("l2", "l1"));
  EXPECT_EQ(arm.world.numShapePairs(CheckScope::Self), n + 2);  // l1 x two shapes of l2
  EXPECT_TRUE(arm.world.inSelfCollision());
  EXPECT_EQ(toSet(arm.world.collidingPairs()), (std::set<LinkPair>{{"l1", "l2"}}));
  arm.world.allowCollision("l2", "l1");
  EXPECT_FALSE(arm.world.inSelfCollision());
  EXPECT_THROW(arm.world.allowCollision("l1", "nope"), std::invalid_argument);
  EXPECT_THROW((void)arm.world.isCollisionAllowed("nope", "l1"), std::invalid_argument);
  // the tip has no shapes but is a link: fine to name
  EXPECT_NO_THROW(arm.world.allowCollision("tip", "l1"));
}

TEST(CollisionWorld, SrdfWithUnknownLinkOrGeometryOnUnknownLinkThrows) {
  Arm arm;
  core::SemanticDescription s;
  s.disabled_collisions.push_back({"base", "ghost", ""});
  const auto geometry = collision::readUrdfCollisionGeometryFromString(kArm);
  try {
    CollisionWorld w(arm.model, geometry, s);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ghost"), std::string::npos) << e.what();
  }
  std::vector<collision::LinkGeometry> bad = {{"phantom", {{collision::Sphere{0.1}, {}}}}};
  EXPECT_THROW(CollisionWorld(arm.model, bad), std::invalid_argument);
  std::vector<collision::LinkGeometry> negative = {{"l1", {{collision::Sphere{-0.1}, {}}}}};
  EXPECT_THROW(CollisionWorld(arm.model, negative), collision::GeometryError);
}

TEST(CollisionWorld, FromUrdfFileReadsTheSrdfBesideIt) {
  const fs::path dir = tempDir("srdf");
  std::ofstream(dir / "arm.urdf") << kArm;
  std::ofstream(dir / "arm.srdf") << R"(<robot name="arm">
    <disable_collisions link1="base" link2="l1" reason="Adjacent"/>
    <disable_collisions link1="l1" link2="l2" reason="Adjacent"/>
    <disable_collisions link1="l2" link2="l3" reason="Adjacent"/>
    <disable_collisions link1="l3" link2="l4" reason="Adjacent"/>
  </robot>)";
  Arm arm;
  CollisionWorld world = CollisionWorld::fromUrdfFile(arm.model, (dir / "arm.urdf").string());
  EXPECT_EQ(toSet(world.checkedPairs(CheckScope::Self)),
            toSet(arm.world.checkedPairs(CheckScope::Self)));
  EXPECT_EQ(world.linkNames(),
            (std::vector<std::string>{"base", "l1", "l2", "l2_cover", "l3", "l4"}));
}

// ---- analytic cases -----------------------------------------------------------------------------

// Two spheres on a prismatic joint along x: distance = q - (0.1 + 0.2).
const char* kSlider = R"(<robot name="slider">
  <link name="base"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="carriage"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="3" effort="1" velocity="1"/></joint>
  <link name="carriage"><collision><geometry><sphere radius="0.2"/></geometry></collision></link>
</robot>)";

struct Slider {
  core::Model model = core::buildModelFromUrdfString(kSlider, "slider");
  core::Data data{model};
  CollisionWorld world{model, collision::readUrdfCollisionGeometryFromString(kSlider)};
  void move(double x) {
    core::forwardKinematics(model, data, Eigen::VectorXd::Constant(1, x));
    world.update(data);
  }
};

TEST(CollisionWorld, TwoSpheresAtKnownDistance) {
  Slider s;
  for (double x = 0.05; x < 2.0; x += 0.0137) {
    s.move(x);
    const double expected = x - 0.3;
    EXPECT_EQ(s.world.inSelfCollision(), expected < 0) << x;
    const collision::DistanceResult d = s.world.minimumDistance(CheckScope::Self);
    if (expected > 0) {
      EXPECT_NEAR(d.distance, expected, 1e-9) << x;
      EXPECT_NEAR((d.point_first - d.point_second).norm(), expected, 1e-6) << x;
    } else {
      EXPECT_EQ(d.distance, 0.0) << x;
    }
    EXPECT_EQ(peer::ordered(d.first, d.second), (LinkPair{"base", "carriage"}));
  }
  // no environment: infinite distance, no pair
  const auto env = s.world.minimumDistance(CheckScope::Environment);
  EXPECT_TRUE(std::isinf(env.distance));
  EXPECT_TRUE(env.first.empty());
  EXPECT_FALSE(s.world.inEnvironmentCollision());
}

TEST(CollisionWorld, BoxAgainstBoxAndSphereAtKnownDistances) {
  Slider s;
  // a 0.2 cube carried 1 m above the carriage, an obstacle cube 0.5 m further along x
  s.world.attachObject("crate", "carriage", collision::Box{{0.2, 0.2, 0.2}},
                       core::transformFromXyzRpy({0, 0, 1}, {0, 0, 0}));
  s.world.addObject("shelf", collision::Box{{0.2, 0.4, 0.2}},
                    core::transformFromXyzRpy({1.5, 0, 1}, {0, 0, 0}));
  s.world.addObject("ball", collision::Sphere{0.1},
                    core::transformFromXyzRpy({0, 1, 0}, {0, 0, 0}));
  for (double x = 1.0; x < 2.0; x += 0.01) {
    s.move(x);
    const double box_gap = std::abs(1.5 - x) - 0.2;  // faces 0.1 + 0.1 from the centres
    EXPECT_EQ(s.world.inEnvironmentCollision(), box_gap < 0) << x;
    const auto d = s.world.minimumDistance(CheckScope::Environment);
    // other candidates: base sphere vs ball 0.8, carriage sphere vs shelf |1.5-x| hypot, ...
    const double carriage_ball = std::hypot(x, 1.0) - 0.3;
    const double carriage_shelf = std::hypot(std::max(std::abs(1.5 - x) - 0.1, 0.0), 0.9) - 0.2;
    const double expected = std::min({std::max(box_gap, -1.0), 0.8, carriage_ball, carriage_shelf});
    if (box_gap > 1e-3) {
      EXPECT_NEAR(d.distance, expected, 1e-6) << x;
    }
    if (box_gap > 1e-3 && box_gap < 0.5) {
      EXPECT_EQ(d.first, "crate");
      EXPECT_EQ(d.second, "shelf");
      EXPECT_TRUE(d.environment);
    }
  }
}

// ---- attached objects ---------------------------------------------------------------------------

TEST(CollisionWorld, AttachedObjectMovesWithItsLinkAndIsCheckedAgainstWorldAndRobot) {
  Arm arm;
  std::vector<PeerObject> objects;
  for (const auto& [name, placed] : armObstacles(objects)) {
    arm.world.addObject(name, placed.shape, placed.pose);
  }
  const core::Transform in_tip = core::transformFromXyzRpy({0.05, 0.0, 0.02}, {0.1, 0.2, 0.3});
  arm.world.attachObject("tool", "tip", collision::Capsule{0.03, 0.12}, in_tip);
  EXPECT_TRUE(arm.world.hasAttachedObject("tool"));
  EXPECT_EQ(arm.world.attachedObjectNames(), std::vector<std::string>{"tool"});
  EXPECT_THROW(arm.world.attachObject("tool", "tip", collision::Sphere{0.1}, {}),
               std::invalid_argument);
  EXPECT_THROW(arm.world.attachObject("x", "no_link", collision::Sphere{0.1}, {}),
               std::invalid_argument);
  EXPECT_THROW(arm.world.addObject("l1", collision::Sphere{0.1}, {}), std::invalid_argument);

  // the tool is checked against every link not on the tip's body (l4) and against every obstacle
  std::set<LinkPair> expected_self = arm.peer.checkedPairs(disabledSet(armSemantic()));
  for (const char* link : {"base", "l1", "l2", "l2_cover", "l3"}) {
    expected_self.insert(peer::ordered("tool", link));
  }
  EXPECT_EQ(toSet(arm.world.checkedPairs(CheckScope::Self)), expected_self);

  const auto tool = std::make_shared<fcl::Capsuled>(0.03, 0.12);
  const KDL::Frame kdl_in_tip = [&] {
    KDL::Frame f;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) f.M(r, c) = in_tip.rotation(r, c);
      f.p[r] = in_tip.translation[r];
    }
    return f;
  }();
  std::mt19937_64 rng(11);
  int self_hits = 0, env_hits = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::VectorXd q = peer::randomConfiguration(arm.model, rng);
    arm.move(q);
    const auto poses = arm.peer.linkPoses(arm.model, q);
    const fcl::Transform3d tool_pose = peer::toFcl(poses.at("tip") * kdl_in_tip);
    const auto world_pose = arm.world.shapePoses("tool");
    ASSERT_EQ(world_pose.size(), 1u);
    ASSERT_LT((world_pose[0].translation - tool_pose.translation()).norm(), 1e-9);
    ASSERT_LT((world_pose[0].rotation - tool_pose.linear()).norm(), 1e-9);

    const auto tf = arm.peer.shapePoses(poses);
    Truth self =
        selfTruth(arm.peer, arm.model, arm.peer.checkedPairs(disabledSet(armSemantic())), tf);
    Truth env = environmentTruth(arm.peer, tf, objects);
    const auto& shapes = arm.peer.shapes();
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      if (shapes[i].link == "l4") continue;
      self.add(shapes[i].link, "tool", shapes[i].geometry.get(), tf[i], tool.get(), tool_pose);
    }
    for (const auto& o : objects)
      env.add("tool", o.name, tool.get(), tool_pose, o.geometry.get(), o.pose);
    const std::string where = "trial " + std::to_string(trial);
    expectMatches(arm.world, CheckScope::Self, self, where);
    expectMatches(arm.world, CheckScope::Environment, env, where);
    self_hits += std::count_if(self.colliding.begin(), self.colliding.end(), [](const LinkPair& p) {
      return p.first == "tool" || p.second == "tool";
    });
    env_hits += std::count_if(env.colliding.begin(), env.colliding.end(), [](const LinkPair& p) {
      return p.first == "tool" || p.second == "tool";
    });
  }
  EXPECT_GT(self_hits, 5);
  EXPECT_GT(env_hits, 5);

  // allowing the tool to touch the crate removes that pair only
  arm.world.allowCollision("tool", "crate");
  for (const auto& [a, b] : arm.world.checkedPairs(CheckScope::Environment)) {
    EXPECT_FALSE(a == "tool" && b == "crate");
  }
  EXPECT_EQ(arm.world.checkedPairs(CheckScope::Environment).size(), 4u * 6u + 3u);
  EXPECT_TRUE(arm.world.detachObject("tool"));
  EXPECT_FALSE(arm.world.detachObject("tool"));
  EXPECT_FALSE(arm.world.hasAttachedObject("tool"));
  EXPECT_EQ(toSet(arm.world.checkedPairs(CheckScope::Self)),
            arm.peer.checkedPairs(disabledSet(armSemantic())));
}

TEST(CollisionWorld, TwoAttachedObjectsOnDifferentBodiesCollideWithEachOther) {
  Slider s;
  s.world.attachObject("a", "base", collision::Sphere{0.05},
                       core::transformFromXyzRpy({0, 0, 1}, {0, 0, 0}));
  s.world.attachObject("b", "carriage", collision::Sphere{0.05},
                       core::transformFromXyzRpy({0, 0, 1}, {0, 0, 0}));
  s.world.attachObject("c", "carriage", collision::Sphere{0.05},
                       core::transformFromXyzRpy({0, 0, 1}, {0, 0, 0}));
  s.move(0.5);  // base and carriage spheres apart; attached spheres 0.5 apart
  EXPECT_FALSE(s.world.inSelfCollision());
  s.move(0.09);  // a overlaps b and c; links overlap too
  EXPECT_EQ(toSet(s.world.collidingPairs(CheckScope::Self)),
            (std::set<LinkPair>{{"base", "carriage"}, {"a", "b"}, {"a", "c"}}));  // not b-c
}

// ---- environment objects ------------------------------------------------------------------------

TEST(CollisionWorld, ObjectsCanBeAddedMovedAndRemovedByName) {
  Slider s;
  s.move(1.0);
  EXPECT_FALSE(s.world.inEnvironmentCollision());
  s.world.addObject(
      "table",
      {{collision::Box{{0.5, 0.5, 0.1}}, core::transformFromXyzRpy({0, 0, 0}, {0, 0, 0})},
       {collision::Cylinder{0.02, 0.5}, core::transformFromXyzRpy({0, 0, -0.3}, {0, 0, 0})}});
  EXPECT_TRUE(s.world.hasObject("table"));
  EXPECT_EQ(s.world.objectNames(), std::vector<std::string>{"table"});
  EXPECT_TRUE(s.world.inEnvironmentCollision());  // the base sphere sits in the table top
  EXPECT_EQ(s.world.collidingPairs(CheckScope::Environment).size(), 1u);
  // move the table under the carriage, leg 0.3 below the top
  s.world.setObjectPose("table", core::transformFromXyzRpy({1.0, 0, 3.0}, {0, 0, 0}));
  EXPECT_FALSE(s.world.inEnvironmentCollision());
  const auto poses = s.world.shapePoses("table");
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_LT((poses[1].translation - Eigen::Vector3d(1.0, 0, 2.7)).norm(), 1e-12);
  // the leg's lower end (2.7 - 0.25) above the carriage sphere's top (0.2)
  EXPECT_NEAR(s.world.minimumDistance(CheckScope::Environment).distance, 2.45 - 0.2, 1e-9);
  s.world.setObjectPose("table", core::transformFromXyzRpy({1.0, 0, 0.5}, {0, 0, 0}));
  const auto pairs = s.world.collidingPairs();
  ASSERT_EQ(pairs.size(), 1u);  // the leg (z from 0.45 down to -0.05) goes through the carriage
  EXPECT_EQ(pairs[0].first, "carriage");
  EXPECT_EQ(pairs[0].second, "table");
  EXPECT_TRUE(pairs[0].environment);
  EXPECT_THROW(s.world.setObjectPose("chair", {}), std::invalid_argument);
  EXPECT_THROW(s.world.addObject("table", collision::Sphere{1}, {}), std::invalid_argument);
  EXPECT_TRUE(s.world.removeObject("table"));
  EXPECT_FALSE(s.world.removeObject("table"));
  EXPECT_FALSE(s.world.inEnvironmentCollision());
  EXPECT_EQ(s.world.numShapePairs(CheckScope::Environment), 0u);
}

TEST(CollisionWorld, CopiesAreIndependent) {
  Slider s;
  s.move(1.0);
  CollisionWorld copy = s.world;
  copy.addObject("wall", collision::Box{{0.1, 1, 1}},
                 core::transformFromXyzRpy({1.0, 0, 0}, {0, 0, 0}));
  EXPECT_TRUE(copy.inEnvironmentCollision());
  EXPECT_FALSE(s.world.inEnvironmentCollision());
  s.move(0.1);
  EXPECT_TRUE(s.world.inSelfCollision());
  EXPECT_FALSE(copy.inSelfCollision());  // still at x = 1
}

TEST(CollisionWorld, UpdateRejectsPosesOfAnotherModel) {
  Slider s;
  Arm arm;
  EXPECT_THROW(s.world.update(arm.data), std::invalid_argument);
}

// ---- OctoMap ------------------------------------------------------------------------------------

std::shared_ptr<octomap::OcTree> makeOctree() {
  auto tree = std::make_shared<octomap::OcTree>(0.05);
  // an occupied slab x in [0.3, 0.6], y in [-0.5, 0.5], z in [0.2, 0.7], one free cell block
  for (double x = 0.325; x < 0.6; x += 0.05) {
    for (double y = -0.475; y < 0.5; y += 0.05) {
      for (double z = 0.225; z < 0.7; z += 0.05) {
        tree->updateNode(octomap::point3d(float(x), float(y), float(z)), !(z > 0.4 && z < 0.5));
      }
    }
  }
  tree->updateInnerOccupancy();
  return tree;
}

TEST(CollisionWorld, OctoMapEqualsFclDirectAndReadsFromFile) {
  const auto tree = makeOctree();
  const fs::path dir = tempDir("octomap");
  const std::string file = (dir / "slab.bt").string();
  ASSERT_TRUE(tree->writeBinary(file));

  const auto fcl_tree =
      std::make_shared<fcl::OcTreed>(std::shared_ptr<const octomap::OcTree>(tree));
  const std::vector<PeerObject> objects = {{"map", fcl_tree, fcl::Transform3d::Identity()}};
  for (int from_file = 0; from_file < 2; ++from_file) {
    Arm arm;
    collision::OctoMap map;
    if (from_file) {
      map.file = file;
    } else {
      map.tree = tree;
    }
    arm.world.addObject("map", map, core::Transform::identity());
    std::mt19937_64 rng(3);
    int hits = 0;
    for (int trial = 0; trial < 300; ++trial) {
      const Eigen::VectorXd q = peer::randomConfiguration(arm.model, rng);
      arm.move(q);
      const auto tf = arm.peer.shapePoses(arm.peer.linkPoses(arm.model, q));
      const Truth env = environmentTruth(arm.peer, tf, objects);
      expectMatches(arm.world, CheckScope::Environment, env, "trial " + std::to_string(trial));
      hits += !env.colliding.empty();
    }
    EXPECT_GT(hits, 15);
    EXPECT_LT(hits, 285);
  }
  Arm arm;
  try {
    arm.world.addObject("map", collision::OctoMap{(dir / "missing.bt").string(), nullptr}, {});
    FAIL() << "no exception";
  } catch (const collision::GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.bt"), std::string::npos) << e.what();
  }
  // an empty octree never collides
  arm.world.addObject("empty", collision::OctoMap{"", std::make_shared<octomap::OcTree>(0.1)}, {});
  EXPECT_FALSE(arm.world.inEnvironmentCollision());
}

// ---- meshes -------------------------------------------------------------------------------------

/// Cube of side `size` centred at `center`: 8 vertices, 12 outward triangles.
void cube(double size, const Eigen::Vector3d& center, std::vector<Eigen::Vector3d>& v,
          std::vector<std::array<int, 3>>& t) {
  v.clear();
  for (int i = 0; i < 8; ++i) {
    v.push_back(center +
                0.5 * size * Eigen::Vector3d(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1));
  }
  t = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
       {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
}

void writeStl(const std::string& path, const std::vector<Eigen::Vector3d>& v,
              const std::vector<std::array<int, 3>>& t) {
  std::ofstream out(path);
  out << "solid cube\n";
  for (const auto& tri : t) {
    const Eigen::Vector3d n = (v[tri[1]] - v[tri[0]]).cross(v[tri[2]] - v[tri[0]]).normalized();
    out << " facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n  outer loop\n";
    for (int i : tri) out << "   vertex " << v[i].x() << " " << v[i].y() << " " << v[i].z() << "\n";
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid cube\n";
}

TEST(CollisionWorld, MeshObstacleFromStlEqualsFclDirect) {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> t;
  cube(0.4, {0.1, 0.0, 0.0}, v, t);
  const fs::path dir = tempDir("mesh");
  const std::string file = (dir / "cube.stl").string();
  writeStl(file, v, t);
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  bvh->beginModel();
  for (const auto& tri : t) bvh->addTriangle(v[tri[0]], v[tri[1]], v[tri[2]]);
  bvh->endModel();
  bvh->computeLocalAABB();
  const core::Transform pose = core::transformFromXyzRpy({0.4, 0.1, 0.5}, {0.3, 0.0, 0.5});
  const std::vector<PeerObject> objects = {{"cube", bvh, toFcl(pose)}};

  Arm arm;
  arm.world.addObject("cube", collision::Mesh{file, Eigen::Vector3d::Ones()}, pose);
  std::mt19937_64 rng(5);
  int hits = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::VectorXd q = peer::randomConfiguration(arm.model, rng);
    arm.move(q);
    const auto tf = arm.peer.shapePoses(arm.peer.linkPoses(arm.model, q));
    const Truth env = environmentTruth(arm.peer, tf, objects);
    ASSERT_EQ(arm.world.inEnvironmentCollision(), !env.colliding.empty()) << trial;
    ASSERT_EQ(toSet(arm.world.collidingPairs(CheckScope::Environment)), env.colliding) << trial;
    if (env.colliding.empty()) {
      ASSERT_NEAR(arm.world.minimumDistance(CheckScope::Environment).distance, env.min_distance,
                  kDistanceTolerance);
    }
    hits += !env.colliding.empty();
  }
  EXPECT_GT(hits, 25);

  // the same cube in memory behaves the same
  Arm in_memory;
  in_memory.world.addObject("cube", collision::TriangleMesh{v, t}, pose);
  arm.move(Eigen::VectorXd::Zero(arm.model.nq));
  in_memory.move(Eigen::VectorXd::Zero(arm.model.nq));
  EXPECT_NEAR(in_memory.world.minimumDistance().distance, arm.world.minimumDistance().distance,
              1e-12);
}

TEST(CollisionWorld, BadMeshGivesAnErrorNamingTheFile) {
  Arm arm;
  const fs::path dir = tempDir("badmesh");
  const std::string missing = (dir / "nowhere.stl").string();
  try {
    arm.world.addObject("thing", collision::Mesh{missing, Eigen::Vector3d::Ones()}, {});
    FAIL() << "no exception";
  } catch (const collision::GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("thing"), std::string::npos) << e.what();
  }
  const std::string garbage = (dir / "garbage.stl").string();
  std::ofstream(garbage) << "this is not a mesh\n";
  try {
    arm.world.attachObject("thing", "tip", collision::Mesh{garbage, Eigen::Vector3d::Ones()}, {});
    FAIL() << "no exception";
  } catch (const collision::GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find(garbage), std::string::npos) << e.what();
  }
  EXPECT_FALSE(arm.world.hasAttachedObject("thing"));
  EXPECT_FALSE(arm.world.hasObject("thing"));
}

// ---- the robots of this project -----------------------------------------------------------------

class CollisionRobotModels : public ::testing::TestWithParam<std::string> {};

TEST_P(CollisionRobotModels, SelfCollisionEqualsFclDirectAt1000Configurations) {
  const std::string urdf = std::string(MOBIMO_SOURCE_DIR) + "/models/" + GetParam() + ".urdf";
  ASSERT_TRUE(fs::exists(urdf)) << urdf << " is part of the repository";
  const core::Model model = core::buildModelFromUrdfFile(urdf);
  core::Data data(model);
  CollisionWorld world = CollisionWorld::fromUrdfFile(model, urdf);
  const core::SemanticDescription semantic = core::loadSemanticDescriptionFor(urdf);
  const peer::UrdfPeer robot(peer::readFile(urdf));
  const std::set<LinkPair> checked = robot.checkedPairs(disabledSet(semantic));
  ASSERT_EQ(toSet(world.checkedPairs(CheckScope::Self)), checked);
  ASSERT_FALSE(checked.empty());

  std::mt19937_64 rng(2024);
  int hits = 0;
  const int trials = 1000;
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::VectorXd q = peer::randomConfiguration(model, rng);
    core::forwardKinematics(model, data, q);
    world.update(data);
    const auto tf = robot.shapePoses(robot.linkPoses(model, q));
    const Truth self = selfTruth(robot, model, checked, tf);
    expectMatches(world, CheckScope::Self, self, GetParam() + " trial " + std::to_string(trial));
    hits += !self.colliding.empty();
  }
  std::cerr << GetParam() << ": " << hits << " of " << trials
            << " random configurations in self-collision, " << checked.size()
            << " link pairs checked (" << world.numShapePairs(CheckScope::Self)
            << " shape pairs)\n";

  // the neutral configuration of a well-made model is collision free
  core::forwardKinematics(model, data, model.neutralConfiguration());
  world.update(data);
  EXPECT_FALSE(world.inSelfCollision()) << [&] {
    std::string s;
    for (const auto& p : world.collidingPairs()) s += p.first + "-" + p.second + " ";
    return s;
  }();
}

TEST_P(CollisionRobotModels, UpdateAndSelfCheckAllocateNothingAndTiming) {
  const std::string urdf = std::string(MOBIMO_SOURCE_DIR) + "/models/" + GetParam() + ".urdf";
  ASSERT_TRUE(fs::exists(urdf)) << urdf << " is part of the repository";
  const core::Model model = core::buildModelFromUrdfFile(urdf);
  core::Data data(model);
  CollisionWorld world = CollisionWorld::fromUrdfFile(model, urdf);
  std::mt19937_64 rng(99);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < 1000; ++i) qs.push_back(peer::randomConfiguration(model, rng));
  // precompute body poses so the timing covers update + check only
  std::vector<std::vector<core::Transform>> poses;
  for (const auto& q : qs) {
    core::forwardKinematics(model, data, q);
    poses.push_back(data.body_poses);
  }
  // warm up (FCL's dispatch tables are static locals), then count allocations
  for (const auto& p : poses) {
    world.update(p);
    (void)world.inSelfCollision();
  }
  int hits = 0;
  {
    const test_support::AllocationCounter counter;
    for (const auto& p : poses) {
      world.update(p);
      hits += world.inSelfCollision();
    }
    if (test_support::kCountsAllocations) {  // (off under ASan)
      EXPECT_EQ(counter.count(), 0);
    }
  }

  // timing: random configurations (mixed outcomes) and the neutral one (free: all pairs tested)
  const auto time = [&](const auto& body) {
    const int reps = 20;
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < reps; ++r) body();
    const auto t1 = std::chrono::steady_clock::now();
    return std::chrono::duration<double, std::nano>(t1 - t0).count() / (reps * poses.size());
  };
  int sink = 0;
  const double random_ns = time([&] {
    for (const auto& p : poses) {
      world.update(p);
      sink += world.inSelfCollision();
    }
  });
  core::forwardKinematics(model, data, model.neutralConfiguration());
  const std::vector<core::Transform> neutral = data.body_poses;
  const double neutral_ns = time([&] {
    for (std::size_t i = 0; i < poses.size(); ++i) {
      world.update(neutral);
      sink += world.inSelfCollision();
    }
  });
  const double fk_ns = time([&] {
    for (const auto& q : qs) {
      core::forwardKinematics(model, data, q);
      world.update(data);
      sink += world.inSelfCollision();
    }
  });
  std::cerr << GetParam() << " self-collision check (update + inSelfCollision): " << random_ns
            << " ns/config at random configurations (" << hits << "/1000 colliding), " << neutral_ns
            << " ns at the neutral one, " << fk_ns << " ns with FK"
            << " [" << sink << "]\n";
}

INSTANTIATE_TEST_SUITE_P(Models, CollisionRobotModels, ::testing::Values("omnirob", "nao"));

// ---- broad phase against the narrow-phase-only path ---------------------------------------------

struct SceneBox {
  const char* name;
  Eigen::Vector3d size, xyz;
  double yaw = 0.0;
};

/// The obstacles of scenes/plan/collision_free.yaml (collision has no scene reader).
void addCollisionFreeScene(CollisionWorld& world) {
  const SceneBox boxes[] = {
      {"wall_left", {0.2, 1.75, 2.0}, {2.5, 1.625, 1.0}},
      {"wall_right", {0.2, 1.75, 2.0}, {2.5, -1.625, 1.0}},
      {"crate", {0.6, 0.6, 0.5}, {3.8, -1.2, 0.25}, 0.4},
      {"table", {0.8, 0.6, 0.75}, {5.6, 1.35, 0.375}},
  };
  for (const SceneBox& b : boxes) {
    world.addObject(b.name, collision::Box{b.size},
                    core::transformFromXyzRpy(b.xyz, Eigen::Vector3d(0, 0, b.yaw)));
  }
  world.addObject("pillar_a", collision::Cylinder{0.15, 2.0},
                  core::transformFromXyzRpy({1.2, -0.9, 1.0}, Eigen::Vector3d::Zero()));
  world.addObject("pillar_b", collision::Cylinder{0.15, 2.0},
                  core::transformFromXyzRpy({4.0, 1.0, 1.0}, Eigen::Vector3d::Zero()));
  world.addObject("ball", collision::Sphere{0.3},
                  core::transformFromXyzRpy({1.0, 1.6, 0.3}, Eigen::Vector3d::Zero()));
}

/// The obstacles and the held glass of scenes/plan/liquid_transport.yaml.
void addLiquidTransportScene(CollisionWorld& world) {
  const SceneBox boxes[] = {
      {"shelf_bottom", {0.4, 0.42, 0.02}, {0.42, 1.14, 0.83}},
      {"shelf_top", {0.4, 0.42, 0.02}, {0.42, 1.14, 1.07}},
      {"shelf_side_a", {0.02, 0.42, 0.26}, {0.23, 1.14, 0.95}},
      {"shelf_side_b", {0.02, 0.42, 0.26}, {0.61, 1.14, 0.95}},
      {"shelf_back", {0.4, 0.02, 0.26}, {0.42, 1.36, 0.95}},
      {"joist", {0.2, 4.0, 0.2}, {1.8, 0.5, 1.38}},
      {"gate_left", {0.3, 1.5, 2.0}, {3.5, 1.75, 1.0}},
      {"gate_right", {0.3, 1.5, 2.0}, {3.5, -1.25, 1.0}},
      {"gate_lintel", {0.3, 1.5, 0.6}, {3.5, 0.25, 1.7}},
  };
  for (const SceneBox& b : boxes) {
    world.addObject(b.name, collision::Box{b.size},
                    core::transformFromXyzRpy(b.xyz, Eigen::Vector3d(0, 0, b.yaw)));
  }
  world.attachObject("glass", "tcp", collision::Cylinder{0.04, 0.12},
                     core::transformFromXyzRpy({0, 0, 0.05}, {1.5707963, 0, 0}));
}

struct VerdictCounts {
  int self = 0, environment = 0, trials = 0;
};

/// Same verdicts (all three scopes) and colliding pairs with and without the broad phase at
/// `trials` configurations from `sample`.
template <class Sample>
VerdictCounts expectBroadPhaseMatchesNarrowPhase(const core::Model& model, CollisionWorld& broad,
                                                 int trials, Sample sample,
                                                 const std::string& what) {
  CollisionWorld narrow = broad;
  narrow.setBroadPhase(false);
  EXPECT_TRUE(broad.broadPhase());
  EXPECT_FALSE(narrow.broadPhase());
  core::Data data(model);
  VerdictCounts counts;
  for (int trial = 0; trial < trials; ++trial) {
    core::forwardKinematics(model, data, sample());
    broad.update(data);
    narrow.update(data);
    const std::string where = what + " trial " + std::to_string(trial);
    // each scope on its own first (the lazy poses start stale), then All
    const bool self = narrow.inSelfCollision();
    EXPECT_EQ(broad.inSelfCollision(), self) << where;
    const bool env = narrow.inEnvironmentCollision();
    broad.update(data);
    EXPECT_EQ(broad.inEnvironmentCollision(), env) << where;
    broad.update(data);
    EXPECT_EQ(broad.inCollision(), self || env) << where;
    EXPECT_EQ(toSet(broad.collidingPairs()), toSet(narrow.collidingPairs())) << where;
    counts.self += self;
    counts.environment += env;
    ++counts.trials;
  }
  std::cerr << what << ": " << counts.self << " self, " << counts.environment
            << " environment collisions in " << counts.trials << " configurations\n";
  return counts;
}

TEST(CollisionWorldBroadPhase, OmniRobInThePlanningScenesSameVerdictAsNarrowPhaseOnly) {
  const std::string urdf = std::string(MOBIMO_SOURCE_DIR) + "/models/omnirob.urdf";
  ASSERT_TRUE(fs::exists(urdf)) << urdf << " is part of the repository";
  const core::Model model = core::buildModelFromUrdfFile(urdf);
  ASSERT_GE(model.nq, 3);  // planar base x, y, yaw first
  for (const bool liquid : {false, true}) {
    CollisionWorld world = CollisionWorld::fromUrdfFile(model, urdf);
    if (liquid) {
      addLiquidTransportScene(world);
    } else {
      addCollisionFreeScene(world);
    }
    std::mt19937_64 rng(liquid ? 77 : 76);
    // base anywhere in the scene bounds, or (every other sample) close to an obstacle so that
    // many pairs pass the broad phase and sit near contact
    const std::vector<std::string> objects = world.objectNames();
    const auto sample = [&] {
      Eigen::VectorXd q = peer::randomConfiguration(model, rng);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      if (u(rng) < 0.5) {
        q[0] = -1.5 + 8.5 * u(rng);
        q[1] = -2.5 + 5.0 * u(rng);
      } else {
        const auto poses =
            world.shapePoses(objects[static_cast<std::size_t>(rng() % objects.size())]);
        q[0] = poses.front().translation.x() + 2.0 * u(rng) - 1.0;
        q[1] = poses.front().translation.y() + 2.0 * u(rng) - 1.0;
      }
      return q;
    };
    const VerdictCounts counts = expectBroadPhaseMatchesNarrowPhase(
        model, world, 4000, sample, liquid ? "omnirob liquid_transport" : "omnirob collision_free");
    // both outcomes are well represented, else the comparison would prove little
    EXPECT_GT(counts.environment, counts.trials / 10);
    EXPECT_LT(counts.environment, counts.trials * 9 / 10);
    EXPECT_GT(counts.self, 0);
  }
}

TEST(CollisionWorldBroadPhase, NaoSelfCollisionSameVerdictAsNarrowPhaseOnly) {
  const std::string urdf = std::string(MOBIMO_SOURCE_DIR) + "/models/nao.urdf";
  ASSERT_TRUE(fs::exists(urdf)) << urdf << " is part of the repository";
  const core::Model model = core::buildModelFromUrdfFile(urdf);
  CollisionWorld world = CollisionWorld::fromUrdfFile(model, urdf);
  std::mt19937_64 rng(31);
  // full joint ranges, and configurations near the neutral one (mostly free, close contacts)
  const Eigen::VectorXd neutral = model.neutralConfiguration();
  int trial = 0;
  const auto sample = [&] {
    const Eigen::VectorXd q = peer::randomConfiguration(model, rng);
    if (++trial % 2 == 0) return q;
    const Eigen::VectorXd near = neutral + 0.3 * (q - neutral);
    return near;
  };
  const VerdictCounts counts =
      expectBroadPhaseMatchesNarrowPhase(model, world, 4000, sample, "nao self");
  EXPECT_GT(counts.self, counts.trials / 10);
  EXPECT_LT(counts.self, counts.trials * 9 / 10);
  EXPECT_EQ(counts.environment, 0);
}

TEST(CollisionWorldBroadPhase, ShapePosesAndDistancesAreCurrentWithLazyPoses) {
  const std::string urdf = std::string(MOBIMO_SOURCE_DIR) + "/models/omnirob.urdf";
  const core::Model model = core::buildModelFromUrdfFile(urdf);
  core::Data data(model);
  CollisionWorld broad = CollisionWorld::fromUrdfFile(model, urdf);
  addCollisionFreeScene(broad);
  CollisionWorld narrow = broad;
  narrow.setBroadPhase(false);
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd q = peer::randomConfiguration(model, rng);
    q[0] = 1.5 * static_cast<double>(trial % 5);
    core::forwardKinematics(model, data, q);
    broad.update(data);
    narrow.update(data);
    (void)broad.inCollision();  // poses only partly computed now
    for (const std::string& link : broad.linkNames()) {
      const auto a = broad.shapePoses(link);
      const auto b = narrow.shapePoses(link);
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].rotation, b[i].rotation) << link;
        EXPECT_EQ(a[i].translation, b[i].translation) << link;
      }
    }
    const auto da = broad.minimumDistance();
    const auto db = narrow.minimumDistance();
    EXPECT_DOUBLE_EQ(da.distance, db.distance) << "trial " << trial;
  }
}

}  // namespace

// ---- motion restriction (edge checks) ------------------------------------------------------

namespace {

struct RestrictionCounts {
  long queries = 0, colliding = 0;
  std::size_t pairs_left = 0, pairs_total = 0;
};

/// Random boxes around random centres (half-widths from 1e-3 to `max_motion` per variable, or
/// zero): at configurations inside the box (corners included) the restricted query must give the
/// full query's verdict; with a nested box inside the first one as well.
RestrictionCounts expectRestrictedVerdictsEqualFull(const core::Model& model, CollisionWorld& world,
                                                    int boxes, double max_motion,
                                                    const std::function<Eigen::VectorXd()>& sample,
                                                    const std::string& what) {
  CollisionWorld full = world;
  core::Data data(model);
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RestrictionCounts counts;
  const Eigen::VectorXd lower = model.lower_limits.cwiseMax(-1e3);
  const Eigen::VectorXd upper = model.upper_limits.cwiseMin(1e3);
  const auto inBox = [&](const Eigen::VectorXd& centre, const Eigen::VectorXd& half, bool corner) {
    Eigen::VectorXd q(model.nq);
    for (int i = 0; i < model.nq; ++i) {
      const double t = corner ? (u(rng) < 0.5 ? -1.0 : 1.0) : 2.0 * u(rng) - 1.0;
      q[i] = std::clamp(centre[i] + t * half[i], lower[i], upper[i]);
    }
    return q;
  };
  const auto check = [&](const Eigen::VectorXd& q, const std::string& where) {
    core::forwardKinematics(model, data, q);
    world.update(data);
    full.update(data);
    const bool expected = full.inCollision();
    EXPECT_EQ(world.inCollision(), expected) << where;
    ++counts.queries;
    counts.colliding += expected;
  };
  for (int box = 0; box < boxes; ++box) {
    const Eigen::VectorXd centre = sample();
    const double scale = std::pow(10.0, -3.0 + 3.0 * u(rng)) * max_motion / 1.0;
    Eigen::VectorXd half(model.nq);
    for (int i = 0; i < model.nq; ++i) half[i] = u(rng) < 0.1 ? 0.0 : scale * u(rng);
    core::forwardKinematics(model, data, centre);
    world.update(data);
    const std::size_t outer_left = world.pushMotionRestriction(half);
    counts.pairs_left += outer_left;
    counts.pairs_total += world.numShapePairs(CheckScope::All);
    const std::string where = what + " box " + std::to_string(box);
    check(centre, where + " centre");
    for (int k = 0; k < 6; ++k) check(inBox(centre, half, k % 2 == 0), where);
    // nested: a quarter-size box around a point of the first one, clipped into it
    const Eigen::VectorXd inner_centre = inBox(centre, 0.5 * half, false);
    const Eigen::VectorXd inner_half = 0.25 * half;
    core::forwardKinematics(model, data, inner_centre);
    world.update(data);
    const std::size_t inner_left = world.pushMotionRestriction(inner_half);
    EXPECT_LE(inner_left, outer_left);
    EXPECT_EQ(world.motionRestrictionDepth(), 2u);
    for (int k = 0; k < 4; ++k)
      check(inBox(inner_centre, inner_half, k % 2 == 0), where + " nested");
    world.popMotionRestriction();
    world.popMotionRestriction();
    EXPECT_EQ(world.motionRestrictionDepth(), 0u);
  }
  std::cerr << what << ": " << counts.colliding << " of " << counts.queries
            << " restricted queries in collision; pairs left " << counts.pairs_left << " of "
            << counts.pairs_total << "\n";
  return counts;
}

}  // namespace

TEST(CollisionWorldMotionRestriction, OmniRobInThePlanningScenesSameVerdictsAsFullQueries) {
  const std::string urdf = std::string(MOBIMO_SOURCE_DIR) + "/models/omnirob.urdf";
  const core::Model model = core::buildModelFromUrdfFile(urdf);
  for (const bool liquid : {false, true}) {
    CollisionWorld world = CollisionWorld::fromUrdfFile(model, urdf);
    liquid ? addLiquidTransportScene(world) : addCollisionFreeScene(world);
    std::mt19937_64 rng(liquid ? 91 : 90);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto sample = [&] {
      Eigen::VectorXd q = peer::randomConfiguration(model, rng);
      q[0] = -1.5 + 8.5 * u(rng);
      q[1] = -2.5 + 5.0 * u(rng);
      return q;
    };
    const RestrictionCounts counts = expectRestrictedVerdictsEqualFull(
        model, world, 1500, 0.6, sample,
        liquid ? "omnirob liquid_transport" : "omnirob collision_free");
    // both verdicts well represented, and the restriction does cull (else it would prove little)
    EXPECT_GT(counts.colliding, counts.queries / 10);
    EXPECT_LT(counts.colliding, counts.queries * 9 / 10);
    EXPECT_LT(counts.pairs_left, counts.pairs_total / 2);
  }
}

TEST(CollisionWorldMotionRestriction, NaoSelfCollisionWithMimicJointsSameVerdictsAsFullQueries) {
  const std::string urdf = std::string(MOBIMO_SOURCE_DIR) + "/models/nao.urdf";
  const core::Model model = core::buildModelFromUrdfFile(urdf);
  ASSERT_FALSE(model.mimic_joints.empty());
  CollisionWorld world = CollisionWorld::fromUrdfFile(model, urdf);
  std::mt19937_64 rng(93);
  const Eigen::VectorXd neutral = model.neutralConfiguration();
  const auto sample = [&] {
    return Eigen::VectorXd(neutral + 0.6 * (peer::randomConfiguration(model, rng) - neutral));
  };
  const RestrictionCounts counts =
      expectRestrictedVerdictsEqualFull(model, world, 1500, 0.8, sample, "nao self");
  EXPECT_GT(counts.colliding, counts.queries / 20);
  EXPECT_LT(counts.colliding, counts.queries * 9 / 10);
  EXPECT_LT(counts.pairs_left, counts.pairs_total);
}

TEST(CollisionWorldMotionRestriction, ArmWithPrismaticJointBelowRevolutesSameVerdicts) {
  const core::Model model = core::buildModelFromUrdfString(kArm, "arm");
  CollisionWorld world(model, collision::readUrdfCollisionGeometryFromString(kArm), armSemantic());
  world.addObject("post", collision::Box{{0.1, 0.1, 1.0}},
                  core::transformFromXyzRpy({0.45, 0.1, 0.5}, Eigen::Vector3d::Zero()));
  world.addObject("ball", collision::Sphere{0.08},
                  core::transformFromXyzRpy({-0.3, -0.3, 0.6}, Eigen::Vector3d::Zero()));
  std::mt19937_64 rng(94);
  const auto sample = [&] { return peer::randomConfiguration(model, rng); };
  const RestrictionCounts counts =
      expectRestrictedVerdictsEqualFull(model, world, 2000, 0.8, sample, "arm");
  EXPECT_GT(counts.colliding, counts.queries / 10);
  EXPECT_LT(counts.colliding, counts.queries * 9 / 10);
  EXPECT_LT(counts.pairs_left, counts.pairs_total);
}

// A revolute joint (z) with a prismatic joint (x, travel 0 .. 0.3) 0.5 m out, a sphere (r 0.05)
// 0.2 m beyond that: at full extension the centre is exactly the bound's 1.0 m from the first
// axis, so the bound is tight. A box 0.1 m from the sphere in y: a box of 0.099 rad cannot touch
// (pair dropped), one of 0.101 rad keeps it, and there the full query does collide (contact at
// asin(0.1) = 0.1002 rad). Same along the prismatic axis (1 m per m).
TEST(CollisionWorldMotionRestriction, BoundIsTightForAStretchedRevolutePrismaticChain) {
  const char* urdf = R"(<robot name="swing">
  <link name="hub"/>
  <joint name="yaw" type="revolute"><parent link="hub"/><child link="bar"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="bar"/>
  <joint name="slide" type="prismatic"><parent link="bar"/><child link="tip"/><origin xyz="0.5 0 0"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.3" effort="1" velocity="1"/></joint>
  <link name="tip"/>
</robot>)";
  const core::Model model = core::buildModelFromUrdfString(urdf, "swing");
  const auto sphere = std::vector<collision::PlacedShape>{
      {collision::Sphere{0.05}, core::transformFromXyzRpy({0.2, 0, 0}, Eigen::Vector3d::Zero())}};
  core::Data data(model);
  const auto at = [&](CollisionWorld& world, const Eigen::Vector2d& q) {
    core::forwardKinematics(model, data, q);
    world.update(data);
  };
  // an obstacle 0.1 m from the sphere along the motion of one joint (`unit`, from q0): a box of
  // 0.099 drops the pair, one of 0.101 keeps it and collides at its edge
  const auto expectTight = [&](const char* name, const collision::Box& box,
                               const Eigen::Vector3d& where, const Eigen::Vector2d& q0,
                               const Eigen::Vector2d& unit) {
    CollisionWorld world(model, {{"tip", sphere}});
    world.addObject(name, box, core::transformFromXyzRpy(where, Eigen::Vector3d::Zero()));
    at(world, q0);
    EXPECT_FALSE(world.inCollision()) << name;
    EXPECT_EQ(world.pushMotionRestriction(0.099 * unit), 0u) << name;
    world.popMotionRestriction();
    EXPECT_EQ(world.pushMotionRestriction(0.101 * unit), 1u) << name;
    at(world, q0 + 0.101 * unit);
    EXPECT_TRUE(world.inCollision()) << name;
    world.popMotionRestriction();
  };
  expectTight("block", collision::Box{{0.4, 0.1, 0.4}}, {1.0, 0.2, 0.0}, {0.0, 0.3}, {1.0, 0.0});
  expectTight("wall", collision::Box{{0.1, 1.0, 1.0}}, {0.8 + 0.05 + 0.1 + 0.05, 0, 0}, {0.0, 0.1},
              {0.0, 1.0});
  CollisionWorld world(model, {{"tip", sphere}});
  at(world, {0.0, 0.1});
  EXPECT_THROW(world.pushMotionRestriction(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(world.pushMotionRestriction(Eigen::VectorXd::Constant(2, -0.1)),
               std::invalid_argument);
  EXPECT_THROW(world.pushMotionRestriction(Eigen::VectorXd::Constant(2, std::nan(""))),
               std::invalid_argument);
  world.popMotionRestriction();  // none left: no-op
  EXPECT_EQ(world.motionRestrictionDepth(), 0u);
  // a change of the world drops the restriction
  world.pushMotionRestriction(Eigen::VectorXd::Constant(2, 0.01));
  world.addObject("far", collision::Sphere{0.1},
                  core::transformFromXyzRpy({5, 5, 5}, Eigen::Vector3d::Zero()));
  EXPECT_EQ(world.motionRestrictionDepth(), 0u);
}

// Joints that move both shapes of a self pair rigidly (the omniRob base for arm-vs-base pairs)
// cannot bring them together: with only the base moving, however far, no more self pairs are left
// than with no motion at all; moving the arm leaves more.
TEST(CollisionWorldMotionRestriction, CommonAncestorJointsDoNotCountForSelfPairs) {
  const std::string urdf = std::string(MOBIMO_SOURCE_DIR) + "/models/omnirob.urdf";
  const core::Model model = core::buildModelFromUrdfFile(urdf);
  CollisionWorld world = CollisionWorld::fromUrdfFile(model, urdf);  // no environment
  core::Data data(model);
  std::mt19937_64 rng(95);
  long more_with_arm = 0;
  for (int trial = 0; trial < 200; ++trial) {
    core::forwardKinematics(model, data, peer::randomConfiguration(model, rng));
    world.update(data);
    const std::size_t still = world.pushMotionRestriction(Eigen::VectorXd::Zero(model.nq));
    world.popMotionRestriction();
    Eigen::VectorXd base = Eigen::VectorXd::Zero(model.nq);
    base.head(3) << 5.0, 5.0, 3.0;  // base x, y [m], yaw [rad]
    EXPECT_EQ(world.pushMotionRestriction(base), still) << "trial " << trial;
    world.popMotionRestriction();
    Eigen::VectorXd arm = Eigen::VectorXd::Constant(model.nq, 0.5);
    arm.head(3).setZero();
    const std::size_t moving = world.pushMotionRestriction(arm);
    world.popMotionRestriction();
    EXPECT_GE(moving, still);
    more_with_arm += moving > still;
  }
  EXPECT_GT(more_with_arm, 100);
}

// Shapes symmetric about a joint axis: a cylinder along its own revolute joint's axis is not
// moved (as a set) by that joint, and a shape symmetric about the axis of the next joint down
// the chain does not see the motion of what that joint turns. Turning those joints however far
// keeps such pairs culled (and indeed they never touch); with a box, which is not symmetric, the
// same motion keeps the pair.
TEST(CollisionWorldMotionRestriction, RotationsAboutASymmetryAxisDoNotCount) {
  const char* urdf = R"(<robot name="wrist">
  <link name="base"/>
  <joint name="spin" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="arm"/>
  <joint name="twist" type="revolute"><parent link="arm"/><child link="hand"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="hand"/>
</robot>)";
  const core::Model model = core::buildModelFromUrdfString(urdf, "wrist");
  const auto at = [](const Eigen::Vector3d& xyz) {
    return core::transformFromXyzRpy(xyz, Eigen::Vector3d::Zero());
  };
  core::Data data(model);
  const Eigen::Vector2d q0(0.4, -0.7);
  const Eigen::Vector2d turn_both(2.5, 2.5);  // rad, both joints
  const auto pairsLeft = [&](const collision::Shape& arm, const collision::Shape& hand,
                             const Eigen::Vector3d& hand_at) {
    CollisionWorld world(model,
                         {{"arm", {{arm, at({0, 0, 0.1})}}}, {"hand", {{hand, at(hand_at)}}}});
    core::forwardKinematics(model, data, q0);
    world.update(data);
    EXPECT_FALSE(world.inCollision());
    const std::size_t left = world.pushMotionRestriction(turn_both);
    world.popMotionRestriction();
    return left;
  };
  const collision::Cylinder arm_cylinder{0.05, 0.2};  // along the twist axis, spinning about it
  const collision::Cylinder hand_disc{0.08, 0.02};    // along its own (twist) axis
  const collision::Sphere hand_ball{0.03};
  // the disc: neither joint moves it relative to the arm's cylinder, nor to a box
  EXPECT_EQ(pairsLeft(arm_cylinder, hand_disc, {0, 0, 0.03}), 0u);
  EXPECT_EQ(pairsLeft(collision::Box{{0.1, 0.1, 0.2}}, hand_disc, {0, 0, 0.03}), 0u);
  // an off-axis ball on the hand circles the twist axis: the cylinder about that axis does not
  // see it, a box does
  EXPECT_EQ(pairsLeft(arm_cylinder, hand_ball, {0.1, 0, -0.1}), 0u);
  EXPECT_EQ(pairsLeft(collision::Box{{0.1, 0.1, 0.2}}, hand_ball, {0.1, 0, -0.1}), 1u);
  // independent check of the culled cases: the full query over the whole twist range
  for (const bool ball : {false, true}) {
    CollisionWorld world(
        model, {{"arm", {{arm_cylinder, at({0, 0, 0.1})}}},
                {"hand",
                 {{ball ? collision::Shape{hand_ball} : collision::Shape{hand_disc},
                   at(ball ? Eigen::Vector3d(0.1, 0, -0.1) : Eigen::Vector3d(0, 0, 0.03))}}}});
    for (double twist = -3.0; twist <= 3.0; twist += 0.01) {
      core::forwardKinematics(model, data, Eigen::Vector2d(q0[0] + 2.0, twist));
      world.update(data);
      EXPECT_FALSE(world.inCollision()) << (ball ? "ball" : "disc") << " at twist " << twist;
    }
  }
}
