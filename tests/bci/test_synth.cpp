// The generator's spectra, measured with a plain DFT periodogram (no filter of the module): the
// ERD is present where it is planted and absent elsewhere, the background falls like 1/f, and a
// session carries balanced cue annotations.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <map>
#include <numbers>

#include "mobimo/bci/synth.hpp"

namespace mobimo::bci {
namespace {

// mean power per Hz in [lo, hi) over 2-s segments (Hann window), channel `row`
double bandPower(const Eigen::MatrixXf& x, int row, double fs, double lo, double hi) {
  const long seg = static_cast<long>(2 * fs);
  double total = 0;
  int count = 0;
  for (long start = 0; start + seg <= x.cols(); start += seg) {
    for (long k = static_cast<long>(lo * 2); k < static_cast<long>(hi * 2); ++k) {
      std::complex<double> acc = 0;
      for (long t = 0; t < seg; ++t) {
        const double w = 0.5 * (1 - std::cos(2 * std::numbers::pi * t / (seg - 1)));
        acc += w * x(row, start + t) * std::polar(1.0, -2 * std::numbers::pi * k * t / seg);
      }
      total += std::norm(acc);
      ++count;
    }
  }
  return total / count;
}

int row(const std::string& name) {
  const auto& n = electrodeNames();
  return static_cast<int>(std::find(n.begin(), n.end(), name) - n.begin());
}

TEST(Synth, SixtyFourElectrodesOnTheScalp) {
  ASSERT_EQ(electrodeNames().size(), 64u);
  EXPECT_NEAR(electrodePosition("Cz").norm(), 0.0, 1e-12);
  EXPECT_NEAR(electrodePosition("T7").x(), -1.0, 1e-12);
  EXPECT_NEAR(electrodePosition("Fpz").y(), 1.0, 1e-12);
  EXPECT_LT(electrodePosition("C3").x(), 0.0);  // left
  EXPECT_GT(electrodePosition("Fz").y(), 0.0);  // front
  EXPECT_THROW(electrodePosition("X9"), std::invalid_argument);
}

TEST(Synth, ErdWherePlantedAndNowhereElse) {
  SynthOptions o;
  o.blink_rate_hz = 0;  // blinks are tested by their own share of frontal power below
  const double fs = o.rate_hz;
  const long n = static_cast<long>(40 * fs);
  EegSynthesizer a(o, 11);
  a.generate(MentalTask::Rest, static_cast<long>(fs));  // let the filters settle
  const Eigen::MatrixXf rest = a.generate(MentalTask::Rest, n);
  EegSynthesizer b(o, 11);
  b.generate(MentalTask::RightHand, static_cast<long>(fs));
  const Eigen::MatrixXf hand = b.generate(MentalTask::RightHand, n);
  EegSynthesizer c(o, 11);
  c.generate(MentalTask::Feet, static_cast<long>(fs));
  const Eigen::MatrixXf feet = c.generate(MentalTask::Feet, n);
  const auto ratio = [&](const Eigen::MatrixXf& task, const char* el, double lo, double hi) {
    return bandPower(task, row(el), fs, lo, hi) / bandPower(rest, row(el), fs, lo, hi);
  };
  // mu band (8-14 Hz covers every subject's IAF + 1) and beta (16-26 Hz)
  EXPECT_LT(ratio(hand, "C3", 8, 14), 0.7);
  EXPECT_LT(ratio(hand, "C3", 16, 26), 0.8);
  EXPECT_GT(ratio(hand, "C4", 8, 14), 0.85);  // the right hemisphere keeps its mu rhythm
  EXPECT_LT(ratio(feet, "Cz", 8, 14), 0.75);
  EXPECT_GT(ratio(feet, "C3", 8, 14), 0.85);
  EXPECT_NEAR(ratio(hand, "O1", 8, 14), 1.0 / 1.2, 0.2);  // rest raises occipital alpha by 20 %
  // separability 0: no class information at all
  SynthOptions none = o;
  none.separability = 0;
  EegSynthesizer d(none, 11);
  d.generate(MentalTask::Rest, static_cast<long>(fs));
  const Eigen::MatrixXf flat = d.generate(MentalTask::RightHand, n);
  EXPECT_NEAR(bandPower(flat, row("C3"), fs, 8, 14) / bandPower(rest, row("C3"), fs, 8, 14), 1.0,
              0.2);
}

TEST(Synth, BackgroundFallsLikeOneOverF) {
  SynthOptions o;
  o.blink_rate_hz = 0;
  EegSynthesizer s(o, 3);
  const Eigen::MatrixXf x = s.generate(MentalTask::Rest, static_cast<long>(60 * o.rate_hz));
  // T8 sits away from the rhythm sources; power per Hz at 2-4 Hz vs 40-45 Hz: 1/f gives a
  // ratio of (ln 2 / 2) / (ln(45/40) / 5) = 14.7; the 1.5-uV white sensor noise lowers it
  const double low = bandPower(x, row("T8"), o.rate_hz, 2, 4);
  const double high = bandPower(x, row("T8"), o.rate_hz, 40, 45);
  EXPECT_GT(low / high, 5.0);
  EXPECT_LT(low / high, 40.0);
  // with blinks: frontal slow power rises, occipital does not
  SynthOptions blinks = o;
  blinks.blink_rate_hz = 0.5;
  EegSynthesizer b(blinks, 3);
  const Eigen::MatrixXf y = b.generate(MentalTask::Rest, static_cast<long>(60 * o.rate_hz));
  EXPECT_GT(
      bandPower(y, row("Fp1"), o.rate_hz, 0.5, 4) / bandPower(x, row("Fp1"), o.rate_hz, 0.5, 4),
      3.0);
  EXPECT_LT(bandPower(y, row("Oz"), o.rate_hz, 0.5, 4) / bandPower(x, row("Oz"), o.rate_hz, 0.5, 4),
            1.5);
}

TEST(Synth, SessionHasBalancedCues) {
  SynthOptions o;
  TrialSchedule s;
  s.trials = 20;
  const Recording r = synthesizeSession(o, s, 1);
  ASSERT_EQ(r.annotations.size(), 20u);
  std::map<std::string, int> count;
  for (const Annotation& a : r.annotations) {
    ++count[a.text];
    EXPECT_DOUBLE_EQ(a.duration_s, 4.0);
  }
  for (int k = 0; k < kTaskCount; ++k)
    EXPECT_EQ(count[std::string(taskName(static_cast<MentalTask>(k)))], 4);
  EXPECT_EQ(r.data.rows(), 64);
  EXPECT_GT(r.durationS(), 20 * 5.5);
  EXPECT_LT(r.durationS(), 2 + 20 * 6.5 + 0.01);
}

}  // namespace
}  // namespace mobimo::bci
