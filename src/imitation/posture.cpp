#include <mobimo/imitation/posture.hpp>

#include <cmath>
#include <string>

namespace mobimo::imitation {
namespace {

// Fallback CoM weights per BodyPart when the source gives no centre of mass (a coarse segment
// mass distribution lumped on the body points; they sum to 1).
constexpr std::array<double, kBodyPartCount> kComWeights = {
    0.40,        // pelvis
    0.10,        // head
    0.10, 0.10,  // shoulders
    0.03, 0.03,  // hands
    0.07, 0.07,  // hips
    0.05, 0.05,  // feet
};

bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

Eigen::Matrix3d axesFromYZ(const Eigen::Vector3d& y_raw, const Eigen::Vector3d& z_raw) {
  const Eigen::Vector3d y = y_raw.normalized();
  const Eigen::Vector3d z = (z_raw - z_raw.dot(y) * y).normalized();
  Eigen::Matrix3d axes;
  axes.col(0) = y.cross(z);
  axes.col(1) = y;
  axes.col(2) = z;
  return axes;
}

}  // namespace

const char* supportModeName(SupportMode mode) {
  switch (mode) {
    case SupportMode::Double:
      return "double";
    case SupportMode::Left:
      return "left";
    case SupportMode::Right:
      return "right";
  }
  return "?";
}

PostureExtractor::PostureExtractor(const MocapMetadata& metadata, bool with_legs)
    : source_(metadata.source), parts_(metadata.body_parts), with_legs_(with_legs) {
  for (size_t p = 0; p < kBodyPartCount; ++p) {
    const auto part = static_cast<BodyPart>(p);
    const bool leg_part = part == BodyPart::LeftHip || part == BodyPart::RightHip ||
                          part == BodyPart::LeftFoot || part == BodyPart::RightFoot;
    if (part == BodyPart::Head) continue;  // only used for the fallback CoM
    if (leg_part && !with_legs_) continue;
    if (parts_[p] < 0 || static_cast<size_t>(parts_[p]) >= metadata.segment_names.size())
      throw ImitationError(source_ + ": skeleton has no '" + std::string(bodyPartName(part)) +
                           "' (give a mapping that names it)");
  }
}

const Eigen::Vector3d& PostureExtractor::point(const MocapFrame& frame, BodyPart part) const {
  return frame.segments[static_cast<size_t>(parts_[static_cast<size_t>(part)])].position;
}

void PostureExtractor::check(const MocapFrame& frame) const {
  for (size_t p = 0; p < kBodyPartCount; ++p) {
    const int s = parts_[p];
    if (s < 0) continue;
    if (static_cast<size_t>(s) >= frame.segments.size())
      throw ImitationError(source_ + ": frame " + std::to_string(frame.index) + " has " +
                           std::to_string(frame.segments.size()) + " segments, expected at least " +
                           std::to_string(s + 1));
    const SegmentPose& pose = frame.segments[static_cast<size_t>(s)];
    if (!finite(pose.position) || !pose.orientation.coeffs().allFinite())
      throw ImitationError(source_ + ": frame " + std::to_string(frame.index) + ": segment " +
                           std::to_string(s) + " (" +
                           std::string(bodyPartName(static_cast<BodyPart>(p))) +
                           ") is not finite (NaN or inf)");
  }
  if (frame.center_of_mass && !finite(*frame.center_of_mass))
    throw ImitationError(source_ + ": frame " + std::to_string(frame.index) +
                         ": centre of mass is not finite");
}

Eigen::Matrix3d PostureExtractor::chestAxes(const MocapFrame& frame) const {
  const Eigen::Vector3d& ls = point(frame, BodyPart::LeftShoulder);
  const Eigen::Vector3d& rs = point(frame, BodyPart::RightShoulder);
  const Eigen::Vector3d up = 0.5 * (ls + rs) - point(frame, BodyPart::Pelvis);
  return axesFromYZ(ls - rs, up);
}

Eigen::Matrix3d PostureExtractor::pelvisAxes(const MocapFrame& frame) const {
  const Eigen::Quaterniond& q =
      frame.segments[static_cast<size_t>(parts_[static_cast<size_t>(BodyPart::Pelvis)])]
          .orientation;
  return (q.normalized() * reference_pelvis_.conjugate()).toRotationMatrix() * reference_heading_;
}

void PostureExtractor::setReference(const MocapFrame& reference) {
  check(reference);
  const Eigen::Vector3d shoulders =
      point(reference, BodyPart::LeftShoulder) - point(reference, BodyPart::RightShoulder);
  if (shoulders.norm() < 1e-3)
    throw ImitationError(source_ + ": reference posture has coincident shoulders");
  reference_pelvis_ =
      reference.segments[static_cast<size_t>(parts_[static_cast<size_t>(BodyPart::Pelvis)])]
          .orientation.normalized();
  if (with_legs_) {
    Eigen::Vector3d hips =
        point(reference, BodyPart::LeftHip) - point(reference, BodyPart::RightHip);
    hips.z() = 0.0;
    if (hips.norm() < 1e-3)
      throw ImitationError(source_ + ": reference posture has coincident hips");
    reference_heading_ = axesFromYZ(hips, Eigen::Vector3d::UnitZ());
  } else {
    Eigen::Vector3d s = shoulders;
    s.z() = 0.0;
    reference_heading_ = axesFromYZ(s, Eigen::Vector3d::UnitZ());
  }
  has_reference_ = true;
  extract(reference, reference_posture_);
  for (size_t l = 0; l < kLimbCount; ++l) lengths_[l] = reference_posture_.end_effectors[l].norm();
  for (size_t l = 0; l < kLimbCount; ++l) {
    if (isLeg(static_cast<Limb>(l)) && !with_legs_) continue;
    if (lengths_[l] < 1e-3)
      throw ImitationError(source_ + ": reference posture has a zero-length " +
                           limbName(static_cast<Limb>(l)));
  }
}

void PostureExtractor::extract(const MocapFrame& frame, HumanPosture& posture) const {
  if (!has_reference_) throw ImitationError(source_ + ": posture extraction needs a reference");
  check(frame);
  const Eigen::Matrix3d chest = chestAxes(frame);
  posture.end_effectors[0] =
      chest.transpose() * (point(frame, BodyPart::LeftHand) - point(frame, BodyPart::LeftShoulder));
  posture.end_effectors[1] = chest.transpose() * (point(frame, BodyPart::RightHand) -
                                                  point(frame, BodyPart::RightShoulder));
  if (with_legs_) {
    const Eigen::Matrix3d pelvis = pelvisAxes(frame);
    posture.left_foot = point(frame, BodyPart::LeftFoot);
    posture.right_foot = point(frame, BodyPart::RightFoot);
    posture.end_effectors[2] =
        pelvis.transpose() * (posture.left_foot - point(frame, BodyPart::LeftHip));
    posture.end_effectors[3] =
        pelvis.transpose() * (posture.right_foot - point(frame, BodyPart::RightHip));
  } else {
    posture.end_effectors[2].setZero();
    posture.end_effectors[3].setZero();
    posture.left_foot = posture.right_foot = point(frame, BodyPart::Pelvis);
  }
  if (frame.center_of_mass) {
    posture.com = *frame.center_of_mass;
  } else {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double weight = 0.0;
    for (size_t p = 0; p < kBodyPartCount; ++p) {
      if (parts_[p] < 0) continue;
      sum += kComWeights[p] * frame.segments[static_cast<size_t>(parts_[p])].position;
      weight += kComWeights[p];
    }
    posture.com = sum / weight;
  }
  posture.contacts = frame.foot_contacts;
}

SupportMode SupportDetector::update(const HumanPosture& posture) {
  if (params_.use_foot_contacts && posture.contacts) {
    const bool left = posture.contacts->left();
    const bool right = posture.contacts->right();
    if (left && right)
      mode_ = SupportMode::Double;
    else if (left)
      mode_ = SupportMode::Left;
    else if (right)
      mode_ = SupportMode::Right;
    return mode_;  // no contact at all (a jump): keep the last mode
  }
  // > 0: the left ankle is higher than in the reference, i.e. standing on the right foot
  const double d = posture.left_foot.z() - posture.right_foot.z() - reference_difference_;
  switch (mode_) {
    case SupportMode::Double:
      if (d > params_.enter_height)
        mode_ = SupportMode::Right;
      else if (-d > params_.enter_height)
        mode_ = SupportMode::Left;
      break;
    case SupportMode::Right:
      if (-d > params_.enter_height)
        mode_ = SupportMode::Left;
      else if (d < params_.exit_height)
        mode_ = SupportMode::Double;
      break;
    case SupportMode::Left:
      if (d > params_.enter_height)
        mode_ = SupportMode::Right;
      else if (-d < params_.exit_height)
        mode_ = SupportMode::Double;
      break;
  }
  return mode_;
}

}  // namespace mobimo::imitation
