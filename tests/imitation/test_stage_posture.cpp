// Stage 1, posture extraction: the human support mode and CoM offset of the synthetic one-leg
// balance follow from its geometry and the detector's thresholds (enter 5 cm, exit 2.5 cm); a
// bad frame throws before any state changes.
#include <mobimo/imitation/posture_stage.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "one_leg_balance.hpp"

namespace im = mobimo::imitation;

namespace {

std::vector<im::HumanState> run(const im::MocapRecording& recording, int skip = -1) {
  im::PostureStage stage;
  stage.start(recording.metadata, *recording.metadata.reference());
  im::HumanPosture posture;
  std::vector<im::HumanState> out;
  for (int k = 0; k < static_cast<int>(recording.frames.size()); ++k) {
    if (k == skip) {
      im::MocapFrame bad = recording.frames[static_cast<std::size_t>(k)];
      bad.segments[0].position.x() = std::numeric_limits<double>::quiet_NaN();
      EXPECT_THROW(stage.process(bad, posture, 0.5), im::ImitationError);
    }
    out.push_back(stage.process(recording.frames[static_cast<std::size_t>(k)], posture, 0.5));
  }
  return out;
}

}  // namespace

TEST(PostureStage, OneLegBalanceSupportFollowsTheFootHeights) {
  constexpr int kHold = 30;
  const im::MocapRecording recording = im::test::oneLegBalance(kHold);
  const std::vector<im::HumanState> human = run(recording);
  // the right foot rises by 1.5 cm per frame from frame 40: 6 cm (> 5) at frame 43; it comes
  // down by 1.5 cm per frame from 50 + hold: 1.5 cm (< 2.5) at frame 50 + hold + 8
  const int first_left = 43, first_double = 50 + kHold + 8;
  for (int k = 0; k < static_cast<int>(human.size()); ++k) {
    const im::SupportMode expected =
        k >= first_left && k < first_double ? im::SupportMode::Left : im::SupportMode::Double;
    EXPECT_EQ(human[static_cast<std::size_t>(k)].support, expected) << "frame " << k;
  }
  // Eq. 2.11: the CoM over the pelvis, feet at y = +-0.09: offset (0.09 - y) / 0.18
  EXPECT_NEAR(human[0].offset, 0.5, 1e-12);
  EXPECT_NEAR(human[39].offset, 0.0, 1e-12);
}

TEST(PostureStage, BadFrameThrowsAndLeavesTheDetectorAlone) {
  const im::MocapRecording recording = im::test::oneLegBalance(30);
  const std::vector<im::HumanState> clean = run(recording);
  const std::vector<im::HumanState> with_bad = run(recording, 45);  // inside the single support
  ASSERT_EQ(clean.size(), with_bad.size());
  for (std::size_t k = 0; k < clean.size(); ++k) {
    EXPECT_EQ(clean[k].support, with_bad[k].support) << k;
    EXPECT_EQ(clean[k].offset, with_bad[k].offset) << k;
  }
}

TEST(PostureStage, UpperBodySourcesStayInDoubleSupportAtTheStanceOffset) {
  im::MocapRecording recording = im::test::oneLegBalance(30);
  recording.metadata.configuration = "UpperBody";
  im::PostureStage stage;
  stage.start(recording.metadata, *recording.metadata.reference());
  EXPECT_TRUE(stage.upperBodyOnly());
  im::HumanPosture posture;
  for (const im::MocapFrame& frame : recording.frames) {
    const im::HumanState human = stage.process(frame, posture, 0.42);
    EXPECT_EQ(human.support, im::SupportMode::Double);
    EXPECT_EQ(human.offset, 0.42);
  }
}
