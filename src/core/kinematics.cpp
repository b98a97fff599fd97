#include <mobimo/core/kinematics.hpp>

#include "joint_motion.hpp"

#include <cmath>
#include <stdexcept>

namespace mobimo::core {
namespace {

void checkFrame(const Model& model, int frame) {
  if (frame < 0 || frame >= static_cast<int>(model.frames.size()))
    throw std::invalid_argument("frame index " + std::to_string(frame) + " out of range");
}

}  // namespace

void forwardKinematics(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (q.size() != model.nq)
    throw std::invalid_argument("forwardKinematics: q has " + std::to_string(q.size()) +
                                " values, robot '" + model.name + "' has " +
                                std::to_string(model.nq));
  data.q = q;
  data.body_poses[0] = model.bodies[0].placement;
  for (size_t b = 1; b < model.bodies.size(); ++b) {
    const Body& body = model.bodies[b];
    const double value = body.multiplier * q[body.variable] + body.offset;
    detail::composeJointMotion(data.body_poses[static_cast<size_t>(body.parent)], body.placement,
                               body.placement_shortcut, body.type, value, data.body_poses[b]);
  }
}

void updateFramePoses(const Model& model, Data& data) {
  for (size_t f = 0; f < model.frames.size(); ++f) {
    const Frame& frame = model.frames[f];
    data.frame_poses[f] = data.body_poses[static_cast<size_t>(frame.body)] * frame.placement;
  }
}

Transform framePose(const Model& model, const Data& data, int frame) {
  checkFrame(model, frame);
  const Frame& f = model.frames[static_cast<size_t>(frame)];
  return data.body_poses[static_cast<size_t>(f.body)] * f.placement;
}

void computeFrameJacobian(const Model& model, const Data& data, int frame,
                          Eigen::Ref<Matrix6Xd> jacobian, JacobianAxes axes) {
  checkFrame(model, frame);
  if (jacobian.cols() != model.nq)
    throw std::invalid_argument("computeFrameJacobian: jacobian must be 6 x " +
                                std::to_string(model.nq));
  jacobian.setZero();
  const Frame& f = model.frames[static_cast<size_t>(frame)];
  const Transform& body_pose = data.body_poses[static_cast<size_t>(f.body)];
  const Eigen::Vector3d point = body_pose * f.placement.translation;
  for (int b = f.body; b > 0; b = model.bodies[static_cast<size_t>(b)].parent) {
    const Body& body = model.bodies[static_cast<size_t>(b)];
    const Transform& pose = data.body_poses[static_cast<size_t>(b)];
    const Eigen::Vector3d z = pose.rotation.col(2);
    auto column = jacobian.col(body.variable);
    if (body.type == JointType::Revolute) {
      column.head<3>() += body.multiplier * z.cross(point - pose.translation);
      column.tail<3>() += body.multiplier * z;
    } else {
      column.head<3>() += body.multiplier * z;
    }
  }
  if (axes == JacobianAxes::Local) {
    const Eigen::Matrix3d rt = (body_pose.rotation * f.placement.rotation).transpose();
    for (int c = 0; c < model.nq; ++c) {
      jacobian.col(c).head<3>() = rt * jacobian.col(c).head<3>();
      jacobian.col(c).tail<3>() = rt * jacobian.col(c).tail<3>();
    }
  }
}

void computeFrameJacobianIn(const Model& model, const Data& data, int frame, int in_frame,
                            Eigen::Ref<Matrix6Xd> jacobian) {
  computeFrameJacobian(model, data, frame, jacobian, JacobianAxes::World);
  const Eigen::Matrix3d rt = framePose(model, data, in_frame).rotation.transpose();
  for (int c = 0; c < model.nq; ++c) {
    jacobian.col(c).head<3>() = rt * jacobian.col(c).head<3>();
    jacobian.col(c).tail<3>() = rt * jacobian.col(c).tail<3>();
  }
}

Eigen::Vector3d centerOfMass(const Model& model, const Data& data) {
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  double mass = 0.0;
  for (size_t b = 0; b < model.bodies.size(); ++b) {
    const Body& body = model.bodies[b];
    weighted += body.mass * (data.body_poses[b] * body.com);
    mass += body.mass;
  }
  return mass > 0.0 ? Eigen::Vector3d(weighted / mass) : Eigen::Vector3d::Zero();
}

std::pair<double, Eigen::Vector3d> subtreeCenterOfMass(const Model& model, const Data& data,
                                                       int frame) {
  checkFrame(model, frame);
  const int root = model.frames[static_cast<size_t>(frame)].body;
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  double mass = 0.0;
  for (size_t b = 0; b < model.bodies.size(); ++b) {
    if (!model.isAncestor(root, static_cast<int>(b))) continue;
    const Body& body = model.bodies[b];
    weighted += body.mass * (data.body_poses[b] * body.com);
    mass += body.mass;
  }
  return {mass, mass > 0.0 ? Eigen::Vector3d(weighted / mass) : Eigen::Vector3d::Zero()};
}

void computeCenterOfMassJacobian(const Model& model, const Data& data,
                                 Eigen::Ref<Eigen::Matrix3Xd> jacobian) {
  if (jacobian.cols() != model.nq)
    throw std::invalid_argument("computeCenterOfMassJacobian: jacobian must be 3 x " +
                                std::to_string(model.nq));
  jacobian.setZero();
  if (model.total_mass <= 0.0) return;
  // Each joint moves the mass of its subtree: column = m_sub * z x (c_sub - o) / M.
  // Accumulate per body from the leaves up (bodies are stored parents first).
  const size_t n = model.bodies.size();
  for (size_t b = n; b-- > 1;) {
    const Body& body = model.bodies[b];
    if (body.mass <= 0.0) continue;
    const Eigen::Vector3d com = data.body_poses[b] * body.com;
    for (int a = static_cast<int>(b); a > 0; a = model.bodies[static_cast<size_t>(a)].parent) {
      const Body& joint = model.bodies[static_cast<size_t>(a)];
      const Transform& pose = data.body_poses[static_cast<size_t>(a)];
      const Eigen::Vector3d z = pose.rotation.col(2);
      const double w = joint.multiplier * body.mass / model.total_mass;
      if (joint.type == JointType::Revolute)
        jacobian.col(joint.variable) += w * z.cross(com - pose.translation);
      else
        jacobian.col(joint.variable) += w * z;
    }
  }
}

}  // namespace mobimo::core
