// The allocation-free narrow phase gives exactly fcl::collide's answers (and minimumDistance
// exactly fcl::distance's) for every pair of shape kinds at random relative poses.
#include <mobimo/collision/collision_world.hpp>
#include <mobimo/core/kinematics.hpp>

#include <fcl/fcl.h>
#include <gtest/gtest.h>
#include <octomap/octomap.h>

#include <random>

using namespace mobimo;
using collision::CheckScope;

namespace {

// a robot without geometry: objects attached to its only link sit at their pose in the world
const char* kAnchor = R"(<robot name="anchor"><link name="anchor"/></robot>)";

struct Kind {
  const char* name;
  collision::Shape shape;
  std::shared_ptr<fcl::CollisionGeometryd> fcl;
};

std::vector<Kind> kinds() {
  std::vector<Kind> out = {
      {"sphere", collision::Sphere{0.2}, std::make_shared<fcl::Sphered>(0.2)},
      {"box", collision::Box{{0.3, 0.2, 0.5}}, std::make_shared<fcl::Boxd>(0.3, 0.2, 0.5)},
      {"cylinder", collision::Cylinder{0.1, 0.6}, std::make_shared<fcl::Cylinderd>(0.1, 0.6)},
      {"capsule", collision::Capsule{0.12, 0.3}, std::make_shared<fcl::Capsuled>(0.12, 0.3)},
  };
  // a tetrahedron mesh
  collision::TriangleMesh mesh{{{0, 0, 0}, {0.5, 0, 0}, {0, 0.5, 0}, {0, 0, 0.5}},
                               {{{0, 2, 1}}, {{0, 1, 3}}, {{0, 3, 2}}, {{1, 2, 3}}}};
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  bvh->beginModel();
  for (const auto& t : mesh.triangles) {
    bvh->addTriangle(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
  }
  bvh->endModel();
  out.push_back({"mesh", mesh, bvh});
  return out;
}

core::Transform randomPose(std::mt19937_64& rng, double spread) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Quaterniond q(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized());
  return {q.toRotationMatrix(), spread * Eigen::Vector3d(u(rng), u(rng), u(rng))};
}

fcl::Transform3d toFcl(const core::Transform& t) {
  fcl::Transform3d out = fcl::Transform3d::Identity();
  out.linear() = t.rotation;
  out.translation() = t.translation;
  return out;
}

TEST(CollisionNarrowPhase, EveryPairOfShapeKindsEqualsFclAtRandomPoses) {
  const core::Model model = core::buildModelFromUrdfString(kAnchor, "anchor");
  const auto all = kinds();
  std::mt19937_64 rng(17);
  for (const Kind& a : all) {
    for (const Kind& b : all) {
      collision::CollisionWorld world(model, {});
      int hits = 0;
      const int trials = 1500;
      for (int trial = 0; trial < trials; ++trial) {
        if (trial % 100 == 0) {  // re-attach a at a new pose now and then
          world.detachObject("a");
          world.attachObject("a", "anchor", a.shape, randomPose(rng, 0.1));
        }
        if (trial == 0) world.addObject("b", b.shape, core::Transform::identity());
        world.setObjectPose("b", randomPose(rng, 0.6));
        const auto pa = world.shapePoses("a")[0];
        const auto pb = world.shapePoses("b")[0];
        fcl::CollisionRequestd request;
        fcl::CollisionResultd result;
        const bool expected =
            fcl::collide(a.fcl.get(), toFcl(pa), b.fcl.get(), toFcl(pb), request, result) > 0;
        ASSERT_EQ(world.inCollision(), expected) << a.name << " vs " << b.name << " " << trial;
        hits += expected;
        fcl::DistanceRequestd drequest(true, false);
        fcl::DistanceResultd dresult;
        const double d = std::max(
            0.0, fcl::distance(a.fcl.get(), toFcl(pa), b.fcl.get(), toFcl(pb), drequest, dresult));
        ASSERT_EQ(world.minimumDistance().distance, d)
            << a.name << " vs " << b.name << " " << pa.translation.transpose() << " / "
            << pb.translation.transpose() << " trial " << trial;
      }
      EXPECT_GT(hits, trials / 20) << a.name << " vs " << b.name;
      EXPECT_LT(hits, trials - trials / 20) << a.name << " vs " << b.name;
    }
  }
}

TEST(CollisionNarrowPhase, OctreeAgainstPrimitivesEqualsFcl) {
  const core::Model model = core::buildModelFromUrdfString(kAnchor, "anchor");
  auto tree = std::make_shared<octomap::OcTree>(0.1);
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int i = 0; i < 60; ++i) {
    tree->updateNode(octomap::point3d(float(u(rng)), float(u(rng)), float(u(rng))), true);
  }
  tree->updateInnerOccupancy();
  const auto fcl_tree =
      std::make_shared<fcl::OcTreed>(std::shared_ptr<const octomap::OcTree>(tree));
  for (const Kind& a : kinds()) {
    collision::CollisionWorld world(model, {});
    world.addObject("map", collision::OctoMap{"", tree}, core::Transform::identity());
    int hits = 0;
    for (int trial = 0; trial < 300; ++trial) {
      world.detachObject("a");
      world.attachObject("a", "anchor", a.shape, randomPose(rng, 0.7));
      const auto pa = world.shapePoses("a")[0];
      fcl::CollisionRequestd request;
      fcl::CollisionResultd result;
      const bool expected = fcl::collide(a.fcl.get(), toFcl(pa), fcl_tree.get(),
                                         fcl::Transform3d::Identity(), request, result) > 0;
      ASSERT_EQ(world.inCollision(), expected) << a.name << " " << trial;
      hits += expected;
    }
    EXPECT_GT(hits, 10) << a.name;
    EXPECT_LT(hits, 290) << a.name;
  }
}

}  // namespace
