#include <mobimo/imitation/verification.hpp>

#include <mobimo/core/kinematics.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

namespace mobimo::imitation {

SupportStability checkSupportStability(const core::Model& model, const core::Data& data,
                                       const std::array<core::Sole, 2>& soles, SupportMode support,
                                       const VerificationParams& params) {
  SupportStability out;
  std::array<core::Transform, 2> pose = {core::framePose(model, data, soles[0].frame),
                                         core::framePose(model, data, soles[1].frame)};
  std::array<bool, 2> in_support = {support != SupportMode::Right, support != SupportMode::Left};
  std::array<Eigen::Vector3d, 2> centre;
  for (int s = 0; s < 2; ++s) {
    const core::Sole& sole = soles[static_cast<size_t>(s)];
    centre[static_cast<size_t>(s)] =
        pose[static_cast<size_t>(s)] *
        Eigen::Vector3d(0.5 * (sole.min_x + sole.max_x), 0.5 * (sole.min_y + sole.max_y), 0.0);
  }
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (int s = 0; s < 2; ++s)
    if (in_support[static_cast<size_t>(s)]) normal += pose[static_cast<size_t>(s)].rotation.col(2);
  normal.normalize();
  // ground plane through the lowest support sole centre
  double ground = std::numeric_limits<double>::infinity();
  for (int s = 0; s < 2; ++s)
    if (in_support[static_cast<size_t>(s)])
      ground = std::min(ground, centre[static_cast<size_t>(s)].dot(normal));
  out.contacts_ok = true;
  for (int s = 0; s < 2; ++s) {
    const auto i = static_cast<size_t>(s);
    const double height = centre[i].dot(normal) - ground;
    if (in_support[i]) {
      const double tilt = std::acos(std::clamp(pose[i].rotation.col(2).dot(normal), -1.0, 1.0));
      if (tilt > params.contact_tilt_tolerance || height > params.contact_height_tolerance)
        out.contacts_ok = false;
    } else {
      // the swing sole must not penetrate the ground (lowest corner)
      const core::Sole& sole = soles[i];
      for (const double x : {sole.min_x, sole.max_x})
        for (const double y : {sole.min_y, sole.max_y})
          if ((pose[i] * Eigen::Vector3d(x, y, 0.0)).dot(normal) - ground <
              -params.contact_height_tolerance)
            out.contacts_ok = false;
    }
  }
  // CoM and support rectangles projected along the normal onto the ground plane
  const Eigen::Vector3d e1 = normal.unitOrthogonal();
  const Eigen::Vector3d e2 = normal.cross(e1);
  std::array<Eigen::Vector2d, 8> corners;
  size_t n = 0;
  for (int s = 0; s < 2; ++s) {
    const auto i = static_cast<size_t>(s);
    if (!in_support[i]) continue;
    const core::Sole& sole = soles[i];
    for (const double x : {sole.min_x, sole.max_x})
      for (const double y : {sole.min_y, sole.max_y}) {
        const Eigen::Vector3d p = pose[i] * Eigen::Vector3d(x, y, 0.0);
        corners[n++] = Eigen::Vector2d(p.dot(e1), p.dot(e2));
      }
  }
  const core::SupportPolygon polygon =
      core::convexHull(std::span<const Eigen::Vector2d>(corners.data(), n));
  const Eigen::Vector3d com = core::centerOfMass(model, data);
  out.margin_m = core::signedDistance(polygon, Eigen::Vector2d(com.dot(e1), com.dot(e2)));
  out.stable = out.contacts_ok && out.margin_m >= params.stability_margin;
  return out;
}

}  // namespace mobimo::imitation
