// GDF (the BCI Competition IV 2a format) read through BioSig, checked against a file this test
// writes byte by byte from the GDF 2.20 specification (Schloegl, "GDF - a general dataformat
// for biosignals", version 2.x: fixed header of 256 bytes, 256 bytes per channel stored field
// by field, data records of channel blocks, event table mode 3 after the data): an independent
// second implementation of the format, not BioSig's writer.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "mobimo/bci/signal.hpp"

namespace mobimo::bci {
namespace {

struct Bytes {
  std::vector<unsigned char> b;
  void put(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    b.insert(b.end(), c, c + n);
  }
  template <typename T>
  void le(T v) {  // the test host is little-endian (x86-64, aarch64), as GDF is
    static_assert(std::is_trivially_copyable_v<T>);
    put(&v, sizeof v);
  }
  void text(const std::string& s, std::size_t n) {
    std::vector<char> f(n, '\0');
    std::memcpy(f.data(), s.data(), std::min(n, s.size()));
    put(f.data(), n);
  }
  void zeros(std::size_t n) { b.insert(b.end(), n, 0); }
};

struct GdfEvent {
  std::uint32_t pos;  // 0-based sample
  std::uint16_t typ;
  std::uint32_t dur;  // samples
};

constexpr double kRate = 250.0;
constexpr int kSeconds = 12;
const std::vector<std::string> kLabels = {"EEG-C3", "EEG-Cz", "EEG-C4"};
// digital int16 -> physical uV: phys = (dig - dmin) * (pmax - pmin) / (dmax - dmin) + pmin
constexpr double kPhysMin = -100.0, kPhysMax = 100.0, kDigMin = -32768, kDigMax = 32767;

double truth(int channel, long k) {  // a 10-Hz sine per channel, different amplitude and phase
  return (20.0 + 15.0 * channel) *
         std::sin(2 * std::numbers::pi * 10.0 * static_cast<double>(k) / kRate + channel);
}

std::int16_t digital(double phys) {
  const double d = (phys - kPhysMin) * (kDigMax - kDigMin) / (kPhysMax - kPhysMin) + kDigMin;
  return static_cast<std::int16_t>(std::lround(d));
}

// GDF 2.20, int16 samples, one-second records, BCI IV 2a event codes (768 trial start,
// 769-772 cues: left hand, right hand, feet, tongue)
std::vector<unsigned char> gdfFile(const std::vector<GdfEvent>& events) {
  const auto ns = static_cast<std::uint16_t>(kLabels.size());
  const int spr = static_cast<int>(kRate);
  Bytes h;
  h.text("GDF 2.20", 8);
  h.text("X mobimo-test", 66);  // patient id
  h.zeros(10);                  // reserved
  h.zeros(4);                   // smoking..., weight, height, gender
  h.text("BCI IV 2a style", 64);
  h.zeros(16);                                                    // recording location
  h.le<std::uint64_t>(static_cast<std::uint64_t>(738000) << 32);  // start (days since year 0)
  h.zeros(8);                                                     // birthday
  h.le<std::uint16_t>(static_cast<std::uint16_t>(1 + ns));  // header length in 256-byte blocks
  h.zeros(6 + 8 + 6 + 6 + 12 + 12);  // classification, equipment, reserved, head size, ref, gnd
  h.le<std::int64_t>(kSeconds);      // data records
  h.le<std::uint32_t>(1);            // record duration numerator [s]
  h.le<std::uint32_t>(1);            // ... denominator
  h.le<std::uint16_t>(ns);
  h.zeros(2);
  EXPECT_EQ(h.b.size(), 256u);
  for (const auto& l : kLabels) h.text(l, 16);
  for (std::size_t c = 0; c < ns; ++c) h.text("Ag/AgCl electrode", 80);
  for (std::size_t c = 0; c < ns; ++c) h.text("uV", 6);
  for (std::size_t c = 0; c < ns; ++c) h.le<std::uint16_t>(4275);  // physical dimension code uV
  for (std::size_t c = 0; c < ns; ++c) h.le<double>(kPhysMin);
  for (std::size_t c = 0; c < ns; ++c) h.le<double>(kPhysMax);
  for (std::size_t c = 0; c < ns; ++c) h.le<double>(kDigMin);
  for (std::size_t c = 0; c < ns; ++c) h.le<double>(kDigMax);
  h.zeros(68u * ns);                                         // pre-filtering (obsolete)
  for (std::size_t c = 0; c < ns; ++c) h.le<float>(100.0f);  // low pass
  for (std::size_t c = 0; c < ns; ++c) h.le<float>(0.5f);    // high pass
  for (std::size_t c = 0; c < ns; ++c) h.le<float>(50.0f);   // notch
  for (std::size_t c = 0; c < ns; ++c) h.le<std::uint32_t>(static_cast<std::uint32_t>(spr));
  for (std::size_t c = 0; c < ns; ++c) h.le<std::uint32_t>(3);  // GDF type 3: int16
  h.zeros(12u * ns);                                            // electrode positions
  h.zeros(1u * ns);                                             // impedance
  h.zeros(19u * ns);                                            // reserved
  EXPECT_EQ(h.b.size(), 256u * (1 + ns));
  for (int r = 0; r < kSeconds; ++r) {  // a record: every channel's block of spr samples
    for (int c = 0; c < ns; ++c) {
      for (int k = 0; k < spr; ++k) h.le<std::int16_t>(digital(truth(c, r * spr + k)));
    }
  }
  // event table, mode 3 (with channel and duration): N in 3 bytes, rate as float32, then the
  // positions (1-based), types, channels, durations as arrays
  h.le<std::uint8_t>(3);
  const auto n = static_cast<std::uint32_t>(events.size());
  h.le<std::uint8_t>(static_cast<std::uint8_t>(n & 0xff));
  h.le<std::uint8_t>(static_cast<std::uint8_t>((n >> 8) & 0xff));
  h.le<std::uint8_t>(static_cast<std::uint8_t>((n >> 16) & 0xff));
  h.le<float>(static_cast<float>(kRate));
  for (const auto& e : events) h.le<std::uint32_t>(e.pos + 1);
  for (const auto& e : events) h.le<std::uint16_t>(e.typ);
  for (std::size_t k = 0; k < events.size(); ++k) h.le<std::uint16_t>(0);  // all channels
  for (const auto& e : events) h.le<std::uint32_t>(e.dur);
  return h.b;
}

std::string writeTemp(const std::vector<unsigned char>& bytes, const std::string& name) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("mobimo_gdf_" + std::to_string(::getpid()) + "_" + name))
                               .string();
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  return path;
}

const std::vector<GdfEvent> kEvents = {{500, 768, 0},    {750, 769, 313},  {1500, 768, 0},
                                       {1750, 770, 313}, {2250, 771, 313}, {2750, 772, 313}};

TEST(Gdf, ChannelsRateSamplesAndTheCueTableReadAsWritten) {
  const std::string path = writeTemp(gdfFile(kEvents), "ok.gdf");
  const RecordingInfo info = readInfo(path);
  EXPECT_EQ(info.format, "GDF");
  ASSERT_EQ(info.channels.size(), kLabels.size());
  for (std::size_t c = 0; c < kLabels.size(); ++c) {
    EXPECT_EQ(info.channels[c].name, kLabels[c]);
    EXPECT_DOUBLE_EQ(info.channels[c].rate_hz, kRate);
    EXPECT_EQ(info.channels[c].samples, static_cast<long long>(kSeconds * kRate));
    EXPECT_NEAR(info.channels[c].physical_min, kPhysMin, 1e-9);
    EXPECT_NEAR(info.channels[c].physical_max, kPhysMax, 1e-9);
  }
  EXPECT_NEAR(info.duration_s, kSeconds, 1e-9);
  ASSERT_EQ(info.annotations.size(), kEvents.size());
  for (std::size_t k = 0; k < kEvents.size(); ++k) {
    const Annotation& a = info.annotations[k];
    EXPECT_EQ(a.text.substr(0, 3), std::to_string(kEvents[k].typ)) << a.text;
    EXPECT_NEAR(a.onset_s, kEvents[k].pos / kRate, 1e-9) << a.text;
    if (kEvents[k].dur > 0) {
      EXPECT_NEAR(a.duration_s, kEvents[k].dur / kRate, 1e-9) << a.text;
    }
  }
  const Recording rec = readRecording(path);
  ASSERT_EQ(rec.channels.size(), kLabels.size());
  EXPECT_DOUBLE_EQ(rec.rate_hz, kRate);
  ASSERT_EQ(rec.samples(), static_cast<long>(kSeconds * kRate));
  const double step = (kPhysMax - kPhysMin) / (kDigMax - kDigMin);  // one quantisation step
  double worst = 0;
  for (int c = 0; c < 3; ++c)
    for (long k = 0; k < rec.samples(); ++k)
      worst = std::max(worst, std::abs(rec.data(c, k) - truth(c, k)));
  EXPECT_LE(worst, step) << "largest error " << worst << " uV, quantisation " << step;
  std::filesystem::remove(path);
}

TEST(Gdf, ATruncatedFileIsRefusedNamingIt) {
  std::vector<unsigned char> bytes = gdfFile(kEvents);
  bytes.resize(256 * 4 + 1000);  // the header and a part of the first record
  const std::string path = writeTemp(bytes, "cut.gdf");
  try {
    const Recording r = readRecording(path);
    FAIL() << "a truncated GDF file read (" << r.samples() << " samples)";
  } catch (const SignalError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(Gdf, FuzzedFilesBioSigWouldMistakeForAnotherFormatAreRefusedFirst) {
  // fuzz_edf: "GDF" + "ALPHA-TRACE-MEDICAL" made BioSig read a null FILE inside sopen
  const std::vector<unsigned char> crash = {
      0x47, 0x44, 0x46, 0x42, 0x41, 0x4c, 0x50, 0x48, 0x41, 0x2d, 0x54, 0x52, 0x41, 0x43,
      0x45, 0x2d, 0x4d, 0x45, 0x44, 0x49, 0x43, 0x41, 0x4c, 0xff, 0xed, 0xff, 0xf0, 0xff,
      0x2b, 0x33, 0xc7, 0xff, 0x00, 0xf2, 0x00, 0xff, 0xf2, 0x00, 0x03, 0x30, 0xe0, 0xff,
      0xe7, 0xff, 0xe2, 0xff, 0xd6, 0xff, 0xc7, 0xff, 0xc5, 0xff, 0xd6, 0xff, 0xf4, 0xff,
      0x09, 0x00, 0x0c, 0x00, 0x00, 0x00, 0xeb, 0xe0, 0x06, 0x5c, 0xee, 0xef, 0x16, 0x0c,
      0xcb, 0x94, 0xe9, 0x20, 0x00, 0xf3, 0x0c, 0xcb, 0x94, 0xe9, 0x20, 0x00, 0xf3, 0x06,
      0x6f, 0x1a, 0x35, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20, 0x20,
      0x20, 0x20, 0x31, 0x00, 0x00, 0x00, 0x00, 0x08};
  std::vector<unsigned char> bad_length = gdfFile(kEvents);
  bad_length[184] = 0xFF;  // a header of 255 blocks in a shorter file
  bad_length[185] = 0x00;
  for (const auto& [bytes, cause] :
       {std::pair{crash, "no GDF version"}, std::pair{bad_length, "does not fit the file"}}) {
    const std::string path = writeTemp(bytes, "fuzzed.gdf");
    try {
      (void)readInfo(path);
      ADD_FAILURE() << "read a file that is not GDF";
    } catch (const SignalError& e) {
      EXPECT_NE(std::string(e.what()).find(cause), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    std::filesystem::remove(path);
  }
}

}  // namespace
}  // namespace mobimo::bci
