// Plausibility of a motion-capture frame (see frame_check.hpp).
#include <mobimo/imitation/frame_check.hpp>

#include <cmath>
#include <iomanip>
#include <sstream>

namespace mobimo::imitation {

std::optional<std::string> implausibleValue(const MocapFrame& frame) {
  const auto coordinateOk = [](const Eigen::Vector3d& p) {
    return p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxMocapCoordinate;
  };
  const auto show = [](double value) {
    std::ostringstream text;
    text << std::setprecision(3) << value;
    return text.str();
  };
  const auto worst = [](const Eigen::Vector3d& p) {
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(p[k])) return p[k];
    Eigen::Index at = 0;
    p.cwiseAbs().maxCoeff(&at);
    return p[at];
  };
  for (std::size_t s = 0; s < frame.segments.size(); ++s) {
    const SegmentPose& pose = frame.segments[s];
    if (!coordinateOk(pose.position))
      return "segment " + std::to_string(s + 1) + " position " + show(worst(pose.position)) +
             " m (at most " + show(kMaxMocapCoordinate) + " m)";
    const double norm = pose.orientation.coeffs().norm();
    if (!(std::abs(norm - 1.0) <= 1e-3))
      return "segment " + std::to_string(s + 1) + " orientation of norm " + show(norm) +
             " (not a unit quaternion)";
  }
  for (std::size_t j = 0; j < frame.joint_angles.size(); ++j)
    if (!(std::abs(frame.joint_angles[j]) <= kMaxMocapJointAngle))
      return "joint angle " + std::to_string(j + 1) + " of " + show(frame.joint_angles[j]) +
             " rad (at most " + show(kMaxMocapJointAngle) + " rad)";
  if (frame.center_of_mass && !coordinateOk(*frame.center_of_mass))
    return "centre of mass " + show(worst(*frame.center_of_mass)) + " m (at most " +
           show(kMaxMocapCoordinate) + " m)";
  return std::nullopt;
}

}  // namespace mobimo::imitation
