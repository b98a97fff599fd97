#include <mobimo/imitation/head_gaze.hpp>
#include <mobimo/imitation/imitation_config.hpp>

#include <cmath>
#include <vector>

namespace mobimo::imitation {
namespace {

std::vector<int> ancestorsOf(const MocapMetadata& metadata, int segment) {
  std::vector<int> chain;
  for (int s = segment; s >= 0; s = metadata.segment_parents[static_cast<size_t>(s)])
    chain.push_back(s);
  return chain;
}

/// The deepest segment that both shoulders hang from (their own segments excluded); without a
/// hierarchy MVN's T8; else -1.
int torsoOf(const MocapMetadata& metadata) {
  const int fallback = metadata.segmentIndex("T8").value_or(-1);
  const int left = metadata.bodyPart(BodyPart::LeftShoulder);
  const int right = metadata.bodyPart(BodyPart::RightShoulder);
  if (left < 0 || right < 0 || metadata.segment_parents.size() != metadata.segment_names.size())
    return fallback;
  const std::vector<int> right_chain = ancestorsOf(metadata, right);
  for (const int s : ancestorsOf(metadata, left))
    if (s != left && s != right)
      for (const int r : right_chain)
        if (r == s) return s;
  return fallback;
}

}  // namespace

Eigen::Vector3d gazeDirection(const GazeAngles& angles) {
  return {std::cos(angles.pitch) * std::cos(angles.yaw),
          std::cos(angles.pitch) * std::sin(angles.yaw), -std::sin(angles.pitch)};
}

GazeAngles gazeAngles(const Eigen::Vector3d& direction) {
  return {std::atan2(direction.y(), direction.x()),
          std::atan2(-direction.z(), std::hypot(direction.x(), direction.y()))};
}

double gazeAngleBetween(const GazeAngles& a, const GazeAngles& b) {
  const Eigen::Vector3d u = gazeDirection(a), v = gazeDirection(b);
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

void HumanGaze::calibrate(const MocapMetadata& metadata, const MocapFrame& reference) {
  const int head = metadata.bodyPart(BodyPart::Head);
  const int left_hip = metadata.bodyPart(BodyPart::LeftHip);
  const int right_hip = metadata.bodyPart(BodyPart::RightHip);
  const int torso = torsoOf(metadata);
  if (head < 0 || left_hip < 0 || right_hip < 0 || torso < 0)
    throw ImitationError(metadata.source +
                         ": head gaze needs a head, both hips and a torso segment both "
                         "shoulders hang from");
  const auto& s = reference.segments;
  Eigen::Vector3d hips =
      s[static_cast<size_t>(left_hip)].position - s[static_cast<size_t>(right_hip)].position;
  hips.z() = 0.0;
  if (hips.norm() < 1e-6)
    throw ImitationError(metadata.source + ": head gaze: the reference hips coincide");
  const Eigen::Vector3d forward = hips.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Quaterniond& head_orientation = s[static_cast<size_t>(head)].orientation;
  const Eigen::Quaterniond& torso_orientation = s[static_cast<size_t>(torso)].orientation;
  gaze_in_head_ = head_orientation.conjugate() * forward;
  forward_in_torso_ = torso_orientation.conjugate() * forward;
  up_in_torso_ = torso_orientation.conjugate() * Eigen::Vector3d::UnitZ();
  head_ = head;
  torso_ = torso;
}

GazeAngles HumanGaze::operator()(const MocapFrame& frame) const {
  const Eigen::Quaterniond& torso = frame.segments[static_cast<size_t>(torso_)].orientation;
  const Eigen::Vector3d gaze =
      frame.segments[static_cast<size_t>(head_)].orientation * gaze_in_head_;
  const Eigen::Vector3d forward = torso * forward_in_torso_;
  const Eigen::Vector3d up = torso * up_in_torso_;
  const Eigen::Vector3d left = up.cross(forward);
  return gazeAngles({gaze.dot(forward), gaze.dot(left), gaze.dot(up)});
}

}  // namespace mobimo::imitation
