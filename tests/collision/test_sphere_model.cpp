// Sphere models: every point of every collision shape (surface, interior, corners, sampled
// independently here) lies in a sphere of its link; spheres reach at most max_overshoot beyond
// their shape (distances computed here); the committed files are what the generator writes.
#include <mobimo/collision/sphere_model.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

using namespace mobimo;
using collision::LinkSphere;

namespace {

const std::string kRoot = MOBIMO_SOURCE_DIR;

/// Points of a shape in its own frame: corners / poles, surface samples and interior samples.
std::vector<Eigen::Vector3d> shapePoints(const collision::Shape& shape, std::mt19937& rng,
                                         int samples) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  const auto clampToUnit = [&](Eigen::Vector3d p, int axis) {  // a point on a face of [-1,1]^3
    p[axis] = p[axis] < 0 ? -1.0 : 1.0;
    return p;
  };
  if (const auto* b = std::get_if<collision::Box>(&shape)) {
    const Eigen::Vector3d h = 0.5 * b->size;
    for (int c = 0; c < 8; ++c)
      points.push_back(
          h.cwiseProduct(Eigen::Vector3d(c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1)));
    for (int i = 0; i < samples; ++i) {
      const Eigen::Vector3d p(u(rng), u(rng), u(rng));
      points.push_back(h.cwiseProduct(p));
      points.push_back(h.cwiseProduct(clampToUnit(p, i % 3)));
    }
  } else if (const auto* s = std::get_if<collision::Sphere>(&shape)) {
    for (int i = 0; i < samples; ++i) {
      Eigen::Vector3d p(u(rng), u(rng), u(rng));
      if (p.norm() < 1e-9) continue;
      points.push_back(s->radius * p.normalized());
      points.push_back(s->radius * std::abs(u(rng)) * p.normalized());
    }
  } else if (const auto* c = std::get_if<collision::Cylinder>(&shape)) {
    for (int i = 0; i < samples; ++i) {
      const double a = M_PI * u(rng), z = 0.5 * c->length * u(rng);
      const double rim = c->radius, inside = c->radius * std::sqrt(std::abs(u(rng)));
      points.emplace_back(rim * std::cos(a), rim * std::sin(a), z);        // side
      points.emplace_back(inside * std::cos(a), inside * std::sin(a), z);  // interior
      points.emplace_back(inside * std::cos(a), inside * std::sin(a),
                          (i % 2 ? 0.5 : -0.5) * c->length);  // caps
      points.emplace_back(rim * std::cos(a), rim * std::sin(a),
                          (i % 2 ? 0.5 : -0.5) * c->length);  // rims
    }
  } else if (const auto* p = std::get_if<collision::Capsule>(&shape)) {
    for (int i = 0; i < samples; ++i) {
      Eigen::Vector3d d(u(rng), u(rng), u(rng));
      if (d.norm() < 1e-9) continue;
      const double z = 0.5 * p->length * u(rng);
      points.push_back(Eigen::Vector3d(0, 0, z) +
                       p->radius * Eigen::Vector3d(d.x(), d.y(), 0).normalized());
      points.push_back(Eigen::Vector3d(0, 0, (i % 2 ? 0.5 : -0.5) * p->length) +
                       p->radius * d.normalized());
    }
  }
  return points;
}

/// Distance from p (shape frame) to the solid shape, 0 inside.
double distanceToShape(const collision::Shape& shape, const Eigen::Vector3d& p) {
  if (const auto* b = std::get_if<collision::Box>(&shape))
    return (p.cwiseAbs() - 0.5 * b->size).cwiseMax(0.0).norm();
  if (const auto* s = std::get_if<collision::Sphere>(&shape))
    return std::max(0.0, p.norm() - s->radius);
  if (const auto* c = std::get_if<collision::Cylinder>(&shape)) {
    const double er = std::max(0.0, std::hypot(p.x(), p.y()) - c->radius);
    const double ez = std::max(0.0, std::abs(p.z()) - 0.5 * c->length);
    return std::hypot(er, ez);
  }
  if (const auto* c = std::get_if<collision::Capsule>(&shape)) {
    const double z = std::clamp(p.z(), -0.5 * c->length, 0.5 * c->length);
    return std::max(0.0, (p - Eigen::Vector3d(0, 0, z)).norm() - c->radius);
  }
  ADD_FAILURE() << "unexpected shape";
  return 0;
}

bool insideSome(const std::vector<LinkSphere>& spheres, const Eigen::Vector3d& p) {
  for (const LinkSphere& s : spheres)
    if ((p - s.centre).norm() <= s.radius) return true;
  return false;
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class RobotSpheres : public ::testing::TestWithParam<std::string> {};

TEST_P(RobotSpheres, EveryPointOfEveryCollisionShapeLiesInASphereOfItsLink) {
  const std::string urdf = kRoot + "/models/" + GetParam() + ".urdf";
  const collision::SphereModel model =
      collision::readSphereModel(collision::sphereModelPathFor(urdf));
  std::mt19937 rng(7);
  std::size_t checked = 0;
  for (const collision::LinkGeometry& link : collision::readUrdfCollisionGeometry(urdf)) {
    const auto it = std::find_if(model.links.begin(), model.links.end(),
                                 [&](const auto& l) { return l.link == link.link; });
    ASSERT_NE(it, model.links.end()) << link.link << " has no spheres";
    for (const collision::PlacedShape& placed : link.shapes)
      for (const Eigen::Vector3d& local : shapePoints(placed.shape, rng, 400)) {
        const Eigen::Vector3d p = placed.pose * local;
        ASSERT_TRUE(insideSome(it->spheres, p))
            << link.link << " " << collision::shapeKind(placed.shape) << " point " << p.transpose()
            << " is in no sphere";
        ++checked;
      }
  }
  EXPECT_GT(checked, 10000u);
}

TEST_P(RobotSpheres, TheCommittedFileIsWhatTheGeneratorWrites) {
  const std::string urdf = kRoot + "/models/" + GetParam() + ".urdf";
  const std::string path = collision::sphereModelPathFor(urdf);
  const collision::SphereModel stored = collision::readSphereModel(path);
  const collision::SphereModel fresh = collision::generateSphereModelForUrdf(urdf, stored.options);
  EXPECT_EQ(collision::sphereModelToYaml(fresh), readText(path))
      << "regenerate with: mobimo collision spheres models/" << GetParam() << ".urdf";
  // the file carries the SRDF's allowed pairs
  const core::SemanticDescription srdf = core::loadSemanticDescriptionFor(urdf);
  EXPECT_EQ(stored.allowed_pairs.size(), srdf.disabled_collisions.size());
  // and reads back to the same model
  const collision::SphereModel again =
      collision::parseSphereModel(collision::sphereModelToYaml(stored));
  ASSERT_EQ(again.numSpheres(), stored.numSpheres());
  for (std::size_t l = 0; l < stored.links.size(); ++l)
    for (std::size_t s = 0; s < stored.links[l].spheres.size(); ++s) {
      EXPECT_EQ(again.links[l].spheres[s].centre, stored.links[l].spheres[s].centre);
      EXPECT_EQ(again.links[l].spheres[s].radius, stored.links[l].spheres[s].radius);
    }
}

INSTANTIATE_TEST_SUITE_P(Robots, RobotSpheres, ::testing::Values("omnirob", "nao"));

TEST(SphereModel, PrimitivesAreEnclosedAndSpheresReachAtMostTheOvershootBeyondThem) {
  const std::vector<collision::Shape> shapes = {collision::Box{{1.196, 0.672, 0.645}},
                                                collision::Box{{0.09, 0.09, 0.025}},
                                                collision::Cylinder{0.07, 0.2085},
                                                collision::Cylinder{0.045, 0.0195},
                                                collision::Sphere{0.06},
                                                collision::Capsule{0.05, 0.3}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const double overshoot : {0.015, 0.04, 0.1}) {
    collision::SphereModelOptions options;
    options.max_overshoot = overshoot;
    for (const collision::Shape& shape : shapes) {
      const core::Transform pose =
          core::transformFromXyzRpy(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(0.3, -0.5, 1));
      const std::vector<LinkSphere> spheres = collision::enclosingSpheres(shape, pose, options);
      for (const Eigen::Vector3d& p : shapePoints(shape, rng, 300))
        ASSERT_TRUE(insideSome(spheres, pose * p))
            << collision::shapeKind(shape) << " " << overshoot;
      double worst = 0;
      for (const LinkSphere& s : spheres)
        for (int i = 0; i < 300; ++i) {
          const Eigen::Vector3d d = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
          const Eigen::Vector3d far = pose.inverse() * (s.centre + s.radius * d);
          worst = std::max(worst, distanceToShape(shape, far));
        }
      EXPECT_LE(worst, overshoot + options.padding + 3e-6)
          << collision::shapeKind(shape) << " at max_overshoot " << overshoot;
    }
  }
  // a smaller overshoot costs more spheres
  collision::SphereModelOptions fine, coarse;
  fine.max_overshoot = 0.015, coarse.max_overshoot = 0.1;
  EXPECT_GT(collision::enclosingSpheres(shapes[0], {}, fine).size(),
            4 * collision::enclosingSpheres(shapes[0], {}, coarse).size());
}

TEST(SphereModel, BadFilesNameTheFileAndLine) {
  const std::string good =
      "robot: r\nmax_overshoot: 0.04\nlinks:\n  - link: a\n    spheres:\n      - [0, 0, 0, 0.1]\n";
  EXPECT_EQ(collision::parseSphereModel(good).numSpheres(), 1u);
  const auto message = [](const std::string& text) {
    try {
      collision::parseSphereModel(text, "s.yaml");
    } catch (const collision::GeometryError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("robot: r\nmax_overshoot: 0.04\nlinks:\n  - link: a\n    spheres:\n      - "
                    "[0, 0, 0, -0.1]\n"),
            "s.yaml:6: a sphere radius must be a finite non-negative number");
  EXPECT_EQ(message("robot: r\nmax_overshoot: 0.04\nlinks:\n  - link: a\n    spheres:\n      - "
                    "[0, .nan, 0, 0.1]\n"),
            "s.yaml:6: a sphere centre must be finite");
  EXPECT_EQ(message("robot: r\nlinks: []\n"), "s.yaml:1: missing key 'max_overshoot'");
  EXPECT_NE(message("robot: [\n").find("s.yaml:"), std::string::npos);
  EXPECT_THROW(collision::readSphereModel(kRoot + "/models/none.spheres.yaml"),
               collision::GeometryError);
  collision::SphereModelOptions bad;
  bad.max_overshoot = 0;
  EXPECT_THROW(collision::generateSphereModel({}, {}, bad), std::invalid_argument);
}

}  // namespace
