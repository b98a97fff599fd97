#pragma once
// Stage 1 of the imitation pipeline: posture extraction (seed section 2.2). Per frame the human
// posture of Eq. 2.2 (hands and feet relative to the shoulder and hip frames, CoM), the human
// support mode (Fig. 2.5's H_D, H_L, H_R) and the human CoM offset o_CoM of Eq. 2.11.
// Upper-body recordings have no legs: the human stays in double support at the robot stance's
// offset.
#include <mobimo/imitation/mocap_frame.hpp>
#include <mobimo/imitation/posture.hpp>

#include <optional>

namespace mobimo::imitation {

struct PostureParams {
  SupportDetectorParams support;  ///< foot-height hysteresis, MVN foot contacts
};

/// What the later stages need of the human in one frame.
struct HumanState {
  SupportMode support = SupportMode::Double;
  double offset = 0.5;  ///< o_CoM of Eq. 2.11 (0 over the left foot, 1 over the right)
};

class PostureStage {
 public:
  explicit PostureStage(const PostureParams& params = {})
      : params_(params), detector_(params.support) {}

  /// Calibrates on `reference` (the source's T-pose or rest frame); resets the support detector.
  /// Throws ImitationError when the source lacks a needed body part or the reference is unusable.
  void start(const MocapMetadata& metadata, const MocapFrame& reference);
  bool started() const { return extractor_.has_value(); }
  bool upperBodyOnly() const { return upper_body_; }
  /// The human reference posture and limb lengths (after start()).
  const PostureExtractor& extractor() const { return *extractor_; }

  /// The posture of `frame` into `posture` (no other state changes: throws ImitationError on a
  /// bad frame first); then the human support and offset (`stance_offset` for upper-body
  /// sources), which advances the support detector's hysteresis.
  HumanState process(const MocapFrame& frame, HumanPosture& posture, double stance_offset);

 private:
  PostureParams params_;
  std::optional<PostureExtractor> extractor_;
  SupportDetector detector_;
  bool upper_body_ = false;
};

}  // namespace mobimo::imitation
