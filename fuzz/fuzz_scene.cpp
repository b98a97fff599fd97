// libFuzzer target: scene YAML -> scene::Scene; bad input ends in scene::SceneError.
#include "fuzz_support.hpp"

#include <mobimo/scene/scene.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(mobimo::fuzz::asText(data, size));
  mobimo::fuzz::expectOnly<mobimo::scene::SceneError>([&] {
    const mobimo::scene::Scene scene = mobimo::scene::parseScene(
        text, "fuzz.yaml", MOBIMO_SOURCE_DIR "/scenes/plan", MOBIMO_SOURCE_DIR);
    if (!mobimo::fuzz::plausible(scene.bounds_min, 1e300) ||
        !mobimo::fuzz::plausible(scene.bounds_max, 1e300))
      mobimo::fuzz::fail("scene accepted with non-finite bounds");
  });
  return 0;
}
