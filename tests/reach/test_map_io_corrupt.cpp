// Corrupt map files (issue 13, found by fuzz_reach_map). libhdf5 1.10 is not safe against corrupt
// metadata: two fuzzed files made it allocate more than 2 GB while opening and divide by zero in
// H5Dread. Map files are therefore sealed (the HDF5 user block holds the file size and a hash of
// every later byte) and the seal is checked before libhdf5 reads anything: these tests take files
// whose bytes are known to be damaged and require the refusal, with its cause.
#include <mobimo/reach/map_io.hpp>
#include <mobimo/reach/reachability_map.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "reach_test_support.hpp"

namespace mobimo::reach {
namespace {

namespace fs = std::filesystem;
const std::string kData = std::string(MOBIMO_SOURCE_DIR) + "/tests/reach/data/";

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << path << " (a file of this repository)";
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// The message of the MapFileError that loading `path` throws ("" when it loads).
std::string refusal(const std::string& path, bool inverse = false) {
  try {
    if (inverse)
      (void)loadInverseReachabilityMap(path);
    else
      (void)loadReachabilityMap(path);
  } catch (const MapFileError& e) {
    return e.what();
  }
  return "";
}

// A small real map: a planar two-link arm, written by saveReachabilityMap.
std::string writeSmallMap(const testing::TempDir& dir) {
  const std::string urdf =
      testing::writeFile(dir.file("planar.urdf"), testing::planarUrdf({0.3, 0.2}));
  BuildParams p;
  p.root = "base";
  p.tip = "tip";
  p.mode = ReachMode::Arm;
  p.steps = {{"default", 0.3}};
  p.voxel_size = 0.1;
  const std::string path = dir.file("planar_rm.h5");
  saveReachabilityMap(buildReachabilityMap(urdf, p), path);
  return path;
}

std::uint64_t littleEndianAt(const std::string& bytes, std::size_t at) {
  std::uint64_t v = 0;
  for (std::size_t i = 8; i-- > 0;) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

// The two fuzzed files that crashed inside libhdf5 (written before maps were sealed): refused by
// the seal check, so libhdf5 never opens them. Without the check the second one is a SIGFPE that
// kills this test.
TEST(MapIoCorrupt, FilesThatCrashedLibhdf5AreRefusedBeforeItOpensThem) {
  for (const char* name : {"libhdf5_oom_irm.h5", "libhdf5_sigfpe_irm.h5"}) {
    ASSERT_TRUE(fs::exists(kData + name)) << name << " (a file of this repository)";
    const std::string what = refusal(kData + name, true);
    EXPECT_NE(what.find("no mobimo seal"), std::string::npos) << name << ": " << what;
    EXPECT_NE(what.find(name), std::string::npos) << what;
  }
}

// The seal's layout, checked against the bytes on disk: the magic, the file size as
// std::filesystem reports it, and HDF5's signature at 512 (where libhdf5 puts the superblock
// after a 512-byte user block).
TEST(MapIoCorrupt, ASavedMapCarriesItsSizeAndTheHdf5SuperblockAfterTheSeal) {
  const testing::TempDir dir;
  const std::string path = writeSmallMap(dir);
  const std::string bytes = readBytes(path);
  ASSERT_GT(bytes.size(), 1024u);
  EXPECT_EQ(bytes.substr(0, 16), "MOBIMO MAP SEAL\n");
  EXPECT_EQ(littleEndianAt(bytes, 16), fs::file_size(path));
  EXPECT_EQ(bytes.substr(512, 8), std::string("\x89HDF\r\n\x1a\n", 8));
  EXPECT_NO_THROW(verifyMapFileSeal(path));
  EXPECT_EQ(loadReachabilityMap(path).voxel_size, 0.1);
}

// One changed byte anywhere (seal, superblock, metadata, data, last byte), a truncated or an
// extended file: each refused, naming the cause.
TEST(MapIoCorrupt, AnyDamagedByteIsRefusedBySeal) {
  const testing::TempDir dir;
  const std::string path = writeSmallMap(dir);
  const std::string intact = readBytes(path);
  const std::string damaged = dir.file("damaged.h5");
  for (const std::size_t at :
       {std::size_t{3}, std::size_t{20}, std::size_t{28}, std::size_t{40}, std::size_t{520},
        std::size_t{700}, intact.size() / 2, intact.size() - 1}) {
    std::string bytes = intact;
    bytes[at] = static_cast<char>(bytes[at] ^ 0x10);
    writeBytes(damaged, bytes);
    const std::string what = refusal(damaged);
    EXPECT_FALSE(what.empty()) << "byte " << at << " changed and the map was read";
    const char* cause = at < 16 ? "no mobimo seal" : at < 24 ? "sealed at" : "seal mismatch";
    EXPECT_NE(what.find(cause), std::string::npos) << "byte " << at << ": " << what;
  }
  writeBytes(damaged, intact.substr(0, intact.size() - 1));
  EXPECT_NE(refusal(damaged).find("truncated"), std::string::npos) << refusal(damaged);
  writeBytes(damaged, intact + '\0');
  EXPECT_NE(refusal(damaged).find("extended"), std::string::npos) << refusal(damaged);
  writeBytes(damaged, intact.substr(0, 100));
  EXPECT_NE(refusal(damaged).find("no mobimo seal"), std::string::npos) << refusal(damaged);
}

// Found by fuzz_reach_map: a dataset whose extent claims 2^36 values made the reader allocate
// 64 GiB. The file is the fuzzer's change made to the sealed seed (fuzz/corpus/reach_map/
// omnirob_arm_rm.h5: the dataspace of a 754-value entry dataset, at byte 14510, set to 2^36),
// sealed again here so that it passes the seal and reaches the reader's extent check: a
// MapFileError naming the dataset and the extent, not an allocation.
TEST(MapIoCorrupt, AnExtentLargerThanTheFileCanHoldIsRefused) {
  const testing::TempDir dir;
  const std::string copy = dir.file("corrupt_extent_rm.h5");
  fs::copy_file(kData + "corrupt_extent_rm.h5", copy);
  sealMapFile(copy);
  const std::string what = refusal(copy);
  EXPECT_NE(what.find("values, more than a"), std::string::npos) << what;
  EXPECT_NE(what.find("-byte file can hold (corrupt)"), std::string::npos) << what;
}

TEST(MapIoCorrupt, ADirectoryIsReportedAsSuch) {
  try {
    (void)loadReachabilityMap(MOBIMO_SOURCE_DIR);
    ADD_FAILURE() << "a directory was accepted";
  } catch (const MapFileError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory, not a map file"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace mobimo::reach
