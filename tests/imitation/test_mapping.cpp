// Posture extraction (Eq. 2.2) and posture mapping (Eqs. 2.3-2.6) on constructed postures with
// known answers.
#include <mobimo/imitation/mapping.hpp>

#include <gtest/gtest.h>

namespace im = mobimo::imitation;

namespace {

im::MocapMetadata metadata() {
  im::MocapMetadata m;
  m.source = "constructed";
  m.segment_names = im::mvnSegmentNames();
  im::assignMvnBodyParts(m);
  return m;
}

// An upright human at `origin`, turned by `yaw` about z, arms sideways (T-pose) unless moved.
im::MocapFrame human(const im::MocapMetadata& m, const Eigen::Vector3d& origin, double yaw,
                     const Eigen::Vector3d& left_hand_offset = Eigen::Vector3d::Zero()) {
  im::MocapFrame f;
  f.segments.resize(m.segment_names.size());
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto set = [&](const char* name, const Eigen::Vector3d& p) {
    auto& s = f.segments[static_cast<size_t>(*m.segmentIndex(name))];
    s.position = origin + r * p;
    s.orientation = Eigen::Quaterniond(r);
  };
  for (const auto& name : m.segment_names) set(name.c_str(), Eigen::Vector3d(0, 0, 1.0));
  set("Pelvis", Eigen::Vector3d(0, 0, 1.0));
  set("Head", Eigen::Vector3d(0, 0, 1.7));
  set("LeftUpperArm", Eigen::Vector3d(0, 0.2, 1.5));
  set("RightUpperArm", Eigen::Vector3d(0, -0.2, 1.5));
  set("LeftHand", Eigen::Vector3d(0, 0.8, 1.5) + left_hand_offset);
  set("RightHand", Eigen::Vector3d(0, -0.8, 1.5));
  set("LeftUpperLeg", Eigen::Vector3d(0, 0.1, 1.0));
  set("RightUpperLeg", Eigen::Vector3d(0, -0.1, 1.0));
  set("LeftFoot", Eigen::Vector3d(0, 0.1, 0.1));
  set("RightFoot", Eigen::Vector3d(0, -0.1, 0.1));
  return f;
}

}  // namespace

TEST(Posture, EndEffectorsRelativeToShoulderAndHipFrames) {
  const im::MocapMetadata m = metadata();
  im::PostureExtractor ex(m);
  ex.setReference(human(m, Eigen::Vector3d::Zero(), 0.0));
  EXPECT_NEAR((ex.reference().end_effectors[0] - Eigen::Vector3d(0, 0.6, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((ex.reference().end_effectors[3] - Eigen::Vector3d(0, 0, -0.9)).norm(), 0, 1e-12);
  EXPECT_NEAR(ex.limbLengths()[0], 0.6, 1e-12);
  EXPECT_NEAR(ex.limbLengths()[2], 0.9, 1e-12);
  // the posture does not depend on where the human stands or which way they face
  im::HumanPosture p;
  ex.extract(human(m, Eigen::Vector3d(3, -2, 0), 1.2, Eigen::Vector3d(0.1, 0, 0.2)), p);
  EXPECT_NEAR((p.end_effectors[0] - Eigen::Vector3d(0.1, 0.6, 0.2)).norm(), 0, 1e-9);
  EXPECT_NEAR((p.end_effectors[1] - Eigen::Vector3d(0, -0.6, 0)).norm(), 0, 1e-9);
  EXPECT_NEAR((p.end_effectors[2] - Eigen::Vector3d(0, 0, -0.9)).norm(), 0, 1e-9);
}

TEST(Mapping, TPoseMapsToRobotTPoseAndDeltasScaleByLimbRatio) {
  const im::MocapMetadata m = metadata();
  im::PostureExtractor ex(m);
  ex.setReference(human(m, Eigen::Vector3d::Zero(), 0.0));
  const std::array<Eigen::Vector3d, im::kLimbCount> robot_ref = {
      Eigen::Vector3d(0, 0.25, 0.1), Eigen::Vector3d(0, -0.25, 0.1), Eigen::Vector3d(0, 0.05, -0.3),
      Eigen::Vector3d(0, -0.05, -0.3)};
  const std::array<double, im::kLimbCount> robot_lengths = {0.15, 0.15, 0.2, 0.2};
  const im::MappingCalibration cal =
      im::calibrateMapping(ex.reference(), ex.limbLengths(), robot_ref, robot_lengths);
  EXPECT_NEAR(cal.ratio[0], 0.25, 1e-12);  // Eq. 2.5: 0.15 / 0.6
  EXPECT_NEAR(cal.ratio[2], 0.2 / 0.9, 1e-12);
  std::array<Eigen::Vector3d, im::kLimbCount> targets;
  im::mapPosture(cal, ex.reference(), targets);  // T-pose -> robot T-pose
  for (size_t c = 0; c < im::kLimbCount; ++c) EXPECT_EQ(targets[c], robot_ref[c]);
  im::HumanPosture p;
  ex.extract(human(m, Eigen::Vector3d(1, 1, 0), 0.3, Eigen::Vector3d(0.2, -0.1, -0.4)), p);
  im::mapPosture(cal, p, targets);  // Eqs. 2.3, 2.4, 2.6
  EXPECT_NEAR((targets[0] - (robot_ref[0] + 0.25 * Eigen::Vector3d(0.2, -0.1, -0.4))).norm(), 0,
              1e-9);
  EXPECT_NEAR((targets[1] - robot_ref[1]).norm(), 0, 1e-9);
  // frozen limbs (upper-body recordings) stay at the robot reference
  const im::MappingCalibration frozen = im::calibrateMapping(
      ex.reference(), ex.limbLengths(), robot_ref, robot_lengths, {true, false, false, false});
  im::mapPosture(frozen, p, targets);
  EXPECT_EQ(targets[0], robot_ref[0]);
  EXPECT_THROW(im::calibrateMapping(ex.reference(), {0.0, 1, 1, 1}, robot_ref, robot_lengths),
               im::ImitationError);
}

TEST(Posture, SupportDetectionUsesHysteresisOrFootContacts) {
  im::SupportDetector d({0.05, 0.025, true});
  im::HumanPosture p;
  p.left_foot = Eigen::Vector3d(0, 0.1, 0.1);
  p.right_foot = Eigen::Vector3d(0, -0.1, 0.1);
  EXPECT_EQ(d.update(p), im::SupportMode::Double);
  p.right_foot.z() = 0.14;  // below the enter threshold
  EXPECT_EQ(d.update(p), im::SupportMode::Double);
  p.right_foot.z() = 0.16;
  EXPECT_EQ(d.update(p), im::SupportMode::Left);
  p.right_foot.z() = 0.13;  // inside the hysteresis band: still single support
  EXPECT_EQ(d.update(p), im::SupportMode::Left);
  p.right_foot.z() = 0.12;
  EXPECT_EQ(d.update(p), im::SupportMode::Double);
  p.contacts = im::FootContacts{false, false, true, true};
  EXPECT_EQ(d.update(p), im::SupportMode::Right);
  p.contacts = im::FootContacts{};  // airborne: keep
  EXPECT_EQ(d.update(p), im::SupportMode::Right);
}
