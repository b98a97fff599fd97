// MXTP protocol: the captured packets decode, types 01 and 02 of the same sample agree,
// fragments reassemble in any order, and loss/reorder/duplicate/malformed are counted.
#include <mobimo/imitation/mxtp_protocol.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <numbers>
#include <random>

#include "mocap_test_support.hpp"

namespace mobimo::imitation::mxtp {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes captured(const std::string& name) {
  const std::string path = test::sharedData("mxtp/" + name);
  if (path.empty()) return {};
  const std::string text = test::readText(path);
  return Bytes(text.begin(), text.end());
}

#define MOBIMO_CAPTURED(var, name)  \
  const Bytes var = captured(name); \
  if (var.empty()) GTEST_SKIP() << "shared data mxtp/" << (name) << " not available"

TEST(MxtpHeader, CapturedPacketsHaveTheDocumentedLayout) {
  MOBIMO_CAPTURED(pose, "mxtp02.bin");
  const std::optional<Header> h = parseHeader(pose);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->message_type, 2);
  EXPECT_EQ(h->sample_counter, 0x1a19u);
  EXPECT_EQ(h->datagram_index, 0);
  EXPECT_TRUE(h->last_fragment);
  EXPECT_EQ(h->item_count, 23);
  EXPECT_EQ(h->time_code_ms, 0x6cbdu);
  EXPECT_EQ(h->character_id, 0);
  EXPECT_EQ(h->body_segments, 23);
  EXPECT_EQ(h->payload_size, pose.size() - kHeaderSize);
  EXPECT_EQ(h->payload_size, 23u * 32u);
  // round trip of the header bytes
  Bytes again(kHeaderSize);
  writeHeader(*h, again.data());
  EXPECT_TRUE(std::equal(again.begin(), again.end(), pose.begin()));

  for (const auto& [file, type, items, item_size] :
       {std::tuple{"mxtp01.bin", 1, 23, 28}, std::tuple{"mxtp12.bin", 12, 1, 0},
        std::tuple{"mxtp13.bin", 13, 0, 0}}) {
    const Bytes d = captured(file);
    const std::optional<Header> hh = parseHeader(d);
    ASSERT_TRUE(hh.has_value()) << file;
    EXPECT_EQ(hh->message_type, type) << file;
    EXPECT_EQ(hh->item_count, items) << file;
    EXPECT_EQ(hh->payload_size, d.size() - kHeaderSize) << file;
    if (item_size != 0) {
      EXPECT_EQ(hh->payload_size, std::size_t(items * item_size)) << file;
    }
  }
}

TEST(MxtpDecoder, CapturedPoseDecodesInBothFormats) {
  MOBIMO_CAPTURED(quaternion, "mxtp02.bin");
  MOBIMO_CAPTURED(euler, "mxtp01.bin");
  Decoder a, b;
  ASSERT_TRUE(a.feed(quaternion));
  ASSERT_TRUE(b.feed(euler));
  MocapFrame fa, fb;
  ASSERT_TRUE(a.pop(fa));
  ASSERT_TRUE(b.pop(fb));
  EXPECT_EQ(fa.index, 0x1a19);
  EXPECT_DOUBLE_EQ(fa.time, 27.837);
  ASSERT_EQ(fa.segments.size(), 23u);
  ASSERT_EQ(fb.segments.size(), 23u);
  // pelvis 1.05 m above the floor, feet at the floor
  EXPECT_NEAR(fa.segments[0].position.z(), 1.048, 1e-3);
  EXPECT_LT(fa.segments[18].position.z(), 0.06);  // RightToe
  // the Euler message (cm, Y-up) is the same pose as the quaternion message (m, Z-up)
  for (std::size_t s = 0; s < 23; ++s) {
    EXPECT_LT((fa.segments[s].position - fb.segments[s].position).norm(), 1e-4) << s;
    EXPECT_LT(fa.segments[s].orientation.angularDistance(fb.segments[s].orientation), 1e-4) << s;
  }
  EXPECT_EQ(a.metadata().segment_names[14], "LeftHand");
  EXPECT_EQ(a.stats().packets, 1u);
  EXPECT_EQ(a.stats().frames, 1u);
  EXPECT_EQ(a.stats().malformed, 0u);
}

TEST(MxtpDecoder, CapturedMetadataAndScale) {
  MOBIMO_CAPTURED(meta, "mxtp12.bin");
  MOBIMO_CAPTURED(scale, "mxtp13.bin");
  Decoder d;
  ASSERT_TRUE(d.feed(meta));
  ASSERT_TRUE(d.feed(scale));
  EXPECT_NE(d.metadataText().find("name:Factory\n"), std::string::npos);
  ASSERT_EQ(d.metadata().segment_names.size(), 23u);
  EXPECT_EQ(d.metadata().segment_names, mvnSegmentNames());
  const MocapFrame* npose = d.metadata().calibrationFrame("npose");
  ASSERT_NE(npose, nullptr);
  EXPECT_NEAR(npose->segments[0].position.z(), 1.0521, 1e-4);
  EXPECT_NEAR(npose->segments[14].position.y(), 0.8244, 1e-4);  // LeftHand, N-pose
  EXPECT_EQ(d.stats().frames, 0u);
  EXPECT_EQ(d.stats().malformed, 0u);
}

MocapFrame syntheticFrame(std::size_t segments, double time) {
  MocapFrame f;
  f.time = time;
  f.segments.resize(segments);
  for (std::size_t s = 0; s < segments; ++s) {
    f.segments[s].position = Eigen::Vector3d(0.01 * s, -0.02 * s, 1.0 + time);
    f.segments[s].orientation = Eigen::Quaterniond(
        Eigen::AngleAxisd(0.01 * s + time, Eigen::Vector3d(1, 2, 3).normalized()));
  }
  return f;
}

TEST(MxtpDecoder, FragmentsReassembleInAnyOrder) {
  // 63 segments (body + fingers) at 10 segments per datagram: 7 fragments
  const MocapFrame frame = syntheticFrame(63, 0.5);
  std::vector<Bytes> datagrams;
  encodePoseQuaternion(frame, 7, datagrams, 320);
  ASSERT_EQ(datagrams.size(), 7u);
  EXPECT_TRUE(parseHeader(datagrams.back())->last_fragment);
  EXPECT_FALSE(parseHeader(datagrams.front())->last_fragment);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Bytes> shuffled = datagrams;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    shuffled.push_back(shuffled[2]);  // a repeated fragment is harmless
    Decoder d;
    for (const Bytes& b : shuffled) ASSERT_TRUE(d.feed(b));
    MocapFrame out;
    ASSERT_TRUE(d.pop(out)) << trial;
    EXPECT_FALSE(d.pop(out));
    ASSERT_EQ(out.segments.size(), 63u);
    for (std::size_t s = 0; s < 63; ++s) {
      EXPECT_LT((out.segments[s].position - frame.segments[s].position).norm(), 1e-6);
      EXPECT_LT(out.segments[s].orientation.angularDistance(frame.segments[s].orientation), 1e-6);
    }
    EXPECT_EQ(d.stats().frames, 1u);
  }
  // a missing fragment: no frame
  Decoder d;
  for (std::size_t k = 0; k < datagrams.size(); ++k)
    if (k != 3) d.feed(datagrams[k]);
  MocapFrame out;
  EXPECT_FALSE(d.pop(out));
}

TEST(MxtpDecoder, CountsLossReorderAndDuplicates) {
  Decoder d;
  std::vector<Bytes> sample(20);
  for (std::uint32_t s = 0; s < 20; ++s) {
    std::vector<Bytes> out;
    encodePoseQuaternion(syntheticFrame(23, s * 0.01), 100 + s, out);
    sample[s] = out[0];
  }
  // order: 0 1 2 4 3 5 5 7 8 9 ... (6 lost, 3 late, 5 twice, 1 again after 9)
  const std::vector<int> order = {0,  1,  2,  4,  3,  5,  5,  7,  8,  9, 1,
                                  10, 11, 12, 13, 14, 15, 16, 17, 18, 19};
  std::vector<std::int64_t> emitted;
  MocapFrame f;
  for (const int k : order) {
    d.feed(sample[static_cast<std::size_t>(k)]);
    while (d.pop(f)) emitted.push_back(f.index);
  }
  EXPECT_EQ(d.stats().packets, order.size());
  EXPECT_EQ(d.stats().lost, 1u);
  EXPECT_EQ(d.stats().reordered, 1u);
  EXPECT_EQ(d.stats().duplicated, 2u);
  EXPECT_EQ(d.stats().frames, 18u);
  EXPECT_TRUE(std::is_sorted(emitted.begin(), emitted.end()));
  EXPECT_EQ(emitted.size(), 18u);
}

TEST(MxtpDecoder, GarbageOversizeAndUnknownTypes) {
  const Bytes good = [] {
    std::vector<Bytes> out;
    encodePoseQuaternion(syntheticFrame(23, 0.0), 1, out);
    return out[0];
  }();
  Decoder d;
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> byte(0, 255);
  int malformed = 0;
  for (int k = 0; k < 200; ++k) {  // random bytes of random length
    Bytes junk(static_cast<std::size_t>(1 + k * 7));
    for (auto& b : junk) b = static_cast<std::uint8_t>(byte(rng));
    EXPECT_FALSE(d.feed(junk));
    ++malformed;
  }
  Bytes truncated(good.begin(), good.end() - 5);  // payload shorter than declared
  EXPECT_FALSE(d.feed(truncated));
  Bytes trailing = good;  // bytes beyond the declared payload
  trailing.insert(trailing.end(), 9000, 0x55);
  EXPECT_FALSE(d.feed(trailing));
  Bytes huge(kMaxDatagramSize + 1, 0);  // larger than UDP allows
  std::copy(good.begin(), good.end(), huge.begin());
  EXPECT_FALSE(d.feed(huge));
  Bytes wrong_items = good;  // 22 items claimed for 23 items' bytes
  wrong_items[11] = 22;
  EXPECT_FALSE(d.feed(wrong_items));
  Bytes bad_id = good;  // segment id 99
  bad_id[kHeaderSize + 3] = 99;
  EXPECT_FALSE(d.feed(bad_id));
  Bytes nan_value = good;
  nan_value[kHeaderSize + 4] = 0x7f;
  nan_value[kHeaderSize + 5] = 0xc0;
  EXPECT_FALSE(d.feed(nan_value));
  malformed += 6;
  EXPECT_EQ(d.stats().frames, 0u);
  // an unknown type (99) with a payload, then a pose message in the same datagram
  Bytes unknown(kHeaderSize + 17, 0xab);
  Header h;
  h.message_type = 99;
  h.payload_size = 17;
  writeHeader(h, unknown.data());
  Bytes combined = unknown;
  combined.insert(combined.end(), good.begin(), good.end());
  EXPECT_TRUE(d.feed(combined));
  EXPECT_EQ(d.stats().skipped, 1u);
  EXPECT_EQ(d.stats().frames, 1u);
  EXPECT_EQ(d.stats().malformed, static_cast<std::uint64_t>(malformed));
  EXPECT_EQ(d.stats().packets, static_cast<std::uint64_t>(malformed + 1));
}

TEST(MxtpDecoder, JointAnglesAndCentreOfMassJoinTheirSample) {
  Decoder d;
  Bytes com(kHeaderSize + 12);
  Header h;
  h.message_type = kCenterOfMass;
  h.sample_counter = 5;
  h.item_count = 1;
  h.payload_size = 12;
  writeHeader(h, com.data());
  const auto putFloat = [](Bytes& b, std::size_t at, float v) {
    const auto u = std::bit_cast<std::uint32_t>(v);
    for (int k = 0; k < 4; ++k)
      b[at + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(u >> (24 - 8 * k));
  };
  putFloat(com, 24, 0.1f);
  putFloat(com, 28, 0.2f);
  putFloat(com, 32, 0.9f);
  Bytes angles(kHeaderSize + 20, 0);
  h.message_type = kJointAngles;
  h.payload_size = 20;
  writeHeader(h, angles.data());
  angles[27] = 1;
  angles[31] = 2;
  putFloat(angles, 32, 90.0f);
  ASSERT_TRUE(d.feed(com));
  ASSERT_TRUE(d.feed(angles));
  std::vector<Bytes> pose;
  encodePoseQuaternion(syntheticFrame(23, 0.0), 5, pose);
  ASSERT_TRUE(d.feed(pose[0]));
  MocapFrame f;
  ASSERT_TRUE(d.pop(f));
  ASSERT_TRUE(f.center_of_mass.has_value());
  EXPECT_NEAR(f.center_of_mass->z(), 0.9, 1e-6);
  ASSERT_EQ(f.joint_angles.size(), 3u);
  EXPECT_NEAR(f.joint_angles[0], std::numbers::pi / 2, 1e-6);
  EXPECT_EQ(d.metadata().joint_names, std::vector<std::string>{"1-2"});
}

}  // namespace
}  // namespace mobimo::imitation::mxtp
