#include "mobimo/bci/preprocess.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>

namespace mobimo::bci {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// zeroth-order modified Bessel function of the first kind (series), for the Kaiser window
double besselI0(double x) {
  double sum = 1.0, term = 1.0;
  for (int k = 1; k < 50; ++k) {
    term *= (x / (2.0 * k)) * (x / (2.0 * k));
    sum += term;
    if (term < 1e-12 * sum) break;
  }
  return sum;
}

// rates as a reduced fraction to/from (rates given to 1e-6 Hz)
std::pair<int, int> ratio(double from_hz, double to_hz) {
  const auto from = static_cast<long long>(std::llround(from_hz * 1e6));
  const auto to = static_cast<long long>(std::llround(to_hz * 1e6));
  if (from <= 0 || to <= 0) throw std::invalid_argument("resampling rates must be positive");
  const long long g = std::gcd(from, to);
  const long long up = to / g, down = from / g;
  if (up > 100000 || down > 100000) {
    throw std::invalid_argument("resampling ratio " + std::to_string(up) + "/" +
                                std::to_string(down) + " is too large");
  }
  return {static_cast<int>(up), static_cast<int>(down)};
}

}  // namespace

std::vector<int> channelRows(const std::vector<std::string>& available,
                             const std::vector<std::string>& names) {
  std::vector<int> rows;
  for (const std::string& n : names) {
    const std::string want = lower(n);
    int found = -1;
    for (std::size_t c = 0; c < available.size(); ++c) {
      if (lower(available[c]) == want) found = static_cast<int>(c);
    }
    if (found < 0) throw std::invalid_argument("channel '" + n + "' is not in the recording");
    rows.push_back(found);
  }
  return rows;
}

Recording selectChannels(const Recording& recording, const std::vector<std::string>& names) {
  const std::vector<int> rows = channelRows(recording.channels, names);
  Recording out;
  out.rate_hz = recording.rate_hz;
  out.annotations = recording.annotations;
  out.data.resize(static_cast<long>(rows.size()), recording.data.cols());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    out.data.row(static_cast<long>(k)) = recording.data.row(rows[k]);
    out.channels.push_back(recording.channels[static_cast<std::size_t>(rows[k])]);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
Resampler::Resampler(int channels, double from_hz, double to_hz) : channels_(channels) {
  std::tie(up_, down_) = ratio(from_hz, to_hz);
  // low-pass at the upsampled rate: cut-off 0.45 of the lower Nyquist, Kaiser beta 5.65 (60 dB)
  const double cutoff = 0.45 / std::max(up_, down_);  // cycles per upsampled sample
  taps_per_phase_ = 2 * static_cast<int>(std::ceil(8.0 * std::max(1.0, double(down_) / up_)));
  const int n = up_ * taps_per_phase_;
  filter_.resize(static_cast<std::size_t>(n));
  // centre the sinc on a multiple of `down` so the delay is a whole number of output samples
  delay_ = (n - 1) / (2 * down_);
  const double beta = 5.65, centre = static_cast<double>(delay_) * down_;
  const double half = std::min(centre, n - 1 - centre);
  for (int k = 0; k < n; ++k) {
    const double t = k - centre;
    const double sinc =
        t == 0 ? 2 * cutoff : std::sin(2 * std::numbers::pi * cutoff * t) / (std::numbers::pi * t);
    const double r = t / half;
    const double w = std::abs(r) > 1 ? 0.0 : besselI0(beta * std::sqrt(1 - r * r)) / besselI0(beta);
    filter_[static_cast<std::size_t>(k)] = static_cast<float>(up_ * sinc * w);
  }
  history_ = Eigen::MatrixXf::Zero(channels, taps_per_phase_);
}

double Resampler::delaySamples() const {
  return static_cast<double>(delay_);
}

Eigen::MatrixXf Resampler::process(const Eigen::MatrixXf& in) {
  if (in.rows() != channels_) throw std::invalid_argument("resampler: wrong number of channels");
  // outputs whose newest input index floor(phase/up) falls inside this block
  const long long last_input = consumed_ + in.cols() - 1;
  long long count = 0;
  for (long long p = phase_; p / up_ <= last_input; p += down_) ++count;
  Eigen::MatrixXf out(channels_, count);
  const int taps = taps_per_phase_;
  long col = 0;
  for (long i = 0; i < in.cols(); ++i) {
    // history: column t holds input (consumed_ - 1 - t) after this shift
    for (int t = taps - 1; t > 0; --t) history_.col(t) = history_.col(t - 1);
    history_.col(0) = in.col(i);
    const long long index = consumed_++;
    while (phase_ / up_ == index) {
      const int p = static_cast<int>(phase_ - index * up_);
      Eigen::VectorXf acc = Eigen::VectorXf::Zero(channels_);
      for (int t = 0; t < taps; ++t) {
        acc += filter_[static_cast<std::size_t>(p + t * up_)] * history_.col(t);
      }
      out.col(col++) = acc;
      phase_ += down_;
    }
  }
  return out;
}

Eigen::MatrixXf Resampler::resample(const Eigen::MatrixXf& in, double from_hz, double to_hz) {
  Resampler r(static_cast<int>(in.rows()), from_hz, to_hz);
  const long want = std::lround(static_cast<double>(in.cols()) * to_hz / from_hz);
  const long delay = std::lround(r.delaySamples());
  // flush the delay with zeros, then drop it from the front
  const long pad = static_cast<long>(std::ceil((delay + 2.0) * from_hz / to_hz)) + r.down();
  Eigen::MatrixXf padded(in.rows(), in.cols() + pad);
  padded << in, Eigen::MatrixXf::Zero(in.rows(), pad);
  const Eigen::MatrixXf y = r.process(padded);
  return y.middleCols(delay, std::min<long>(want, y.cols() - delay));
}

// ---------------------------------------------------------------------------------------------
BandpassFilter::BandpassFilter(int channels, double rate_hz, double low_hz, double high_hz,
                               int order)
    : rate_hz_(rate_hz) {
  if (order < 2 || order % 2 != 0) throw std::invalid_argument("band-pass order must be even");
  if (!(low_hz > 0 && low_hz < high_hz && high_hz < rate_hz / 2)) {
    throw std::invalid_argument("band-pass needs 0 < low < high < rate/2");
  }
  // Butterworth of order n = n/2 biquads with Q_k = 1 / (2 cos((2k+1) pi / (2n))); the RBJ
  // sections pre-warp at f0, so the cascade is the bilinear transform of the analog filter
  for (const bool high_pass : {true, false}) {
    const double f0 = high_pass ? low_hz : high_hz;
    const double w0 = 2 * std::numbers::pi * f0 / rate_hz;
    for (int k = 0; k < order / 2; ++k) {
      const double q = 1.0 / (2.0 * std::cos((2 * k + 1) * std::numbers::pi / (2.0 * order)));
      const double alpha = std::sin(w0) / (2 * q), c = std::cos(w0), a0 = 1 + alpha;
      Biquad s{};
      if (high_pass) {
        s.b0 = (1 + c) / 2 / a0;
        s.b1 = -(1 + c) / a0;
      } else {
        s.b0 = (1 - c) / 2 / a0;
        s.b1 = (1 - c) / a0;
      }
      s.b2 = s.b0;
      s.a1 = -2 * c / a0;
      s.a2 = (1 - alpha) / a0;
      sections_.push_back(s);
    }
  }
  state_ = Eigen::MatrixXd::Zero(2 * static_cast<long>(sections_.size()), channels);
}

void BandpassFilter::process(Eigen::Ref<Eigen::MatrixXf> block) {
  if (block.rows() != state_.cols()) throw std::invalid_argument("band-pass: wrong channel count");
  for (long ch = 0; ch < block.rows(); ++ch) {
    double* z = state_.col(ch).data();
    for (long i = 0; i < block.cols(); ++i) {
      double x = block(ch, i);
      for (std::size_t s = 0; s < sections_.size(); ++s) {
        const Biquad& q = sections_[s];
        double& z1 = z[2 * s];
        double& z2 = z[2 * s + 1];
        const double y = q.b0 * x + z1;
        z1 = q.b1 * x - q.a1 * y + z2;
        z2 = q.b2 * x - q.a2 * y;
        x = y;
      }
      block(ch, i) = static_cast<float>(x);
    }
  }
}

double BandpassFilter::magnitude(double hz) const {
  const double w = 2 * std::numbers::pi * hz / rate_hz_;
  double m = 1.0;
  for (const Biquad& q : sections_) {
    // |b0 + b1 z^-1 + b2 z^-2| / |1 + a1 z^-1 + a2 z^-2| at z = e^{jw}
    const double nr = q.b0 + q.b1 * std::cos(w) + q.b2 * std::cos(2 * w);
    const double ni = -q.b1 * std::sin(w) - q.b2 * std::sin(2 * w);
    const double dr = 1 + q.a1 * std::cos(w) + q.a2 * std::cos(2 * w);
    const double di = -q.a1 * std::sin(w) - q.a2 * std::sin(2 * w);
    m *= std::sqrt((nr * nr + ni * ni) / (dr * dr + di * di));
  }
  return m;
}

// ---------------------------------------------------------------------------------------------
ExponentialStandardizer::ExponentialStandardizer(int channels, double factor, double eps)
    : factor_(factor),
      eps_(eps),
      mean_num_(Eigen::ArrayXd::Zero(channels)),
      var_num_(Eigen::ArrayXd::Zero(channels)) {
  if (!(factor > 0 && factor <= 1)) throw std::invalid_argument("standardisation factor in (0, 1]");
}

void ExponentialStandardizer::process(Eigen::Ref<Eigen::MatrixXf> block) {
  if (block.rows() != mean_num_.size()) {
    throw std::invalid_argument("standardiser: wrong channel count");
  }
  const double keep = 1.0 - factor_;
  for (long i = 0; i < block.cols(); ++i) {
    weight_ = 1.0 + keep * weight_;
    for (long c = 0; c < block.rows(); ++c) {
      const double x = block(c, i);
      mean_num_(c) = x + keep * mean_num_(c);
      const double d = x - mean_num_(c) / weight_;
      var_num_(c) = d * d + keep * var_num_(c);
      const double sd = std::sqrt(var_num_(c) / weight_);
      block(c, i) = static_cast<float>(d / std::max(eps_, sd));
    }
  }
}

// ---------------------------------------------------------------------------------------------
Preprocessor::Preprocessor(const std::vector<std::string>& input_channels, double input_rate_hz,
                           const PreprocessOptions& options)
    : options_(options),
      rows_(options.channels.empty()
                ? [&] {
                    std::vector<int> all(input_channels.size());
                    std::iota(all.begin(), all.end(), 0);
                    return all;
                  }()
                : channelRows(input_channels, options.channels)),
      resample_(std::abs(input_rate_hz - options.rate_hz) > 1e-9),
      resampler_(static_cast<int>(rows_.size()), input_rate_hz, options.rate_hz),
      bandpass_(static_cast<int>(rows_.size()), options.rate_hz, options.low_hz, options.high_hz),
      standardizer_(static_cast<int>(rows_.size()), options.standardize_factor) {
  for (int r : rows_) names_.push_back(input_channels[static_cast<std::size_t>(r)]);
}

Eigen::MatrixXf Preprocessor::process(const Eigen::MatrixXf& block) {
  Eigen::MatrixXf selected(static_cast<long>(rows_.size()), block.cols());
  for (std::size_t k = 0; k < rows_.size(); ++k)
    selected.row(static_cast<long>(k)) = block.row(rows_[k]);
  Eigen::MatrixXf x = resample_ ? resampler_.process(selected) : std::move(selected);
  bandpass_.process(x);
  standardizer_.process(x);
  return x;
}

Recording preprocess(const Recording& recording, const PreprocessOptions& options) {
  Recording out =
      options.channels.empty() ? recording : selectChannels(recording, options.channels);
  if (std::abs(out.rate_hz - options.rate_hz) > 1e-9) {
    out.data = Resampler::resample(out.data, out.rate_hz, options.rate_hz);
    out.rate_hz = options.rate_hz;
  }
  const int n = static_cast<int>(out.data.rows());
  BandpassFilter bp(n, out.rate_hz, options.low_hz, options.high_hz);
  bp.process(out.data);
  ExponentialStandardizer st(n, options.standardize_factor);
  st.process(out.data);
  return out;
}

}  // namespace mobimo::bci
