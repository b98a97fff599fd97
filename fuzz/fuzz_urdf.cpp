// libFuzzer target: URDF text -> core::Model and the collision geometry of the same text.
// Bad input must end in core::ModelError (or collision::GeometryError for meshes).
#include "fuzz_support.hpp"

#include <mobimo/collision/shapes.hpp>
#include <mobimo/collision/urdf_geometry.hpp>
#include <mobimo/core/model.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(mobimo::fuzz::asText(data, size));
  bool parsed = false;
  mobimo::fuzz::expectOnly<mobimo::core::ModelError>([&] {
    const mobimo::core::Model model = mobimo::core::buildModelFromUrdfString(xml, "fuzz.urdf");
    parsed = true;
    for (int i = 0; i < model.nq; ++i)
      if (std::isnan(model.lower_limits[i]) || std::isnan(model.upper_limits[i]))
        mobimo::fuzz::fail("a NaN joint limit was accepted");
  });
  if (!parsed) return 0;
  // meshes are looked up in a folder that does not exist, so no file is read
  mobimo::fuzz::expectOnly<mobimo::core::ModelError, mobimo::collision::GeometryError>([&] {
    (void)mobimo::collision::readUrdfCollisionGeometryFromString(xml, "/nonexistent-mobimo-fuzz",
                                                                 "fuzz.urdf");
  });
  return 0;
}
