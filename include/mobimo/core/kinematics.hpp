#pragma once
// Forward kinematics and geometric Jacobians over the whole tree.
// Call forwardKinematics first; the other functions read data.body_poses.
#include <mobimo/core/data.hpp>

namespace mobimo::core {

/// Fill data.body_poses for configuration q (dim model.nq). Allocates nothing.
void forwardKinematics(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q);

/// Fill data.frame_poses for every frame (after forwardKinematics).
void updateFramePoses(const Model& model, Data& data);

/// World pose of one frame (after forwardKinematics).
Transform framePose(const Model& model, const Data& data, int frame);

/// Axes in which a Jacobian is expressed. The reference point is always the frame origin.
enum class JacobianAxes { World, Local };

/// Geometric Jacobian of `frame` (6 x nq, linear rows first) after forwardKinematics:
/// [v; w] = J * qdot with v the velocity of the frame origin. `axes` chooses world or frame axes.
void computeFrameJacobian(const Model& model, const Data& data, int frame,
                          Eigen::Ref<Matrix6Xd> jacobian, JacobianAxes axes = JacobianAxes::World);

/// Jacobian of `frame` expressed in the axes of another frame `in_frame` (reference point still
/// at `frame`'s origin): rows rotated by R_in^T.
void computeFrameJacobianIn(const Model& model, const Data& data, int frame, int in_frame,
                            Eigen::Ref<Matrix6Xd> jacobian);

/// World position of the whole-body centre of mass [m] (after forwardKinematics).
Eigen::Vector3d centerOfMass(const Model& model, const Data& data);

/// Mass [kg] and world CoM [m] of the subtree rooted at the body carrying `frame`.
std::pair<double, Eigen::Vector3d> subtreeCenterOfMass(const Model& model, const Data& data,
                                                       int frame);

/// CoM Jacobian (3 x nq): com_dot = Jc * qdot, world axes.
void computeCenterOfMassJacobian(const Model& model, const Data& data,
                                 Eigen::Ref<Eigen::Matrix3Xd> jacobian);

}  // namespace mobimo::core
