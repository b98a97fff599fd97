// The ConvNets in libtorch (the only translation unit that includes torch). Layout inside:
// (batch, 1, time, channels), braindecode's layout after its transpose_time_to_spat.
#include "mobimo/bci/nets.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>

namespace mobimo::bci {
namespace {

namespace nn = torch::nn;

int scaled(int filters, double width) {
  return std::max(2, static_cast<int>(std::lround(filters * width)));
}

// A braindecode branch built dense. Deep4: conv_time, conv_spat, bnorm, elu, maxpool, 3 blocks
// (dropout, conv, bnorm, elu, maxpool), final conv. Shallow: conv_time, conv_spat, bnorm, square,
// avgpool(75), safe_log, dropout, final conv.
struct BranchImpl : nn::Module {
  bool deep = true;
  int time_length = 10;
  nn::Conv2d conv_time{nullptr}, conv_spat{nullptr};
  nn::BatchNorm2d bnorm{nullptr};
  std::vector<nn::Conv2d> convs;
  std::vector<nn::BatchNorm2d> bnorms;
  std::vector<int> dilations;
  nn::Conv2d final_conv{nullptr};
  int final_dilation = 1;
  nn::Dropout drop{nullptr};

  // deep: filters = {time, spat, 2, 3, 4}; shallow: {time, spat}
  BranchImpl(bool is_deep, int channels, const std::vector<int>& filters, int filter_time,
             int final_length, int final_out, bool braindecode_init_final)
      : deep(is_deep), time_length(filter_time) {
    conv_time = register_module("conv_time",
                                nn::Conv2d(nn::Conv2dOptions(1, filters[0], {filter_time, 1})));
    conv_spat = register_module(
        "conv_spat",
        nn::Conv2d(nn::Conv2dOptions(filters[0], filters[1], {1, channels}).bias(false)));
    bnorm = register_module(
        "bnorm", nn::BatchNorm2d(nn::BatchNorm2dOptions(filters[1]).momentum(0.1).eps(1e-5)));
    drop = register_module("drop", nn::Dropout(nn::DropoutOptions(0.5)));
    int before = filters[1];
    if (deep) {
      int dilation = 3;
      for (std::size_t b = 2; b < filters.size(); ++b) {
        convs.push_back(register_module("conv_" + std::to_string(b),
                                        nn::Conv2d(nn::Conv2dOptions(before, filters[b], {10, 1})
                                                       .bias(false)
                                                       .dilation({dilation, 1}))));
        bnorms.push_back(register_module(
            "bnorm_" + std::to_string(b),
            nn::BatchNorm2d(nn::BatchNorm2dOptions(filters[b]).momentum(0.1).eps(1e-5))));
        dilations.push_back(dilation);
        before = filters[b];
        dilation *= 3;
      }
      final_dilation = dilation;  // 81 after three blocks
    } else {
      final_dilation = 15;  // the mean pool's stride 15 turned into a dilation
    }
    final_conv = register_module(
        "final_conv",
        nn::Conv2d(
            nn::Conv2dOptions(before, final_out, {final_length, 1}).dilation({final_dilation, 1})));
    // braindecode: xavier-uniform weights, zero biases, batch norm 1/0
    torch::NoGradGuard no_grad;
    nn::init::xavier_uniform_(conv_time->weight);
    nn::init::zeros_(conv_time->bias);
    nn::init::xavier_uniform_(conv_spat->weight);
    for (auto& c : convs) nn::init::xavier_uniform_(c->weight);
    if (braindecode_init_final) {
      nn::init::xavier_uniform_(final_conv->weight);
      nn::init::zeros_(final_conv->bias);
    }
  }

  // x: (B, electrodes, T, 1). conv_time and conv_spat have no nonlinearity between them, so
  // they are applied as one convolution from the electrodes with the product of their weights
  // (the same function and the same gradients for both factors): braindecode's order would
  // materialise a (B, filters, T, electrodes) tensor, 20-40 times the input, in every pass.
  torch::Tensor forward(torch::Tensor x) {
    x = bnorm->forward(firstConvolution(x));
    return rest(x);
  }
  // braindecode's order on (B, 1, T, C): the reference the merged form is tested against
  torch::Tensor forwardFactorized(const torch::Tensor& x) {
    const torch::Tensor y = conv_spat->forward(conv_time->forward(x));  // (B, G, T', 1)
    return rest(bnorm->forward(y));
  }
  torch::Tensor firstConvolution(const torch::Tensor& x) {
    const torch::Tensor wt = conv_time->weight.squeeze(3).squeeze(1);  // (F, k)
    const torch::Tensor ws = conv_spat->weight.squeeze(2);             // (G, F, C)
    const torch::Tensor merged = torch::einsum("gfc,fk->gck", {ws, wt}).unsqueeze(3);
    const torch::Tensor merged_bias = torch::einsum("gfc,f->g", {ws, conv_time->bias});
    return torch::conv2d(x, merged, merged_bias);
  }
  torch::Tensor rest(torch::Tensor x) {
    if (deep) {
      x = torch::max_pool2d(torch::elu(x), {3, 1}, {1, 1});
      for (std::size_t b = 0; b < convs.size(); ++b) {
        x = drop->forward(x);
        x = torch::elu(bnorms[b]->forward(convs[b]->forward(x)));
        x = torch::max_pool2d(x, {3, 1}, {1, 1}, {0, 0}, {dilations[b], 1});
      }
    } else {
      x = torch::avg_pool2d(x * x, {75, 1}, {1, 1});
      x = torch::log(torch::clamp_min(x, 1e-6));
      x = drop->forward(x);
    }
    return final_conv->forward(x);
  }
};
TORCH_MODULE(Branch);

struct NetImpl : nn::Module {
  NetOptions options;
  Branch deep{nullptr}, shallow{nullptr};
  nn::Conv2d head{nullptr};

  explicit NetImpl(const NetOptions& o) : options(o) {
    const double w = o.width;
    const int c = o.channels;
    switch (o.kind) {
      case NetKind::Deep4:
        deep = register_module("deep",
                               Branch(true, c,
                                      std::vector<int>{scaled(25, w), scaled(25, w), scaled(50, w),
                                                       scaled(100, w), scaled(200, w)},
                                      10, 2, o.classes, true));
        break;
      case NetKind::Shallow:
        shallow = register_module(
            "shallow", Branch(false, c, std::vector<int>{scaled(40, w), scaled(40, w)}, 25, 30,
                              o.classes, true));
        break;
      case NetKind::Hybrid: {
        const int deep_out = scaled(60, w), shallow_out = scaled(40, w);
        deep =
            register_module("deep", Branch(true, c,
                                           std::vector<int>{scaled(20, w), scaled(30, w),
                                                            scaled(40, w), scaled(50, w), deep_out},
                                           10, 2, deep_out, false));
        shallow = register_module(
            "shallow", Branch(false, c, std::vector<int>{scaled(30, w), scaled(40, w)}, 28, 29,
                              shallow_out, false));
        head = register_module(
            "head", nn::Conv2d(nn::Conv2dOptions(deep_out + shallow_out, o.classes, {1, 1})));
        break;
      }
    }
  }

  // (B, 1, T, C) -> (B, classes, T') log-probabilities, braindecode's order of operations
  torch::Tensor forwardFactorized(const torch::Tensor& x) {
    return combine(deep ? deep->forwardFactorized(x) : torch::Tensor(),
                   shallow ? shallow->forwardFactorized(x) : torch::Tensor());
  }
  // (B, C, T, 1) -> (B, classes, T'): the same function, the first two convolutions merged
  torch::Tensor forwardElectrodes(const torch::Tensor& x) {
    return combine(deep ? deep->forward(x) : torch::Tensor(),
                   shallow ? shallow->forward(x) : torch::Tensor());
  }
  torch::Tensor combine(torch::Tensor d, torch::Tensor s) {
    torch::Tensor out;
    if (options.kind == NetKind::Hybrid) {
      if (options.branch_elu) {
        d = torch::elu(d);
        s = torch::elu(s);
      }
      // braindecode pads the shorter output at the front: both end at the newest sample
      const int64_t diff = d.size(2) - s.size(2);
      if (diff < 0) d = torch::constant_pad_nd(d, {0, 0, -diff, 0});
      if (diff > 0) s = torch::constant_pad_nd(s, {0, 0, diff, 0});
      out = head->forward(torch::cat({d, s}, 1));
    } else {
      out = options.kind == NetKind::Deep4 ? d : s;
    }
    return torch::log_softmax(out, 1).squeeze(3);
  }
};
TORCH_MODULE(Net);

int branchField(const BranchImpl& b) {
  int field = b.time_length;  // conv_time
  if (b.deep) {
    field += 2;  // max pool 3
    for (std::size_t k = 0; k < b.convs.size(); ++k)
      field += 9 * b.dilations[k] + 2 * b.dilations[k];
  } else {
    field += 74;  // mean pool 75
  }
  const int final_length = static_cast<int>(b.final_conv->options.kernel_size()->at(0));
  return field + (final_length - 1) * b.final_dilation;
}

torch::Tensor windowTensor(const Eigen::MatrixXf& window) {
  // column-major channels x n is row-major n x channels: (1, 1, n, channels) without a copy
  return torch::from_blob(const_cast<float*>(window.data()), {1, 1, window.cols(), window.rows()},
                          torch::kFloat32)
      .clone();
}

Eigen::MatrixXf toEigen(const torch::Tensor& t2d) {  // (rows, cols) float tensor
  const torch::Tensor c = t2d.contiguous();
  Eigen::MatrixXf m(c.size(0), c.size(1));
  const auto a = c.accessor<float, 2>();
  for (int64_t r = 0; r < c.size(0); ++r) {
    for (int64_t k = 0; k < c.size(1); ++k) m(r, k) = a[r][k];
  }
  return m;
}

// conv weight (out, in, k, 1) -> out x (k * in), column tap * in + channel
DenseOp convOp(const nn::Conv2d& conv, int dilation) {
  const torch::Tensor w = conv->weight.detach();
  DenseOp op;
  op.type = DenseOp::Type::Conv;
  op.out = static_cast<int>(w.size(0));
  op.in = static_cast<int>(w.size(1));
  op.kernel = static_cast<int>(w.size(2));
  op.dilation = dilation;
  op.weight.resize(op.out, op.kernel * op.in);
  const auto a = w.accessor<float, 4>();
  for (int o = 0; o < op.out; ++o) {
    for (int t = 0; t < op.kernel; ++t) {
      for (int i = 0; i < op.in; ++i) op.weight(o, t * op.in + i) = a[o][i][t][0];
    }
  }
  op.bias = Eigen::VectorXf::Zero(op.out);
  if (conv->options.bias()) op.bias = toEigen(conv->bias.detach().reshape({-1, 1})).col(0);
  return op;
}

void foldBatchNorm(DenseOp& op, const nn::BatchNorm2d& bn) {
  const Eigen::VectorXf mean = toEigen(bn->running_mean.reshape({-1, 1})).col(0);
  const Eigen::VectorXf var = toEigen(bn->running_var.reshape({-1, 1})).col(0);
  const Eigen::VectorXf gamma = toEigen(bn->weight.detach().reshape({-1, 1})).col(0);
  const Eigen::VectorXf beta = toEigen(bn->bias.detach().reshape({-1, 1})).col(0);
  const double eps = bn->options.eps();
  for (int o = 0; o < op.out; ++o) {
    const float s = gamma(o) / static_cast<float>(std::sqrt(var(o) + eps));
    op.weight.row(o) *= s;
    op.bias(o) = s * (op.bias(o) - mean(o)) + beta(o);
  }
}

DenseOp simple(DenseOp::Type type, int channels, int kernel = 1, int dilation = 1) {
  DenseOp op;
  op.type = type;
  op.in = op.out = channels;
  op.kernel = kernel;
  op.dilation = dilation;
  return op;
}

std::vector<DenseOp> exportBranch(const BranchImpl& b) {
  std::vector<DenseOp> ops;
  // conv_time (nt, 1, kt, 1) then conv_spat (ns, nt, 1, C) without a nonlinearity between:
  // one convolution from the electrodes, weight[g][tap*C + c] = sum_f spat[g][f][c] time[f][tap]
  const torch::Tensor wt = b.conv_time->weight.detach().squeeze(3).squeeze(1);       // (nt, kt)
  const torch::Tensor bt = b.conv_time->bias.detach();                               // (nt)
  const torch::Tensor ws = b.conv_spat->weight.detach().squeeze(2);                  // (ns, nt, C)
  const torch::Tensor merged = torch::einsum("gfc,fk->gkc", {ws, wt}).contiguous();  // (ns, kt, C)
  const torch::Tensor bias = torch::einsum("gfc,f->g", {ws, bt});
  DenseOp first;
  first.type = DenseOp::Type::Conv;
  first.out = static_cast<int>(ws.size(0));
  first.kernel = static_cast<int>(wt.size(1));
  first.in = static_cast<int>(ws.size(2));
  first.weight = toEigen(merged.reshape({first.out, first.kernel * first.in}));
  first.bias = toEigen(bias.reshape({-1, 1})).col(0);
  foldBatchNorm(first, b.bnorm);
  ops.push_back(first);
  if (b.deep) {
    ops.push_back(simple(DenseOp::Type::Elu, first.out));
    ops.push_back(simple(DenseOp::Type::MaxPool, first.out, 3, 1));
    for (std::size_t k = 0; k < b.convs.size(); ++k) {
      DenseOp c = convOp(b.convs[k], b.dilations[k]);
      foldBatchNorm(c, b.bnorms[k]);
      ops.push_back(c);
      ops.push_back(simple(DenseOp::Type::Elu, c.out));
      ops.push_back(simple(DenseOp::Type::MaxPool, c.out, 3, b.dilations[k]));
    }
  } else {
    ops.push_back(simple(DenseOp::Type::Square, first.out));
    ops.push_back(simple(DenseOp::Type::AvgPool, first.out, 75, 1));
    ops.push_back(simple(DenseOp::Type::SafeLog, first.out));
  }
  ops.push_back(convOp(b.final_conv, b.final_dilation));
  return ops;
}

nlohmann::json optionsJson(const NetOptions& o) {
  return {{"kind", std::string(netKindName(o.kind))},
          {"channels", o.channels},
          {"classes", o.classes},
          {"width", o.width},
          {"branch_elu", o.branch_elu}};
}

}  // namespace

std::string_view netKindName(NetKind kind) {
  switch (kind) {
    case NetKind::Hybrid:
      return "hybrid";
    case NetKind::Deep4:
      return "deep4";
    case NetKind::Shallow:
      return "shallow";
  }
  return "hybrid";
}

std::optional<NetKind> parseNetKind(std::string_view name) {
  for (const NetKind k : {NetKind::Hybrid, NetKind::Deep4, NetKind::Shallow}) {
    if (netKindName(k) == name) return k;
  }
  return std::nullopt;
}

void setTorchThreads(int threads) {
  torch::set_num_threads(std::max(1, threads));
}

struct ConvNet::Impl {
  Net net;
  explicit Impl(const NetOptions& o) : net(o) {}
};

ConvNet::ConvNet(const NetOptions& options, std::uint64_t seed) {
  if (options.channels < 1 || options.classes < 2 || !(options.width > 0)) {
    throw std::invalid_argument("net: needs channels >= 1, classes >= 2, width > 0");
  }
  torch::manual_seed(seed);
  impl_ = std::make_unique<Impl>(options);
  impl_->net->eval();
}
ConvNet::~ConvNet() = default;
ConvNet::ConvNet(ConvNet&&) noexcept = default;
ConvNet& ConvNet::operator=(ConvNet&&) noexcept = default;

const NetOptions& ConvNet::options() const {
  return impl_->net->options;
}

int ConvNet::receptiveField() const {
  const NetImpl& n = *impl_->net;
  int field = 0;
  if (n.deep) field = std::max(field, branchField(*n.deep));
  if (n.shallow) field = std::max(field, branchField(*n.shallow));
  return field;
}

std::int64_t ConvNet::parameters() const {
  std::int64_t count = 0;
  for (const auto& p : impl_->net->parameters()) count += p.numel();
  return count;
}

TrainReport ConvNet::train(const Trials& trials, const TrainOptions& o) {
  if (trials.size() == 0) throw std::invalid_argument("train: no trials");
  const long length = trials.x.front().cols();
  const long channels = trials.x.front().rows();
  if (channels != options().channels)
    throw std::invalid_argument("train: channel count differs from the net's");
  const long needed = o.input_samples > 0 ? o.input_samples : length;
  if (needed < receptiveField() || needed > length) {
    throw std::invalid_argument("train: crop length must lie between the receptive field (" +
                                std::to_string(receptiveField()) + ") and the trial length (" +
                                std::to_string(length) + ")");
  }
  torch::set_num_threads(std::max(1, o.threads));
  torch::manual_seed(o.seed);
  const auto n = static_cast<int64_t>(trials.size());
  // (trials, electrodes, time, 1): the layout the first (merged) convolution reads
  torch::Tensor data = torch::empty({n, channels, length, 1});
  for (int64_t i = 0; i < n; ++i) {
    const Eigen::MatrixXf& x = trials.x[static_cast<std::size_t>(i)];
    if (x.cols() != length) throw std::invalid_argument("train: trials differ in length");
    // Eigen is column-major (channels x samples): a row-major (samples, channels) block
    const torch::Tensor t =
        torch::from_blob(const_cast<float*>(x.data()), {length, channels}, torch::kFloat32);
    data[i].copy_(t.t().unsqueeze(2));
  }
  const torch::Tensor labels =
      torch::tensor(std::vector<int64_t>(trials.y.begin(), trials.y.end()));
  Net& net = impl_->net;
  torch::optim::AdamW opt(net->parameters(),
                          torch::optim::AdamWOptions(o.lr).weight_decay(o.weight_decay));
  const int64_t per_epoch = (n + o.batch - 1) / o.batch;
  const int64_t total = per_epoch * o.epochs;
  std::mt19937_64 rng(o.seed);
  std::vector<int64_t> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  const long window = o.input_samples > 0 ? o.input_samples : length;
  std::uniform_int_distribution<long> shift(0, length - window);
  TrainReport report;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  int64_t step = 0;
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    net->train();
    std::shuffle(order.begin(), order.end(), rng);
    double loss_sum = 0;
    for (int64_t b = 0; b < per_epoch; ++b) {
      const int64_t from = b * o.batch, to = std::min<int64_t>(n, from + o.batch);
      const torch::Tensor idx = torch::from_blob(order.data() + from, {to - from}, torch::kInt64);
      torch::Tensor x = data.index_select(0, idx);
      if (window < length) {  // the seed's shifted windows: one random offset per batch
        x = x.narrow(2, shift(rng), window);
      }
      const torch::Tensor y = labels.index_select(0, idx);
      // cosine annealing from lr to 0 over every step
      const double lr =
          o.lr * 0.5 *
          (1 + std::cos(std::numbers::pi * static_cast<double>(step) / static_cast<double>(total)));
      for (auto& g : opt.param_groups())
        static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr);
      opt.zero_grad();
      // cropped loss (braindecode's CroppedLoss): every dense output is the prediction of one
      // crop; the mean of the window's log-probabilities, then NLL
      const torch::Tensor loss = torch::nll_loss(net->forwardElectrodes(x).mean(2), y);
      loss.backward();
      opt.step();
      loss_sum += loss.item<double>() * static_cast<double>(to - from);
      ++step;
    }
    report.epoch_loss.push_back(loss_sum / static_cast<double>(n));
    report.epochs = epoch + 1;
    report.train_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report.train_cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
    if (o.verbose) {
      std::fprintf(stderr, "epoch %d/%d: loss %.4f, %.1f s wall, %.1f s CPU\n", epoch + 1, o.epochs,
                   report.epoch_loss.back(), report.train_s, report.train_cpu_s);
    }
    if (o.max_seconds > 0 && report.train_s > o.max_seconds) break;
  }
  net->eval();
  return report;
}

Eigen::MatrixXf ConvNet::denseLogProbs(const Eigen::MatrixXf& window) const {
  if (window.rows() != options().channels)
    throw std::invalid_argument("net: channel count differs");
  if (window.cols() < receptiveField())
    throw std::invalid_argument("net: window shorter than the receptive field");
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  const torch::Tensor out =
      impl_->net->forwardFactorized(windowTensor(window));  // (1, classes, T')
  return toEigen(out[0]);
}

std::vector<int> ConvNet::predict(const Trials& trials) const {
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  std::vector<int> out;
  for (const Eigen::MatrixXf& x : trials.x) {
    if (x.rows() != options().channels) throw std::invalid_argument("net: channel count differs");
    // (1, C, T, 1) from the column-major channels x T matrix
    const torch::Tensor t = windowTensor(x).permute({0, 3, 2, 1}).contiguous();
    const torch::Tensor mean = impl_->net->forwardElectrodes(t).mean(2)[0];
    out.push_back(static_cast<int>(mean.argmax().item<int64_t>()));
  }
  return out;
}

DenseNet ConvNet::exportDense() const {
  const NetImpl& n = *impl_->net;
  DenseNet d;
  d.channels = n.options.channels;
  d.classes = n.options.classes;
  for (const Branch* b : {&n.deep, &n.shallow}) {
    if (!*b) continue;
    std::vector<DenseOp> ops = exportBranch(**b);
    if (n.options.kind == NetKind::Hybrid && n.options.branch_elu) {
      ops.push_back(simple(DenseOp::Type::Elu, ops.back().out));
    }
    d.branches.push_back(std::move(ops));
  }
  if (n.head) d.head = convOp(n.head, 1);
  return d;
}

void ConvNet::save(const std::string& path, const ModelMeta& meta) const {
  nlohmann::json j = {{"format", "mobimo-bci-net"},
                      {"version", 1},
                      {"net", optionsJson(options())},
                      {"channels", meta.channels},
                      {"rate_hz", meta.rate_hz},
                      {"classes", meta.classes},
                      {"extra", meta.extra}};
  try {
    torch::serialize::OutputArchive archive;
    impl_->net->save(archive);
    archive.write("mobimo_meta", c10::IValue(j.dump()));
    archive.save_to(path);
  } catch (const c10::Error& e) {
    throw std::invalid_argument(path + ": cannot save the model (" + e.what_without_backtrace() +
                                ")");
  }
}

ConvNet ConvNet::load(const std::string& path, ModelMeta* meta) {
  torch::serialize::InputArchive archive;
  nlohmann::json j;
  try {
    archive.load_from(path);
    c10::IValue v;
    if (!archive.try_read("mobimo_meta", v) || !v.isString()) {
      throw std::invalid_argument(path + ": not a mobimo BCI net (no mobimo_meta record)");
    }
    j = nlohmann::json::parse(v.toStringRef());
  } catch (const c10::Error& e) {
    throw std::invalid_argument(path + ": not a readable model file (" +
                                std::string(e.what_without_backtrace()).substr(0, 160) + ")");
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(path + ": model metadata is not valid JSON (" + e.what() + ")");
  }
  if (j.value("format", "") != "mobimo-bci-net")
    throw std::invalid_argument(path + ": not a mobimo BCI net");
  NetOptions o;
  try {
    const auto& n = j.at("net");
    const auto kind = parseNetKind(n.at("kind").get<std::string>());
    if (!kind) throw std::invalid_argument("unknown net kind");
    o.kind = *kind;
    o.channels = n.at("channels").get<int>();
    o.classes = n.at("classes").get<int>();
    o.width = n.at("width").get<double>();
    o.branch_elu = n.at("branch_elu").get<bool>();
    if (meta != nullptr) {
      meta->channels = j.at("channels").get<std::vector<std::string>>();
      meta->rate_hz = j.at("rate_hz").get<double>();
      meta->classes = j.at("classes").get<std::vector<std::string>>();
      meta->extra = j.value("extra", nlohmann::json::object());
      if (static_cast<int>(meta->channels.size()) != o.channels)
        throw std::invalid_argument("channel list size");
    }
  } catch (const std::exception& e) {
    throw std::invalid_argument(path + ": bad model metadata (" + e.what() + ")");
  }
  ConvNet net(o);
  try {
    net.impl_->net->load(archive);
  } catch (const c10::Error& e) {
    throw std::invalid_argument(path + ": weights do not match the net (" +
                                std::string(e.what_without_backtrace()).substr(0, 160) + ")");
  }
  net.impl_->net->eval();
  return net;
}

}  // namespace mobimo::bci
