#include "mobimo/bci/trials.hpp"

#include <cmath>
#include <stdexcept>

#include "mobimo/bci/synth.hpp"

namespace mobimo::bci {

Trials cutTrials(const Recording& recording, const TrialWindow& window) {
  Trials out;
  const long length = std::lround(window.length_s * recording.rate_hz);
  for (const Annotation& a : recording.annotations) {
    const auto task = parseTask(a.text);
    if (!task) continue;
    const long start = std::lround((a.onset_s + window.start_s) * recording.rate_hz);
    if (start < 0 || start + length > recording.samples()) continue;
    out.x.push_back(recording.data.middleCols(start, length));
    out.y.push_back(static_cast<int>(*task));
  }
  if (out.y.empty()) {
    throw std::invalid_argument(
        "no mental-task cue (right_hand, feet, rotation, words, rest) "
        "with a complete window in the recording");
  }
  return out;
}

void append(Trials& into, const Trials& more) {
  into.x.insert(into.x.end(), more.x.begin(), more.x.end());
  into.y.insert(into.y.end(), more.y.begin(), more.y.end());
}

}  // namespace mobimo::bci
