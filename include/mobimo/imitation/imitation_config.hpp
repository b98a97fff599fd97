#pragma once
// What the imitation pipeline needs to know about a robot beyond its URDF: which chains are the
// arms and legs, which joints to lock on them, which frames are the soles, and the robot's
// reference (T-pose) and default stance. Read from a small YAML file (config/robots/*.yaml), so
// nothing robot-specific lives in the code.
//
//   robot: nao
//   soles: [l_sole, r_sole]          # left, right; rectangles come from the SRDF
//   left_arm:
//     root: torso                    # chain root: the trunk, shared by all four limbs
//     tip: l_gripper                 # end-effector frame (IK tip)
//     locked: [LHand]                # joints frozen at zero (grippers, shared mimic joints)
//     base: LShoulder                # link whose origin is the shoulder (Eq. 2.2)
//     end: l_wrist                   # link whose origin ends the limb for its length (Eq. 2.5)
//   ...
//   reference: {LShoulderRoll: 1.25, RShoulderRoll: -1.25, ...}   # T-pose [rad], others 0
//   stance: {LHipPitch: -0.35, ...}                                # safe stance [rad]
#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mobimo::imitation {

/// Bad robot config or a frame the pipeline cannot use; the message names the input.
class ImitationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The four kinematic chains of Eq. 2.2, in this order everywhere (arrays of dim kLimbCount).
enum class Limb : std::size_t { LeftArm, RightArm, LeftLeg, RightLeg };
inline constexpr std::size_t kLimbCount = 4;
/// "left_arm", "right_arm", "left_leg", "right_leg" (the config keys).
const char* limbName(Limb limb);
inline bool isLeg(Limb limb) {
  return limb == Limb::LeftLeg || limb == Limb::RightLeg;
}

struct LimbConfig {
  std::string root;                 ///< chain root frame (the trunk)
  std::string tip;                  ///< end-effector frame (hand / sole)
  std::vector<std::string> locked;  ///< URDF joints frozen at zero on this chain
  std::string base;                 ///< link whose origin is the shoulder / hip point
  std::string end;                  ///< link whose origin ends the limb (length); "" = tip
};

using JointValues = std::vector<std::pair<std::string, double>>;  ///< URDF joint -> [rad or m]

struct RobotImitationConfig {
  std::string robot;                         ///< name, for messages
  std::string source;                        ///< file the config came from
  std::array<LimbConfig, kLimbCount> limbs;  ///< by Limb
  std::array<std::string, 2> soles;          ///< left, right sole frames (SRDF rectangles)
  JointValues reference;                     ///< robot T-pose; joints not listed are 0
  JointValues stance;                        ///< default double-support stance; others 0
};

/// Parses a config file; throws ImitationError naming file and line.
RobotImitationConfig loadRobotImitationConfig(const std::string& path);
/// Parses config text; `source` names it in errors.
RobotImitationConfig parseRobotImitationConfig(const std::string& text, const std::string& source);
/// The config beside a robot's URDF: <urdf dir>/../config/robots/<urdf stem>_imitation.yaml.
std::string defaultImitationConfigFor(const std::string& urdf_path);
/// Every joint the config's chains lock (grippers, shared mimic joints).
std::vector<std::string> lockedJoints(const RobotImitationConfig& config);

}  // namespace mobimo::imitation
