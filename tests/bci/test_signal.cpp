// EDF+/BDF+ written through EDFlib checked against header facts read byte by byte (the EDF
// specification, not EDFlib), the shared recordings, and bad files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <unistd.h>

#include <Eigen/QR>

#include "mobimo/bci/signal.hpp"

namespace mobimo::bci {
namespace {

namespace fs = std::filesystem;
const std::string kEeg = std::string(MOBIMO_SHARED_DIR) + "/data/eeg/";

std::string tmp(const std::string& name) {
  return (fs::temp_directory_path() / ("mobimo_bci_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::string field(const std::string& header, std::size_t at, std::size_t len) {
  std::string s = header.substr(at, len);
  s.erase(s.find_last_not_of(' ') + 1);
  return s;
}

Recording sample(int channels, double seconds) {
  Recording r;
  r.rate_hz = 250;
  for (int c = 0; c < channels; ++c) r.channels.push_back(c == 0 ? "C3" : (c == 1 ? "Cz" : "C4"));
  const long n = std::lround(seconds * r.rate_hz);
  r.data.resize(channels, n);
  for (int c = 0; c < channels; ++c) {
    for (long t = 0; t < n; ++t) {
      r.data(c, t) =
          static_cast<float>(40.0 * std::sin(2 * std::numbers::pi * (5.0 + c) * t / 250.0));
    }
  }
  r.annotations = {{1.25, 4.0, "right_hand"}, {6.5, 4.0, "rest"}, {8.0, -1.0, "feet"}};
  return r;
}

TEST(Edf, WrittenHeaderMatchesTheSpecification) {
  const Recording rec = sample(3, 10.0);
  for (const bool bdf : {false, true}) {
    const std::string path = tmp(bdf ? "rt.bdf" : "rt.edf");
    writeEdf(path, rec, bdf ? EdfFlavor::BdfPlus : EdfFlavor::EdfPlus);
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GT(bytes.size(), 256u);
    if (bdf) {
      EXPECT_EQ(static_cast<unsigned char>(bytes[0]), 0xFF);
      EXPECT_EQ(bytes.substr(1, 7), "BIOSEMI");
    } else {
      EXPECT_EQ(field(bytes, 0, 8), "0");
    }
    const int header_bytes = std::stoi(field(bytes, 184, 8));
    EXPECT_EQ(field(bytes, 192, 5), bdf ? "BDF+C" : "EDF+C");
    const int records = std::stoi(field(bytes, 236, 8));
    EXPECT_EQ(std::stod(field(bytes, 244, 8)), 1.0);
    const int ns = std::stoi(field(bytes, 252, 4));
    EXPECT_EQ(ns, 4);  // three signals and the annotation signal
    EXPECT_EQ(header_bytes, 256 * (ns + 1));
    EXPECT_EQ(records, 10);
    const std::size_t base = 256;
    EXPECT_EQ(field(bytes, base, 16), "C3");
    EXPECT_EQ(field(bytes, base + 16, 16), "Cz");
    EXPECT_EQ(field(bytes, base + 48, 16), bdf ? "BDF Annotations" : "EDF Annotations");
    // samples per record: after label 16, transducer 80, dimension 8, phys min/max 8+8,
    // dig min/max 8+8, prefilter 80 (per signal each)
    const std::size_t spr_at =
        base + static_cast<std::size_t>(ns) * (16 + 80 + 8 + 8 + 8 + 8 + 8 + 80);
    int record_samples = 0;
    for (int s = 0; s < ns; ++s) {
      const int spr = std::stoi(field(bytes, spr_at + static_cast<std::size_t>(s) * 8, 8));
      if (s < 3) {
        EXPECT_EQ(spr, 250);
      }
      record_samples += spr;
    }
    EXPECT_EQ(field(bytes, base + static_cast<std::size_t>(ns) * (16 + 80), 8), "uV");
    const std::size_t bytes_per_sample = bdf ? 3 : 2;
    EXPECT_EQ(bytes.size(),
              static_cast<std::size_t>(header_bytes) +
                  static_cast<std::size_t>(records * record_samples) * bytes_per_sample);

    const Recording back = readRecording(path);
    ASSERT_EQ(back.channels.size(), 3u);
    EXPECT_EQ(back.channels[1], "Cz");
    EXPECT_DOUBLE_EQ(back.rate_hz, 250.0);
    ASSERT_EQ(back.samples(), rec.samples());
    const double quantum = 40.1 / (bdf ? 8388607.0 : 32767.0);
    EXPECT_LT((back.data - rec.data).cwiseAbs().maxCoeff(), 2 * quantum + 1e-4);
    ASSERT_EQ(back.annotations.size(), 3u);
    EXPECT_NEAR(back.annotations[0].onset_s, 1.25, 1e-4);
    EXPECT_NEAR(back.annotations[0].duration_s, 4.0, 1e-4);
    EXPECT_EQ(back.annotations[0].text, "right_hand");
    EXPECT_LT(back.annotations[2].duration_s, 0);
    const RecordingInfo info = readInfo(path);
    EXPECT_EQ(info.format, bdf ? "BDF+" : "EDF+");
    EXPECT_NEAR(info.duration_s, 10.0, 1e-9);
    fs::remove(path);
  }
}

TEST(Edf, TruncatedGarbageAndMissingFilesAreRejectedWithAReason) {
  const std::string path = tmp("trunc.edf");
  writeEdf(path, sample(2, 5.0));
  const auto size = fs::file_size(path);
  fs::resize_file(path, size - 100);
  try {
    readRecording(path);
    FAIL() << "truncated file read";
  } catch (const SignalError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << "this is not an EEG file at all";
  }
  EXPECT_THROW(readInfo(path), SignalError);
  fs::remove(path);
  EXPECT_THROW(readInfo(path), SignalError);
  // an EDF+ needs an integer rate
  Recording bad = sample(1, 2.0);
  bad.rate_hz = 250.5;
  EXPECT_THROW(writeEdf(path, bad), SignalError);
}

TEST(Edf, SharedRecordingsRead) {
  if (!fs::exists(kEeg + "test_generator.bdf")) GTEST_SKIP() << "no shared EEG data";
  const RecordingInfo info = readInfo(kEeg + "test_generator.bdf");
  EXPECT_EQ(info.format, "BDF+");
  ASSERT_EQ(info.channels.size(), 5u);
  EXPECT_EQ(info.channels[0].name, "sine 5Hz");
  EXPECT_DOUBLE_EQ(info.channels[0].rate_hz, 1000.0);
  EXPECT_DOUBLE_EQ(info.channels[3].rate_hz, 975.0);
  EXPECT_NEAR(info.duration_s, 30.0, 1e-9);
  // mixed rates: resampled to 250 Hz; the 5-Hz sine stays a 5-Hz sine (least-squares fit)
  EXPECT_THROW(readRecording(kEeg + "test_generator.bdf"), SignalError);
  const Recording rec = readRecording(kEeg + "test_generator.bdf", 250.0);
  EXPECT_EQ(rec.samples(), 7500);
  const long n = 5000;
  Eigen::MatrixXd basis(n, 3);
  Eigen::VectorXd y(n);
  for (long t = 0; t < n; ++t) {
    const double time = (t + 1000) / 250.0;
    basis(t, 0) = std::sin(2 * std::numbers::pi * 5 * time);
    basis(t, 1) = std::cos(2 * std::numbers::pi * 5 * time);
    basis(t, 2) = 1.0;
    y(t) = rec.data(0, t + 1000);
  }
  const Eigen::VectorXd coef = basis.colPivHouseholderQr().solve(y);
  const double residual = (basis * coef - y).norm() / y.norm();
  EXPECT_LT(residual, 0.02);
  // the original's phase: sin(2 pi 5 t) starting at t = 0, so the cosine term is ~0
  EXPECT_LT(std::abs(coef(1)), 0.05 * std::abs(coef(0)));

  const RecordingInfo sub = readInfo(kEeg + "test_subsecond.edf");
  EXPECT_EQ(sub.format, "EDF+");
  ASSERT_EQ(sub.channels.size(), 1u);
  EXPECT_EQ(sub.channels[0].name, "Fp1");
  EXPECT_DOUBLE_EQ(sub.channels[0].rate_hz, 128.0);
  ASSERT_EQ(sub.annotations.size(), 4u);
  EXPECT_EQ(sub.annotations[0].text, "XLSpike");
  EXPECT_NEAR(sub.annotations[0].onset_s, 1.9511719, 1e-6);
  EXPECT_EQ(readRecording(kEeg + "test_subsecond.edf").samples(), 89344);
}

}  // namespace
}  // namespace mobimo::bci
