#pragma once
// EEG recordings on disk: EDF/EDF+/BDF/BDF+ through EDFlib (read and write, with annotations) and
// GDF (the BCI Competition IV 2a format) through BioSig (read). A Recording is plain data: channel
// names, one common sampling rate, the samples (channels x samples, microvolts) and the
// annotations (trial cues). Bad files throw SignalError with "FILE: reason".
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace mobimo::bci {

/// A file that cannot be read or written: the message names the file and the cause.
class SignalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Annotation {
  double onset_s = 0.0;
  double duration_s = -1.0;  ///< negative: no duration
  std::string text;
};

struct ChannelInfo {
  std::string name;
  double rate_hz = 0.0;
  long long samples = 0;
  std::string unit;  ///< as written in the file ("uV", "mV", ...)
  double physical_min = 0.0;
  double physical_max = 0.0;
};

/// What `mobimo bci info` prints: the header without the samples.
struct RecordingInfo {
  std::string format;  ///< "EDF", "EDF+", "BDF", "BDF+", "GDF"
  std::vector<ChannelInfo> channels;
  double duration_s = 0.0;
  std::vector<Annotation> annotations;
};

struct Recording {
  std::vector<std::string> channels;
  double rate_hz = 0.0;
  Eigen::MatrixXf data;  ///< channels x samples [uV]
  std::vector<Annotation> annotations;

  long samples() const { return static_cast<long>(data.cols()); }
  double durationS() const { return rate_hz > 0 ? static_cast<double>(data.cols()) / rate_hz : 0; }
  /// Index of a channel by 10-20 name (case-insensitive), nullopt when absent.
  std::optional<int> channelIndex(const std::string& name) const;
};

/// Header facts and annotations (format chosen by the file's first bytes, not its extension).
RecordingInfo readInfo(const std::string& path);

/// All signals at one rate: channels sampled at another rate than `rate_hz` are resampled to it
/// (polyphase, see preprocess.hpp); without `rate_hz` every channel must share one rate.
/// Physical units are converted to microvolts where the unit is V, mV, uV or nV.
Recording readRecording(const std::string& path, std::optional<double> rate_hz = std::nullopt);

enum class EdfFlavor { EdfPlus, BdfPlus };

/// Writes EDF+ (16 bit) or BDF+ (24 bit) with one-second data records; the rate must be an
/// integer; a last incomplete record is padded with zeros. Physical ranges are the data's range
/// (symmetric, at least 1 uV). Annotations go into the EDF+ annotation signal.
void writeEdf(const std::string& path, const Recording& recording,
              EdfFlavor flavor = EdfFlavor::EdfPlus);

}  // namespace mobimo::bci
