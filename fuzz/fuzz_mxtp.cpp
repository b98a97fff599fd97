// libFuzzer target: a stream of MXTP datagrams (the input split before each "MXTP" magic) fed to
// the decoder. Datagrams are dropped or decoded, never crash it, and every frame it emits has
// finite, plausible values.
#include "fuzz_support.hpp"

#include <mobimo/imitation/frame_check.hpp>
#include <mobimo/imitation/mxtp_protocol.hpp>

#include <span>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = mobimo::fuzz::asText(data, size);
  mobimo::imitation::mxtp::Decoder decoder;
  mobimo::imitation::MocapFrame frame;
  std::size_t begin = 0;
  while (begin < size) {
    std::size_t end = text.find("MXTP", begin + 1);
    if (end == std::string_view::npos) end = size;
    decoder.feed(std::span<const std::uint8_t>(data + begin, end - begin));
    while (decoder.pop(frame))
      if (const auto bad = mobimo::imitation::implausibleValue(frame))
        mobimo::fuzz::fail("MXTP frame emitted with " + *bad);
    begin = end;
  }
  const mobimo::imitation::mxtp::MxtpStats& stats = decoder.stats();
  if (stats.malformed > stats.packets) mobimo::fuzz::fail("more malformed datagrams than packets");
  return 0;
}
