#include <mobimo/core/chain.hpp>

#include "joint_motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mobimo::core {

Chain::Chain(const Model& model, std::string_view root, std::string_view tip,
             const std::vector<std::string>& locked)
    : root_name_(root), tip_name_(tip) {
  std::vector<int> locked_variables;
  for (const std::string& joint : locked) locked_variables.push_back(model.variableIndex(joint));
  const auto is_locked = [&](const Body& body) {
    return std::find(locked_variables.begin(), locked_variables.end(), body.variable) !=
           locked_variables.end();
  };
  // A frozen joint at q = 0 still moves by its offset (mimic joints).
  const auto frozen = [](const Body& body, double value) {
    Transform motion;
    if (body.type == JointType::Revolute)
      motion.rotation = Eigen::AngleAxisd(value, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    else
      motion.translation.z() = value;
    return motion;
  };
  const Frame& root_frame = model.frames[static_cast<size_t>(model.frameIndex(root))];
  const Frame& tip_frame = model.frames[static_cast<size_t>(model.frameIndex(tip))];

  // Path root body -> common ancestor (up) and common ancestor -> tip body (down).
  std::vector<int> up, down;
  int common = root_frame.body;
  while (!model.isAncestor(common, tip_frame.body)) {
    up.push_back(common);
    common = model.bodies[static_cast<size_t>(common)].parent;
  }
  for (int b = tip_frame.body; b != common; b = model.bodies[static_cast<size_t>(b)].parent)
    down.push_back(b);
  std::reverse(down.begin(), down.end());

  auto column_of = [&](int variable) {
    const auto it = std::find(variables_.begin(), variables_.end(), variable);
    if (it != variables_.end()) return static_cast<int>(it - variables_.begin());
    variables_.push_back(variable);
    return static_cast<int>(variables_.size()) - 1;
  };

  // Going up a joint inverts it: (placement * Rz(v))^-1 = Rz(-v) * placement^-1.
  Transform fixed = root_frame.placement.inverse();
  for (const int b : up) {
    const Body& body = model.bodies[static_cast<size_t>(b)];
    if (is_locked(body)) {
      fixed = fixed * frozen(body, -body.offset) * body.placement.inverse();
      continue;
    }
    elements_.push_back(
        {fixed, {}, body.type, column_of(body.variable), -body.multiplier, -body.offset});
    fixed = body.placement.inverse();
  }
  for (const int b : down) {
    const Body& body = model.bodies[static_cast<size_t>(b)];
    if (is_locked(body)) {
      fixed = fixed * body.placement * frozen(body, body.offset);
      continue;
    }
    elements_.push_back({fixed * body.placement,
                         {},
                         body.type,
                         column_of(body.variable),
                         body.multiplier,
                         body.offset});
    fixed = Transform::identity();
  }
  tip_fixed_ = fixed * tip_frame.placement;
  for (ChainElement& element : elements_)
    element.fixed_shortcut = classifyRotation(element.fixed.rotation);

  const int n = dof();
  lower_.resize(n);
  upper_.resize(n);
  for (int i = 0; i < n; ++i) {
    const int v = variables_[static_cast<size_t>(i)];
    joint_names_.push_back(model.variable_names[static_cast<size_t>(v)]);
    lower_[i] = model.lower_limits[v];
    upper_[i] = model.upper_limits[v];
  }
}

Eigen::VectorXd Chain::gather(const Eigen::Ref<const Eigen::VectorXd>& q_model) const {
  Eigen::VectorXd q(dof());
  for (int i = 0; i < dof(); ++i) q[i] = q_model[variables_[static_cast<size_t>(i)]];
  return q;
}

void Chain::scatter(const Eigen::Ref<const Eigen::VectorXd>& q_chain,
                    Eigen::VectorXd& q_model) const {
  if (q_chain.size() != dof())
    throw std::invalid_argument("Chain::scatter: expected " + std::to_string(dof()) + " values");
  for (int i = 0; i < dof(); ++i) q_model[variables_[static_cast<size_t>(i)]] = q_chain[i];
}

ChainData::ChainData(const Chain& chain)
    : element_poses(chain.elements().size()), jacobian(Matrix6Xd::Zero(6, chain.dof())) {}

const Transform& chainForwardKinematics(const Chain& chain, ChainData& data,
                                        const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (q.size() != chain.dof())
    throw std::invalid_argument("chainForwardKinematics: q has " + std::to_string(q.size()) +
                                " values, chain " + chain.rootName() + " -> " + chain.tipName() +
                                " has " + std::to_string(chain.dof()));
  const std::vector<ChainElement>& elements = chain.elements();
  const Transform identity;
  const Transform* previous = &identity;
  for (size_t i = 0; i < elements.size(); ++i) {
    const ChainElement& e = elements[i];
    detail::composeJointMotion(*previous, e.fixed, e.fixed_shortcut, e.type,
                               e.scale * q[e.column] + e.offset, data.element_poses[i]);
    previous = &data.element_poses[i];
  }
  const Transform& pose = *previous;
  detail::composeTransforms(pose, chain.tipFixed(), data.tip_pose);
  return data.tip_pose;
}

const Matrix6Xd& chainJacobian(const Chain& chain, ChainData& data) {
  data.jacobian.setZero();
  const std::vector<ChainElement>& elements = chain.elements();
  const Eigen::Vector3d& tip = data.tip_pose.translation;
  for (size_t i = 0; i < elements.size(); ++i) {
    const ChainElement& e = elements[i];
    const Transform& pose = data.element_poses[i];
    const Eigen::Vector3d z = pose.rotation.col(2);
    auto column = data.jacobian.col(e.column);
    if (e.type == JointType::Revolute) {
      column.head<3>() += e.scale * z.cross(tip - pose.translation);
      column.tail<3>() += e.scale * z;
    } else {
      column.head<3>() += e.scale * z;
    }
  }
  return data.jacobian;
}

}  // namespace mobimo::core
