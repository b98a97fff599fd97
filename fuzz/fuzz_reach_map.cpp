// libFuzzer target: an HDF5 reachability or inverse reachability map file (mapFileKind chooses
// the loader); bad input ends in reach::MapFileError.
#include "fuzz_support.hpp"

#include <mobimo/reach/map_io.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static mobimo::fuzz::ScratchFile file(".h5");
  const std::string& path = file.write(data, size);
  mobimo::fuzz::expectOnly<mobimo::reach::MapFileError>([&] {
    if (mobimo::reach::mapFileKind(path) == "irm")
      (void)mobimo::reach::loadInverseReachabilityMap(path);
    else
      (void)mobimo::reach::loadReachabilityMap(path);
  });
  return 0;
}
