// Corrupt map files (issue 13, found by fuzz_reach_map): a dataset whose extent claims 2^36
// values made the reader allocate 64 GiB; it must be a MapFileError naming the dataset.
#include <mobimo/reach/map_io.hpp>

#include <gtest/gtest.h>

#include <string>

namespace mobimo::reach {
namespace {

const std::string kCorrupt =
    std::string(MOBIMO_SOURCE_DIR) + "/tests/reach/data/corrupt_extent_irm.h5";

TEST(MapIoCorrupt, AnExtentLargerThanTheFileCanHoldIsRefused) {
  try {
    if (mapFileKind(kCorrupt) == "irm")
      (void)loadInverseReachabilityMap(kCorrupt);
    else
      (void)loadReachabilityMap(kCorrupt);
    ADD_FAILURE() << "a corrupt map was accepted";
  } catch (const MapFileError& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos) << e.what();
  }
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
