// Mutated motion-capture input (issue 13): non-finite and absurd numbers in MVNX, BVH and MXTP
// are bad input. Files end in a MocapError naming file, line and value; a live datagram with such
// a value is dropped and counted as malformed, and the frames around it come through unchanged.
#include <mobimo/imitation/bvh_reader.hpp>
#include <mobimo/imitation/frame_check.hpp>
#include <mobimo/imitation/imitation_config.hpp>
#include <mobimo/imitation/mvnx_reader.hpp>
#include <mobimo/imitation/mxtp_protocol.hpp>

#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <limits>

#include "mocap_test_support.hpp"

namespace mobimo::imitation {
namespace {

// Two segments, one normal frame; `position` and `extra` (more elements of the frame) mutated.
std::string mvnx(const std::string& position, const std::string& extra = "") {
  return "<?xml version=\"1.0\"?>\n<mvnx version=\"4\">\n"
         "<subject frameRate=\"100\" segmentCount=\"2\">\n"
         "<segments><segment label=\"Pelvis\" id=\"1\"/><segment label=\"L5\" id=\"2\"/>"
         "</segments>\n<frames segmentCount=\"2\">\n"
         "<frame time=\"0\" index=\"0\" type=\"normal\">\n"
         "<orientation>1 0 0 0 1 0 0 0</orientation>\n"
         "<position>" +
         position + "</position>\n" + extra + "</frame>\n</frames></subject></mvnx>\n";
}

std::string mvnxError(const std::string& text) {
  const test::TempFile file("mutated.mvnx", text);
  try {
    (void)loadMocapFile(file.path());
  } catch (const MocapError& e) {
    const std::string message = e.what();
    return message.substr(message.rfind('/') + 1);  // "mutated.mvnx:LINE: ..."
  }
  return "(accepted)";
}

TEST(MutatedMvnx, TheUnmutatedFileIsRead) {
  const test::TempFile file("fine.mvnx",
                            mvnx("0 0 1 0 0 1.1", "<velocity>0 0 0 0 0 0</velocity>\n"));
  EXPECT_EQ(loadMocapFile(file.path()).frames.size(), 1u);
}

TEST(MutatedMvnx, InfAndOneE309PositionsAreRefusedWithTheirLine) {
  EXPECT_EQ(mvnxError(mvnx("0 0 inf 0 0 1.1")),
            "mutated.mvnx:8: frame 0: position value 3 is not finite ('inf')");
  EXPECT_EQ(mvnxError(mvnx("0 0 1 0 0 1e309")),
            "mutated.mvnx:8: frame 0: position value '1e309' is not a number");
}

TEST(MutatedMvnx, NonFiniteVelocitiesAreRefusedToo) {
  const std::string message =
      mvnxError(mvnx("0 0 1 0 0 1.1", "<velocity>0 0 0 inf 0 0</velocity>\n"));
  EXPECT_EQ(message, "mutated.mvnx:9: frame 0: velocity value 4 is not finite ('inf')");
  EXPECT_NE(mvnxError(mvnx("0 0 1 0 0 1.1", "<acceleration>1e309 0 0 0 0 0</acceleration>\n"))
                .find("mutated.mvnx:9: frame 0: acceleration value '1e309' is not a number"),
            std::string::npos);
}

TEST(MutatedMvnx, AbsurdButFinitePositionsAreRefused) {
  EXPECT_EQ(mvnxError(mvnx("0 0 1 0 3.4e38 1.1")),
            "mutated.mvnx:6: frame 0: segment 2 position 3.4e+38 m (at most 1e+04 m)");
}

TEST(MutatedMvnx, AnAbsurdFrameIndexIsRefused) {
  std::string text = mvnx("0 0 1 0 0 1.1");
  text.replace(text.find("index=\"0\""), 9, "index=\"1e300\"");
  EXPECT_NE(mvnxError(text).find("mutated.mvnx:6: frame index '1e300' is not an integer"),
            std::string::npos);
}

// A one-joint BVH skeleton with `frames` as its frame count and `motion` as its motion lines.
std::string bvh(const std::string& frames, const std::string& motion) {
  return "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition "
         "Zrotation Xrotation Yrotation\n  End Site\n  {\n    OFFSET 0 170 0\n  }\n}\n"
         "MOTION\nFrames: " +
         frames + "\nFrame Time: 0.01\n" + motion;
}

std::string bvhError(const std::string& text) {
  const test::TempFile file("mutated.bvh", text);
  try {
    (void)loadMocapFile(file.path());
  } catch (const MocapError& e) {
    const std::string message = e.what();
    return message.substr(message.rfind('/') + 1);
  }
  return "(accepted)";
}

TEST(MutatedBvh, TheUnmutatedFileIsRead) {
  const test::TempFile file("fine.bvh", bvh("1", "0 90 0 0 0 0\n"));
  EXPECT_EQ(loadMocapFile(file.path()).frames.size(), 1u);
}

TEST(MutatedBvh, TwoToTheSixtyFourFramesIsRefusedBeforeAnyConversion) {
  EXPECT_EQ(bvhError(bvh("18446744073709551616", "0 90 0 0 0 0\n")),
            "mutated.bvh:12: frame count 1.84467e+19 is absurd (at most 1000000000)");
}

TEST(MutatedBvh, TwoToTheSixtyFourInAFrameIsRefused) {
  EXPECT_EQ(bvhError(bvh("1", "0 18446744073709551616 0 0 0 0\n")),
            "mutated.bvh:14: frame 0: channel value 2 (1.84467e+19) is absurd (at most 1e6 in "
            "magnitude)");
  EXPECT_EQ(bvhError(bvh("1", "0 90 0 0 inf 0\n")),
            "mutated.bvh:14: frame 0: channel value 5 is not finite");
}

TEST(MutatedBvh, DeeplyNestedJointsGiveAMessageNotAStackOverflow) {
  std::string text =
      "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n";
  for (int i = 1; i < 100000; ++i) text += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\n";
  const std::string message = bvhError(text);
  EXPECT_NE(message.find(": joints nested deeper than 256 levels"), std::string::npos) << message;
}

// --- MXTP: a stream of good type-02 datagrams with damaged ones in between

using Bytes = std::vector<std::uint8_t>;

Bytes poseDatagram(std::uint32_t sample) {
  MocapFrame frame;
  frame.segments.resize(23);
  for (std::size_t s = 0; s < 23; ++s)
    frame.segments[s].position = Eigen::Vector3d(0.01 * s, 0.0, 1.0 + 0.001 * sample);
  std::vector<Bytes> out;
  mxtp::encodePoseQuaternion(frame, sample, out);
  return out.front();
}

// Writes big-endian float `value` as coordinate `k` (0..6: x y z qw qx qy qz) of item `item`.
void setFloat(Bytes& datagram, std::size_t item, std::size_t k, float value) {
  const auto bits = std::bit_cast<std::uint32_t>(value);
  const std::size_t at = mxtp::kHeaderSize + item * 32 + 4 + 4 * k;
  for (int b = 0; b < 4; ++b) datagram[at + b] = static_cast<std::uint8_t>(bits >> (24 - 8 * b));
}

TEST(MutatedMxtp, NanInfAndHugeFloatsAreDroppedAndCountedAsMalformed) {
  const float kDamaged[] = {std::numeric_limits<float>::quiet_NaN(),
                            std::numeric_limits<float>::infinity(), 3.4e38f, -3.4e38f, 2e4f};
  mxtp::Decoder decoder;
  MocapFrame frame;
  std::vector<double> hand_heights;
  std::uint32_t sample = 1;
  int damaged = 0;
  for (const float value : kDamaged) {
    for (std::size_t k = 0; k < 3; ++k) {  // position x, y, z of the right hand (segment 11)
      EXPECT_TRUE(decoder.feed(poseDatagram(sample++)));
      Bytes bad = poseDatagram(sample++);
      setFloat(bad, 10, k, value);
      EXPECT_FALSE(decoder.feed(bad)) << value << " as coordinate " << k;
      ++damaged;
    }
  }
  EXPECT_TRUE(decoder.feed(poseDatagram(sample++)));
  while (decoder.pop(frame)) {
    EXPECT_FALSE(implausibleValue(frame).has_value()) << *implausibleValue(frame);
    hand_heights.push_back(frame.segments[10].position.z());
  }
  EXPECT_EQ(decoder.stats().malformed, static_cast<std::uint64_t>(damaged));
  EXPECT_EQ(decoder.stats().frames, 16u);
  ASSERT_EQ(hand_heights.size(), 16u);
  // the good frames are the odd samples 1, 3, ... with their own heights
  for (std::size_t i = 0; i < hand_heights.size(); ++i)
    EXPECT_NEAR(hand_heights[i], 1.0 + 0.001 * static_cast<double>(2 * i + 1), 1e-6);
}

TEST(MutatedMxtp, ABigButPlausiblePositionStillPasses) {
  mxtp::Decoder decoder;
  Bytes datagram = poseDatagram(1);
  setFloat(datagram, 0, 0, 9000.0f);  // 9 km from the origin: odd, not damaged
  EXPECT_TRUE(decoder.feed(datagram));
  EXPECT_EQ(decoder.stats().malformed, 0u);
}

// --- the YAML readers (yaml-cpp): block and flow style alike, errors with their line

TEST(MutatedYaml, BvhMappingsAcceptFlowStyleAndNameTheLineOfAnUnknownKey) {
  const BvhMapping flow = parseBvhMapping(
      "{name: mine, require: [A, B], pelvis: Hips, left_hand: \"L Wrist\"}", "m.yaml");
  EXPECT_EQ(flow.name, "mine");
  EXPECT_EQ(flow.require, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(flow.joints[static_cast<std::size_t>(BodyPart::LeftHand)], "L Wrist");
  try {
    parseBvhMapping("name: x\npelvis: Hips\nelbow: E\n", "m.yaml");
    ADD_FAILURE() << "accepted an unknown key";
  } catch (const MocapError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("m.yaml:3: unknown key 'elbow'", 0), 0u) << e.what();
  }
  EXPECT_THROW(parseBvhMapping("pelvis: Hips\npelvis: Root\n", "m.yaml"), MocapError);
  EXPECT_THROW(parseBvhMapping("pelvis: [unclosed\n", "m.yaml"), MocapError);
}

TEST(MutatedYaml, TheImitationConfigReadsTheShippedFileAndRefusesNonFiniteAngles) {
  const std::string path = std::string(MOBIMO_SOURCE_DIR) + "/config/robots/nao_imitation.yaml";
  const RobotImitationConfig config = loadRobotImitationConfig(path);
  EXPECT_EQ(config.soles[0], "l_sole");
  EXPECT_EQ(config.limbs[0].locked, (std::vector<std::string>{"LHand"}));
  ASSERT_FALSE(config.reference.empty());
  std::string text = test::readText(path);
  text.replace(text.find("LShoulderRoll: 1.25"), 19, "LShoulderRoll: .inf");
  try {
    parseRobotImitationConfig(text, "nao.yaml");
    ADD_FAILURE() << "accepted .inf";
  } catch (const ImitationError& e) {
    EXPECT_NE(std::string(e.what()).find("reference joint 'LShoulderRoll': expected a finite "
                                         "number, got '.inf'"),
              std::string::npos)
        << e.what();
  }
}

TEST(MutatedYaml, ADirectoryGivenAsAConfigIsReportedAsSuch) {
  try {
    loadRobotImitationConfig(MOBIMO_SOURCE_DIR);
    ADD_FAILURE() << "accepted a directory";
  } catch (const ImitationError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mobimo::imitation
