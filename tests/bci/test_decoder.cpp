// The online decoder's rules on hand-made networks with known outputs: rest never emits, the
// threshold and the refractory time hold, a channel mismatch is refused, a stream gap holds the
// menu until the receptive field is full again.
#include <gtest/gtest.h>

#include "mobimo/bci/streaming.hpp"

namespace mobimo::bci {
namespace {

// one conv of width `kernel` from 2 channels to 5 classes: logits = bias + gain * mean of ch0
DenseNet fixedNet(int favoured, float logit, int kernel = 25) {
  DenseNet n;
  n.channels = 2;
  n.classes = 5;
  DenseOp op;
  op.type = DenseOp::Type::Conv;
  op.in = 2;
  op.out = 5;
  op.kernel = kernel;
  op.weight = Eigen::MatrixXf::Zero(5, 2 * kernel);
  op.bias = Eigen::VectorXf::Zero(5);
  op.bias(favoured) = logit;
  n.branches.push_back({op});
  return n;
}

ModelMeta meta() {
  ModelMeta m;
  m.channels = {"C3", "C4"};
  m.rate_hz = 250;
  return m;
}

TEST(Decoder, RestNeverEmitsAndTheRefractoryTimeHolds) {
  const Eigen::MatrixXf block = Eigen::MatrixXf::Random(2, 50);
  OnlineDecoder rest(fixedNet(4, 10), meta(), {"C3", "C4"}, 250, {}, {});
  int emitted = 0;
  for (int k = 0; k < 100; ++k) emitted += static_cast<int>(rest.feed(block, k * 0.2).size());
  EXPECT_EQ(emitted, 0);
  EXPECT_EQ(rest.steps().size(), 100u);
  // class 1 certain: a command, then none for the refractory second, then the next
  DecoderOptions d;
  d.refractory_s = 1.0;
  OnlineDecoder feet(fixedNet(1, 10), meta(), {"C4", "X", "C3"}, 250, {}, d);
  std::vector<DecodedCommand> all;
  const Eigen::MatrixXf three = Eigen::MatrixXf::Random(3, 50);
  for (int k = 0; k < 50; ++k) {
    for (const auto& c : feet.feed(three, k * 0.2)) all.push_back(c);
  }
  ASSERT_GE(all.size(), 5u);
  for (std::size_t i = 1; i < all.size(); ++i) {
    EXPECT_EQ(all[i].task, 1);
    EXPECT_GE(all[i].time_s - all[i - 1].time_s, 1.0 - 1e-9);
  }
  // below the threshold (uniform-ish probabilities): nothing
  OnlineDecoder weak(fixedNet(1, 0.5f), meta(), {"C3", "C4"}, 250, {}, {});
  for (int k = 0; k < 50; ++k) EXPECT_TRUE(weak.feed(block, k * 0.2).empty());
}

TEST(Decoder, ChannelMismatchIsRefusedByName) {
  try {
    OnlineDecoder d(fixedNet(1, 10), meta(), {"C3", "Pz"}, 250, {}, {});
    FAIL() << "decoder built without C4";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("C4"), std::string::npos) << e.what();
  }
  OnlineDecoder d(fixedNet(1, 10), meta(), {"C3", "C4"}, 250, {}, {});
  EXPECT_THROW(d.feed(Eigen::MatrixXf::Zero(3, 50), 0.0), std::invalid_argument);
}

TEST(Decoder, AStreamGapHoldsCommandsUntilTheNetIsWarmAgain) {
  const int kernel = 200;  // 0.8 s receptive field
  DecoderOptions d;
  d.refractory_s = 0.0;
  d.smoothing = 0.0;
  OnlineDecoder dec(fixedNet(2, 10, kernel), meta(), {"C3", "C4"}, 250, {}, d);
  const Eigen::MatrixXf block = Eigen::MatrixXf::Random(2, 50);
  std::vector<DecodedCommand> before, after;
  for (int k = 0; k < 10; ++k) {
    for (const auto& c : dec.feed(block, k * 0.2)) before.push_back(c);
  }
  ASSERT_FALSE(before.empty());
  // warm after 200 samples = 4 steps: the first command at the 4th step
  EXPECT_NEAR(before.front().time_s, 0.8, 1e-9);
  // 1 s of samples never arrives
  for (int k = 15; k < 25; ++k) {
    for (const auto& c : dec.feed(block, k * 0.2)) after.push_back(c);
  }
  EXPECT_EQ(dec.gaps(), 1);
  ASSERT_FALSE(after.empty());
  EXPECT_GE(after.front().time_s, 15 * 0.2 + 0.8 - 1e-9);
}

}  // namespace
}  // namespace mobimo::bci
