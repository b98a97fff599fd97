// libFuzzer target: SRDF text -> core::SemanticDescription; bad input ends in core::ModelError.
#include "fuzz_support.hpp"

#include <mobimo/core/model.hpp>
#include <mobimo/core/semantic.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(mobimo::fuzz::asText(data, size));
  mobimo::fuzz::expectOnly<mobimo::core::ModelError>(
      [&] { (void)mobimo::core::parseSemanticDescription(text, "fuzz.srdf"); });
  return 0;
}
