// The ConvNets on tiny widths: braindecode's receptive fields (analytic sums of the layers'
// reaches), the plain-Eigen dense forward pass and the streaming decoder equal to libtorch's
// forward pass on the same window, cropped training learning a separable problem, save/load.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include <unistd.h>

#include "mobimo/bci/nets.hpp"
#include "mobimo/bci/streaming.hpp"

namespace mobimo::bci {
namespace {

Trials sineTrials(int count, int channels, long length, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::uniform_real_distribution<double> ph(0, 2 * std::numbers::pi);
  Trials t;
  for (int i = 0; i < count; ++i) {
    const int cls = i % 2;
    const double p = ph(rng);
    Eigen::MatrixXf x(channels, length);
    for (long s = 0; s < length; ++s) {
      for (int c = 0; c < channels; ++c) x(c, s) = n(rng);
      x(cls, s) += static_cast<float>(2.0 * std::sin(2 * std::numbers::pi * 12.0 * s / 250.0 + p));
    }
    t.x.push_back(x);
    t.y.push_back(cls);
  }
  return t;
}

NetOptions tiny(NetKind kind, bool elu = false) {
  NetOptions o;
  o.kind = kind;
  o.channels = 3;
  o.classes = 2;
  o.width = 0.1;
  o.branch_elu = elu;
  return o;
}

TEST(Nets, ReceptiveFieldsAreBraindecodes) {
  // deep4: 10 + 2 + sum over blocks (9 d + 2 d), d = 3, 9, 27, + (2-1) * 81 = 522
  EXPECT_EQ(ConvNet(tiny(NetKind::Deep4)).receptiveField(), 522);
  // shallow: 25 + 74 + (30-1) * 15 = 534; hybrid shallow part: 28 + 74 + 28 * 15 = 522
  EXPECT_EQ(ConvNet(tiny(NetKind::Shallow)).receptiveField(), 534);
  EXPECT_EQ(ConvNet(tiny(NetKind::Hybrid)).receptiveField(), 522);
  // full size hybrid: braindecode's parameter count for 64 channels, 5 classes is fixed by the
  // layer table; conv_time 20*10+20, conv_spat 30*20*64, bnorm 60, conv_2 40*30*10, bnorm 80, ...
  NetOptions full;
  const std::int64_t deep = (20 * 10 + 20) + 30 * 20 * 64 + 2 * 30 + 40 * 30 * 10 + 2 * 40 +
                            50 * 40 * 10 + 2 * 50 + 60 * 50 * 10 + 2 * 60 + (60 * 60 * 2 + 60);
  const std::int64_t shallow = (30 * 28 + 30) + 40 * 30 * 64 + 2 * 40 + (40 * 40 * 29 + 40);
  EXPECT_EQ(ConvNet(full).parameters(), deep + shallow + (5 * 100 + 5));
}

TEST(Nets, EigenAndStreamingForwardEqualLibtorch) {
  std::mt19937 rng(9);
  std::normal_distribution<float> n(0.0f, 1.0f);
  for (const NetOptions& o : {tiny(NetKind::Hybrid), tiny(NetKind::Hybrid, true),
                              tiny(NetKind::Deep4), tiny(NetKind::Shallow)}) {
    ConvNet net(o, 3);
    // one short epoch so batch norm carries non-trivial running statistics
    TrainOptions to;
    to.epochs = 1;
    to.batch = 4;
    to.input_samples = 560;
    to.threads = 1;
    net.train(sineTrials(8, 3, 600, 1), to);
    Eigen::MatrixXf window(3, 750);
    for (long t = 0; t < window.cols(); ++t) {
      for (int c = 0; c < 3; ++c) window(c, t) = n(rng);
    }
    const Eigen::MatrixXf ref = net.denseLogProbs(window);
    const int rf = net.receptiveField();
    ASSERT_EQ(ref.cols(), 750 - rf + 1);
    const DenseNet dense = net.exportDense();
    EXPECT_EQ(dense.receptiveField(), rf);
    const Eigen::MatrixXf eig = denseForward(dense, window);
    EXPECT_LT((eig - ref).cwiseAbs().maxCoeff(), 2e-4) << netKindName(o.kind);
    // streaming in blocks of 50 (the 200-ms step) and 7: the same columns, newest last
    for (const int block : {50, 7}) {
      StreamingNet stream(dense, 64);
      Eigen::MatrixXf got(dense.classes, 0);
      for (long at = 0; at < window.cols(); at += block) {
        const long k = std::min<long>(block, window.cols() - at);
        const int m = stream.push(window.middleCols(at, k));
        Eigen::MatrixXf cat(dense.classes, got.cols() + m);
        cat << got, stream.output().leftCols(m);
        got = cat;
      }
      ASSERT_EQ(got.cols(), ref.cols()) << block;
      EXPECT_LT((got - ref).cwiseAbs().maxCoeff(), 2e-4)
          << netKindName(o.kind) << " block " << block;
    }
  }
}

TEST(Nets, TrainingsMergedFirstConvolutionIsBraindecodesFactorisedOne) {
  // training and predict() run conv_time and conv_spat as one convolution with the product of
  // their weights; denseLogProbs() runs them as braindecode does, one after the other
  for (const NetOptions& o : {tiny(NetKind::Hybrid), tiny(NetKind::Shallow)}) {
    ConvNet net(o, 4);
    TrainOptions to;
    to.epochs = 1;
    to.batch = 4;
    to.threads = 1;
    net.train(sineTrials(8, 3, 600, 3), to);
    const Trials probe = sineTrials(10, 3, 600, 21);
    const std::vector<int> merged = net.predict(probe);
    for (std::size_t i = 0; i < probe.size(); ++i) {
      Eigen::Index best = 0;
      net.denseLogProbs(probe.x[i]).rowwise().mean().maxCoeff(&best);
      EXPECT_EQ(merged[i], static_cast<int>(best)) << netKindName(o.kind) << " trial " << i;
    }
  }
}

TEST(Nets, CroppedTrainingLearnsASeparableProblemAndSurvivesSaveLoad) {
  ConvNet net(tiny(NetKind::Hybrid), 5);
  TrainOptions to;
  to.epochs = 6;
  to.batch = 8;
  to.input_samples = 560;
  to.threads = 2;
  to.lr = 3e-3;
  const TrainReport rep = net.train(sineTrials(48, 3, 640, 2), to);
  EXPECT_EQ(rep.epochs, 6);
  EXPECT_LT(rep.epoch_loss.back(), rep.epoch_loss.front());
  const Trials test = sineTrials(30, 3, 640, 77);
  const std::vector<int> pred = net.predict(test);
  int ok = 0;
  for (std::size_t i = 0; i < pred.size(); ++i) ok += pred[i] == test.y[i];
  EXPECT_GE(ok, 27) << "held-out accuracy " << ok << "/30";

  const std::string path = (std::filesystem::temp_directory_path() /
                            ("mobimo_bci_net_" + std::to_string(::getpid()) + ".pt"))
                               .string();
  ModelMeta meta;
  meta.channels = {"C3", "Cz", "C4"};
  meta.classes = {"right_hand", "feet"};
  net.save(path, meta);
  ModelMeta back;
  const ConvNet loaded = ConvNet::load(path, &back);
  EXPECT_EQ(back.channels, meta.channels);
  EXPECT_LT((loaded.denseLogProbs(test.x[0]) - net.denseLogProbs(test.x[0])).cwiseAbs().maxCoeff(),
            1e-6);
  // a file that is not a model, and a truncated model
  {
    std::ofstream out(path, std::ios::trunc);
    out << "not a model";
  }
  try {
    ConvNet::load(path);
    FAIL() << "garbage loaded";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
  EXPECT_THROW(ConvNet::load(path), std::invalid_argument);
}

}  // namespace
}  // namespace mobimo::bci
