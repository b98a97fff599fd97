// Stage 2, mapping and the reachable shells on the NAO: the reference posture maps onto the
// robot's reference tips (Eq. 2.6 at p_H = p_ref,H), a target far outside is clamped onto the
// shell's outer sphere about the limb's base (the legs a margin inside), and the distance
// outside is reported.
#include <mobimo/imitation/mapping_stage.hpp>
#include <mobimo/imitation/posture_stage.hpp>

#include <gtest/gtest.h>

#include "nao_test_robot.hpp"
#include "one_leg_balance.hpp"

namespace im = mobimo::imitation;

namespace {

struct Calibrated {
  im::RobotLimbs limbs;
  im::MappingStage mapping;
  im::PostureStage posture;
  Calibrated(const im::MappingParams& params, const im::MocapRecording& recording)
      : limbs(im::test::naoTestRobot().model, im::test::naoTestRobot().semantic,
              im::test::naoTestRobot().config),
        mapping(limbs, params) {
    posture.start(recording.metadata, *recording.metadata.reference());
    mapping.calibrate(limbs, posture.extractor(), false);
  }
};

}  // namespace

TEST(MappingStage, ReferencePostureMapsOntoTheRobotReferenceInsideTheShell) {
  const im::MocapRecording recording = im::test::oneLegBalance(30);
  Calibrated c({}, recording);
  im::MappedTargets out;
  c.mapping.map(c.limbs, c.posture.extractor().reference(), out);
  for (std::size_t l = 0; l < im::kLimbCount; ++l) {
    const Eigen::Vector3d tip = c.limbs.tipPose(l).translation;  // robot reference (forward done)
    EXPECT_NEAR((out.mapped[l] - tip).norm(), 0.0, 1e-9) << l;
    EXPECT_NEAR((out.reachable[l] - out.mapped[l]).norm(), 0.0, 1e-9) << l;
    EXPECT_EQ(out.unreachable[l], 0.0) << l;
  }
}

TEST(MappingStage, FarTargetsAreClampedOntoTheOuterSphere) {
  const im::MocapRecording recording = im::test::oneLegBalance(30);
  im::MappingParams params;
  Calibrated c(params, recording);
  im::HumanPosture far = c.posture.extractor().reference();
  for (auto& p : far.end_effectors) p *= 4.0;  // every limb four times as long
  im::MappedTargets out;
  c.mapping.map(c.limbs, far, out);
  for (std::size_t l = 0; l < im::kLimbCount; ++l) {
    const Eigen::Vector3d base = c.limbs.basePoint(l);
    const double r = (out.mapped[l] - base).norm();
    const double r_max = c.mapping.maximumReach()[l];
    ASSERT_GT(r, r_max) << l;
    const double margin = im::isLeg(static_cast<im::Limb>(l)) ? params.leg_reach_margin : 0.0;
    EXPECT_NEAR((out.reachable[l] - base).norm(), r_max - margin, 1e-9) << l;
    // on the ray from the base through the mapped target
    EXPECT_NEAR((out.reachable[l] - base).normalized().dot((out.mapped[l] - base).normalized()),
                1.0, 1e-12)
        << l;
    EXPECT_NEAR(out.unreachable[l], r - r_max, 1e-12) << l;
  }
  EXPECT_EQ(&c.mapping.ikTargets(out), &out.reachable);
  im::MappingParams faithful;
  faithful.clamp_to_workspace = false;
  Calibrated f(faithful, recording);
  EXPECT_EQ(&f.mapping.ikTargets(out), &out.mapped);
}
