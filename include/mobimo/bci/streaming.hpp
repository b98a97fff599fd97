#pragma once
// Online decoding. StreamingNet runs a DenseNet incrementally: every layer keeps the last
// reach() = (kernel-1)*dilation columns of its input, so a block of n new samples costs n output
// columns per layer instead of the whole 522-sample window (the previous step's intermediate
// results are reused); its outputs equal the offline dense forward pass on the same samples
// (tested). OnlineDecoder adds the streaming preprocessing, one prediction per 200-ms step
// (mean class probabilities of the step's dense outputs), exponential smoothing, a confidence
// threshold and a refractory time; `rest` never emits; a gap in the sample stream resets the
// state and holds every command until the network is warm again.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mobimo/bci/nets.hpp"
#include "mobimo/bci/preprocess.hpp"

namespace mobimo::bci {

class StreamingNet {
 public:
  /// `max_block`: the largest block push() accepts (buffers are allocated once, here).
  explicit StreamingNet(DenseNet net, int max_block = 64);
  /// Feeds channels x n samples (n <= max_block); returns how many new outputs (log-probability
  /// columns, newest last) output() holds: n once warm, fewer while the first receptive field
  /// fills.
  int push(const Eigen::Ref<const Eigen::MatrixXf>& samples);
  const Eigen::MatrixXf& output() const { return out_; }
  void reset();
  int receptiveField() const { return net_.receptiveField(); }
  const DenseNet& net() const { return net_; }

 private:
  struct OpState {
    Eigen::MatrixXf history;  // in x (reach + max_block)
    int filled = 0;
    Eigen::MatrixXf patch;  // (kernel * in) x max_block, conv only
    Eigen::MatrixXf out;    // out x max_block
  };
  int run(const DenseOp& op, OpState& s, const Eigen::Ref<const Eigen::MatrixXf>& in, int n);
  DenseNet net_;
  int max_block_;
  std::vector<std::vector<OpState>> states_;
  OpState head_state_;
  Eigen::MatrixXf concat_, out_;
};

struct DecoderOptions {
  double step_s = 0.2;
  double smoothing = 0.6;   ///< p <- smoothing * p + (1 - smoothing) * p_step
  double threshold = 0.55;  ///< smoothed probability needed to emit
  double refractory_s = 1.0;
  double max_gap_s = 0.05;  ///< a later block than this starts over (held menu)
  int rest_class = 4;
};

struct DecodedCommand {
  double time_s = 0.0;  ///< stream time of the step that emitted it
  int task = 0;
  double confidence = 0.0;
};

struct DecoderStep {
  double time_s = 0.0;
  Eigen::VectorXf probabilities;  ///< smoothed
  double latency_ms = 0.0;        ///< preprocessing + network + smoothing of this step [wall]
  double cpu_ms = 0.0;            ///< the same in this thread's CPU time (immune to preemption)
};

class OnlineDecoder {
 public:
  /// `input_channels` at `input_rate_hz` as they arrive; the model's channels are selected by
  /// name (std::invalid_argument naming a missing one: a channel mismatch never decodes).
  OnlineDecoder(const DenseNet& net, const ModelMeta& meta,
                const std::vector<std::string>& input_channels, double input_rate_hz,
                const PreprocessOptions& preprocess, const DecoderOptions& options = {});
  /// Raw samples (input channels x n) starting at stream time t0_s; returns the commands
  /// emitted by the steps completed inside the block.
  std::vector<DecodedCommand> feed(const Eigen::MatrixXf& raw, double t0_s);
  const std::vector<DecoderStep>& steps() const { return steps_; }
  int gaps() const { return gaps_; }
  bool warm() const { return warm_; }

 private:
  void restart();
  DenseNet net_;
  ModelMeta meta_;
  std::vector<std::string> input_channels_;
  double input_rate_hz_;
  PreprocessOptions preprocess_options_;
  DecoderOptions options_;
  std::optional<Preprocessor> preprocess_;
  StreamingNet stream_;
  Eigen::MatrixXf pending_;  // preprocessed samples not yet pushed (channels x cap)
  int pending_count_ = 0;
  int step_samples_;
  long pushed_ = 0;  // samples pushed since the last restart
  bool warm_ = false;
  Eigen::VectorXf smoothed_;
  double refractory_until_ = -1e300;
  double next_t_ = -1.0;  // expected stream time of the next raw sample
  double step_time_ = 0.0;
  int gaps_ = 0;
  std::vector<DecoderStep> steps_;
};

}  // namespace mobimo::bci
