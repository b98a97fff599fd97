#pragma once
// Model: the immutable kinematic and inertial description of a robot, built from any URDF.
//
// Fixed joints are folded: every URDF link becomes a `Frame` rigidly attached to a `Body`, and
// each body is moved by exactly one revolute, continuous or prismatic joint. A body's frame is its
// joint frame turned so that the joint axis is +z (the FK step is then a cheap Rz or Tz); frames
// carry the URDF link frames exactly. Mimic joints share the variable of the joint they mimic.
#include <mobimo/core/se3.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mobimo::core {

enum class JointType { Revolute, Prismatic };

/// One moving joint and the rigid links folded onto it.
struct Body {
  std::string joint_name;  ///< URDF joint that moves this body; "" for the root body
  int parent = -1;         ///< parent body index; -1 for the root body (index 0)
  JointType type = JointType::Revolute;
  Transform placement;  ///< joint frame (axis = +z) in the parent body frame, joint value 0
  RotationShortcut placement_shortcut;  ///< fast form of placement.rotation
  int variable = -1;        ///< index into q of the variable driving this body; -1 for the root
  double multiplier = 1.0;  ///< joint value = multiplier * q[variable] + offset (mimic joints)
  double offset = 0.0;
  double mass = 0.0;                                  ///< [kg], links folded onto this body
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< [m], in the body frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< [kg m^2] about com, body axes
};

/// A named frame (every URDF link) rigidly attached to a body.
struct Frame {
  std::string name;
  int body = 0;
  Transform placement;       ///< frame in its body's frame
  std::string parent_joint;  ///< URDF joint whose child this link is; "" for the root link
};

/// The robot. Build with `buildModelFromUrdfFile`; treat as read-only afterwards.
struct Model {
  std::string name;
  int nq = 0;                               ///< number of independent joint variables
  std::vector<std::string> variable_names;  ///< dim nq: URDF name of the joint owning q[i]
  Eigen::VectorXd lower_limits;             ///< dim nq [rad or m]; -inf for continuous joints
  Eigen::VectorXd upper_limits;             ///< dim nq [rad or m]; +inf for continuous joints
  Eigen::VectorXd velocity_limits;          ///< dim nq [rad/s or m/s]; 0 when the URDF has none
  Eigen::VectorXd effort_limits;            ///< dim nq [N m or N]
  std::vector<JointType> variable_types;    ///< dim nq
  std::vector<Body> bodies;                 ///< parents before children; bodies[0] is the root
  std::vector<Frame> frames;                ///< one per URDF link, URDF order
  std::vector<std::string> mimic_joints;    ///< URDF joints that follow another joint
  double total_mass = 0.0;                  ///< [kg]

  /// Frame index by link name, or nullopt.
  std::optional<int> findFrame(std::string_view link) const;
  /// Frame index by link name; throws std::invalid_argument naming the link.
  int frameIndex(std::string_view link) const;
  /// Variable index by joint name (a mimic joint gives its master's variable), or nullopt.
  std::optional<int> findVariable(std::string_view joint) const;
  /// Variable index by joint name; throws std::invalid_argument naming the joint.
  int variableIndex(std::string_view joint) const;
  /// True when body `ancestor` is `body` or lies on its path to the root.
  bool isAncestor(int ancestor, int body) const;
  /// Joint positions at the middle of each limited range, 0 for continuous joints; dim nq.
  Eigen::VectorXd neutralConfiguration() const;
  /// Clamp q (dim nq) into the joint limits.
  Eigen::VectorXd clampToLimits(const Eigen::VectorXd& q) const;
};

/// Parse a URDF file. Throws ModelError (message names the file and the problem).
Model buildModelFromUrdfFile(const std::string& path);
/// Parse URDF text; `source` names it in error messages.
Model buildModelFromUrdfString(const std::string& xml, const std::string& source = "<string>");

/// Bad robot description (missing file, malformed XML, unsupported joint, broken mimic, ...).
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace mobimo::core
