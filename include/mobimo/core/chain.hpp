#pragma once
// Chain: the serial path between any two frames of a Model, also across the root
// (e.g. r_sole -> torso -> r_gripper). Joints traversed from child to parent enter with a
// negative sign. Pose and Jacobian are relative to the root frame of the chain.
//
// A chain has its own variables (the distinct model variables on the path, dim dof()) so that
// IK and reachability work on small fixed problems; gather/scatter map to and from full q.
#include <mobimo/core/model.hpp>

namespace mobimo::core {

/// One step of a chain: a fixed transform, then a motion Rz(v) or Tz(v) with
/// v = scale * q_chain[column] + offset.
struct ChainElement {
  Transform fixed;
  RotationShortcut fixed_shortcut;  ///< fast form of fixed.rotation
  JointType type = JointType::Revolute;
  int column = 0;      ///< chain variable index (column of the chain Jacobian)
  double scale = 1.0;  ///< +-1 times the mimic multiplier
  double offset = 0.0;
};

class Chain {
 public:
  /// Chain from frame `root` to frame `tip` of `model`. Joints named in `locked` (URDF joint or
  /// variable names, e.g. a gripper joint on the way to the gripper frame) are frozen at zero
  /// and are not chain variables. Throws std::invalid_argument on unknown names.
  Chain(const Model& model, std::string_view root, std::string_view tip,
        const std::vector<std::string>& locked = {});

  int dof() const { return static_cast<int>(variables_.size()); }
  const std::string& rootName() const { return root_name_; }
  const std::string& tipName() const { return tip_name_; }
  const std::vector<ChainElement>& elements() const { return elements_; }
  const Transform& tipFixed() const { return tip_fixed_; }
  /// dim dof(): model variable index of each chain variable, in order from root to tip.
  const std::vector<int>& variables() const { return variables_; }
  /// dim dof(): joint names of the chain variables.
  const std::vector<std::string>& jointNames() const { return joint_names_; }
  const Eigen::VectorXd& lowerLimits() const { return lower_; }  ///< dim dof()
  const Eigen::VectorXd& upperLimits() const { return upper_; }  ///< dim dof()

  /// Chain variables (dim dof()) taken from a full configuration (dim model.nq).
  Eigen::VectorXd gather(const Eigen::Ref<const Eigen::VectorXd>& q_model) const;
  /// Write chain variables (dim dof()) into a full configuration (dim model.nq).
  void scatter(const Eigen::Ref<const Eigen::VectorXd>& q_chain, Eigen::VectorXd& q_model) const;

 private:
  std::string root_name_, tip_name_;
  std::vector<ChainElement> elements_;
  Transform tip_fixed_;
  std::vector<int> variables_;
  std::vector<std::string> joint_names_;
  Eigen::VectorXd lower_, upper_;
};

/// Buffers for one chain; one per thread.
struct ChainData {
  explicit ChainData(const Chain& chain);
  std::vector<Transform> element_poses;  ///< pose after each element's motion, in root frame
  Transform tip_pose;                    ///< tip in the root frame
  Matrix6Xd jacobian;                    ///< 6 x dof, root axes, reference point at the tip
};

/// Pose of the tip in the root frame for chain variables q (dim chain.dof()). No allocation.
const Transform& chainForwardKinematics(const Chain& chain, ChainData& data,
                                        const Eigen::Ref<const Eigen::VectorXd>& q);

/// Jacobian of the tip relative to the root (after chainForwardKinematics), root axes,
/// reference point at the tip; fills and returns data.jacobian.
const Matrix6Xd& chainJacobian(const Chain& chain, ChainData& data);

}  // namespace mobimo::core
