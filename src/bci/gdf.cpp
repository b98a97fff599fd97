// GDF through BioSig, in its own translation unit: biosig.h defines macros (isfinite, ...)
// that clash with <cmath>.
#include "gdf.hpp"

#include <cstdlib>
#include <string>

extern "C" {
#include <biosig.h>
}

namespace mobimo::bci {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(' ');
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(' ') - b + 1);
}

struct GdfFile {
  HDRTYPE* hdr = nullptr;
  explicit GdfFile(const std::string& path) {
    hdr = sopen(path.c_str(), "r", nullptr);
    if (hdr == nullptr) throw SignalError(path + ": BioSig cannot open the file");
    if (biosig_check_error(hdr) != 0) {
      const char* msg = biosig_get_errormsg(hdr);
      const std::string reason = msg != nullptr ? msg : "unreadable GDF file";
      std::free(const_cast<char*>(msg));
      close();
      throw SignalError(path + ": " + reason);
    }
  }
  void close() {
    if (hdr != nullptr) {
      sclose(hdr);
      destructHDR(hdr);
      hdr = nullptr;
    }
  }
  ~GdfFile() { close(); }
  GdfFile(const GdfFile&) = delete;
  GdfFile& operator=(const GdfFile&) = delete;
};

RecordingInfo gdfInfo(const GdfFile& f) {
  RecordingInfo info;
  info.format = "GDF";
  const double fs = biosig_get_samplerate(f.hdr);
  const long n = biosig_get_number_of_channels(f.hdr);
  const auto samples = static_cast<long long>(biosig_get_number_of_samples(f.hdr));
  info.duration_s = fs > 0 ? static_cast<double>(samples) / fs : 0.0;
  for (int c = 0; c < n; ++c) {
    CHANNEL_TYPE* ch = biosig_get_channel(f.hdr, c);
    ChannelInfo out;
    out.name = trim(biosig_channel_get_label(ch));
    out.rate_hz = biosig_get_channel_samplerate(f.hdr, c);
    out.samples = samples;
    const char* unit = biosig_channel_get_physdim(ch);
    out.unit = unit != nullptr ? unit : "";
    // Debian's BioSig 2.x biosig_channel_get_scaling writes PhysMin into its PhysMax argument
    // and leaves PhysMin unset (found by tests/bci/test_gdf.cpp); the digital range and the
    // calibration (phys = dig * cal + off) it reports are right, so the physical range is
    // computed from them
    double pmax = 0, pmin = 0, dmax = 0, dmin = 0;
    biosig_channel_get_scaling(ch, &pmax, &pmin, &dmax, &dmin);
    const double cal = biosig_channel_get_cal(ch), off = biosig_channel_get_off(ch);
    out.physical_min = dmin * cal + off;
    out.physical_max = dmax * cal + off;
    info.channels.push_back(out);
  }
  const double event_fs = biosig_get_eventtable_samplerate(f.hdr);
  const std::size_t events = biosig_get_number_of_events(f.hdr);
  for (std::size_t k = 0; k < events; ++k) {
    uint16_t typ = 0, chn = 0;
    uint32_t pos = 0, dur = 0;
    const char* desc = nullptr;
    biosig_get_nth_event(f.hdr, k, &typ, &pos, &chn, &dur, nullptr, &desc);
    Annotation a;
    const double efs = event_fs > 0 ? event_fs : fs;
    a.onset_s = efs > 0 ? pos / efs : 0.0;
    a.duration_s = (dur > 0 && efs > 0) ? dur / efs : -1.0;
    // BCI IV 2a: numeric event types (769-772 cues, 768 trial start); keep the number with the
    // BioSig description when there is one
    a.text = std::to_string(typ);
    if (desc != nullptr && *desc != '\0') a.text += " " + std::string(desc);
    info.annotations.push_back(a);
  }
  return info;
}

}  // namespace

RecordingInfo readGdf(const std::string& path, std::vector<std::vector<double>>* raw) {
  GdfFile f(path);
  RecordingInfo info = gdfInfo(f);
  if (raw == nullptr) return info;
  const std::size_t n = biosig_get_number_of_samples(f.hdr);
  const std::size_t records = biosig_get_number_of_records(f.hdr);
  f.hdr->FLAG.ROW_BASED_CHANNELS = 1;  // each channel one row of the data block
  const std::size_t got = sread(nullptr, 0, records, f.hdr);
  if (got != records) {
    throw SignalError(path + ": truncated GDF data (" + std::to_string(got) + " of " +
                      std::to_string(records) + " records)");
  }
  biosig_data_type* block = nullptr;
  std::size_t rows = 0, cols = 0;
  biosig_get_datablock(f.hdr, &block, &rows, &cols);
  if (block == nullptr || rows < info.channels.size())
    throw SignalError(path + ": BioSig returned no data");
  raw->assign(info.channels.size(), std::vector<double>(n < cols ? n : cols));
  for (std::size_t c = 0; c < info.channels.size(); ++c) {
    for (std::size_t k = 0; k < (*raw)[c].size(); ++k) {
      const double v = block[c + k * rows];
      (*raw)[c][k] = v - v == 0.0 ? v : 0.0;  // NaN (overflow, missing) -> 0
    }
  }
  return info;
}

}  // namespace mobimo::bci
