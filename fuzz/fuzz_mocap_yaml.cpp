// libFuzzer target: the imitation's YAML readers, a BVH mapping and a robot imitation config
// (the first input byte chooses). Bad input ends in MocapError / ImitationError.
#include "fuzz_support.hpp"

#include <mobimo/imitation/bvh_reader.hpp>
#include <mobimo/imitation/imitation_config.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(mobimo::fuzz::asText(data + 1, size - 1));
  if (data[0] % 2 == 0)
    mobimo::fuzz::expectOnly<mobimo::imitation::MocapError>(
        [&] { (void)mobimo::imitation::parseBvhMapping(text, "fuzz.yaml"); });
  else
    mobimo::fuzz::expectOnly<mobimo::imitation::ImitationError>(
        [&] { (void)mobimo::imitation::parseRobotImitationConfig(text, "fuzz.yaml"); });
  return 0;
}
