// MVNX reader: the shared recordings parse with the counts their text shows, bodies stay rigid,
// and bad files give errors naming file and line.
#include <mobimo/imitation/mvnx_reader.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mocap_test_support.hpp"

namespace mobimo::imitation {
namespace {

using test::countOccurrences;
using test::readText;
using test::TempFile;

struct Expected {
  std::string file;
  int version;
  double rate;
  std::string configuration;
};

void PrintTo(const Expected& e, std::ostream* os) {
  *os << e.file;
}

class SharedMvnx : public ::testing::TestWithParam<Expected> {};

TEST_P(SharedMvnx, CountsMatchTheFileText) {
  const Expected& e = GetParam();
  MOBIMO_REQUIRE_SHARED(path, "mocap/" + e.file);
  const std::string text = readText(path);
  // independent counts by plain string scans
  const std::size_t normal = countOccurrences(text, "type=\"normal\"");
  const std::size_t all_frames = countOccurrences(text, "<frame ");
  const std::size_t segments = countOccurrences(text, "<segment label=");
  const std::size_t joints = countOccurrences(text, "<joint label=");
  ASSERT_GT(normal, 0u);

  MvnxReader reader(path);
  const MocapMetadata& meta = reader.metadata();
  EXPECT_EQ(meta.format, MocapFormat::Mvnx);
  EXPECT_EQ(meta.version, e.version);
  EXPECT_DOUBLE_EQ(meta.frame_rate, e.rate);
  EXPECT_EQ(meta.configuration, e.configuration);
  EXPECT_EQ(meta.segment_names.size(), segments);
  EXPECT_EQ(meta.segment_names.size(), 23u);
  EXPECT_EQ(meta.joint_names.size(), joints);
  EXPECT_EQ(meta.calibration.size(), all_frames - normal);
  ASSERT_NE(meta.reference(), nullptr);
  EXPECT_EQ(meta.reference()->type, "tpose");
  EXPECT_EQ(meta.bodyPart(BodyPart::Pelvis), 0);
  EXPECT_EQ(meta.segment_names[static_cast<std::size_t>(meta.bodyPart(BodyPart::LeftHand))],
            "LeftHand");
  for (std::size_t i = 0; i < kBodyPartCount; ++i) EXPECT_GE(meta.body_parts[i], 0);

  MocapFrame frame;
  std::size_t count = 0;
  double last_time = -1.0;
  while (reader.next(frame)) {
    EXPECT_EQ(frame.type, "normal");
    EXPECT_EQ(frame.segments.size(), 23u);
    EXPECT_GT(frame.time, last_time);
    last_time = frame.time;
    EXPECT_EQ(frame.joint_angles.size(), 3 * joints);
    ASSERT_TRUE(frame.center_of_mass.has_value());
    for (const SegmentPose& s : frame.segments) {
      EXPECT_NEAR(s.orientation.norm(), 1.0, 1e-9);
      EXPECT_TRUE(s.position.allFinite());
    }
    ++count;
  }
  EXPECT_EQ(count, normal);
  EXPECT_NEAR(last_time, static_cast<double>(normal - 1) / e.rate, 1e-9);
  EXPECT_LE(text.size() - reader.bytesRead(), 2u);  // all but the newline after </mvnx>
}

TEST_P(SharedMvnx, SegmentLengthsStayConstant) {
  const Expected& e = GetParam();
  MOBIMO_REQUIRE_SHARED(path, "mocap/" + e.file);
  const MocapRecording rec = [&] {
    MvnxReader reader(path);
    return readAll(reader);
  }();
  const std::vector<int>& parents = rec.metadata.segment_parents;
  ASSERT_EQ(parents.size(), 23u);
  EXPECT_EQ(std::count(parents.begin(), parents.end(), -1), 1);  // one root: the pelvis
  EXPECT_EQ(parents[0], -1);
  for (std::size_t s = 1; s < parents.size(); ++s) {
    ASSERT_GE(parents[s], 0) << rec.metadata.segment_names[s];
    double low = 1e9, high = -1e9;
    for (const MocapFrame& f : rec.frames) {
      const double length =
          (f.segments[s].position - f.segments[static_cast<std::size_t>(parents[s])].position)
              .norm();
      low = std::min(low, length);
      high = std::max(high, length);
    }
    EXPECT_LT(high - low, 1e-3) << rec.metadata.segment_names[s];
    EXPECT_LT(high, 0.6) << rec.metadata.segment_names[s];
  }
}

INSTANTIATE_TEST_SUITE_P(Recordings, SharedMvnx,
                         ::testing::Values(Expected{"test_mocap.mvnx", 4, 60.0, "UpperBody"},
                                           Expected{"Meri-020.mvnx", 3, 240.0, "FullBody"}),
                         [](const auto& p) {
                           return std::string(p.param.version == 4 ? "v4" : "v3");
                         });

TEST(MvnxReader, FullBodyFeetAreNearTheFloorWhileStanding) {
  MOBIMO_REQUIRE_SHARED(path, "mocap/Meri-020.mvnx");
  MvnxReader reader(path);
  const MocapMetadata& meta = reader.metadata();
  const auto left = static_cast<std::size_t>(meta.bodyPart(BodyPart::LeftFoot));
  const auto right = static_cast<std::size_t>(meta.bodyPart(BodyPart::RightFoot));
  const auto toe = static_cast<std::size_t>(*meta.segmentIndex("LeftToe"));
  const auto head = static_cast<std::size_t>(meta.bodyPart(BodyPart::Head));
  MocapFrame frame;
  while (reader.next(frame)) {
    // ankles 5-15 cm, toes 0-6 cm above the floor, head well above
    EXPECT_GT(frame.segments[left].position.z(), 0.05);
    EXPECT_LT(frame.segments[left].position.z(), 0.15);
    EXPECT_LT(frame.segments[right].position.z(), 0.15);
    EXPECT_GT(frame.segments[toe].position.z(), -0.01);
    EXPECT_LT(frame.segments[toe].position.z(), 0.06);
    EXPECT_GT(frame.segments[head].position.z(), 1.4);
    // the centre of mass lies between the feet in the horizontal plane
    const Eigen::Vector2d com = frame.center_of_mass->head<2>();
    const Eigen::Vector2d mid =
        0.5 * (frame.segments[left].position + frame.segments[right].position).head<2>();
    EXPECT_LT((com - mid).norm(), 0.15);
  }
}

TEST(MvnxReader, UpperBodyFileHasContactsAndTposeFrames) {
  MOBIMO_REQUIRE_SHARED(path, "mocap/test_mocap.mvnx");
  MvnxReader reader(path);
  const MocapMetadata& meta = reader.metadata();
  EXPECT_TRUE(meta.upperBodyOnly());
  ASSERT_NE(meta.calibrationFrame("identity"), nullptr);
  ASSERT_NE(meta.calibrationFrame("tpose-isb"), nullptr);
  const MocapFrame& tpose = *meta.reference();
  // T-pose: hands at shoulder height, far apart
  const auto lh = static_cast<std::size_t>(meta.bodyPart(BodyPart::LeftHand));
  const auto rh = static_cast<std::size_t>(meta.bodyPart(BodyPart::RightHand));
  const auto ls = static_cast<std::size_t>(meta.bodyPart(BodyPart::LeftShoulder));
  EXPECT_NEAR(tpose.segments[lh].position.z(), tpose.segments[ls].position.z(), 0.05);
  EXPECT_GT((tpose.segments[lh].position - tpose.segments[rh].position).norm(), 1.0);
  MocapFrame frame;
  ASSERT_TRUE(reader.next(frame));
  ASSERT_TRUE(frame.foot_contacts.has_value());
  EXPECT_TRUE(frame.foot_contacts->left() && frame.foot_contacts->right());
  EXPECT_EQ(frame.index, 0);
  // first normal frame, first values in the file text
  EXPECT_NEAR(frame.segments[0].orientation.w(), 0.988107, 1e-6);
  EXPECT_NEAR(frame.segments[0].orientation.x(), 0.008481, 1e-6);
  EXPECT_NEAR(frame.segments[1].position.z(), 0.109272, 1e-6);
  EXPECT_NEAR(frame.center_of_mass->x(), 0.031696, 1e-6);
  EXPECT_NEAR(frame.joint_angles[2], 16.309278 * std::numbers::pi / 180.0, 1e-9);
}

TEST(MvnxReader, SmallBufferGivesTheSameFrames) {
  MOBIMO_REQUIRE_SHARED(path, "mocap/test_mocap.mvnx");
  MvnxOptions small;
  small.buffer_bytes = 4096;
  MvnxReader a(path), b(path, small);
  MocapFrame fa, fb;
  std::size_t n = 0;
  while (a.next(fa)) {
    ASSERT_TRUE(b.next(fb));
    ASSERT_EQ(fa.index, fb.index);
    for (std::size_t s = 0; s < fa.segments.size(); ++s)
      ASSERT_EQ(fa.segments[s].position, fb.segments[s].position);
    ++n;
  }
  EXPECT_FALSE(b.next(fb));
  EXPECT_GT(n, 100u);
}

TEST(MvnxReader, CallbackCanStopEarly) {
  MOBIMO_REQUIRE_SHARED(path, "mocap/test_mocap.mvnx");
  int seen = 0;
  const MocapMetadata meta = readMvnx(path, [&](const MocapFrame&) { return ++seen < 5; });
  EXPECT_EQ(seen, 5);
  EXPECT_EQ(meta.segment_names.size(), 23u);
}

// --- bad input -------------------------------------------------------------------------------

std::size_t lineOf(const std::string& text, std::size_t offset) {
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + offset, '\n'));
}

std::string errorOf(const std::string& path) {
  try {
    MvnxReader reader(path);
    MocapFrame frame;
    while (reader.next(frame)) {
    }
  } catch (const MocapError& e) {
    return e.what();
  }
  return "";
}

class BrokenMvnx : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string path = test::sharedData("mocap/test_mocap.mvnx");
    if (path.empty()) GTEST_SKIP() << "shared data not available";
    text_ = readText(path);
  }
  // offset of the <tag> element of normal frame `index`
  std::size_t elementOfFrame(int index, const std::string& tag) const {
    const std::size_t frame = text_.find("index=\"" + std::to_string(index) + "\"");
    return text_.find("<" + tag + ">", frame);
  }
  std::string text_;
};

TEST_F(BrokenMvnx, WrongSegmentCountNamesFileLineAndFrame) {
  std::string text = text_;
  const std::size_t at = elementOfFrame(17, "position");
  const std::size_t close = text.find("</position>", at);
  // drop the last segment's three numbers
  std::size_t cut = close;
  for (int k = 0; k < 3; ++k) cut = text.rfind(' ', cut - 1);
  text.erase(cut, close - cut);
  const TempFile file("test.mvnx", text);
  const std::string error = errorOf(file.path());
  EXPECT_NE(error.find("test.mvnx:" + std::to_string(lineOf(text, at)) +
                       ": frame 17 has 22 segment positions, expected 23"),
            std::string::npos)
      << error;
}

TEST_F(BrokenMvnx, NanIsRejectedWithItsLine) {
  std::string text = text_;
  const std::size_t at = elementOfFrame(40, "orientation");
  text.replace(at + std::string("<orientation>").size(), 8, "nan     ");
  const TempFile file("test.mvnx", text);
  const std::string error = errorOf(file.path());
  EXPECT_NE(error.find("test.mvnx:" + std::to_string(lineOf(text, at)) + ": frame 40"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("not finite"), std::string::npos) << error;
}

TEST_F(BrokenMvnx, NonNumberAndNonUnitQuaternionAreRejected) {
  {
    std::string text = text_;
    const std::size_t at = elementOfFrame(3, "position");
    text.replace(at + std::string("<position>").size(), 9, "0.0x0000 ");
    const TempFile file("test.mvnx", text);
    const std::string error = errorOf(file.path());
    EXPECT_NE(error.find("is not a number"), std::string::npos) << error;
  }
  {
    std::string text = text_;
    const std::size_t at = elementOfFrame(5, "orientation");
    text.replace(at + std::string("<orientation>").size(), 8, "0.200000");
    const TempFile file("test.mvnx", text);
    const std::string error = errorOf(file.path());
    EXPECT_NE(error.find("not a unit quaternion"), std::string::npos) << error;
  }
}

TEST_F(BrokenMvnx, TruncatedFilesAreErrorsAtEveryCut) {
  // cut inside the header, inside a calibration frame, inside a tag, inside a normal frame's
  // data and just before </mvnx>
  const std::vector<std::size_t> cuts = {200,
                                         text_.find("<frames") + 3,
                                         text_.find("type=\"tpose\"") + 500,
                                         elementOfFrame(10, "position") + 100,
                                         elementOfFrame(50, "jointAngle") + 4,
                                         text_.rfind("</mvnx>")};
  for (const std::size_t cut : cuts) {
    const TempFile file("test.mvnx", text_.substr(0, cut));
    const std::string error = errorOf(file.path());
    EXPECT_NE(error.find("test.mvnx:"), std::string::npos) << cut << ": " << error;
    EXPECT_NE(error.find("truncated"), std::string::npos) << cut << ": " << error;
  }
}

TEST(MvnxReader, NotMvnxAndMissingFilesAreErrors) {
  const TempFile html("page.mvnx", "<?xml version=\"1.0\"?>\n<html><body/></html>\n");
  EXPECT_NE(errorOf(html.path()).find("not an MVNX file"), std::string::npos);
  const TempFile empty("empty.mvnx", "");
  EXPECT_NE(errorOf(empty.path()).find("not an MVNX file"), std::string::npos);
  EXPECT_NE(errorOf("/nonexistent/x.mvnx").find("cannot open"), std::string::npos);
}

TEST(MvnxReader, MinimalHandWrittenFile) {
  // two segments, no calibration frames, v4 layout
  const std::string text =
      "<?xml version=\"1.0\"?>\n<mvnx version=\"4\">\n"
      "<subject frameRate=\"100\" segmentCount=\"2\" configuration=\"FullBody\">\n"
      "<segments><segment label=\"Pelvis\" id=\"1\"/><segment label=\"L5\" id=\"2\"/></segments>\n"
      "<joints><joint label=\"jL5S1\"><connector1>Pelvis/jL5S1</connector1>"
      "<connector2>L5/jL5S1</connector2></joint></joints>\n"
      "<frames segmentCount=\"2\">\n"
      "<frame time=\"0\" index=\"0\" type=\"normal\">\n"
      "<orientation>1 0 0 0 0 0 0 1</orientation>\n<position>0 0 1 0 0 1.1</position>\n"
      "</frame>\n<frame time=\"10\" index=\"1\" type=\"normal\">\n"
      "<orientation>1 0 0 0 1 0 0 0</orientation>\n<position>0.1 0 1 0.1 0 1.1</position>\n"
      "</frame>\n</frames></subject></mvnx>\n";
  const TempFile file("mini.mvnx", text);
  const MocapRecording rec = loadMocapFile(file.path());
  ASSERT_EQ(rec.frames.size(), 2u);
  EXPECT_EQ(rec.metadata.segment_parents[1], 0);
  EXPECT_EQ(rec.metadata.reference(), nullptr);
  EXPECT_DOUBLE_EQ(rec.frames[1].time, 0.01);
  EXPECT_DOUBLE_EQ(rec.frames[0].segments[1].orientation.z(), 1.0);
  EXPECT_FALSE(rec.frames[0].center_of_mass.has_value());
  EXPECT_TRUE(rec.frames[0].joint_angles.empty());
}

}  // namespace
}  // namespace mobimo::imitation
