// libFuzzer target: a world file (rooms, furniture, objects, persons, robot) -> WorldDescription;
// bad input ends in world::WorldError. Relative paths resolve in the repository, as for
// worlds/*.yaml; the reader only checks that they exist.
#include "fuzz_support.hpp"

#include <mobimo/world/world.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(mobimo::fuzz::asText(data, size));
  mobimo::fuzz::expectOnly<mobimo::world::WorldError>([&] {
    const mobimo::world::WorldDescription world = mobimo::world::parseWorld(
        text, "fuzz.yaml", MOBIMO_SOURCE_DIR "/worlds", MOBIMO_SOURCE_DIR);
    if (!mobimo::fuzz::plausible(world.bounds_min, 1e300) ||
        !mobimo::fuzz::plausible(world.bounds_max, 1e300))
      mobimo::fuzz::fail("world accepted with non-finite bounds");
  });
  return 0;
}
