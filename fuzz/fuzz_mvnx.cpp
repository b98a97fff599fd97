// libFuzzer target: an MVNX file, read to the end; bad input ends in imitation::MocapError, and
// every frame read has finite, plausible values.
#include "fuzz_support.hpp"

#include <mobimo/imitation/frame_check.hpp>
#include <mobimo/imitation/mvnx_reader.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static mobimo::fuzz::ScratchFile file(".mvnx");
  const std::string& path = file.write(data, size);
  mobimo::fuzz::expectOnly<mobimo::imitation::MocapError>([&] {
    mobimo::imitation::MvnxOptions options;
    options.buffer_bytes = 4096;  // small, so that tags straddle buffer refills
    mobimo::imitation::MvnxReader reader(path, options);
    for (const mobimo::imitation::MocapFrame& calibration : reader.metadata().calibration)
      if (const auto bad = mobimo::imitation::implausibleValue(calibration))
        mobimo::fuzz::fail("calibration frame accepted with " + *bad);
    mobimo::imitation::MocapFrame frame;
    while (reader.next(frame))
      if (const auto bad = mobimo::imitation::implausibleValue(frame))
        mobimo::fuzz::fail("frame accepted with " + *bad);
  });
  return 0;
}
