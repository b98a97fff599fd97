#include "kdl_peer.hpp"

#include <kdl_parser/kdl_parser.hpp>

#include <stdexcept>

namespace mobimo::peers {

core::Transform toTransform(const KDL::Frame& frame) {
  core::Transform t;
  for (int r = 0; r < 3; ++r) {
    t.translation[r] = frame.p(r);
    for (int c = 0; c < 3; ++c) t.rotation(r, c) = frame.M(r, c);
  }
  return t;
}

namespace {

// mobimo's drive of a URDF joint: (variable, multiplier, offset).
std::tuple<int, double, double> driveOf(const core::Model& model, const std::string& joint) {
  for (const core::Body& body : model.bodies)
    if (body.joint_name == joint) return {body.variable, body.multiplier, body.offset};
  throw std::runtime_error("KDL joint '" + joint + "' is not a moving joint of mobimo's model");
}

}  // namespace

KdlTree::KdlTree(const std::string& urdf_path, const core::Model& model) {
  if (!kdl_parser::treeFromFile(urdf_path, tree_))
    throw std::runtime_error(urdf_path + ": kdl_parser failed");
  drives_.resize(tree_.getNrOfJoints());
  offsets_.resize(tree_.getNrOfJoints());
  for (const auto& [name, element] : tree_.getSegments()) {
    const KDL::Joint& joint = GetTreeElementSegment(element).getJoint();
    if (joint.getType() == KDL::Joint::None) continue;
    const auto [variable, multiplier, offset] = driveOf(model, joint.getName());
    const auto q_nr = GetTreeElementQNr(element);
    drives_[q_nr] = {variable, multiplier};
    offsets_[q_nr] = offset;
  }
}

KDL::JntArray KdlTree::toKdl(const Eigen::VectorXd& q_model) const {
  KDL::JntArray q(static_cast<unsigned>(drives_.size()));
  for (size_t i = 0; i < drives_.size(); ++i)
    q(static_cast<unsigned>(i)) = drives_[i].second * q_model[drives_[i].first] + offsets_[i];
  return q;
}

KdlChain::KdlChain(const std::string& urdf_path, const core::Model& model, const core::Chain& chain)
    : dof_(chain.dof()) {
  KDL::Tree tree;
  if (!kdl_parser::treeFromFile(urdf_path, tree))
    throw std::runtime_error(urdf_path + ": kdl_parser failed");
  if (!tree.getChain(chain.rootName(), chain.tipName(), chain_))
    throw std::runtime_error("KDL cannot build the chain " + chain.rootName() + " -> " +
                             chain.tipName());
  for (const KDL::Segment& segment : chain_.segments) {
    const KDL::Joint& joint = segment.getJoint();
    if (joint.getType() == KDL::Joint::None) continue;
    const auto [variable, multiplier, offset] = driveOf(model, joint.getName());
    const auto& vars = chain.variables();
    const auto it = std::find(vars.begin(), vars.end(), variable);
    if (it == vars.end()) throw std::runtime_error("KDL chain joint outside mobimo's chain");
    columns_.push_back(static_cast<int>(it - vars.begin()));
    scales_.push_back(multiplier);
    offsets_.push_back(offset);
  }
  lower_ = chain.lowerLimits();
  upper_ = chain.upperLimits();
}

void KdlChain::toKdl(const Eigen::VectorXd& q_chain, KDL::JntArray& out) const {
  if (out.rows() != columns_.size()) out.resize(static_cast<unsigned>(columns_.size()));
  for (size_t i = 0; i < columns_.size(); ++i)
    out(static_cast<unsigned>(i)) = scales_[i] * q_chain[columns_[i]] + offsets_[i];
}

Eigen::VectorXd KdlChain::fromKdl(const KDL::JntArray& q) const {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(dof_);
  std::vector<bool> seen(static_cast<size_t>(dof_), false);
  for (size_t i = 0; i < columns_.size(); ++i) {
    const auto c = static_cast<size_t>(columns_[i]);
    if (seen[c]) continue;
    seen[c] = true;
    out[columns_[i]] = (q(static_cast<unsigned>(i)) - offsets_[i]) / scales_[i];
  }
  return out;
}

void KdlChain::limits(KDL::JntArray& lower, KDL::JntArray& upper) const {
  lower.resize(static_cast<unsigned>(columns_.size()));
  upper.resize(static_cast<unsigned>(columns_.size()));
  for (size_t i = 0; i < columns_.size(); ++i) {
    const double a = scales_[i] * lower_[columns_[i]] + offsets_[i];
    const double b = scales_[i] * upper_[columns_[i]] + offsets_[i];
    lower(static_cast<unsigned>(i)) = std::min(a, b);
    upper(static_cast<unsigned>(i)) = std::max(a, b);
  }
}

core::Matrix6Xd KdlChain::jacobianToChain(const Eigen::MatrixXd& kdl_jacobian) const {
  core::Matrix6Xd j = core::Matrix6Xd::Zero(6, dof_);
  for (size_t i = 0; i < columns_.size(); ++i)
    j.col(columns_[i]) += scales_[i] * kdl_jacobian.col(static_cast<Eigen::Index>(i));
  return j;
}

}  // namespace mobimo::peers
