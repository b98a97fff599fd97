// Stage 5, stabilization on the NAO: the two Stabilizer implementations (the seed's offset
// control of Figs. 2.4/2.5, capture-point stepping) against closed forms and physical
// expectations, and the feet placed for a target offset, checked by FK from scratch.
#include <mobimo/core/kinematics.hpp>
#include <mobimo/imitation/foot_placement.hpp>
#include <mobimo/imitation/verification.hpp>

#include <gtest/gtest.h>

#include <string>

#include "nao_test_robot.hpp"

namespace im = mobimo::imitation;
namespace core = mobimo::core;

namespace {

constexpr double kDt = 1.0 / 30.0;

// The NAO's limbs in the config's stance, and the stabilization state of a start there.
struct Stance {
  im::RobotLimbs limbs{im::test::naoTestRobot().model, im::test::naoTestRobot().semantic,
                       im::test::naoTestRobot().config};
  im::StabilizationState state;
  std::array<Eigen::Vector3d, im::kLimbCount> tips;
  Stance() {
    limbs.q() = limbs.configStance();
    limbs.forward();
    state.robot_offset =
        im::comOffset(limbs.centerOfMass(), limbs.soleCentre(0), limbs.soleCentre(1));
    state.last_sole_centre = {limbs.soleCentre(0), limbs.soleCentre(1)};
    state.sole_difference = state.last_sole_centre[1] - state.last_sole_centre[0];
    state.sole_difference.z() = 0.0;
    for (std::size_t l = 0; l < im::kLimbCount; ++l) tips[l] = limbs.tipPose(l).translation;
  }
  im::StabilizerInput input(im::SupportMode human, double human_offset) const {
    return {human, human_offset, kDt, &tips, &tips};
  }
};

// Eq. 2.11 from a fresh FK of q (not the stabilization's bookkeeping).
double offsetByFk(const im::RobotLimbs& limbs) {
  const core::Model& model = limbs.model();
  core::Data data(model);
  core::forwardKinematics(model, data, limbs.q());
  std::array<Eigen::Vector3d, 2> centre;
  for (int s = 0; s < 2; ++s) {
    const core::Sole& sole = limbs.soles()[static_cast<std::size_t>(s)];
    centre[static_cast<std::size_t>(s)] =
        core::framePose(model, data, sole.frame) * limbs.soleCentreLocal(s);
  }
  return im::comOffset(core::centerOfMass(model, data), centre[0], centre[1]);
}

}  // namespace

TEST(Stabilizers, TheParamsPickTheImplementationAndBadValuesAreErrors) {
  im::StabilizationParams params;
  EXPECT_EQ(std::string(im::makeStabilizer(params, {})->name()), "capture_point");
  params.dynamic_stepping = false;
  EXPECT_EQ(std::string(im::makeStabilizer(params, {})->name()), "frame_by_frame");
  EXPECT_FALSE(im::makeStabilizer(params, {})->plantsFeet());
  params.upright_trunk = true;
  EXPECT_TRUE(im::makeStabilizer(params, {})->plantsFeet());
  im::StabilizationParams bad;
  bad.capture_point_rate = 0.0;
  EXPECT_THROW(im::makeStabilizer(bad, {}), im::ImitationError);
  bad = {};
  bad.trunk_tilt_speed = -1.0;
  EXPECT_THROW(im::makeStabilizer(bad, {}), im::ImitationError);
}

TEST(Stabilizers, OffsetControlMovesAtTheFig24LimitAndEntersSingleSupportNearTheFoot) {
  Stance stance;
  im::StabilizationParams params;
  params.dynamic_stepping = false;
  im::OffsetControlStabilizer control(params, {});
  stance.state.robot_offset = 0.5;
  // Fig. 2.4 at o = 0.5: the maximum velocity
  const double target = control.updateSupportAndOffset(stance.limbs, stance.state,
                                                       stance.input(im::SupportMode::Double, 0.1));
  EXPECT_NEAR(target, 0.5 - params.offset.max_velocity * kDt, 1e-12);
  // the human on the left foot: double support until the offset is within the entry offset
  double offset = 0.5;
  int frames = 0;
  stance.state.robot_support = im::SupportMode::Double;
  while (stance.state.robot_support == im::SupportMode::Double && frames < 300) {
    stance.state.robot_offset = offset;
    offset = control.updateSupportAndOffset(stance.limbs, stance.state,
                                            stance.input(im::SupportMode::Left, 0.0));
    ++frames;
  }
  EXPECT_EQ(stance.state.robot_support, im::SupportMode::Left);
  EXPECT_LE(stance.state.robot_offset, params.single_support_entry_offset);
  EXPECT_GT(frames, 5);  // 0.45 of offset at <= 1.5 /s
}

TEST(Stabilizers, CapturePointSteppingShiftsTheWeightBeforeItLiftsAFoot) {
  Stance stance;
  im::StabilizationParams params;
  im::CapturePointStabilizer stepping(params, {});
  const double start = stance.state.robot_offset;
  ASSERT_GT(start, 0.3);  // the stance's CoM is between the feet
  double previous = start;
  int frames = 0;
  while (stance.state.robot_support == im::SupportMode::Double && frames < 150) {
    const double target = stepping.updateSupportAndOffset(stance.limbs, stance.state,
                                                          stance.input(im::SupportMode::Left, 0.0));
    ++frames;
    if (stance.state.robot_support != im::SupportMode::Double) break;
    EXPECT_LE(target, previous + 1e-12) << frames;  // towards the left foot, no overshoot
    EXPECT_GE(target, 0.0);
    stance.state.robot_offset = previous = target;  // the feet placed perfectly
  }
  EXPECT_GT(frames, 1);  // not on the first frame: the CoM is not over the left sole
  EXPECT_EQ(stance.state.robot_support, im::SupportMode::Left) << frames << " frames";
  // over the stance sole: within its half width (less the margin) of the left sole centre
  const core::Sole& left = stance.limbs.soles()[0];
  const double half_width = 0.5 * (left.max_y - left.min_y);
  EXPECT_LE(previous * stance.state.sole_difference.norm(), half_width);
}

TEST(Stabilizers, FeetArePlacedForTheTargetOffset) {
  for (const bool planted : {false, true}) {
    Stance stance;
    im::StabilizationParams params;
    im::StabilizerCoupling coupling;
    for (std::size_t l = 0; l < im::kLimbCount; ++l) coupling.maximum_reach[l] = 0.3;
    const im::FootPlacement feet(params, coupling);
    im::FrameResult result;
    const Eigen::Vector3d difference = stance.state.sole_difference;
    feet.place(stance.limbs, stance.state, stance.input(im::SupportMode::Double, 0.3), 0.3, planted,
               result);
    EXPECT_NEAR(offsetByFk(stance.limbs), 0.3, 0.02) << planted;
    EXPECT_EQ(stance.state.robot_offset, 0.3);
    const im::SupportStability check = im::checkSupportStability(
        stance.limbs.model(), stance.limbs.data(), stance.limbs.soles(), im::SupportMode::Double);
    EXPECT_TRUE(check.contacts_ok) << planted;
    if (planted) {  // the feet keep their relative position in the ground plane
      const Eigen::Vector3d d = stance.limbs.soleCentre(1) - stance.limbs.soleCentre(0);
      EXPECT_NEAR((d - difference).head<2>().norm(), 0.0, 2e-3);
    }
  }
}
