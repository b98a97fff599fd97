#include <mobimo/imitation/mapping.hpp>

#include <cmath>
#include <string>

namespace mobimo::imitation {

MappingCalibration calibrateMapping(const HumanPosture& human_reference,
                                    const std::array<double, kLimbCount>& human_lengths,
                                    const std::array<Eigen::Vector3d, kLimbCount>& robot_reference,
                                    const std::array<double, kLimbCount>& robot_lengths,
                                    const std::array<bool, kLimbCount>& frozen) {
  MappingCalibration calibration;
  for (size_t c = 0; c < kLimbCount; ++c) {
    calibration.human_reference[c] = human_reference.end_effectors[c];
    calibration.robot_reference[c] = robot_reference[c];
    if (frozen[c]) {
      calibration.ratio[c] = 0.0;
      continue;
    }
    const double lh = human_lengths[c], lr = robot_lengths[c];
    if (!(lh > 0.0) || !(lr > 0.0) || !std::isfinite(lh) || !std::isfinite(lr))
      throw ImitationError(std::string("mapping: limb '") + limbName(static_cast<Limb>(c)) +
                           "' has a non-positive length (human " + std::to_string(lh) +
                           " m, robot " + std::to_string(lr) + " m)");
    calibration.ratio[c] = lr / lh;  // Eq. 2.5
  }
  return calibration;
}

void mapPosture(const MappingCalibration& calibration, const HumanPosture& human,
                std::array<Eigen::Vector3d, kLimbCount>& targets) {
  for (size_t c = 0; c < kLimbCount; ++c) {
    const Eigen::Vector3d delta_h = human.end_effectors[c] - calibration.human_reference[c];  // 2.3
    const Eigen::Vector3d delta_r = calibration.ratio[c] * delta_h;                           // 2.4
    targets[c] = calibration.robot_reference[c] + delta_r;                                    // 2.6
  }
}

}  // namespace mobimo::imitation
