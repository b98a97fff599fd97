#pragma once
// The seed's decoders (Section 6.2, after Schirrmeister et al. 2017) with the libtorch C++
// frontend, layer for layer as braindecode defines Deep4Net, ShallowFBCSPNet and HybridNet
// (the layer table is in docs/bci.md), built directly as dense-prediction models
// (braindecode's to_dense_prediction_model: strides 1, later layers dilated), so one forward
// pass over a window of n samples gives n - receptiveField() + 1 predictions, one per newest
// sample. Training is cropped (random shifted windows inside each trial, loss on the mean of the
// window's log-probabilities), AdamW with cosine annealing.
//
// libtorch stays inside nets.cpp: this header is plain C++ and Eigen. DenseNet is the trained
// network as plain data (batch norm folded, the temporal and spatial first convolutions merged)
// for the streaming decoder (streaming.hpp).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "mobimo/bci/trials.hpp"

namespace mobimo::bci {

enum class NetKind { Hybrid, Deep4, Shallow };
std::string_view netKindName(NetKind kind);
std::optional<NetKind> parseNetKind(std::string_view name);

struct NetOptions {
  NetKind kind = NetKind::Hybrid;
  int channels = 64;
  int classes = 5;
  /// Multiplies every filter count (1: braindecode's sizes; tests use tiny nets).
  double width = 1.0;
  /// The seed's text puts an ELU after each branch's final convolution; braindecode's HybridNet
  /// has none (the default, braindecode's).
  bool branch_elu = false;
};

struct TrainOptions {
  int epochs = 30;
  int batch = 32;
  /// 0: the whole trial window, every dense output one crop (braindecode's cropped training);
  /// > 0: a randomly shifted window of this length inside the trial (the seed's shifted
  /// windows; 625 = receptive field 522 + 103 predictions).
  int input_samples = 0;
  double lr = 1e-3;
  double weight_decay = 0.0;
  int threads = 2;
  std::uint64_t seed = 1;
  double max_seconds = 0.0;  ///< stop after the epoch that crosses it (0: no limit)
  bool verbose = false;      ///< one line per epoch on stderr
};

struct TrainReport {
  int epochs = 0;
  double train_s = 0.0;      ///< wall
  double train_cpu_s = 0.0;  ///< process CPU time (all threads)
  std::vector<double> epoch_loss;
};

/// One layer of a dense network as plain data. Conv: weight is out x (kernel * in), column
/// tap * in + channel, tap 0 the oldest sample of the kernel's reach.
struct DenseOp {
  enum class Type { Conv, MaxPool, AvgPool, Elu, Square, SafeLog };
  Type type = Type::Conv;
  int in = 0, out = 0, kernel = 1, dilation = 1;
  Eigen::MatrixXf weight;
  Eigen::VectorXf bias;
  int reach() const { return (kernel - 1) * dilation; }  ///< extra past samples it needs
};

struct DenseNet {
  int channels = 0, classes = 0;
  std::vector<std::vector<DenseOp>> branches;  ///< Deep4/Shallow: one; Hybrid: deep, shallow
  std::optional<DenseOp> head;                 ///< Hybrid: the 1x1 classifier on the concatenation
  int receptiveField() const;
};

/// Dense forward pass of a DenseNet in plain Eigen (the reference for the streaming decoder and
/// a second implementation against libtorch): input channels x n -> log-probabilities
/// classes x (n - receptiveField() + 1).
Eigen::MatrixXf denseForward(const DenseNet& net, const Eigen::MatrixXf& window);

/// What a model file carries besides the weights.
struct ModelMeta {
  std::vector<std::string> channels;
  double rate_hz = 250.0;
  std::vector<std::string> classes;                 ///< task names, output order
  nlohmann::json extra = nlohmann::json::object();  ///< preprocessing, accuracy, ...
};

/// Threads libtorch may use (intra-op); 1 for one-core latency figures.
void setTorchThreads(int threads);

class ConvNet {
 public:
  explicit ConvNet(const NetOptions& options, std::uint64_t seed = 1);
  ~ConvNet();
  ConvNet(ConvNet&&) noexcept;
  ConvNet& operator=(ConvNet&&) noexcept;

  const NetOptions& options() const;
  int receptiveField() const;
  std::int64_t parameters() const;
  /// Cropped training; trials must be at least options.input_samples long.
  TrainReport train(const Trials& trials, const TrainOptions& options);
  /// Eval mode: classes x (n - receptiveField() + 1) log-probabilities.
  Eigen::MatrixXf denseLogProbs(const Eigen::MatrixXf& window) const;
  /// Trial label = argmax of the mean dense log-probabilities over the trial.
  std::vector<int> predict(const Trials& trials) const;
  DenseNet exportDense() const;

  void save(const std::string& path, const ModelMeta& meta) const;
  /// Throws std::invalid_argument "PATH: reason" for a file that is not a mobimo net.
  static ConvNet load(const std::string& path, ModelMeta* meta = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mobimo::bci
