// Consistency of models/*.urdf with their *.srdf: names, groups, soles, disabled pairs, and the
// collision geometry every massive link must carry. urdfdom, KDL and pugixml only.
#include <gtest/gtest.h>

#include <kdl/chain.hpp>

#include <cmath>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "model_test_support.hpp"

namespace {

using namespace mobimo_models_test;

class ModelFiles : public ::testing::TestWithParam<std::string> {};

/// The nearest ancestor of `link` that carries collision geometry (geometry-less fixed frames
/// such as lwr_flange are skipped), or "" at the root.
std::string geometricParent(const urdf::ModelInterface& model, const std::string& link) {
  auto parent = model.getLink(link)->getParent();
  while (parent && parent->collision_array.empty()) parent = parent->getParent();
  return parent ? parent->name : "";
}

bool sameGeometry(const urdf::Geometry& a, const urdf::Geometry& b) {
  if (a.type != b.type) return false;
  switch (a.type) {
    case urdf::Geometry::BOX: {
      const auto& da = static_cast<const urdf::Box&>(a).dim;
      const auto& db = static_cast<const urdf::Box&>(b).dim;
      return da.x == db.x && da.y == db.y && da.z == db.z;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& ca = static_cast<const urdf::Cylinder&>(a);
      const auto& cb = static_cast<const urdf::Cylinder&>(b);
      return ca.radius == cb.radius && ca.length == cb.length;
    }
    case urdf::Geometry::SPHERE:
      return static_cast<const urdf::Sphere&>(a).radius ==
             static_cast<const urdf::Sphere&>(b).radius;
    default:
      return false;
  }
}

TEST_P(ModelFiles, SrdfNamesExistInUrdf) {
  const auto model = loadUrdf(GetParam() + ".urdf");
  const auto srdf = loadSrdf(GetParam() + ".srdf");
  EXPECT_EQ(srdf.robot_name, model->getName());
  EXPECT_EQ(srdf.robot_name, GetParam());
  for (const auto& c : srdf.chains) {
    EXPECT_TRUE(model->getLink(c.base_link)) << c.name << ": " << c.base_link;
    EXPECT_TRUE(model->getLink(c.tip_link)) << c.name << ": " << c.tip_link;
  }
  for (const auto& p : srdf.disabled) {
    EXPECT_TRUE(model->getLink(p.link1)) << p.link1;
    EXPECT_TRUE(model->getLink(p.link2)) << p.link2;
  }
  for (const auto& s : srdf.soles) {
    EXPECT_TRUE(model->getLink(s.link)) << s.link;
  }
}

TEST_P(ModelFiles, GroupsAreKdlChains) {
  const auto tree = loadTree(GetParam() + ".urdf");
  const auto srdf = loadSrdf(GetParam() + ".srdf");
  ASSERT_FALSE(srdf.chains.empty());
  for (const auto& c : srdf.chains) {
    KDL::Chain chain;
    EXPECT_TRUE(tree.getChain(c.base_link, c.tip_link, chain)) << c.name;
    EXPECT_GT(chain.getNrOfJoints(), 0u) << c.name;
  }
}

TEST_P(ModelFiles, DisabledPairsAreJustified) {
  const auto model = loadUrdf(GetParam() + ".urdf");
  const auto srdf = loadSrdf(GetParam() + ".srdf");
  std::set<std::pair<std::string, std::string>> seen;
  for (const auto& p : srdf.disabled) {
    SCOPED_TRACE(p.link1 + " / " + p.link2);
    EXPECT_NE(p.link1, p.link2);
    EXPECT_TRUE(seen.insert(std::minmax(p.link1, p.link2)).second) << "listed twice";
    ASSERT_TRUE(model->getLink(p.link1) && model->getLink(p.link2));
    // a pair without geometry on both sides would be pointless
    EXPECT_FALSE(model->getLink(p.link1)->collision_array.empty());
    EXPECT_FALSE(model->getLink(p.link2)->collision_array.empty());
    EXPECT_TRUE(p.reason == "Adjacent" || p.reason == "Never") << p.reason;
    if (p.reason == "Adjacent") {
      EXPECT_TRUE(geometricParent(*model, p.link1) == p.link2 ||
                  geometricParent(*model, p.link2) == p.link1)
          << "not adjacent";
    }
  }
  // every adjacent pair with geometry on both sides is disabled (their shapes meet at the joint)
  for (const auto& [name, link] : model->links_) {
    if (link->collision_array.empty()) continue;
    const std::string parent = geometricParent(*model, name);
    if (parent.empty()) continue;
    EXPECT_TRUE(srdf.isDisabled(name, parent)) << name << " / " << parent;
  }
}

TEST_P(ModelFiles, MassiveLinksHavePrimitiveCollisionAndMatchingVisual) {
  const auto model = loadUrdf(GetParam() + ".urdf");
  for (const auto& [name, link] : model->links_) {
    SCOPED_TRACE(name);
    if (link->inertial && link->inertial->mass > 0.01) {
      EXPECT_FALSE(link->collision_array.empty()) << "massive link without collision";
    }
    if (!link->inertial) {
      EXPECT_TRUE(link->collision_array.empty()) << "shape on a massless frame";
    }
    ASSERT_EQ(link->visual_array.size(), link->collision_array.size());
    for (std::size_t i = 0; i < link->collision_array.size(); ++i) {
      const auto& c = *link->collision_array[i];
      const auto& v = *link->visual_array[i];
      EXPECT_NE(c.geometry->type, urdf::Geometry::MESH);
      EXPECT_TRUE(sameGeometry(*c.geometry, *v.geometry));
      EXPECT_EQ(c.origin.position.x, v.origin.position.x);
      EXPECT_EQ(c.origin.position.y, v.origin.position.y);
      EXPECT_EQ(c.origin.position.z, v.origin.position.z);
      EXPECT_EQ(c.origin.rotation.w, v.origin.rotation.w);
      EXPECT_EQ(c.origin.rotation.x, v.origin.rotation.x);
    }
    if (link->inertial) {
      // physically valid inertia: positive principal moments satisfying the triangle inequality
      const auto& in = *link->inertial;
      EXPECT_GT(in.ixx, 0);
      EXPECT_GT(in.iyy, 0);
      EXPECT_GT(in.izz, 0);
      EXPECT_LE(in.ixx, in.iyy + in.izz);
      EXPECT_LE(in.iyy, in.ixx + in.izz);
      EXPECT_LE(in.izz, in.ixx + in.iyy);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, ModelFiles, ::testing::Values("nao", "omnirob"));

TEST(NaoSrdf, GroupsAndSolesFromFacts) {
  const auto srdf = loadSrdf("nao.srdf");
  const std::vector<SrdfChain> expected = {{"left_arm", "torso", "l_gripper"},
                                           {"right_arm", "torso", "r_gripper"},
                                           {"left_leg", "torso", "l_sole"},
                                           {"right_leg", "torso", "r_sole"},
                                           {"head", "torso", "gaze"}};
  ASSERT_EQ(srdf.chains.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(srdf.chains[i].name, expected[i].name);
    EXPECT_EQ(srdf.chains[i].base_link, expected[i].base_link);
    EXPECT_EQ(srdf.chains[i].tip_link, expected[i].tip_link);
  }
  // facts section 4: FSR quadrilateral bounds, sole frame
  ASSERT_EQ(srdf.soles.size(), 2u);
  EXPECT_EQ(srdf.soles[0].link, "l_sole");
  EXPECT_EQ(srdf.soles[0].min_x, -0.03025);
  EXPECT_EQ(srdf.soles[0].max_x, 0.07025);
  EXPECT_EQ(srdf.soles[0].min_y, -0.0231);
  EXPECT_EQ(srdf.soles[0].max_y, 0.0299);
  EXPECT_EQ(srdf.soles[1].link, "r_sole");
  EXPECT_EQ(srdf.soles[1].min_x, -0.03025);
  EXPECT_EQ(srdf.soles[1].max_x, 0.07025);
  EXPECT_EQ(srdf.soles[1].min_y, -0.0299);
  EXPECT_EQ(srdf.soles[1].max_y, 0.0231);
}

TEST(NaoFeet, SoleBoxOfTheFacts) {
  // facts section 4: sole box x in [-0.06, 0.10], y in [-0.03, 0.03] of the ankle frame. The
  // foot shapes start 1 mm above the sole plane: standing on a floor is not a collision.
  const auto model = loadUrdf("nao.urdf");
  for (const char* foot : {"l_ankle", "r_ankle"}) {
    double lo[3] = {1, 1, 1}, hi[3] = {-1, -1, -1};
    for (const auto& c : model->getLink(foot)->collision_array) {
      ASSERT_EQ(c->geometry->type, urdf::Geometry::BOX);
      const auto& dim = std::static_pointer_cast<urdf::Box>(c->geometry)->dim;
      const auto& p = c->origin.position;
      const double centre[3] = {p.x, p.y, p.z}, half[3] = {dim.x / 2, dim.y / 2, dim.z / 2};
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], centre[k] - half[k]);
        hi[k] = std::max(hi[k], centre[k] + half[k]);
      }
    }
    EXPECT_NEAR(lo[0], -0.06, 1e-9) << foot;
    EXPECT_NEAR(hi[0], 0.10, 1e-9) << foot;
    EXPECT_NEAR(lo[1], -0.03, 1e-9) << foot;
    EXPECT_NEAR(hi[1], 0.03, 1e-9) << foot;
    EXPECT_NEAR(lo[2], -0.04511 + 0.001, 1e-9) << foot;
    EXPECT_LT(hi[2], 0.0) << foot;  // below the ankle joint
  }
}

TEST(OmnirobSrdf, Groups) {
  const auto srdf = loadSrdf("omnirob.srdf");
  const std::vector<SrdfChain> expected = {
      {"arm", "lwr_link_0", "tcp"}, {"whole_body", "world", "tcp"}, {"base", "world", "base_link"}};
  ASSERT_EQ(srdf.chains.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(srdf.chains[i].name, expected[i].name);
    EXPECT_EQ(srdf.chains[i].base_link, expected[i].base_link);
    EXPECT_EQ(srdf.chains[i].tip_link, expected[i].tip_link);
  }
  EXPECT_TRUE(srdf.soles.empty());
}

}  // namespace
