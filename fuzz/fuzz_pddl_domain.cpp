// libFuzzer target: PDDL domain text; bad input ends in assist::PddlError.
#include "fuzz_support.hpp"

#include <mobimo/assist/pddl.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = mobimo::fuzz::asText(data, size);
  mobimo::fuzz::expectOnly<mobimo::assist::PddlError>(
      [&] { (void)mobimo::assist::parseDomain(text, "fuzz-domain.pddl"); });
  return 0;
}
