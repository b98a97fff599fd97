// SphereChecker against independent truths: sphere centres by core FK and distances written
// here; FCL (CollisionWorld) on 10^5 random states per robot (never a false "free"); the AVX2 and
// scalar kernels bit for bit; the edge-rate bound against measured motion; the conservative edge
// check against FCL sampled 100x finer than the planners' 0.025; an analytic slider.
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/collision/sphere_checker.hpp>
#include <mobimo/core/kinematics.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "../support/random_configuration.hpp"

using namespace mobimo;
using collision::SphereChecker;
using collision::SphereEnvironment;

namespace {

const std::string kRoot = MOBIMO_SOURCE_DIR;

struct Fixture {
  std::string urdf;
  core::Model model;
  collision::SphereModel spheres;
  SphereEnvironment environment;
  Eigen::VectorXd lower, upper;  ///< sampling box
};

core::Transform at(double x, double y, double z, double yaw = 0) {
  return core::transformFromXyzRpy(Eigen::Vector3d(x, y, z), Eigen::Vector3d(0, 0, yaw));
}

/// The omniRob among obstacles of every kind (the collision_free room plus a capsule), base in
/// the room's bounds.
Fixture omnirob() {
  Fixture f;
  f.urdf = kRoot + "/models/omnirob.urdf";
  f.model = core::buildModelFromUrdfFile(f.urdf);
  f.spheres = collision::readSphereModel(collision::sphereModelPathFor(f.urdf));
  f.environment.obstacles = {
      {"wall_left", {collision::Box{{0.2, 1.75, 2.0}}, at(2.5, 1.625, 1.0)}},
      {"wall_right", {collision::Box{{0.2, 1.75, 2.0}}, at(2.5, -1.625, 1.0)}},
      {"pillar_a", {collision::Cylinder{0.15, 2.0}, at(1.2, -0.9, 1.0)}},
      {"crate", {collision::Box{{0.6, 0.6, 0.5}}, at(3.8, -1.2, 0.25, 0.4)}},
      {"ball", {collision::Sphere{0.3}, at(1.0, 1.6, 0.3)}},
      {"table", {collision::Box{{0.8, 0.6, 0.75}}, at(5.6, 1.35, 0.375)}},
      {"bar",
       {collision::Capsule{0.05, 1.0},
        core::transformFromXyzRpy(Eigen::Vector3d(4.5, -0.5, 1.1), Eigen::Vector3d(1.2, 0, 0.3))}}};
  f.lower = f.model.lower_limits, f.upper = f.model.upper_limits;
  f.lower[0] = -1.5, f.upper[0] = 7.0, f.lower[1] = -2.5, f.upper[1] = 2.5;
  return f;
}

/// The NAO (fixed torso) with its own limbs and a box and a ball within reach.
Fixture nao() {
  Fixture f;
  f.urdf = kRoot + "/models/nao.urdf";
  f.model = core::buildModelFromUrdfFile(f.urdf);
  f.spheres = collision::readSphereModel(collision::sphereModelPathFor(f.urdf));
  f.environment.obstacles = {{"box", {collision::Box{{0.1, 0.3, 0.1}}, at(0.17, 0.0, -0.05, 0.2)}},
                             {"ball", {collision::Sphere{0.05}, at(0.0, 0.2, 0.05)}}};
  f.lower = f.model.lower_limits, f.upper = f.model.upper_limits;
  return f;
}

/// FCL on everything; with `spheres_part`, without the exact pairs (the pairs the sphere model
/// leaves to FCL), i.e. what the spheres alone answer for.
collision::CollisionWorld fclWorld(const Fixture& f, bool spheres_part = false) {
  collision::CollisionWorld world = collision::CollisionWorld::fromUrdfFile(f.model, f.urdf);
  for (const auto& o : f.environment.obstacles)
    world.addObject(o.name, o.shape.shape, o.shape.pose);
  if (spheres_part)
    for (const auto& [a, b] : f.spheres.exact_pairs) world.allowCollision(a, b);
  return world;
}

bool fclCollides(const Fixture& f, collision::CollisionWorld& world, core::Data& data,
                 const Eigen::VectorXd& q) {
  core::forwardKinematics(f.model, data, q);
  world.update(data);
  return world.inCollision();
}

class Robots : public ::testing::TestWithParam<std::string> {
 protected:
  Fixture fixture() const { return GetParam() == "omnirob" ? omnirob() : nao(); }
};

// Independent: world centres from core::framePose, distances to the solids written here, pairs
// from the model's bodies and the file's allowed pairs.
TEST_P(Robots, ClearanceEqualsABruteForceOverTheSpheresByCoreKinematics) {
  const Fixture f = fixture();
  const SphereChecker checker(f.model, f.spheres, f.environment);
  collision::SphereCheckData data(checker);
  core::Data kin(f.model);
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::VectorXd q = test_support::randomConfiguration(f.lower, f.upper, rng);
    core::forwardKinematics(f.model, kin, q);
    struct World {
      Eigen::Vector3d c;
      double r;
      int body;
      std::string link;
    };
    std::vector<World> w;
    for (const auto& l : f.spheres.links) {
      const int frame = f.model.frameIndex(l.link);
      const core::Transform pose = core::framePose(f.model, kin, frame);
      for (const auto& s : l.spheres)
        w.push_back({pose * s.centre, s.radius, f.model.frames[frame].body, l.link});
    }
    double best = std::numeric_limits<double>::infinity();
    for (const World& s : w)
      for (const auto& o : f.environment.obstacles) {
        const Eigen::Vector3d p = o.shape.pose.inverse() * s.c;
        double d = 0;
        if (const auto* b = std::get_if<collision::Box>(&o.shape.shape))
          d = (p.cwiseAbs() - 0.5 * b->size).cwiseMax(0.0).norm();
        else if (const auto* sp = std::get_if<collision::Sphere>(&o.shape.shape))
          d = p.norm() - sp->radius;
        else if (const auto* c = std::get_if<collision::Cylinder>(&o.shape.shape))
          d = std::hypot(std::max(0.0, std::hypot(p.x(), p.y()) - c->radius),
                         std::max(0.0, std::abs(p.z()) - 0.5 * c->length));
        else if (const auto* k = std::get_if<collision::Capsule>(&o.shape.shape))
          d = (p - Eigen::Vector3d(0, 0, std::clamp(p.z(), -0.5 * k->length, 0.5 * k->length)))
                  .norm() -
              k->radius;
        best = std::min(best, d - s.r);
      }
    const auto allowed = [&](const std::string& a, const std::string& b) {
      for (const auto& [x, y] : f.spheres.allowed_pairs)
        if ((x == a && y == b) || (x == b && y == a)) return true;
      for (const auto& [x, y] : f.spheres.exact_pairs)
        if ((x == a && y == b) || (x == b && y == a)) return true;
      return false;
    };
    for (std::size_t i = 0; i < w.size(); ++i)
      for (std::size_t j = i + 1; j < w.size(); ++j)
        if (w[i].body != w[j].body && !allowed(w[i].link, w[j].link))
          best = std::min(best, (w[i].c - w[j].c).norm() - w[i].r - w[j].r);
    ASSERT_NEAR(collision::stateClearance(checker, data, q), best, 1e-9) << q.transpose();
    EXPECT_EQ(collision::isStateFree(checker, data, q), best > 0) << q.transpose();
  }
}

TEST_P(Robots, NeverFreeWhereFclFindsACollisionOn100kRandomStates) {
  const Fixture f = fixture();
  const SphereChecker checker(f.model, f.spheres, f.environment);
  collision::SphereCheckData data(checker);
  collision::CollisionWorld world = fclWorld(f);
  collision::CollisionWorld exact = collision::exactPairsWorld(f.model, f.urdf, f.spheres);
  core::Data kin(f.model);
  std::mt19937_64 rng(5);
  long false_free = 0, fcl_colliding = 0, sphere_colliding_fcl_free = 0, fcl_free = 0;
  Eigen::MatrixXd batch(f.model.nq, 4);
  for (int i = 0; i < 100000 / 4; ++i) {
    for (int l = 0; l < 4; ++l)
      batch.col(l) = test_support::randomConfiguration(f.lower, f.upper, rng);
    std::array<bool, 4> free{};
    collision::checkStates(checker, data, batch, free);
    for (int l = 0; l < 4; ++l) {
      // the whole verdict: spheres, then FCL on the exact pairs where the spheres say free
      if (free[static_cast<std::size_t>(l)] && fclCollides(f, exact, kin, batch.col(l)))
        free[static_cast<std::size_t>(l)] = false;
      const bool fcl = fclCollides(f, world, kin, batch.col(l));
      fcl_colliding += fcl;
      fcl_free += !fcl;
      if (fcl && free[static_cast<std::size_t>(l)]) {
        ++false_free;
        ADD_FAILURE() << "spheres call a colliding state free: " << batch.col(l).transpose();
      }
      if (!fcl && !free[static_cast<std::size_t>(l)]) ++sphere_colliding_fcl_free;
    }
  }
  EXPECT_EQ(false_free, 0);
  // both verdicts occur, so the comparison means something; the spheres are not "always
  // colliding" either
  EXPECT_GT(fcl_colliding, 5000);
  EXPECT_GT(fcl_free, 5000);
  EXPECT_LT(static_cast<double>(sphere_colliding_fcl_free) / static_cast<double>(fcl_free), 0.9);
  std::cout << GetParam() << ": FCL colliding " << fcl_colliding << ", FCL free " << fcl_free
            << ", of these called colliding by the spheres " << sphere_colliding_fcl_free << "\n";
}

TEST_P(Robots, Avx2AndScalarKernelsGiveBitIdenticalAnswers) {
  if (!collision::sphereKernelAvailable(collision::SphereKernel::Avx2))
    GTEST_SKIP() << "this CPU has no AVX2";
  const Fixture f = fixture();
  const SphereChecker avx(f.model, f.spheres, f.environment, {collision::SphereKernel::Avx2});
  const SphereChecker scalar = avx.withKernel(collision::SphereKernel::Scalar);
  collision::SphereCheckData da(avx), ds(scalar);
  std::mt19937_64 rng(9);
  Eigen::MatrixXd batch(f.model.nq, 4);
  int differ = 0, free_count = 0;
  for (int i = 0; i < 25000; ++i) {
    for (int l = 0; l < 4; ++l)
      batch.col(l) = test_support::randomConfiguration(f.lower, f.upper, rng);
    std::array<bool, 4> fa{}, fs{};
    collision::checkStates(avx, da, batch, fa);
    collision::checkStates(scalar, ds, batch, fs);
    differ += fa != fs;
    free_count += fa[0];
    if (i % 10 == 0) {
      const double ca = collision::stateClearance(avx, da, batch.col(0));
      const double cs = collision::stateClearance(scalar, ds, batch.col(0));
      ASSERT_EQ(std::memcmp(&ca, &cs, sizeof ca), 0) << ca << " vs " << cs;
      const Eigen::VectorXd delta = 0.3 * (batch.col(1) - batch.col(0));
      const auto ea = collision::checkEdge(avx, da, batch.col(0), delta);
      const auto es = collision::checkEdge(scalar, ds, batch.col(0), delta);
      ASSERT_EQ(ea.free, es.free);
      ASSERT_EQ(ea.states, es.states);
    }
  }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(free_count, 500);
}

// The bound the edge check rests on, measured: no sphere centre moves (against the world, or
// relative to a sphere of a checked pair) faster than the checker's rate per unit t.
TEST_P(Robots, SpheresMoveNoFasterThanTheEdgeRateBound) {
  const Fixture f = fixture();
  const SphereChecker checker(f.model, f.spheres, f.environment);
  core::Data kin(f.model);
  std::mt19937_64 rng(21);
  const auto nq = static_cast<std::size_t>(f.model.nq);
  const auto centres = [&](const Eigen::VectorXd& q) {
    core::forwardKinematics(f.model, kin, q);
    std::vector<Eigen::Vector3d> out;
    for (const auto& g : checker.groups())
      for (int s = g.begin; s < g.end; ++s) {
        const core::Transform& body = kin.body_poses[static_cast<std::size_t>(g.body)];
        out.push_back(body * Eigen::Vector3d(checker.sphereX()[s], checker.sphereY()[s],
                                             checker.sphereZ()[s]));
      }
    return out;
  };
  double tightest = 0;  // largest measured / bound
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd a = test_support::randomConfiguration(f.lower, f.upper, rng);
    const Eigen::VectorXd delta = test_support::randomConfiguration(f.lower, f.upper, rng) - a;
    const std::vector<Eigen::Vector3d> p0 = centres(a);
    for (const double t : {0.001, 0.01, 0.1, 0.5, 1.0}) {
      const std::vector<Eigen::Vector3d> p1 = centres(a + t * delta);
      for (std::size_t g = 0; g < checker.groups().size(); ++g) {
        double rate = 0;
        for (std::size_t v = 0; v < nq; ++v)
          rate += checker.groupRateCoefficients()[g * nq + v] * std::abs(delta[v]);
        const auto& group = checker.groups()[g];
        for (int s = group.begin; s < group.end; ++s) {
          const double moved = (p1[s] - p0[s]).norm();
          ASSERT_LE(moved, rate * t + 1e-12) << group.name << " t " << t;
          tightest = std::max(tightest, moved / (rate * t));
        }
      }
      for (std::size_t p = 0; p < checker.selfPairs().size(); ++p) {
        double rate = 0;
        for (std::size_t v = 0; v < nq; ++v)
          rate += checker.pairRateCoefficients()[p * nq + v] * std::abs(delta[v]);
        const auto& ga = checker.groups()[checker.selfPairs()[p][0]];
        const auto& gb = checker.groups()[checker.selfPairs()[p][1]];
        const int i = ga.begin, j = gb.begin;
        const double change = std::abs((p1[i] - p1[j]).norm() - (p0[i] - p0[j]).norm());
        ASSERT_LE(change, rate * t + 1e-12) << ga.name << " - " << gb.name;
      }
    }
  }
  EXPECT_GT(tightest, 0.2);  // the bound is not vacuous
}

// Edges between random free states near each other: a certified edge is free for FCL (all pairs
// but the exact ones, which callers check with FCL) at every 1/100 of the planners' 0.025
// resolution; edges FCL finds colliding between free endpoints
// exist in the set and are all rejected.
TEST_P(Robots, CertifiedEdgesAreFreeForFclSampled100xFinerThanThePlanners) {
  const Fixture f = fixture();
  const SphereChecker checker(f.model, f.spheres, f.environment);
  collision::SphereCheckData data(checker);
  collision::CollisionWorld world = fclWorld(f, true);
  core::Data kin(f.model);
  std::mt19937_64 rng(33);
  std::normal_distribution<double> gauss(0.0, 1.0);
  int certified = 0, fcl_colliding_inside = 0, tried = 0;
  while (tried < 150) {
    const Eigen::VectorXd a = test_support::randomConfiguration(f.lower, f.upper, rng);
    if (!collision::isStateFree(checker, data, a)) continue;
    Eigen::VectorXd step(f.model.nq);
    for (int k = 0; k < f.model.nq; ++k) step[k] = gauss(rng);
    const Eigen::VectorXd b =
        a + (0.3 + 2.7 * std::uniform_real_distribution<double>()(rng)) * step.normalized();
    if (!collision::isStateFree(checker, data, b)) continue;
    ++tried;
    const auto edge = collision::checkEdge(checker, data, a, b - a);
    const int samples = static_cast<int>(std::ceil((b - a).norm() / 0.00025));
    bool fcl_hit = false;
    for (int s = 1; s < samples && !fcl_hit; ++s)
      fcl_hit = fclCollides(f, world, kin, a + (static_cast<double>(s) / samples) * (b - a));
    fcl_colliding_inside += fcl_hit;
    certified += edge.free;
    if (edge.free) {
      EXPECT_FALSE(fcl_hit) << "certified edge collides: " << a.transpose();
      EXPECT_FALSE(edge.colliding);
    }
  }
  EXPECT_GT(certified, 30);
  std::cout << GetParam() << ": " << tried << " edges, certified " << certified
            << ", FCL collides inside " << fcl_colliding_inside << "\n";
  if (GetParam() == "omnirob") {
    EXPECT_GT(fcl_colliding_inside, 2);
  }
}

INSTANTIATE_TEST_SUITE_P(Both, Robots, ::testing::Values("omnirob", "nao"));

// A sphere of radius 0.1 on a slider along x toward a box face at x = 1: the clearance is
// 1 - x - r exactly; an edge stopping 1 cm short is certified, one through the face is not.
TEST(SphereChecker, SliderAgainstABoxFaceIsAnalytic) {
  const std::string urdf = R"(<robot name="slider">
    <link name="world"/>
    <link name="puck"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
    <joint name="x" type="prismatic"><parent link="world"/><child link="puck"/>
      <axis xyz="1 0 0"/><limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
  </robot>)";
  const core::Model model = core::buildModelFromUrdfString(urdf);
  collision::SphereModelOptions options;
  options.padding = 0;
  const collision::SphereModel spheres = collision::generateSphereModel(
      collision::readUrdfCollisionGeometryFromString(urdf), {}, options);
  ASSERT_EQ(spheres.numSpheres(), 1u);
  const double r = spheres.links[0].spheres[0].radius;
  EXPECT_NEAR(r, 0.1, 2e-6);
  SphereEnvironment env;
  env.obstacles = {{"wall", {collision::Box{{0.2, 2, 2}}, at(1.1, 0, 0)}}};
  const SphereChecker checker(model, spheres, env);
  collision::SphereCheckData data(checker);
  for (const double x : {-1.0, 0.0, 0.5, 0.85}) {
    Eigen::VectorXd q(1);
    q << x;
    EXPECT_NEAR(collision::stateClearance(checker, data, q), 1.0 - x - r, 1e-12);
  }
  Eigen::VectorXd a(1), d(1);
  a << -2.0;
  d << 2.0 + 1.0 - r - 0.01;
  const auto ok = collision::checkEdge(checker, data, a, d);
  EXPECT_TRUE(ok.free);
  // halving: the checked states needed grow like log(length / final gap), not like the length
  EXPECT_LT(ok.states, 40);
  d << 4.0;  // through the wall to x = 2 (the end is inside the wall's far half: colliding)
  EXPECT_TRUE(collision::checkEdge(checker, data, a, d).colliding);
  // ends 1e-7 m short of touching: for a slider the bound is exact (the gap falls at the rate),
  // so the two endpoint clearances already cover the edge
  a << 0.5, d << 1.0 - r - 0.5 - 1e-7;
  const auto tight = collision::checkEdge(checker, data, a, d);
  EXPECT_TRUE(tight.free);
  EXPECT_EQ(tight.states, 2);
}

TEST(SphereChecker, UnsupportedObstaclesAndBadSizesAreRejectedWithTheirName) {
  const Fixture f = omnirob();
  SphereEnvironment env;
  env.obstacles = {{"statue", {collision::TriangleMesh{}, {}}}};
  try {
    const SphereChecker checker(f.model, f.spheres, env);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("statue"), std::string::npos);
  }
  env.obstacles.clear();
  env.attached = {{"cup", "no_such_link", {collision::Sphere{0.1}, {}}}};
  EXPECT_THROW(SphereChecker(f.model, f.spheres, env), std::invalid_argument);
  const SphereChecker checker(f.model, f.spheres);
  collision::SphereCheckData data(checker);
  EXPECT_THROW(collision::isStateFree(checker, data, Eigen::VectorXd::Zero(3)),
               std::invalid_argument);
}

}  // namespace
