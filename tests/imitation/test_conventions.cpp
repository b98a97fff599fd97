// Any skeleton (issue 18): the BVH naming conventions of the common sources are recognised
// without a mapping file, unknown names fall back to the structure of the rest skeleton, and a
// refusal names what was tried. The test files (tests/imitation/data/bvh_conventions/, written by
// make_conventions.py) are one synthetic performer and motion under each convention's joint
// names, so the truth is the geometry: every detection must pick the same body points, and the
// imitation of every file must be the same trajectory.
#include <mobimo/imitation/bvh_reader.hpp>
#include <mobimo/imitation/imitation_pipeline.hpp>
#include <mobimo/imitation/imitation_summary.hpp>

#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

#include "mocap_test_support.hpp"
#include "nao_test_robot.hpp"

namespace mobimo::imitation {
namespace {

std::string conventionFile(const std::string& name) {
  return std::string(MOBIMO_SOURCE_DIR) + "/tests/imitation/data/bvh_conventions/" + name + ".bvh";
}

const std::vector<std::string>& conventions() {
  static const std::vector<std::string> names = {
      "cmu",       "cmu_motionbuilder", "mixamo",         "mvn_bvh",
      "xsens_mvn", "optitrack_motive",  "rokoko",         "lafan1",
      "biped",     "game_engine",       "blender_rigify", "makehuman"};
  return names;
}

// Rest-pose position of each body part [m].
std::array<Eigen::Vector3d, kBodyPartCount> restBodyPoints(const BvhReader& reader) {
  const MocapMetadata& m = reader.metadata();
  std::array<Eigen::Vector3d, kBodyPartCount> points{};
  for (std::size_t p = 0; p < kBodyPartCount; ++p) {
    EXPECT_GE(m.body_parts[p], 0) << m.source << " " << bodyPartName(static_cast<BodyPart>(p));
    if (m.body_parts[p] >= 0)
      points[p] =
          m.calibration.front().segments[static_cast<std::size_t>(m.body_parts[p])].position;
  }
  return points;
}

TEST(BvhConventions, EveryShippedConventionIsTested) {
  std::vector<std::string> shipped;
  for (const BvhMapping& m : builtinBvhMappings()) shipped.push_back(m.name);
  std::vector<std::string> tested = conventions();
  std::sort(shipped.begin(), shipped.end());
  std::sort(tested.begin(), tested.end());
  EXPECT_EQ(shipped, tested);
}

TEST(BvhConventions, EachConventionIsDetectedAndPicksTheSameBodyPoints) {
  const BvhReader reference(conventionFile("cmu"));
  const auto truth = restBodyPoints(reference);
  // the template's geometry [cm]: left shoulder 17 cm aside, 143 cm up (floor at 2 cm)
  EXPECT_NEAR(truth[static_cast<std::size_t>(BodyPart::LeftShoulder)].y(), 0.17, 1e-9);
  EXPECT_NEAR(truth[static_cast<std::size_t>(BodyPart::LeftShoulder)].z(), 1.41, 1e-9);
  EXPECT_NEAR(truth[static_cast<std::size_t>(BodyPart::RightFoot)].y(), -0.09, 1e-9);
  for (const std::string& name : conventions()) {
    const BvhReader reader(conventionFile(name));
    EXPECT_EQ(reader.detection().convention, name);
    ASSERT_TRUE(reader.mapping().has_value()) << name;
    const auto points = restBodyPoints(reader);
    for (std::size_t p = 0; p < kBodyPartCount; ++p)
      EXPECT_LT((points[p] - truth[p]).norm(), 1e-9)
          << name << " " << bodyPartName(static_cast<BodyPart>(p));
  }
  // the shared prefixes are stripped (Mixamo's namespace, Motive's asset name)
  EXPECT_EQ(BvhReader(conventionFile("mixamo")).detection().stripped_prefix, "mixamorig:");
  EXPECT_EQ(BvhReader(conventionFile("optitrack_motive")).detection().stripped_prefix, "Skeleton_");
  EXPECT_EQ(BvhReader(conventionFile("mixamo")).mapping()->joints[0], "mixamorig:Hips");
}

TEST(BvhConventions, UnknownNamesFallBackToTheStructure) {
  const BvhReader reference(conventionFile("cmu"));
  const auto truth = restBodyPoints(reference);
  const BvhReader anonymous(conventionFile("structure"));
  EXPECT_EQ(anonymous.detection().convention, "structure");
  EXPECT_EQ(anonymous.detection().tried.size(), builtinBvhMappings().size());
  const auto points = restBodyPoints(anonymous);
  for (std::size_t p = 0; p < kBodyPartCount; ++p)
    EXPECT_LT((points[p] - truth[p]).norm(), 1e-9) << bodyPartName(static_cast<BodyPart>(p));
  // the same performer facing -Z in BVH: turned by 180 deg about the vertical, and its left
  // side (by the toes) is still its left
  const BvhReader back(conventionFile("structure_facing_back"));
  EXPECT_EQ(back.detection().convention, "structure");
  const auto turned = restBodyPoints(back);
  const Eigen::Vector3d flip(-1, -1, 1);
  for (std::size_t p = 0; p < kBodyPartCount; ++p)
    EXPECT_LT((turned[p] - truth[p].cwiseProduct(flip)).norm(), 1e-9)
        << bodyPartName(static_cast<BodyPart>(p));
}

// Real recordings with every joint renamed: the structure finds the joints the named
// convention maps (the hands: the wrist or the hand joint right after it, which carries the
// fingers in the CMU skeleton).
TEST(BvhConventions, StructureMatchesTheNamedMappingOnRealRecordings) {
  for (const char* file : {"mocap/cmu_131_01_walk.bvh", "mocap/test_mocap.bvh"}) {
    const std::string path = test::sharedData(file);
    if (path.empty()) continue;
    const BvhReader named(path);
    ASSERT_TRUE(named.mapping().has_value());
    std::string text = test::readText(path);
    int counter = 0;
    const std::regex joint(R"((ROOT|JOINT) (\S+))");
    std::string renamed;
    std::sregex_iterator it(text.begin(), text.end(), joint), end;
    std::size_t last = 0;
    for (; it != end; ++it) {
      renamed += text.substr(last, static_cast<std::size_t>(it->position()) - last);
      renamed += (*it)[1].str() + " n" + std::to_string(counter++);
      last = static_cast<std::size_t>(it->position() + it->length());
    }
    renamed += text.substr(last);
    const test::TempFile anonymous("anonymous.bvh", renamed);
    const BvhReader structure(anonymous.path());
    ASSERT_EQ(structure.detection().convention, "structure")
        << file << ": " << structure.detection().refusal();
    const MocapMetadata& a = named.metadata();
    const MocapMetadata& b = structure.metadata();
    for (std::size_t p = 0; p < kBodyPartCount; ++p) {
      const auto part = static_cast<BodyPart>(p);
      if (part == BodyPart::LeftHand || part == BodyPart::RightHand) {
        const int found = b.body_parts[p];
        EXPECT_TRUE(found == a.body_parts[p] ||
                    b.segment_parents[static_cast<std::size_t>(found)] == a.body_parts[p])
            << file << " " << bodyPartName(part);
      } else {
        EXPECT_EQ(b.body_parts[p], a.body_parts[p]) << file << " " << bodyPartName(part);
      }
    }
  }
}

TEST(BvhConventions, ARefusalNamesTheConventionsTriedAndWhatTheyMissed) {
  const test::TempFile file("arm.bvh",
                            "HIERARCHY\nROOT Base\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition "
                            "Yposition Zposition\n JOINT Elbow\n {\n  OFFSET 0 100 0\n  CHANNELS 1 "
                            "Xrotation\n  End Site\n  {\n   OFFSET 0 50 0\n  }\n }\n}\n"
                            "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0\n");
  const BvhReader reader(file.path());
  EXPECT_FALSE(reader.mapping().has_value());
  const std::string refusal = reader.detection().refusal();
  EXPECT_NE(refusal.find("cmu (missing LHipJoint, RHipJoint, lowerback, Hips"), std::string::npos)
      << refusal;
  EXPECT_NE(refusal.find("mixamo (missing a joint prefix 'mixamorig...:')"), std::string::npos)
      << refusal;
  EXPECT_NE(refusal.find("by structure: fewer than 6 joints"), std::string::npos) << refusal;
  EXPECT_EQ(refusal.find('\n'), std::string::npos);
}

// The same performer under every name gives the same robot trajectory, and it is executable:
// no unstable or held frame, no joint above its URDF velocity limit.
TEST(BvhConventions, EveryConventionImitatesTheSameTrajectory) {
  const test::NaoTestRobot& robot = test::naoTestRobot();
  const auto imitate = [&](const std::string& name) {
    const MocapRecording recording = loadMocapFile(conventionFile(name));
    ImitationPipeline pipeline(robot.model, robot.semantic, robot.config, ImitationParams{});
    pipeline.start(recording.metadata, nullptr);
    std::vector<Eigen::VectorXd> q;
    std::vector<FrameResult> results;
    for (const MocapFrame& frame : recording.frames) {
      results.push_back(pipeline.process(frame));
      q.push_back(pipeline.configuration());
    }
    const ImitationSummary summary = summarize(results, recording.metadata.frame_rate);
    EXPECT_EQ(summary.unstable_frames, 0u) << name;
    EXPECT_EQ(summary.held_frames, 0u) << name;
    EXPECT_EQ(summary.joint_speed_violation_frames, 0u) << name;
    return q;
  };
  const std::vector<Eigen::VectorXd> reference = imitate("cmu");
  ASSERT_EQ(reference.size(), 90u);
  std::vector<std::string> names = conventions();
  names.push_back("structure");
  names.push_back("structure_facing_back");
  for (const std::string& name : names) {
    if (name == "cmu") continue;
    const std::vector<Eigen::VectorXd> q = imitate(name);
    ASSERT_EQ(q.size(), reference.size()) << name;
    double worst = 0.0;
    for (std::size_t k = 0; k < q.size(); ++k)
      worst = std::max(worst, (q[k] - reference[k]).cwiseAbs().maxCoeff());
    EXPECT_LT(worst, 1e-6) << name;
  }
}

}  // namespace
}  // namespace mobimo::imitation
