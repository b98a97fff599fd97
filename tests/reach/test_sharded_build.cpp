// Multi-process build without MPI: K shards built separately, moved as bytes and merged give the
// map of the single-process build, entry for entry (the independent truth), whatever the number
// of shards and TBB threads; bad shards are refused.
#include <mobimo/reach/map_io.hpp>
#include <mobimo/reach/sharded_build.hpp>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "reach_test_support.hpp"

namespace mobimo::reach {
namespace {

using testing::TempDir;

void expectSameMap(const ReachabilityMap& x, const ReachabilityMap& y) {
  EXPECT_EQ(x.shard_count, 1);
  EXPECT_EQ(y.shard_count, 1);
  EXPECT_EQ(x.a_samples, y.a_samples);
  EXPECT_EQ(x.a_swing, y.a_swing);
  EXPECT_EQ(x.entry_cell, y.entry_cell);
  EXPECT_EQ(x.entry_a, y.entry_a);
  EXPECT_EQ(x.entry_b, y.entry_b);
  EXPECT_EQ(x.entry_w, y.entry_w);
  EXPECT_EQ(x.configs_sampled, y.configs_sampled);
  EXPECT_EQ(x.configs_valid, y.configs_valid);
  EXPECT_EQ(x.a_sampled, y.a_sampled);
  EXPECT_EQ(x.b_valid, y.b_valid);
  EXPECT_EQ(shardDefinitionHash(x), shardDefinitionHash(y));
}

// Build `count` shards (each with `threads` TBB threads), serialize, deserialize, merge.
ReachabilityMap buildSharded(const std::string& urdf, BuildParams p, int count, int threads) {
  tbb::global_control c(tbb::global_control::max_allowed_parallelism,
                        static_cast<std::size_t>(threads));
  p.shard_count = count;
  std::vector<ReachabilityMap> built;
  for (int s = count - 1; s >= 0; --s) {  // any order
    p.shard_index = s;
    built.push_back(buildReachabilityMap(urdf, p));
    EXPECT_EQ(built.back().shard_index, s);
  }
  std::vector<std::string> parts;  // what the transport gathers on the root
  for (const ReachabilityMap& m : built) parts.push_back(serializeShard(m));
  return mergeSerializedShards(parts, built.front());
}

BuildParams planarParams(double step, double voxel, double orientation_bin) {
  BuildParams p;
  p.root = "base";
  p.tip = "tip";
  p.mode = ReachMode::Arm;
  p.steps = {{"default", step}};
  p.voxel_size = voxel;
  p.orientation_bin = orientation_bin;
  return p;
}

TEST(ReachShards, PlanarChainMergesToTheSingleProcessMap) {
  TempDir dir;
  // with geometry: self-collision rejects some samples, so shards differ in what they keep
  const std::string urdf =
      testing::writeFile(dir.file("planar3.urdf"), testing::planarUrdf({0.2, 0.15, 0.1}, true));
  for (const double bin : {0.0, 0.3}) {  // faithful (every configuration) and best per cell
    const BuildParams p = planarParams(0.15, 0.04, bin);
    const ReachabilityMap single = buildReachabilityMap(urdf, p);
    ASSERT_GT(single.numEntries(), 100u);
    ASSERT_LT(single.configs_valid, single.configs_sampled);
    for (const int count : {2, 3, 7}) {
      SCOPED_TRACE("orientation bin " + std::to_string(bin) + ", " + std::to_string(count) +
                   " shards");
      expectSameMap(buildSharded(urdf, p, count, count == 3 ? 1 : 2), single);
    }
  }
}

TEST(ReachShards, MoreShardsThanSamples) {
  TempDir dir;
  const std::string urdf =
      testing::writeFile(dir.file("planar2.urdf"), testing::planarUrdf({0.3, 0.2}));
  const BuildParams p = planarParams(1.0, 0.05, 0.3);  // 7 values per joint: 7 part-A samples
  const ReachabilityMap single = buildReachabilityMap(urdf, p);
  expectSameMap(buildSharded(urdf, p, 9, 2), single);  // two shards are empty
}

TEST(ReachShards, NaoDoubleSupportMergesToTheSingleProcessMap) {
  const std::string nao = std::string(MOBIMO_SOURCE_DIR) + "/models/nao.urdf";
  BuildParams p;
  p.root = "r_sole";
  p.tip = "r_gripper";
  p.mode = ReachMode::DoubleSupport;
  p.locked = {"RHand"};
  p.steps = parseStepSpec("legs=0.4,arms=0.6");
  p.voxel_size = 0.02;
  p.orientation_bin = 0.3;
  const ReachabilityMap single = buildReachabilityMap(nao, p);
  ASSERT_GT(single.numEntries(), 1000u);
  expectSameMap(buildSharded(nao, p, 2, 2), single);
  // the stored file of the merged map has the same checksum as the single-process one
  TempDir dir;
  saveReachabilityMap(single, dir.file("single.h5"));
  saveReachabilityMap(buildSharded(nao, p, 3, 1), dir.file("merged.h5"));
  EXPECT_EQ(mapFileChecksum(dir.file("single.h5")), mapFileChecksum(dir.file("merged.h5")));
}

TEST(ReachShards, BadShardsAreRefused) {
  TempDir dir;
  const std::string urdf =
      testing::writeFile(dir.file("planar2.urdf"), testing::planarUrdf({0.3, 0.2}));
  BuildParams p = planarParams(0.3, 0.05, 0.3);
  p.shard_count = 2;
  p.shard_index = 0;
  const ReachabilityMap s0 = buildReachabilityMap(urdf, p);
  p.shard_index = 1;
  const ReachabilityMap s1 = buildReachabilityMap(urdf, p);
  // a shard is not a map: it cannot be stored
  EXPECT_THROW(saveReachabilityMap(s0, dir.file("shard.h5")), MapFileError);
  // missing and duplicated shards
  EXPECT_THROW(mergeReachabilityShards({s0}), std::invalid_argument);
  EXPECT_THROW(mergeReachabilityShards({s0, s0}), std::invalid_argument);
  EXPECT_NO_THROW(mergeReachabilityShards({s1, s0}));
  // corrupt and truncated bytes
  std::string bytes = serializeShard(s1);
  EXPECT_EQ(deserializeShard(bytes, s0).entry_cell, s1.entry_cell);
  std::string flipped = bytes;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x20);
  EXPECT_THROW(deserializeShard(flipped, s0), std::invalid_argument);
  EXPECT_THROW(deserializeShard(bytes.substr(0, bytes.size() - 9), s0), std::invalid_argument);
  EXPECT_THROW(deserializeShard("junk", s0), std::invalid_argument);
  // a shard of another build (other voxel size)
  BuildParams other = p;
  other.voxel_size = 0.04;
  const ReachabilityMap foreign = buildReachabilityMap(urdf, other);
  EXPECT_THROW(deserializeShard(serializeShard(foreign), s0), std::invalid_argument);
  EXPECT_THROW(mergeReachabilityShards({s0, foreign}), std::invalid_argument);
  // impossible shard numbers
  p.shard_index = 2;
  EXPECT_THROW(buildReachabilityMap(urdf, p), std::invalid_argument);
}

}  // namespace
}  // namespace mobimo::reach
