#include <mobimo/imitation/posture_stage.hpp>
#include <mobimo/imitation/stabilization.hpp>

#include <utility>

namespace mobimo::imitation {

void PostureStage::start(const MocapMetadata& metadata, const MocapFrame& reference) {
  upper_body_ = metadata.upperBodyOnly();
  extractor_.reset();
  PostureExtractor extractor(metadata, !upper_body_);
  extractor.setReference(reference);
  extractor_ = std::move(extractor);
  const HumanPosture& human_reference = extractor_->reference();
  detector_ = SupportDetector(params_.support);
  detector_.setReferenceDifference(human_reference.left_foot.z() - human_reference.right_foot.z());
}

HumanState PostureStage::process(const MocapFrame& frame, HumanPosture& posture,
                                 double stance_offset) {
  extractor_->extract(frame, posture);
  HumanState human;
  human.support = upper_body_ ? SupportMode::Double : detector_.update(posture);
  human.offset =
      upper_body_ ? stance_offset : comOffset(posture.com, posture.left_foot, posture.right_foot);
  return human;
}

}  // namespace mobimo::imitation
