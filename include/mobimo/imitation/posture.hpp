#pragma once
// Human posture model of the seed's section 2.2: per frame the hand and foot positions relative
// to the shoulder / hip frames (Eq. 2.2), the centre of mass and the support mode.
//
// Frames (any skeleton, from the BodyPart points of the common MocapFrame):
//  - shoulder frame: origin at the shoulder point, axes of the chest: y from the right to the
//    left shoulder, z towards the shoulders from the pelvis (orthogonalized), x = y x z (forward);
//  - hip frame: origin at the hip point, axes of the pelvis segment: its rotation since the
//    reference posture applied to the reference heading frame (y from right to left hip, z up).
// CoM: the frame's centre_of_mass when present (MVN), else a fixed-weight average of the body
// points. Support mode: MVN footContacts when present, else the foot height difference with
// hysteresis.
#include <mobimo/imitation/imitation_config.hpp>
#include <mobimo/imitation/mocap_frame.hpp>

#include <array>

namespace mobimo::imitation {

/// Support mode of the human (H_D, H_L, H_R of Fig. 2.5) and of the robot.
enum class SupportMode { Double, Left, Right };
/// "double", "left", "right".
const char* supportModeName(SupportMode mode);

struct HumanPosture {
  /// Eq. 2.2 by Limb: hand (foot) position relative to the shoulder (hip) frame [m], frame axes.
  std::array<Eigen::Vector3d, kLimbCount> end_effectors;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();         ///< CoM [m], world
  Eigen::Vector3d left_foot = Eigen::Vector3d::Zero();   ///< ankle [m], world
  Eigen::Vector3d right_foot = Eigen::Vector3d::Zero();  ///< ankle [m], world
  std::optional<FootContacts> contacts;                  ///< MVN footContacts when present
};

/// Extracts postures from frames of one source. The reference posture (T-pose) fixes the
/// heading of the hip frame and the limb lengths.
class PostureExtractor {
 public:
  /// Checks that the source names every body part needed (the legs only when `with_legs`);
  /// throws ImitationError naming the source and the missing part.
  explicit PostureExtractor(const MocapMetadata& metadata, bool with_legs = true);

  /// Sets the reference posture; throws ImitationError on an unusable frame (NaN, degenerate).
  void setReference(const MocapFrame& reference);
  bool hasReference() const { return has_reference_; }
  /// Posture of `frame`; throws ImitationError naming the frame index on NaN or missing data.
  void extract(const MocapFrame& frame, HumanPosture& posture) const;
  /// Posture of the reference frame.
  const HumanPosture& reference() const { return reference_posture_; }
  /// Limb lengths of the reference posture [m], by Limb: |hand - shoulder|, |foot - hip|.
  const std::array<double, kLimbCount>& limbLengths() const { return lengths_; }

 private:
  const Eigen::Vector3d& point(const MocapFrame& frame, BodyPart part) const;
  void check(const MocapFrame& frame) const;
  Eigen::Matrix3d chestAxes(const MocapFrame& frame) const;
  Eigen::Matrix3d pelvisAxes(const MocapFrame& frame) const;

  std::string source_;
  std::array<int, kBodyPartCount> parts_{};
  bool with_legs_ = true;
  bool has_reference_ = false;
  Eigen::Quaterniond reference_pelvis_ = Eigen::Quaterniond::Identity();
  Eigen::Matrix3d reference_heading_ = Eigen::Matrix3d::Identity();
  HumanPosture reference_posture_;
  std::array<double, kLimbCount> lengths_{};
};

/// Human support mode from foot heights with hysteresis: single support starts when one ankle is
/// `enter_height` above the other (relative to their difference in the reference posture) and
/// ends when the difference falls below `exit_height`. MVN footContacts win when present.
struct SupportDetectorParams {
  double enter_height = 0.05;  ///< [m]
  double exit_height = 0.025;  ///< [m]
  bool use_foot_contacts = true;
};

class SupportDetector {
 public:
  explicit SupportDetector(SupportDetectorParams params = {}) : params_(params) {}
  /// Height of the left ankle minus the right one in the reference posture [m].
  void setReferenceDifference(double left_minus_right) { reference_difference_ = left_minus_right; }
  SupportMode update(const HumanPosture& posture);
  SupportMode mode() const { return mode_; }
  void reset() { mode_ = SupportMode::Double; }

 private:
  SupportDetectorParams params_;
  double reference_difference_ = 0.0;
  SupportMode mode_ = SupportMode::Double;
};

}  // namespace mobimo::imitation
