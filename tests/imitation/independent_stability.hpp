#pragma once
// A second static-stability check for the imitation tests, written apart from the pipeline's
// (imitation::checkSupportStability) and from mobimo's kinematics:
//  - link poses from KDL (kdl_parser on the same URDF), the CoM as the mass-weighted sum of
//    urdfdom's inertial origins at those poses;
//  - the support soles' contact rectangles (SRDF) at KDL's sole poses; the ground normal is the
//    mean z axis of the soles in support;
//  - the CoM and the corners projected along the normal; the convex hull's edges found by brute
//    force (a pair of corners is an edge when every corner lies on its left), the margin the
//    smallest signed distance of the CoM to those edge lines (> 0 inside).
// No convex-hull or signed-distance routine of core:: is used.
#include <mobimo/core/model.hpp>
#include <mobimo/core/semantic.hpp>

#include <urdf_parser/urdf_parser.h>
#include <kdl/treefksolverpos_recursive.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "kdl_peer.hpp"

namespace mobimo::imitation::test {

struct IndependentVerdict {
  double margin_m = 0;           ///< CoM projection inside the support polygon by this [m]
  double sole_height_gap_m = 0;  ///< double support: soles' centres apart along the normal [m]
  double sole_tilt_rad = 0;      ///< double support: angle between the soles' normals [rad]
  double swing_clearance_m = 0;  ///< single support: lowest swing-sole corner above ground [m]
};

class IndependentStability {
 public:
  /// `soles`: the SRDF's rectangles of the left and the right sole, in that order.
  IndependentStability(const std::string& urdf, const core::Model& model,
                       const std::vector<core::SoleRectangle>& soles)
      : kdl_(urdf, model), fk_(kdl_.tree()), parsed_(urdf::parseURDFFile(urdf)) {
    if (!parsed_) throw std::runtime_error(urdf + ": urdfdom cannot parse it");
    if (soles.size() != 2) throw std::runtime_error("two soles expected");
    for (const auto& sole : soles)
      soles_[sole.link.rfind("l", 0) == 0 ? 0 : 1] = sole;  // l_sole, r_sole
    for (const auto& [name, link] : parsed_->links_)
      if (link->inertial && link->inertial->mass > 0) masses_.push_back({name, link->inertial});
  }

  /// q: full configuration (dim model.nq). Support: left and/or right sole on the ground.
  IndependentVerdict check(const Eigen::VectorXd& q, bool left, bool right) {
    const KDL::JntArray kq = kdl_.toKdl(q);
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    double mass = 0;
    for (const auto& [name, inertial] : masses_) {
      const KDL::Frame f = pose(kq, name);
      const KDL::Vector c =
          f * KDL::Vector(inertial->origin.position.x, inertial->origin.position.y,
                          inertial->origin.position.z);
      com += inertial->mass * Eigen::Vector3d(c.x(), c.y(), c.z());
      mass += inertial->mass;
    }
    com /= mass;
    const bool support[2] = {left, right};
    KDL::Frame sole_pose[2];
    Eigen::Vector3d normal = Eigen::Vector3d::Zero(), centre[2];
    std::vector<Eigen::Vector3d> corners[2];
    for (int s = 0; s < 2; ++s) {
      sole_pose[s] = pose(kq, soles_[s].link);
      const core::SoleRectangle& r = soles_[s];
      for (double x : {r.min_x, r.max_x})
        for (double y : {r.min_y, r.max_y})
          corners[s].push_back(toEigen(sole_pose[s] * KDL::Vector(x, y, 0)));
      centre[s] = toEigen(sole_pose[s] *
                          KDL::Vector(0.5 * (r.min_x + r.max_x), 0.5 * (r.min_y + r.max_y), 0));
      if (support[s]) normal += toEigen(sole_pose[s].M.UnitZ());
    }
    normal.normalize();
    IndependentVerdict out;
    if (left && right) {
      out.sole_height_gap_m = std::abs((centre[0] - centre[1]).dot(normal));
      out.sole_tilt_rad = std::acos(std::clamp(
          toEigen(sole_pose[0].M.UnitZ()).dot(toEigen(sole_pose[1].M.UnitZ())), -1.0, 1.0));
    } else {
      const int stance = left ? 0 : 1;
      double lowest = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& c : corners[1 - stance])
        lowest = std::min(lowest, (c - centre[stance]).dot(normal));
      out.swing_clearance_m = lowest;
    }
    // ground-plane coordinates: world x (or y) with its normal component removed, then n x e1
    Eigen::Vector3d e1 = Eigen::Vector3d::UnitX() - normal.x() * normal;
    if (e1.norm() < 0.1) e1 = Eigen::Vector3d::UnitY() - normal.y() * normal;
    e1.normalize();
    const Eigen::Vector3d e2 = normal.cross(e1);
    std::vector<Eigen::Vector2d> points;
    for (int s = 0; s < 2; ++s)
      if (support[s])
        for (const Eigen::Vector3d& c : corners[s]) points.emplace_back(c.dot(e1), c.dot(e2));
    const Eigen::Vector2d p(com.dot(e1), com.dot(e2));
    const auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return a.x() * b.y() - a.y() * b.x();
    };
    out.margin_m = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < points.size(); ++i)
      for (std::size_t j = 0; j < points.size(); ++j) {
        const Eigen::Vector2d edge = points[j] - points[i];
        if (i == j || edge.norm() < 1e-9) continue;
        bool hull_edge = true;
        for (const Eigen::Vector2d& k : points)
          if (cross(edge, k - points[i]) < -1e-12) hull_edge = false;
        if (hull_edge)
          out.margin_m = std::min(out.margin_m, cross(edge, p - points[i]) / edge.norm());
      }
    return out;
  }

 private:
  static Eigen::Vector3d toEigen(const KDL::Vector& v) { return {v.x(), v.y(), v.z()}; }
  KDL::Frame pose(const KDL::JntArray& q, const std::string& link) {
    KDL::Frame f = KDL::Frame::Identity();
    if (link != kdl_.tree().getRootSegment()->first && fk_.JntToCart(q, f, link) < 0)
      throw std::runtime_error("KDL has no segment " + link);
    return f;
  }

  peers::KdlTree kdl_;
  KDL::TreeFkSolverPos_recursive fk_;
  urdf::ModelInterfaceSharedPtr parsed_;
  core::SoleRectangle soles_[2];
  std::vector<std::pair<std::string, urdf::InertialSharedPtr>> masses_;
};

}  // namespace mobimo::imitation::test
