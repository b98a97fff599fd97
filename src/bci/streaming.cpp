#include "mobimo/bci/streaming.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <time.h>

namespace mobimo::bci {
namespace {

// the layer applied to a whole window (denseForward) and to the newest columns (StreamingNet)
// share this: output column for input position j of `hist`, j >= reach
void applyColumns(const DenseOp& op, const Eigen::Ref<const Eigen::MatrixXf>& hist, int first,
                  int count, Eigen::MatrixXf& patch, Eigen::Ref<Eigen::MatrixXf> out) {
  const int reach = op.reach();
  switch (op.type) {
    case DenseOp::Type::Conv: {
      for (int k = 0; k < count; ++k) {
        const int start = first + k - reach;
        for (int t = 0; t < op.kernel; ++t) {
          patch.block(static_cast<long>(t) * op.in, k, op.in, 1) =
              hist.col(start + t * op.dilation);
        }
      }
      out.leftCols(count).noalias() = op.weight * patch.leftCols(count);
      out.leftCols(count).colwise() += op.bias;
      break;
    }
    case DenseOp::Type::MaxPool:
    case DenseOp::Type::AvgPool: {
      for (int k = 0; k < count; ++k) {
        const int start = first + k - reach;
        auto col = out.col(k);
        col = hist.col(start);
        for (int t = 1; t < op.kernel; ++t) {
          if (op.type == DenseOp::Type::MaxPool) {
            col = col.cwiseMax(hist.col(start + t * op.dilation));
          } else {
            col += hist.col(start + t * op.dilation);
          }
        }
        if (op.type == DenseOp::Type::AvgPool) col /= static_cast<float>(op.kernel);
      }
      break;
    }
    case DenseOp::Type::Elu:
      out.leftCols(count) = hist.middleCols(first, count).unaryExpr([](float v) {
        return v > 0 ? v : std::expm1(v);
      });
      break;
    case DenseOp::Type::Square:
      out.leftCols(count) = hist.middleCols(first, count).array().square().matrix();
      break;
    case DenseOp::Type::SafeLog:
      out.leftCols(count) = hist.middleCols(first, count).array().max(1e-6f).log().matrix();
      break;
  }
}

void logSoftmaxColumns(Eigen::Ref<Eigen::MatrixXf> x) {
  for (long c = 0; c < x.cols(); ++c) {
    const float m = x.col(c).maxCoeff();
    const float lse = m + std::log((x.col(c).array() - m).exp().sum());
    x.col(c).array() -= lse;
  }
}

double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

int branchField(const std::vector<DenseOp>& ops) {
  int f = 1;
  for (const DenseOp& op : ops) f += op.reach();
  return f;
}

}  // namespace

int DenseNet::receptiveField() const {
  int f = 1;
  for (const auto& b : branches) f = std::max(f, branchField(b));
  return f;
}

Eigen::MatrixXf denseForward(const DenseNet& net, const Eigen::MatrixXf& window) {
  if (window.rows() != net.channels) throw std::invalid_argument("denseForward: channel count");
  const int n_out = static_cast<int>(window.cols()) - net.receptiveField() + 1;
  if (n_out < 1)
    throw std::invalid_argument("denseForward: window shorter than the receptive field");
  std::vector<Eigen::MatrixXf> outs;
  for (const auto& branch : net.branches) {
    Eigen::MatrixXf x = window;
    for (const DenseOp& op : branch) {
      const int count = static_cast<int>(x.cols()) - op.reach();
      Eigen::MatrixXf patch(static_cast<long>(op.kernel) * op.in,
                            op.type == DenseOp::Type::Conv ? count : 0);
      Eigen::MatrixXf y(op.type == DenseOp::Type::Conv ? op.out : op.in, count);
      applyColumns(op, x, op.reach(), count, patch, y);
      x = std::move(y);
    }
    outs.push_back(x.rightCols(n_out));  // aligned at the newest sample
  }
  Eigen::MatrixXf merged;
  if (net.head) {
    long rows = 0;
    for (const auto& o : outs) rows += o.rows();
    Eigen::MatrixXf cat(rows, n_out);
    long at = 0;
    for (const auto& o : outs) {
      cat.middleRows(at, o.rows()) = o;
      at += o.rows();
    }
    Eigen::MatrixXf patch(cat.rows(), n_out);
    merged.resize(net.head->out, n_out);
    applyColumns(*net.head, cat, 0, n_out, patch, merged);
  } else {
    merged = outs.front();
  }
  logSoftmaxColumns(merged);
  return merged;
}

// ---------------------------------------------------------------------------------------------
StreamingNet::StreamingNet(DenseNet net, int max_block)
    : net_(std::move(net)), max_block_(max_block) {
  if (max_block < 1) throw std::invalid_argument("StreamingNet: max_block >= 1");
  const auto make = [&](const DenseOp& op) {
    OpState s;
    s.history = Eigen::MatrixXf::Zero(op.in, op.reach() + max_block);
    if (op.type == DenseOp::Type::Conv)
      s.patch.resize(static_cast<long>(op.kernel) * op.in, max_block);
    s.out.resize(op.type == DenseOp::Type::Conv ? op.out : op.in, max_block);
    return s;
  };
  long rows = 0;
  for (const auto& b : net_.branches) {
    std::vector<OpState> st;
    for (const DenseOp& op : b) st.push_back(make(op));
    states_.push_back(std::move(st));
    rows += b.back().type == DenseOp::Type::Conv ? b.back().out : b.back().in;
  }
  if (net_.head) head_state_ = make(*net_.head);
  concat_.resize(rows, max_block);
  out_.resize(net_.classes, max_block);
}

void StreamingNet::reset() {
  for (auto& b : states_) {
    for (auto& s : b) s.filled = 0;
  }
  head_state_.filled = 0;
}

// appends n columns to the op's history and computes the outputs that became complete
int StreamingNet::run(const DenseOp& op, OpState& s, const Eigen::Ref<const Eigen::MatrixXf>& in,
                      int n) {
  const int reach = op.reach();
  s.history.middleCols(s.filled, n) = in.leftCols(n);
  const int total = s.filled + n;
  const int first = std::max(reach, s.filled);
  const int count = std::max(0, total - first);
  if (count > 0) applyColumns(op, s.history, first, count, s.patch, s.out);
  // keep the last `reach` columns for the next block
  if (total > reach) {
    if (reach > 0) {
      // overlapping move to the front (left to right is safe for a leftward shift)
      for (int c = 0; c < reach; ++c) s.history.col(c) = s.history.col(total - reach + c);
    }
    s.filled = reach;
  } else {
    s.filled = total;
  }
  return count;
}

int StreamingNet::push(const Eigen::Ref<const Eigen::MatrixXf>& samples) {
  const int n = static_cast<int>(samples.cols());
  if (n > max_block_) throw std::invalid_argument("StreamingNet: block larger than max_block");
  if (samples.rows() != net_.channels) throw std::invalid_argument("StreamingNet: channel count");
  int m_min = n;
  long row = 0;
  for (std::size_t b = 0; b < net_.branches.size(); ++b) {
    int m = n;
    const Eigen::MatrixXf* in = nullptr;
    for (std::size_t k = 0; k < net_.branches[b].size(); ++k) {
      OpState& s = states_[b][k];
      m = k == 0 ? run(net_.branches[b][k], s, samples, m) : run(net_.branches[b][k], s, *in, m);
      in = &s.out;
      if (m == 0) break;
    }
    m_min = std::min(m_min, m);
    const long rows = states_[b].back().out.rows();
    if (m > 0) concat_.block(row, max_block_ - m, rows, m) = in->leftCols(m);
    row += rows;
  }
  // every branch must have produced: the newest m columns are aligned
  const int m = m_min;
  if (m == 0) return 0;
  if (net_.head) {
    const int h = run(*net_.head, head_state_, concat_.rightCols(m), m);
    out_.leftCols(h) = head_state_.out.leftCols(h);
  } else {
    out_.leftCols(m) = concat_.rightCols(m);
  }
  logSoftmaxColumns(out_.leftCols(m));
  return m;
}

// ---------------------------------------------------------------------------------------------
OnlineDecoder::OnlineDecoder(const DenseNet& net, const ModelMeta& meta,
                             const std::vector<std::string>& input_channels, double input_rate_hz,
                             const PreprocessOptions& preprocess, const DecoderOptions& options)
    : net_(net),
      meta_(meta),
      input_channels_(input_channels),
      input_rate_hz_(input_rate_hz),
      preprocess_options_(preprocess),
      options_(options),
      stream_(net, static_cast<int>(std::lround(options.step_s * meta.rate_hz))),
      step_samples_(static_cast<int>(std::lround(options.step_s * meta.rate_hz))) {
  preprocess_options_.channels = meta.channels;
  preprocess_options_.rate_hz = meta.rate_hz;
  if (static_cast<int>(meta.channels.size()) != net.channels) {
    throw std::invalid_argument("model: channel list does not match the network");
  }
  restart();  // throws naming a channel the input lacks
  pending_.resize(net.channels, step_samples_ * 4 + 64);
  smoothed_ = Eigen::VectorXf::Constant(net.classes, 1.0f / static_cast<float>(net.classes));
}

void OnlineDecoder::restart() {
  preprocess_.emplace(input_channels_, input_rate_hz_, preprocess_options_);
  stream_.reset();
  pending_count_ = 0;
  pushed_ = 0;
  warm_ = false;
  if (smoothed_.size() > 0) smoothed_.setConstant(1.0f / static_cast<float>(smoothed_.size()));
}

std::vector<DecodedCommand> OnlineDecoder::feed(const Eigen::MatrixXf& raw, double t0_s) {
  std::vector<DecodedCommand> out;
  if (raw.rows() != static_cast<long>(input_channels_.size())) {
    throw std::invalid_argument("decoder: block has " + std::to_string(raw.rows()) +
                                " channels, the stream declared " +
                                std::to_string(input_channels_.size()));
  }
  if (next_t_ >= 0 && std::abs(t0_s - next_t_) > options_.max_gap_s) {
    // a gap (or overlap) in the stream: the filters' and the network's state no longer describe
    // the signal; start over and hold commands until warm again
    ++gaps_;
    restart();
    step_time_ = t0_s;
  } else if (next_t_ < 0) {
    step_time_ = t0_s;
  }
  next_t_ = t0_s + static_cast<double>(raw.cols()) / input_rate_hz_;
  const auto t_start = std::chrono::steady_clock::now();
  const double cpu_start = threadCpuMs();
  const Eigen::MatrixXf x = preprocess_->process(raw);
  double pre_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
  double pre_cpu = threadCpuMs() - cpu_start;
  long used = 0;
  while (used < x.cols()) {
    const long take = std::min<long>(x.cols() - used, step_samples_ - pending_count_);
    pending_.middleCols(pending_count_, take) = x.middleCols(used, take);
    pending_count_ += static_cast<int>(take);
    used += take;
    if (pending_count_ < step_samples_) break;
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = threadCpuMs();
    const int m = stream_.push(pending_.leftCols(step_samples_));
    pushed_ += step_samples_;
    pending_count_ = 0;
    step_time_ += options_.step_s;
    DecoderStep step;
    step.time_s = step_time_;
    if (m > 0) {
      warm_ = true;
      const Eigen::VectorXf p = stream_.output().leftCols(m).array().exp().rowwise().mean();
      smoothed_ = options_.smoothing * smoothed_ + (1.0 - options_.smoothing) * p;
      Eigen::Index best = 0;
      const float conf = smoothed_.maxCoeff(&best);
      if (static_cast<int>(best) != options_.rest_class && conf >= options_.threshold &&
          step_time_ >= refractory_until_) {
        out.push_back({step_time_, static_cast<int>(best), conf});
        refractory_until_ = step_time_ + options_.refractory_s;
        // the user moves on to the next intention: forget the evidence for this one
        smoothed_.setConstant(1.0f / static_cast<float>(smoothed_.size()));
      }
    }
    step.probabilities = smoothed_;
    step.latency_ms =
        pre_ms +
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
    step.cpu_ms = pre_cpu + threadCpuMs() - c1;
    pre_ms = 0;
    pre_cpu = 0;
    steps_.push_back(std::move(step));
  }
  return out;
}

}  // namespace mobimo::bci
