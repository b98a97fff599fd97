// libFuzzer target: an EEG file (EDF/EDF+, BDF/BDF+ through EDFlib; GDF through BioSig, chosen by
// the first bytes) -> bci::readInfo and bci::readRecording; bad input ends in bci::SignalError.
// Every sample of an accepted recording must be finite.
#include "fuzz_support.hpp"

#include <mobimo/bci/signal.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static mobimo::fuzz::ScratchFile file(".edf");
  const std::string& path = file.write(data, size);
  mobimo::fuzz::expectOnly<mobimo::bci::SignalError>([&] {
    (void)mobimo::bci::readInfo(path);
    const mobimo::bci::Recording recording = mobimo::bci::readRecording(path);
    if (!recording.data.allFinite())
      mobimo::fuzz::fail("recording accepted with a non-finite sample");
    if (!(recording.rate_hz > 0.0) || !std::isfinite(recording.rate_hz))
      mobimo::fuzz::fail("recording accepted with a sampling rate of " +
                         std::to_string(recording.rate_hz));
  });
  return 0;
}
