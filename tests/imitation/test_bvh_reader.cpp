// BVH reader: CMU and MVN files map and scale themselves, FK matches a hand computation, bones
// stay rigid, channel order matters, and bad files give errors with line numbers.
#include <mobimo/imitation/bvh_reader.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mocap_test_support.hpp"

namespace mobimo::imitation {
namespace {

using test::countOccurrences;
using test::readText;
using test::TempFile;

double frameHeight(const MocapFrame& frame) {
  double low = 1e9, high = -1e9;
  for (const SegmentPose& s : frame.segments) {
    low = std::min(low, s.position.z());
    high = std::max(high, s.position.z());
  }
  return high - low;
}

std::size_t part(const MocapMetadata& m, BodyPart p) {
  const int index = m.bodyPart(p);
  EXPECT_GE(index, 0) << bodyPartName(p);
  return static_cast<std::size_t>(std::max(index, 0));
}

TEST(BvhReader, CmuFileNeedsNoFlags) {
  MOBIMO_REQUIRE_SHARED(path, "mocap/cmu_131_01_walk.bvh");
  const std::string text = readText(path);
  BvhReader reader(path);
  const MocapMetadata& meta = reader.metadata();
  ASSERT_TRUE(reader.mapping().has_value());
  EXPECT_EQ(reader.mapping()->name, "cmu");
  // CMU/ASF unit: inch / 0.45, detected from the skeleton's height
  EXPECT_NEAR(reader.metersPerUnit(), 0.0254 / 0.45, 1e-12);
  // the CMU rest pose has splayed legs, so its vertical extent is below the stature
  EXPECT_GT(reader.restHeight(), 1.3);
  EXPECT_LT(reader.restHeight(), 2.0);
  EXPECT_EQ(meta.format, MocapFormat::Bvh);
  EXPECT_NEAR(meta.frame_rate, 1.0 / 0.0083333, 1e-6);
  // every JOINT, the ROOT and every End Site is a segment
  EXPECT_EQ(meta.segment_names.size(), countOccurrences(text, "JOINT ") +
                                           countOccurrences(text, "ROOT ") +
                                           countOccurrences(text, "End Site"));
  EXPECT_EQ(meta.segment_names[part(meta, BodyPart::LeftHand)], "LeftWrist");
  EXPECT_EQ(meta.segment_names[part(meta, BodyPart::RightFoot)], "RightAnkle");
  ASSERT_NE(meta.reference(), nullptr);
  EXPECT_EQ(meta.reference()->type, "rest");

  const MocapFrame& rest = *meta.reference();
  // the rest pose stands on the floor, head up, left side on +Y, toes forward (+X)
  const Eigen::Vector3d head = rest.segments[part(meta, BodyPart::Head)].position;
  const Eigen::Vector3d lhip = rest.segments[part(meta, BodyPart::LeftHip)].position;
  const Eigen::Vector3d rhip = rest.segments[part(meta, BodyPart::RightHip)].position;
  const Eigen::Vector3d lfoot = rest.segments[part(meta, BodyPart::LeftFoot)].position;
  const Eigen::Vector3d ltoe =
      rest.segments[static_cast<std::size_t>(*meta.segmentIndex("LeftToe"))].position;
  EXPECT_GT(head.z(), 1.2);
  EXPECT_GT(lhip.y(), rhip.y());
  EXPECT_GT(ltoe.x(), lfoot.x());
  EXPECT_LT(lfoot.z(), 0.15);

  MocapFrame frame;
  std::size_t n = 0;
  const auto top = static_cast<std::size_t>(*meta.segmentIndex("Head_End"));
  double stature = 0.0;
  while (reader.next(frame)) {
    ++n;
    stature = std::max(stature, frame.segments[top].position.z());
    EXPECT_LT(frameHeight(frame), 2.0) << n;
    // walking: the lower foot stays near the floor
    const double foot = std::min(frame.segments[part(meta, BodyPart::LeftFoot)].position.z(),
                                 frame.segments[part(meta, BodyPart::RightFoot)].position.z());
    EXPECT_GT(foot, -0.1) << n;
    EXPECT_LT(foot, 0.3) << n;
  }
  EXPECT_EQ(static_cast<int64_t>(n), *meta.frame_count);
  EXPECT_EQ(n, 994u);
  // standing upright the top of the head is 1.4-2 m above the floor (subject 131: 1.45 m)
  EXPECT_GT(stature, 1.4);
  EXPECT_LT(stature, 2.0);
  EXPECT_NEAR(frame.time, 993 * 0.0083333, 1e-9);
}

TEST(BvhReader, MvnExportMapsAndDetectsCentimetres) {
  MOBIMO_REQUIRE_SHARED(path, "mocap/test_mocap.bvh");
  BvhReader reader(path);
  ASSERT_TRUE(reader.mapping().has_value());
  EXPECT_EQ(reader.mapping()->name, "mvn_bvh");
  EXPECT_DOUBLE_EQ(reader.metersPerUnit(), 0.01);
  EXPECT_GT(reader.restHeight(), 1.5);
  EXPECT_LT(reader.restHeight(), 2.0);
  const MocapRecording rec = readAll(reader);
  EXPECT_EQ(rec.frames.size(), 112u);
  EXPECT_NEAR(rec.metadata.frame_rate, 60.0, 0.01);
}

TEST(BvhReader, BoneLengthsStayConstant) {
  for (const char* name : {"mocap/cmu_131_01_walk.bvh", "mocap/test_mocap.bvh"}) {
    const std::string path = test::sharedData(name);
    if (path.empty()) GTEST_SKIP() << "shared data not available";
    BvhReader reader(path);
    const std::vector<BvhJoint>& joints = reader.joints();
    const MocapRecording rec = readAll(reader);
    for (std::size_t j = 0; j < joints.size(); ++j) {
      if (joints[j].parent < 0) continue;
      bool translated = false;
      for (const BvhJoint::Channel c : joints[j].channels)
        translated = translated || static_cast<int>(c) < 3;
      if (translated) continue;
      const double expected = joints[j].offset.norm() * reader.metersPerUnit();
      for (const MocapFrame& f : rec.frames) {
        const double length = (f.segments[j].position -
                               f.segments[static_cast<std::size_t>(joints[j].parent)].position)
                                  .norm();
        ASSERT_NEAR(length, expected, 1e-9) << name << " " << joints[j].name;
      }
    }
  }
}

// A two-joint arm, values checked by hand.
const char* kArm =
    "HIERARCHY\n"
    "ROOT Base\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
    "Yrotation\n"
    "  JOINT Elbow\n  {\n    OFFSET 0 100 0\n    CHANNELS 3 Xrotation Zrotation Yrotation\n"
    "    End Site\n    {\n      OFFSET 0 50 0\n    }\n  }\n}\n"
    "MOTION\nFrames: 2\nFrame Time: 0.1\n"
    "0 0 0 0 0 0 0 0 0\n"
    "10 20 30 90 0 0 0 0 -90\n";

TEST(BvhReader, ForwardKinematicsByHand) {
  const TempFile file("arm.bvh", kArm);
  BvhOptions options;
  options.meters_per_unit = 0.01;
  BvhReader reader(file.path(), options);
  EXPECT_FALSE(reader.mapping().has_value());  // no shipped mapping fits
  ASSERT_EQ(reader.metadata().segment_names.size(), 3u);
  EXPECT_EQ(reader.metadata().segment_names[2], "Elbow_End");
  MocapFrame frame;
  ASSERT_TRUE(reader.next(frame));
  // rest: straight up along BVH +Y = world +Z
  EXPECT_TRUE(frame.segments[1].position.isApprox(Eigen::Vector3d(0, 0, 1.0)));
  EXPECT_TRUE(frame.segments[2].position.isApprox(Eigen::Vector3d(0, 0, 1.5)));
  ASSERT_TRUE(reader.next(frame));
  // root at BVH (10,20,30) cm = world (0.3, 0.1, 0.2); Rz(90) turns BVH +Y into -X
  const Eigen::Vector3d root(0.3, 0.1, 0.2);
  EXPECT_TRUE(frame.segments[0].position.isApprox(root));
  // elbow at root + Rz(90)*(0,100,0) = BVH (-100,0,0) cm -> world (0,-1,0)
  EXPECT_TRUE(frame.segments[1].position.isApprox(root + Eigen::Vector3d(0, -1.0, 0)));
  // elbow Yrotation(-90) does not move a point on its Y axis
  EXPECT_TRUE(frame.segments[2].position.isApprox(root + Eigen::Vector3d(0, -1.5, 0)));
  // orientation of the root: BVH Z is world X, so Rz(90) turns about world +X
  const Eigen::Quaterniond expected(
      Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(frame.segments[0].orientation.angularDistance(expected), 0.0, 1e-9);
  EXPECT_FALSE(reader.next(frame));
}

TEST(BvhReader, ChannelOrderMatters) {
  // the same angles listed in two orders give different poses
  std::string zxy = kArm;
  std::string xzy = kArm;
  const std::string motion = "0 0 0 30 40 0 0 0 0\n";
  const auto lastFrame = [&](std::string text) {
    text.replace(text.rfind("10 20 30"), std::string::npos, motion);
    const TempFile file("order.bvh", text);
    BvhReader reader(file.path());
    MocapFrame frame;
    reader.next(frame);
    reader.next(frame);
    return frame.segments[1].position;
  };
  const std::string swapped = [&] {
    std::string t = xzy;
    t.replace(t.find("Zrotation Xrotation"), 19, "Xrotation Zrotation");
    return t;
  }();
  const Eigen::Vector3d a = lastFrame(zxy);
  const Eigen::Vector3d b = lastFrame(swapped);
  EXPECT_GT((a - b).norm(), 0.05);
  // Rz(30) Rx(40) (0,1,0) = (-sin30 cos40, cos30 cos40, sin40) in BVH axes, 100 units long
  const double s30 = 0.5, c30 = std::sqrt(3.0) / 2, c40 = std::cos(40 * std::numbers::pi / 180),
               s40 = std::sin(40 * std::numbers::pi / 180);
  const Eigen::Vector3d bvh(-s30 * c40, c30 * c40, s40);
  EXPECT_TRUE(a.normalized().isApprox(Eigen::Vector3d(bvh.z(), bvh.x(), bvh.y()), 1e-9));
}

TEST(BvhReader, UnitsFollowTheSkeletonSize) {
  // the same 1.75 m figure written in metres, centimetres, millimetres and inches
  for (const double unit : {1.0, 0.01, 0.001, 0.0254}) {
    const double h = 1.75 / unit;
    const std::string text =
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
        " JOINT Head\n {\n  OFFSET 0 " +
        std::to_string(h * 0.45) +
        " 0\n  CHANNELS 0\n"
        "  End Site\n  {\n   OFFSET 0 " +
        std::to_string(h * 0.05) +
        " 0\n  }\n }\n"
        " JOINT Leg\n {\n  OFFSET 0 " +
        std::to_string(-h * 0.5) +
        " 0\n  CHANNELS 0\n }\n}\n"
        "MOTION\nFrames: 0\nFrame Time: 0.01\n";
    const TempFile file("units.bvh", text);
    BvhReader reader(file.path());
    EXPECT_DOUBLE_EQ(reader.metersPerUnit(), unit);
    EXPECT_NEAR(reader.restHeight(), 1.75, 1e-6);
  }
}

std::string errorOf(const std::string& path, BvhOptions options = {}) {
  try {
    BvhReader reader(path, options);
    MocapFrame frame;
    while (reader.next(frame)) {
    }
  } catch (const MocapError& e) {
    return e.what();
  }
  return "";
}

TEST(BvhReader, BadFilesNameTheLine) {
  const auto check = [](const std::string& text, const std::string& expected) {
    const TempFile file("bad.bvh", text);
    const std::string error = errorOf(file.path());
    EXPECT_NE(error.find("bad.bvh:" + expected), std::string::npos) << error;
  };
  std::string text = kArm;
  // wrong number of channel values on the second motion line (line 18)
  check(std::string(text).replace(text.rfind(" -90"), 4, ""),
        "20: frame 1 has 8 channel values, expected 9");
  check(std::string(text).replace(text.rfind("-90"), 3, "nan"), "20: frame 1: channel value 9");
  check(std::string(text).replace(text.rfind("-90"), 3, "x9"), "20: frame 1: 'x9' is not a number");
  check(std::string(text).replace(text.find("Yrotation\n  JOINT"), 9, "Wrotation"),
        "5: unknown channel 'Wrotation'");
  check(std::string(text).replace(text.find("Frames: 2"), 9, "Frames: 3"),
        "20: truncated file: 2 motion lines, expected 3");
  check(text.substr(0, text.find("MOTION")), "");
  check(text.substr(0, text.find("End Site")), "9: truncated hierarchy");
  check("not a bvh\n", "1: not a BVH file");
}

TEST(BvhMapping, ParsesAndValidates) {
  const BvhMapping m = parseBvhMapping(
      "# comment\nname: mine\nrequire: [A, B]\npelvis: Hips  # trailing\nleft_hand: \"L Wrist\"\n",
      "mine.yaml");
  EXPECT_EQ(m.name, "mine");
  EXPECT_EQ(m.require, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(m.joints[static_cast<std::size_t>(BodyPart::Pelvis)], "Hips");
  EXPECT_EQ(m.joints[static_cast<std::size_t>(BodyPart::LeftHand)], "L Wrist");
  try {
    parseBvhMapping("name: x\nleft_elbow: E\n", "x.yaml");
    FAIL();
  } catch (const MocapError& e) {
    EXPECT_NE(std::string(e.what()).find("x.yaml:2: unknown key 'left_elbow'"), std::string::npos);
  }
  // a mapping naming a joint the skeleton lacks is refused
  const TempFile file("arm.bvh", kArm);
  BvhOptions options;
  options.mapping = parseBvhMapping("pelvis: Base\nhead: Skull\n", "m.yaml");
  EXPECT_NE(errorOf(file.path(), options).find("names joint 'Skull'"), std::string::npos);
  options.mapping = parseBvhMapping("pelvis: Base\nleft_hand: Elbow_End\n", "m.yaml");
  BvhReader reader(file.path(), options);
  EXPECT_EQ(reader.metadata().bodyPart(BodyPart::LeftHand), 2);
}

TEST(BvhMapping, ShippedMappingsAreCompiledIn) {
  const std::vector<BvhMapping>& all = builtinBvhMappings();
  ASSERT_GE(all.size(), 2u);
  EXPECT_EQ(all[0].name, "cmu");
  // the compiled-in text is the file in config/mocap
  const BvhMapping from_file =
      loadBvhMapping(std::string(MOBIMO_SOURCE_DIR) + "/config/mocap/cmu.yaml");
  EXPECT_EQ(from_file.joints, all[0].joints);
  EXPECT_EQ(from_file.require, all[0].require);
  for (const BvhMapping& m : all)
    for (std::size_t p = 0; p < kBodyPartCount; ++p)
      EXPECT_FALSE(m.joints[p].empty()) << m.name << " " << bodyPartName(static_cast<BodyPart>(p));
}

}  // namespace
}  // namespace mobimo::imitation
