// libFuzzer target: a BVH file, read to the end (at most 10,000 frames); bad input ends in
// imitation::MocapError, and every frame read has finite, plausible values.
#include "fuzz_support.hpp"

#include <mobimo/imitation/bvh_reader.hpp>
#include <mobimo/imitation/frame_check.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static mobimo::fuzz::ScratchFile file(".bvh");
  const std::string& path = file.write(data, size);
  mobimo::fuzz::expectOnly<mobimo::imitation::MocapError>([&] {
    mobimo::imitation::BvhReader reader(path);
    for (const mobimo::imitation::MocapFrame& calibration : reader.metadata().calibration)
      if (const auto bad = mobimo::imitation::implausibleValue(calibration))
        mobimo::fuzz::fail("rest frame accepted with " + *bad);
    mobimo::imitation::MocapFrame frame;
    for (int n = 0; n < 10000 && reader.next(frame); ++n)
      if (const auto bad = mobimo::imitation::implausibleValue(frame))
        mobimo::fuzz::fail("frame accepted with " + *bad);
  });
  return 0;
}
