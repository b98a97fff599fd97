// Self-collision of the primitive shapes of models/*.urdf, checked with FCL directly over every
// link pair that the SRDF does not disable. Poses from KDL (TreeFkSolverPos_recursive). This is
// the proof that the shapes hug their links without clashing at the reference postures.
#include <gtest/gtest.h>

#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "model_test_support.hpp"

namespace {

using namespace mobimo_models_test;
using Joints = std::map<std::string, double>;

struct Shape {
  std::string link;
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  Eigen::Isometry3d origin;  // shape in its link frame
};

Eigen::Isometry3d toEigen(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return t;
}

Eigen::Isometry3d toEigen(const KDL::Frame& f) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.linear()(r, c) = f.M(r, c);
    t.translation()(r) = f.p(r);
  }
  return t;
}

std::vector<Shape> collisionShapes(const urdf::ModelInterface& model) {
  std::vector<Shape> shapes;
  for (const auto& [name, link] : model.links_) {
    for (const auto& collision : link->collision_array) {
      std::shared_ptr<fcl::CollisionGeometryd> g;
      switch (collision->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& d = std::static_pointer_cast<urdf::Box>(collision->geometry)->dim;
          g = std::make_shared<fcl::Boxd>(d.x, d.y, d.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto c = std::static_pointer_cast<urdf::Cylinder>(collision->geometry);
          g = std::make_shared<fcl::Cylinderd>(c->radius, c->length);
          break;
        }
        case urdf::Geometry::SPHERE: {
          g = std::make_shared<fcl::Sphered>(
              std::static_pointer_cast<urdf::Sphere>(collision->geometry)->radius);
          break;
        }
        default:
          ADD_FAILURE() << "link " << name << " has a mesh collision shape";
          continue;
      }
      shapes.push_back({name, g, toEigen(collision->origin)});
    }
  }
  return shapes;
}

struct PairReport {
  std::string link1, link2;
  double distance;  // [m] smallest over the two links' shapes; < 0 when they overlap
  bool colliding;
};

class SelfCollision {
 public:
  explicit SelfCollision(const std::string& robot)
      : model_(loadUrdf(robot + ".urdf")),
        tree_(loadTree(robot + ".urdf")),
        srdf_(loadSrdf(robot + ".srdf")),
        shapes_(collisionShapes(*model_)) {}

  const Srdf& srdf() const { return srdf_; }
  const KDL::Tree& tree() const { return tree_; }

  /// Every link pair with shapes, with `only_enabled` restricted to pairs the SRDF keeps.
  std::vector<PairReport> check(const Joints& joints, bool only_enabled = true) const {
    const KDL::JntArray q = treeJoints(tree_, joints);
    std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
    for (const auto& s : shapes_) {
      const Eigen::Isometry3d pose = toEigen(linkPose(tree_, q, s.link)) * s.origin;
      objects.push_back(std::make_unique<fcl::CollisionObjectd>(s.geometry, pose));
    }
    std::map<std::pair<std::string, std::string>, PairReport> pairs;
    for (std::size_t i = 0; i < shapes_.size(); ++i) {
      for (std::size_t j = i + 1; j < shapes_.size(); ++j) {
        auto a = shapes_[i].link, b = shapes_[j].link;
        if (a == b) continue;
        if (only_enabled && srdf_.isDisabled(a, b)) continue;
        if (b < a) std::swap(a, b);
        fcl::CollisionRequestd creq;
        fcl::CollisionResultd cres;
        fcl::collide(objects[i].get(), objects[j].get(), creq, cres);
        fcl::DistanceRequestd dreq;
        fcl::DistanceResultd dres;
        double d = fcl::distance(objects[i].get(), objects[j].get(), dreq, dres);
        if (cres.isCollision()) d = std::min(d, 0.0);
        auto [it, inserted] = pairs.try_emplace({a, b}, PairReport{a, b, d, cres.isCollision()});
        if (!inserted) {
          it->second.distance = std::min(it->second.distance, d);
          it->second.colliding = it->second.colliding || cres.isCollision();
        }
      }
    }
    std::vector<PairReport> out;
    for (const auto& entry : pairs) out.push_back(entry.second);
    std::sort(out.begin(), out.end(),
              [](const PairReport& x, const PairReport& y) { return x.distance < y.distance; });
    return out;
  }

 private:
  urdf::ModelInterfaceSharedPtr model_;
  KDL::Tree tree_;
  Srdf srdf_;
  std::vector<Shape> shapes_;
};

/// Expect no enabled pair in collision; print the tightest clearances for the record.
void expectCollisionFree(const SelfCollision& checker, const Joints& q, const std::string& what,
                         double min_clearance = 0.0) {
  const auto report = checker.check(q);
  ASSERT_FALSE(report.empty());
  std::ostringstream tightest;
  for (std::size_t i = 0; i < std::min<std::size_t>(5, report.size()); ++i) {
    tightest << " " << report[i].link1 << "/" << report[i].link2 << "=" << report[i].distance;
  }
  std::cout << what << ": " << report.size() << " enabled pairs; tightest:" << tightest.str()
            << "\n";
  for (const auto& p : report) {
    EXPECT_FALSE(p.colliding) << what << ": " << p.link1 << " collides with " << p.link2;
    EXPECT_GT(p.distance, min_clearance) << what << ": " << p.link1 << " / " << p.link2;
  }
}

// NAO postures. Stance: knees bent 0.5, feet flat. StandInit-like: NAOqi's StandInit posture
// (arms hanging forward with elbows bent, knees bent 0.7).
const Joints kNaoZero = {};
const Joints kNaoBentKnees = {{"LHipPitch", -0.25}, {"LKneePitch", 0.5}, {"LAnklePitch", -0.25},
                              {"RHipPitch", -0.25}, {"RKneePitch", 0.5}, {"RAnklePitch", -0.25}};
const Joints kNaoStandInit = {
    {"LHipPitch", -0.45},     {"LKneePitch", 0.70},     {"LAnklePitch", -0.35},
    {"RHipPitch", -0.45},     {"RKneePitch", 0.70},     {"RAnklePitch", -0.35},
    {"LShoulderPitch", 1.40}, {"LShoulderRoll", 0.30},  {"LElbowYaw", -1.39},
    {"LElbowRoll", -1.00},    {"RShoulderPitch", 1.40}, {"RShoulderRoll", -0.30},
    {"RElbowYaw", 1.39},      {"RElbowRoll", 1.00}};

TEST(SelfCollision, NaoFreeAtZero) {
  SelfCollision nao("nao");
  expectCollisionFree(nao, kNaoZero, "nao q=0", 0.001);
}

TEST(SelfCollision, NaoFreeWithKneesBent) {
  SelfCollision nao("nao");
  expectCollisionFree(nao, kNaoBentKnees, "nao bent knees", 0.001);
}

TEST(SelfCollision, NaoFreeAtStandInit) {
  SelfCollision nao("nao");
  expectCollisionFree(nao, kNaoStandInit, "nao StandInit");
}

TEST(SelfCollision, NaoCheckerSeesContacts) {
  // The checker is not vacuous: with nothing disabled, adjacent shapes overlap at q = 0, and
  // folding the arms across the chest brings the hands together.
  SelfCollision nao("nao");
  const auto all = nao.check(kNaoZero, false);
  const auto neck = std::find_if(all.begin(), all.end(), [](const PairReport& p) {
    return p.link1 == "Neck" && p.link2 == "torso";
  });
  ASSERT_NE(neck, all.end());
  EXPECT_TRUE(neck->colliding);
  const auto crossed = nao.check({{"LShoulderRoll", -0.314159},
                                  {"RShoulderRoll", 0.314159},
                                  {"LElbowRoll", -1.2},
                                  {"RElbowRoll", 1.2}});
  EXPECT_TRUE(std::any_of(crossed.begin(), crossed.end(), [](const PairReport& p) {
    return p.colliding && p.link1 == "l_wrist" && p.link2 == "r_wrist";
  }));
}

TEST(SelfCollision, OmnirobFreeAtZero) {
  SelfCollision omnirob("omnirob");
  expectCollisionFree(omnirob, {}, "omnirob q=0", 0.001);
  // the base joints move everything rigidly
  expectCollisionFree(omnirob, {{"base_x", 3.0}, {"base_y", -2.0}, {"base_theta", 2.5}},
                      "omnirob moved base", 0.001);
}

TEST(SelfCollision, OmnirobFreeAtSceneStart) {
  // the start configuration of the docs/scenes.md example: arm bent over the base
  SelfCollision omnirob("omnirob");
  expectCollisionFree(omnirob, {{"lwr_joint_2", 0.5}, {"lwr_joint_4", -1.2}, {"lwr_joint_6", 0.6}},
                      "omnirob scene start");
}

TEST(SelfCollision, OmnirobNeverPairsHoldOverRandomConfigurations) {
  // The SRDF's reason="Never" pairs are argued geometrically; sample the joint ranges to back it.
  SelfCollision omnirob("omnirob");
  const auto model = loadUrdf("omnirob.urdf");
  std::vector<SrdfPair> never;
  for (const auto& p : omnirob.srdf().disabled) {
    if (p.reason == "Never") never.push_back(p);
  }
  ASSERT_FALSE(never.empty());
  std::mt19937 rng(7);
  for (int sample = 0; sample < 300; ++sample) {
    Joints q;
    for (int i = 1; i <= 7; ++i) {
      const std::string name = "lwr_joint_" + std::to_string(i);
      const auto& lim = model->getJoint(name)->limits;
      q[name] = std::uniform_real_distribution<double>(lim->lower, lim->upper)(rng);
    }
    const auto all = omnirob.check(q, false);
    for (const auto& p : never) {
      for (const auto& r : all) {
        if ((r.link1 == p.link1 && r.link2 == p.link2) ||
            (r.link1 == p.link2 && r.link2 == p.link1)) {
          EXPECT_GT(r.distance, 0.0) << p.link1 << "/" << p.link2 << " at sample " << sample;
        }
      }
    }
  }
}

}  // namespace
