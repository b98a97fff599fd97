// libFuzzer target: PDDL problem text against the shipped domestic domain; bad input ends in
// assist::PddlError.
#include "fuzz_support.hpp"

#include <mobimo/assist/pddl.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const mobimo::assist::Domain domain =
      mobimo::assist::loadDomain(MOBIMO_SOURCE_DIR "/scenes/assist/domestic.pddl");
  const std::string_view text = mobimo::fuzz::asText(data, size);
  mobimo::fuzz::expectOnly<mobimo::assist::PddlError>(
      [&] { (void)mobimo::assist::parseProblem(text, domain, "fuzz-problem.pddl"); });
  return 0;
}
