#pragma once
// Independent truth for the collision tests: the robot's collision shapes read with urdfdom, link
// poses from KDL (kdl_parser on the same URDF) and FCL called directly on every link pair that is
// not disabled by the SRDF and not rigidly connected by fixed joints.
#include <mobimo/core/model.hpp>

#include <fcl/fcl.h>
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "../support/random_configuration.hpp"

namespace peer {

using LinkPair = std::pair<std::string, std::string>;

inline LinkPair ordered(const std::string& a, const std::string& b) {
  return a < b ? LinkPair{a, b} : LinkPair{b, a};
}

inline fcl::Transform3d toFcl(const KDL::Frame& f) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.linear()(r, c) = f.M(r, c);
    t.translation()[r] = f.p[r];
  }
  return t;
}

inline KDL::Frame toKdl(const urdf::Pose& p) {
  return KDL::Frame(
      KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
      KDL::Vector(p.position.x, p.position.y, p.position.z));
}

inline std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct PeerShape {
  std::string link;
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  KDL::Frame origin;  // in the link frame
};

/// Everything FCL needs, computed without mobimo::collision.
class UrdfPeer {
 public:
  /// `meshes` maps URDF mesh file names to FCL geometries the test built itself.
  UrdfPeer(const std::string& xml,
           std::map<std::string, std::shared_ptr<fcl::CollisionGeometryd>> meshes = {})
      : urdf_(urdf::parseURDF(xml)) {
    if (!urdf_) throw std::runtime_error("peer: bad URDF");
    if (!kdl_parser::treeFromUrdfModel(*urdf_, tree_)) throw std::runtime_error("peer: no KDL");
    fk_ = std::make_unique<KDL::TreeFkSolverPos_recursive>(tree_);
    root_ = urdf_->getRoot()->name;
    for (const auto& [name, link] : urdf_->links_) {
      for (const auto& c : link->collision_array) {
        std::shared_ptr<fcl::CollisionGeometryd> g;
        switch (c->geometry->type) {
          case urdf::Geometry::BOX: {
            const auto& b = static_cast<const urdf::Box&>(*c->geometry);
            g = std::make_shared<fcl::Boxd>(b.dim.x, b.dim.y, b.dim.z);
            break;
          }
          case urdf::Geometry::SPHERE:
            g = std::make_shared<fcl::Sphered>(
                static_cast<const urdf::Sphere&>(*c->geometry).radius);
            break;
          case urdf::Geometry::CYLINDER: {
            const auto& y = static_cast<const urdf::Cylinder&>(*c->geometry);
            g = std::make_shared<fcl::Cylinderd>(y.radius, y.length);
            break;
          }
          case urdf::Geometry::MESH:
            g = meshes.at(static_cast<const urdf::Mesh&>(*c->geometry).filename);
            break;
        }
        shapes_.push_back({name, g, toKdl(c->origin)});
      }
      // rigid group: climb while the parent joint is fixed
      urdf::LinkConstSharedPtr top = link;
      while (top->parent_joint && top->parent_joint->type == urdf::Joint::FIXED) {
        top = top->getParent();
      }
      group_[name] = top->name;
    }
    for (const auto& [name, element] : tree_.getSegments()) {
      const KDL::Joint& joint = GetTreeElementSegment(element).getJoint();
      if (joint.getType() != KDL::Joint::None) {
        kdl_joints_.emplace_back(joint.getName(), GetTreeElementQNr(element));
      }
    }
  }

  /// Link pairs a correct checker must look at: every pair of links with shapes, minus the
  /// disabled pairs, minus pairs of rigidly connected links.
  std::set<LinkPair> checkedPairs(const std::set<LinkPair>& disabled) const {
    std::set<std::string> links;
    for (const auto& s : shapes_) links.insert(s.link);
    std::set<LinkPair> out;
    for (const auto& a : links) {
      for (const auto& b : links) {
        if (a < b && group_.at(a) != group_.at(b) && !disabled.count(ordered(a, b))) {
          out.insert({a, b});
        }
      }
    }
    return out;
  }

  /// World pose of every link for the model configuration q (core::Model variable order).
  std::map<std::string, KDL::Frame> linkPoses(const mobimo::core::Model& model,
                                              const Eigen::VectorXd& q) const {
    KDL::JntArray kq(tree_.getNrOfJoints());
    for (const auto& [name, index] : kdl_joints_) {
      const auto joint = urdf_->getJoint(name);
      if (joint->mimic) {
        kq(index) = joint->mimic->multiplier * q[*model.findVariable(joint->mimic->joint_name)] +
                    joint->mimic->offset;
      } else {
        kq(index) = q[*model.findVariable(name)];
      }
    }
    std::map<std::string, KDL::Frame> poses;
    for (const auto& [name, link] : urdf_->links_) {
      KDL::Frame f;
      if (name != root_ && fk_->JntToCart(kq, f, name) < 0) throw std::runtime_error(name);
      poses[name] = f;
    }
    return poses;
  }

  /// World transforms of the shapes for given link poses.
  std::vector<fcl::Transform3d> shapePoses(const std::map<std::string, KDL::Frame>& poses) const {
    std::vector<fcl::Transform3d> out;
    for (const auto& s : shapes_) out.push_back(toFcl(poses.at(s.link) * s.origin));
    return out;
  }

  const std::vector<PeerShape>& shapes() const { return shapes_; }
  const urdf::ModelInterface& urdf() const { return *urdf_; }

 private:
  urdf::ModelInterfaceSharedPtr urdf_;
  KDL::Tree tree_;
  std::unique_ptr<KDL::TreeFkSolverPos_recursive> fk_;
  std::string root_;
  std::vector<PeerShape> shapes_;
  std::map<std::string, std::string> group_;
  std::vector<std::pair<std::string, unsigned>> kdl_joints_;
};

/// FCL on one pair, as documented for CollisionWorld: default collision request; unsigned
/// distance with nearest points, 0 for pairs in contact.
inline bool fclCollide(const fcl::CollisionGeometryd* a, const fcl::Transform3d& ta,
                       const fcl::CollisionGeometryd* b, const fcl::Transform3d& tb) {
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  return fcl::collide(a, ta, b, tb, request, result) > 0;
}
inline double fclDistance(const fcl::CollisionGeometryd* a, const fcl::Transform3d& ta,
                          const fcl::CollisionGeometryd* b, const fcl::Transform3d& tb) {
  fcl::DistanceRequestd request(true, false);
  fcl::DistanceResultd result;
  return std::max(0.0, fcl::distance(a, ta, b, tb, request, result));
}

using mobimo::test_support::randomConfiguration;

}  // namespace peer
