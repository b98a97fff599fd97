#pragma once
// Human to humanoid posture mapping (seed section 2.3, Eqs. 2.3-2.6).
//
// With the human and the robot in the reference posture (T-pose), each limb c gets the ratio
// m_c = l_R / l_H of the robot and human limb lengths (Eq. 2.5). A human posture then maps to
// robot end-effector targets p_R = p_ref,R + m_c (p_H - p_ref,H) (Eqs. 2.3, 2.4, 2.6), in the
// robot chain root frame (the trunk), whose axes correspond to the human shoulder / hip frames
// (x forward, y left, z up).
#include <mobimo/imitation/posture.hpp>

#include <array>

namespace mobimo::imitation {

struct MappingCalibration {
  std::array<Eigen::Vector3d, kLimbCount> human_reference;  ///< p_ref,H by Limb [m], Eq. 2.2
  std::array<Eigen::Vector3d, kLimbCount> robot_reference;  ///< robot tips in the T-pose [m], root
  std::array<double, kLimbCount> ratio{};                   ///< m_c of Eq. 2.5 (0 = limb frozen)
};

/// Calibration from the human reference posture and limb lengths (dim kLimbCount, [m]) and the
/// robot reference tips (chain root frame) and limb lengths. Limbs with `frozen[c]` get m_c = 0
/// (e.g. the legs of an upper-body recording). Throws ImitationError on a non-positive length.
MappingCalibration calibrateMapping(const HumanPosture& human_reference,
                                    const std::array<double, kLimbCount>& human_lengths,
                                    const std::array<Eigen::Vector3d, kLimbCount>& robot_reference,
                                    const std::array<double, kLimbCount>& robot_lengths,
                                    const std::array<bool, kLimbCount>& frozen = {});

/// Robot end-effector targets (chain root frame [m], by Limb) for a human posture (Eq. 2.6).
void mapPosture(const MappingCalibration& calibration, const HumanPosture& human,
                std::array<Eigen::Vector3d, kLimbCount>& targets);

}  // namespace mobimo::imitation
