#pragma once
// KDL as an independent second implementation: the reference in tests and the peer in
// benchmarks (never in mobimo's hot paths). The same URDF goes through kdl_parser.
#include <mobimo/core/chain.hpp>
#include <mobimo/core/model.hpp>

#include <kdl/chain.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>

#include <map>
#include <string>

namespace mobimo::peers {

/// KDL tree of a URDF with a map from mobimo variables to KDL joint indices.
class KdlTree {
 public:
  KdlTree(const std::string& urdf_path, const core::Model& model);
  const KDL::Tree& tree() const { return tree_; }
  /// Joint array for a full mobimo configuration (dim model.nq); mimic joints get their value.
  KDL::JntArray toKdl(const Eigen::VectorXd& q_model) const;
  /// mobimo variable and multiplier of each KDL tree joint (by q_nr).
  const std::vector<std::pair<int, double>>& jointDrives() const { return drives_; }

 private:
  KDL::Tree tree_;
  std::vector<std::pair<int, double>> drives_;
  std::vector<double> offsets_;
};

/// KDL chain for the same root and tip as a mobimo Chain.
class KdlChain {
 public:
  KdlChain(const std::string& urdf_path, const core::Model& model, const core::Chain& chain);
  const KDL::Chain& chain() const { return chain_; }
  /// Joint array for chain variables (dim chain.dof()).
  void toKdl(const Eigen::VectorXd& q_chain, KDL::JntArray& out) const;
  /// Chain variables from a KDL joint array (first KDL joint driven by each variable).
  Eigen::VectorXd fromKdl(const KDL::JntArray& q) const;
  /// KDL limits in KDL joint order.
  void limits(KDL::JntArray& lower, KDL::JntArray& upper) const;
  /// Sum KDL Jacobian columns onto chain variables (mimic joints share a variable).
  core::Matrix6Xd jacobianToChain(const Eigen::MatrixXd& kdl_jacobian) const;

 private:
  KDL::Chain chain_;
  std::vector<int> columns_;  ///< chain column of each KDL joint
  std::vector<double> scales_, offsets_;
  Eigen::VectorXd lower_, upper_;
  int dof_ = 0;
};

core::Transform toTransform(const KDL::Frame& frame);

}  // namespace mobimo::peers
