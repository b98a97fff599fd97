#pragma once
// The robot as every stage of the imitation pipeline sees it: the four limb chains of the robot
// config (all from the same trunk frame), the soles, the configuration q being built for the
// current frame and its forward kinematics. Targets, tips and sole centres are in the chain root
// frame (the trunk); the ground is the plane of the support sole(s).
//
// One object per pipeline (per thread); its buffers are sized at construction, so the stages
// that move q and solve IK through it allocate nothing.
#include <mobimo/core/data.hpp>
#include <mobimo/core/ik.hpp>
#include <mobimo/core/kinematics.hpp>
#include <mobimo/core/semantic.hpp>
#include <mobimo/core/stability.hpp>
#include <mobimo/imitation/imitation_config.hpp>

#include <array>
#include <vector>

namespace mobimo::imitation {

class RobotLimbs {
 public:
  /// Chains and soles from `config` (soles' rectangles from `semantic`); throws ImitationError
  /// naming the config on unknown frames/joints, chains with different roots, chains that share
  /// a variable, or reference / stance values for unknown joints.
  RobotLimbs(const core::Model& model, const core::SemanticDescription& semantic,
             const RobotImitationConfig& config);

  const core::Model& model() const { return model_; }
  const RobotImitationConfig& config() const { return config_; }
  const core::Chain& chain(std::size_t limb) const { return chains_[limb]; }
  const std::array<core::Sole, 2>& soles() const { return soles_; }
  /// Sole rectangle centre in its sole frame, by side (0 left, 1 right).
  const Eigen::Vector3d& soleCentreLocal(int side) const {
    return sole_centre_local_[static_cast<std::size_t>(side)];
  }
  /// The config's reference (T-pose) and stance, clamped to the joint limits (dim model.nq).
  const Eigen::VectorXd& configReference() const { return q_config_reference_; }
  const Eigen::VectorXd& configStance() const { return q_config_stance_; }

  /// The configuration being built (dim model.nq); forward() after changing it.
  Eigen::VectorXd& q() { return q_; }
  const Eigen::VectorXd& q() const { return q_; }
  /// Forward kinematics of q() (and the inverse pose of the chain root).
  void forward() {
    core::forwardKinematics(model_, data_, q_);
    root_pose_inverse_ = core::framePose(model_, data_, root_frame_).inverse();
  }
  const core::Data& data() const { return data_; }
  /// Inverse world pose of the chain root after forward() (world -> root frame).
  const core::Transform& rootPoseInverse() const { return root_pose_inverse_; }

  // After forward(), in the chain root frame (inline: the stages call them in their loops).
  /// A limb's tip pose.
  core::Transform tipPose(std::size_t limb) const {
    return root_pose_inverse_ * core::framePose(model_, data_, tip_frames_[limb]);
  }
  /// A limb's base (shoulder / hip) point.
  Eigen::Vector3d basePoint(std::size_t limb) const {
    return root_pose_inverse_ * core::framePose(model_, data_, base_frames_[limb]).translation;
  }
  /// A sole's rectangle centre, by side (0 left, 1 right).
  Eigen::Vector3d soleCentre(int side) const {
    const auto s = static_cast<std::size_t>(side);
    return root_pose_inverse_ *
           (core::framePose(model_, data_, sole_frames_[s]) * sole_centre_local_[s]);
  }
  Eigen::Vector3d centerOfMass() const {
    return root_pose_inverse_ * core::centerOfMass(model_, data_);
  }
  /// Rotation of a sole frame.
  Eigen::Matrix3d soleRotation(int side) const {
    return root_pose_inverse_.rotation *
           core::framePose(model_, data_, sole_frames_[static_cast<std::size_t>(side)]).rotation;
  }

  /// Solver state of one limb (chain kinematics scratch, IK workspace).
  core::ChainData& chainData(std::size_t limb) { return chain_data_[limb]; }
  core::IkWorkspace& workspace(std::size_t limb) { return workspaces_[limb]; }
  /// The limb's joints of q(), copied into a scratch vector shared by all limbs (valid until
  /// the next call); write them back with scatterLimb().
  Eigen::VectorBlock<Eigen::VectorXd> gatherLimb(std::size_t limb);
  /// Writes a limb's chain joints (dim chain(limb).dof()) into q().
  template <typename Vector>
  void scatterLimb(std::size_t limb, const Vector& qc) {
    const auto& variables = chains_[limb].variables();
    for (std::size_t i = 0; i < variables.size(); ++i)
      q_[variables[i]] = qc[static_cast<Eigen::Index>(i)];
  }
  /// Forgets the IK solvers' warm-start history (a new source or a resumed stream).
  void resetIkHistory();

 private:
  const core::Model& model_;
  RobotImitationConfig config_;
  core::Data data_;
  std::vector<core::Chain> chains_;  ///< by Limb
  std::vector<core::ChainData> chain_data_;
  std::vector<core::IkWorkspace> workspaces_;
  std::array<int, 2> sole_frames_{};
  std::array<core::Sole, 2> soles_{};
  std::array<Eigen::Vector3d, 2> sole_centre_local_;  ///< rectangle centre in the sole frame
  int root_frame_ = 0;
  std::array<int, kLimbCount> tip_frames_{}, base_frames_{};
  Eigen::VectorXd q_config_reference_, q_config_stance_;
  Eigen::VectorXd q_;
  Eigen::VectorXd q_chain_;  ///< scratch, dim kIkMaxDof
  core::Transform root_pose_inverse_;
};

}  // namespace mobimo::imitation
