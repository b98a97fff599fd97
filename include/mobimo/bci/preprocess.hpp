#pragma once
// Preprocessing that runs offline on a whole recording and online sample by sample with the same
// result (every stage is causal and keeps its state between calls):
//   channel selection by 10-20 name -> resampling to the decoder's rate (250 Hz) ->
//   causal Butterworth band-pass -> exponential moving standardisation (braindecode's
//   exponential_moving_standardize: pandas' adjusted EWM mean and variance, factor 1e-3).
// Each stage takes blocks of channels x samples; splitting a signal into any blocks gives the
// same output as one call on the whole signal (tested).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mobimo/bci/signal.hpp"

namespace mobimo::bci {

/// Rows of `names` in `available` (case-insensitive); throws std::invalid_argument naming the
/// first missing channel.
std::vector<int> channelRows(const std::vector<std::string>& available,
                             const std::vector<std::string>& names);
/// The recording restricted to `names`, in that order.
Recording selectChannels(const Recording& recording, const std::vector<std::string>& names);

/// Rational resampling by L/M = to/from (reduced) with a Kaiser-windowed sinc low-pass
/// (cut-off at 0.45 of the lower Nyquist rate, 60 dB stop band) centred on a whole output
/// sample, polyphase, streaming.
/// Output sample n corresponds to input time n*M/L minus the filter's group delay, which
/// `delaySamples()` reports in output samples.
class Resampler {
 public:
  Resampler(int channels, double from_hz, double to_hz);
  /// Consumes `in` (channels x n) and returns the output samples that became complete.
  Eigen::MatrixXf process(const Eigen::MatrixXf& in);
  int up() const { return up_; }
  int down() const { return down_; }
  double delaySamples() const;
  /// Offline: the whole signal with the filter delay removed (output time = input time),
  /// round(n * to / from) samples.
  static Eigen::MatrixXf resample(const Eigen::MatrixXf& in, double from_hz, double to_hz);

 private:
  int channels_, up_, down_, taps_per_phase_;
  int delay_ = 0;              // output samples
  std::vector<float> filter_;  // length up_*taps_per_phase_, gain up_
  Eigen::MatrixXf history_;    // channels x taps_per_phase_ (newest last)
  long long phase_ = 0;        // next output's position on the upsampled grid
  long long consumed_ = 0;     // input samples seen
};

/// Causal band-pass: Butterworth high-pass and low-pass of order `order` (even) as cascaded
/// biquads (bilinear transform with pre-warping), direct form II transposed, per channel.
class BandpassFilter {
 public:
  BandpassFilter(int channels, double rate_hz, double low_hz, double high_hz, int order = 4);
  void process(Eigen::Ref<Eigen::MatrixXf> block);  ///< in place, channels x n
  /// |H(e^{jw})| at `hz` from the sections' coefficients (for tests and docs).
  double magnitude(double hz) const;

 private:
  struct Biquad {
    double b0, b1, b2, a1, a2;
  };
  std::vector<Biquad> sections_;
  Eigen::MatrixXd state_;  // (2 * sections) x channels
  double rate_hz_;
};

/// braindecode's exponential moving standardisation: mean m_t and variance v_t are pandas'
/// adjusted exponentially weighted means (alpha = factor) of x and of (x - m_t)^2;
/// out = (x - m_t) / max(eps, sqrt(v_t)).
class ExponentialStandardizer {
 public:
  explicit ExponentialStandardizer(int channels, double factor = 1e-3, double eps = 1e-4);
  void process(Eigen::Ref<Eigen::MatrixXf> block);  ///< in place

 private:
  double factor_, eps_;
  Eigen::ArrayXd mean_num_, var_num_;
  double weight_ = 0.0;  // sum of (1-alpha)^i, shared by every channel
};

struct PreprocessOptions {
  std::vector<std::string> channels;  ///< empty: keep all
  double rate_hz = 250.0;
  double low_hz = 4.0;
  double high_hz = 38.0;  ///< braindecode's BCI IV 2a example: 4-38 Hz
  double standardize_factor = 1e-3;
};

/// The whole chain, streaming. Built for the input's channel names and rate.
class Preprocessor {
 public:
  Preprocessor(const std::vector<std::string>& input_channels, double input_rate_hz,
               const PreprocessOptions& options);
  /// input channels x n -> selected channels x m at options.rate_hz
  Eigen::MatrixXf process(const Eigen::MatrixXf& block);
  const std::vector<std::string>& channels() const { return names_; }
  double rateHz() const { return options_.rate_hz; }

 private:
  PreprocessOptions options_;
  std::vector<int> rows_;
  std::vector<std::string> names_;
  bool resample_;
  Resampler resampler_;
  BandpassFilter bandpass_;
  ExponentialStandardizer standardizer_;
};

/// Offline: the chain over a whole recording (annotations kept, times unchanged).
Recording preprocess(const Recording& recording, const PreprocessOptions& options);

}  // namespace mobimo::bci
