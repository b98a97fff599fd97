// EDF/BDF through EDFlib, GDF through BioSig. Both libraries are C with global tables of open
// files; every handle is closed by an RAII guard before an exception leaves.
#include "mobimo/bci/signal.hpp"

#include <edflib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>

#include "mobimo/bci/preprocess.hpp"

#include "gdf.hpp"

namespace mobimo::bci {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(' ');
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(' ') - b + 1);
}

enum class FileKind { Edf, Gdf };

FileKind detect(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SignalError(path + ": cannot open the file");
  char head[8] = {};
  in.read(head, 8);
  if (in.gcount() < 8) throw SignalError(path + ": too short for an EEG file header");
  if (std::memcmp(head, "GDF", 3) == 0) {
    // BioSig guesses among dozens of formats and is not safe against hostile files (a fuzzed
    // "GDF" + another format's magic crashed inside it): hand it only what is GDF by its header
    const auto digit = [](char c) { return c >= '0' && c <= '9'; };
    if (head[3] != ' ' || (head[4] != '1' && head[4] != '2') || head[5] != '.' || !digit(head[6]) ||
        !digit(head[7]))
      throw SignalError(
          path + ": starts with \"GDF\" but has no GDF version (\"GDF 1.xx\" or \"GDF 2.xx\")");
    unsigned char field[8] = {};
    in.seekg(184);
    in.read(reinterpret_cast<char*>(field), 8);
    if (in.gcount() < 8)
      throw SignalError(path + ": truncated GDF header (shorter than 256 bytes)");
    std::uint64_t header_bytes = 0;  // GDF 1: int64 bytes; GDF 2: uint16 count of 256-byte blocks
    if (head[4] == '1')
      for (int i = 7; i >= 0; --i) header_bytes = (header_bytes << 8) | field[i];
    else
      header_bytes = 256u * (static_cast<std::uint64_t>(field[0]) |
                             (static_cast<std::uint64_t>(field[1]) << 8));
    in.seekg(0, std::ios::end);
    const auto file_bytes = static_cast<std::uint64_t>(in.tellg());
    if (header_bytes < 256 || header_bytes > file_bytes)
      throw SignalError(path + ": GDF header length " + std::to_string(header_bytes) +
                        " bytes does not fit the file (" + std::to_string(file_bytes) + " bytes)");
    return FileKind::Gdf;
  }
  if (head[0] == '0' || static_cast<unsigned char>(head[0]) == 0xFF) return FileKind::Edf;
  throw SignalError(path + ": not an EDF, BDF or GDF file (unknown header)");
}

std::string edfError(int code) {
  switch (code) {
    case EDFLIB_MALLOC_ERROR:
      return "out of memory";
    case EDFLIB_NO_SUCH_FILE_OR_DIRECTORY:
      return "cannot open the file";
    case EDFLIB_FILE_CONTAINS_FORMAT_ERRORS:
      return "the header is inconsistent or the file is truncated (its size does not match "
             "the header's records)";
    case EDFLIB_MAXFILES_REACHED:
      return "too many open EDF files";
    case EDFLIB_FILE_READ_ERROR:
      return "read error";
    case EDFLIB_FILE_ALREADY_OPENED:
      return "already opened";
    case EDFLIB_FILETYPE_ERROR:
      return "not an EDF or BDF file";
    case EDFLIB_FILE_WRITE_ERROR:
      return "write error";
    case EDFLIB_NUMBER_OF_SIGNALS_INVALID:
      return "invalid number of signals";
    case EDFLIB_FILE_IS_DISCONTINUOUS:
      return "discontinuous EDF+D/BDF+D files are not supported";
    case EDFLIB_INVALID_READ_ANNOTS_VALUE:
      return "invalid annotation mode";
    default:
      return "EDFlib error " + std::to_string(code);
  }
}

// Scale from the file's unit to microvolts (1 for unknown units: kept as written).
double toMicrovolt(const std::string& unit) {
  const std::string u = lower(trim(unit));
  if (u == "v") return 1e6;
  if (u == "mv") return 1e3;
  if (u == "nv") return 1e-3;
  return 1.0;  // uV, µV and non-voltage channels
}

struct EdfFile {
  edf_hdr_struct hdr{};
  int handle = -1;
  explicit EdfFile(const std::string& path) {
    const int r = edfopen_file_readonly(path.c_str(), &hdr, EDFLIB_READ_ALL_ANNOTATIONS);
    if (r < 0) throw SignalError(path + ": " + edfError(hdr.filetype));
    handle = hdr.handle;
  }
  ~EdfFile() {
    if (handle >= 0) edfclose_file(handle);
  }
  EdfFile(const EdfFile&) = delete;
  EdfFile& operator=(const EdfFile&) = delete;
};

RecordingInfo edfInfo(const std::string& path, const EdfFile& f) {
  RecordingInfo info;
  static const char* kinds[] = {"EDF", "EDF+", "BDF", "BDF+"};
  info.format = (f.hdr.filetype >= 0 && f.hdr.filetype <= 3) ? kinds[f.hdr.filetype] : "EDF";
  const double record_s = static_cast<double>(f.hdr.datarecord_duration) / EDFLIB_TIME_DIMENSION;
  if (record_s <= 0) throw SignalError(path + ": data record duration is not positive");
  info.duration_s = static_cast<double>(f.hdr.file_duration) / EDFLIB_TIME_DIMENSION;
  for (int s = 0; s < f.hdr.edfsignals; ++s) {
    const edf_param_struct& p = f.hdr.signalparam[s];
    ChannelInfo c;
    c.name = trim(p.label);
    c.rate_hz = p.smp_in_datarecord / record_s;
    c.samples = p.smp_in_file;
    c.unit = trim(p.physdimension);
    c.physical_min = p.phys_min;
    c.physical_max = p.phys_max;
    info.channels.push_back(c);
  }
  for (long long k = 0; k < f.hdr.annotations_in_file; ++k) {
    edf_annotation_struct a{};
    if (edf_get_annotation(f.handle, static_cast<int>(k), &a) != 0) {
      throw SignalError(path + ": annotation " + std::to_string(k) + " cannot be read");
    }
    Annotation out;
    out.onset_s = static_cast<double>(a.onset) / EDFLIB_TIME_DIMENSION;
    out.duration_s =
        a.duration_l < 0 ? -1.0 : static_cast<double>(a.duration_l) / EDFLIB_TIME_DIMENSION;
    out.text = trim(a.annotation);
    info.annotations.push_back(out);
  }
  return info;
}

Recording assemble(const std::string& path, const RecordingInfo& info,
                   const std::vector<std::vector<double>>& raw, std::optional<double> rate_hz) {
  Recording rec;
  rec.annotations = info.annotations;
  if (info.channels.empty()) throw SignalError(path + ": the file has no signals");
  double rate = info.channels.front().rate_hz;
  if (rate_hz) {
    rate = *rate_hz;
  } else {
    for (const ChannelInfo& c : info.channels) {
      if (std::abs(c.rate_hz - rate) > 1e-9) {
        throw SignalError(path + ": channels have different rates (" + c.name + " " +
                          std::to_string(c.rate_hz) + " Hz); give a common rate to resample to");
      }
    }
  }
  if (rate <= 0) throw SignalError(path + ": sampling rate is not positive");
  rec.rate_hz = rate;
  std::vector<Eigen::VectorXf> columns;
  long n = -1;
  for (std::size_t c = 0; c < info.channels.size(); ++c) {
    const double scale = toMicrovolt(info.channels[c].unit);
    Eigen::MatrixXf x(1, static_cast<long>(raw[c].size()));
    for (std::size_t k = 0; k < raw[c].size(); ++k) {
      x(0, static_cast<long>(k)) = static_cast<float>(raw[c][k] * scale);
    }
    if (std::abs(info.channels[c].rate_hz - rate) > 1e-9) {
      x = Resampler::resample(x, info.channels[c].rate_hz, rate);
    }
    columns.push_back(x.row(0).transpose());
    n = n < 0 ? x.cols() : std::min<long>(n, x.cols());
    rec.channels.push_back(info.channels[c].name);
  }
  rec.data.resize(static_cast<long>(columns.size()), n);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    rec.data.row(static_cast<long>(c)) = columns[c].head(n).transpose();
  }
  return rec;
}

}  // namespace

std::optional<int> Recording::channelIndex(const std::string& name) const {
  const std::string want = lower(name);
  for (std::size_t c = 0; c < channels.size(); ++c) {
    if (lower(channels[c]) == want) return static_cast<int>(c);
  }
  return std::nullopt;
}

RecordingInfo readInfo(const std::string& path) {
  if (detect(path) == FileKind::Gdf) return readGdf(path, nullptr);
  const EdfFile f(path);
  return edfInfo(path, f);
}

Recording readRecording(const std::string& path, std::optional<double> rate_hz) {
  std::vector<std::vector<double>> raw;
  RecordingInfo info;
  if (detect(path) == FileKind::Gdf) {
    info = readGdf(path, &raw);
  } else {
    const EdfFile f(path);
    info = edfInfo(path, f);
    raw.resize(info.channels.size());
    for (int s = 0; s < static_cast<int>(info.channels.size()); ++s) {
      const long long n = info.channels[static_cast<std::size_t>(s)].samples;
      raw[static_cast<std::size_t>(s)].resize(static_cast<std::size_t>(n));
      if (n > 0) {
        const int got = edfread_physical_samples(f.handle, s, static_cast<int>(n),
                                                 raw[static_cast<std::size_t>(s)].data());
        if (got != n) {
          throw SignalError(path + ": signal '" + info.channels[static_cast<std::size_t>(s)].name +
                            "' is truncated (" + std::to_string(got) + " of " + std::to_string(n) +
                            " samples)");
        }
      }
    }
  }
  return assemble(path, info, raw, rate_hz);
}

void writeEdf(const std::string& path, const Recording& rec, EdfFlavor flavor) {
  const int ns = static_cast<int>(rec.channels.size());
  if (ns == 0 || ns != rec.data.rows()) {
    throw SignalError(path + ": a recording to write needs one name per data row");
  }
  const long rate = std::lround(rec.rate_hz);
  if (rate <= 0 || std::abs(static_cast<double>(rate) - rec.rate_hz) > 1e-9) {
    throw SignalError(path + ": EDF+ with one-second records needs an integer rate, got " +
                      std::to_string(rec.rate_hz));
  }
  const bool bdf = flavor == EdfFlavor::BdfPlus;
  const int handle = edfopen_file_writeonly(
      path.c_str(), bdf ? EDFLIB_FILETYPE_BDFPLUS : EDFLIB_FILETYPE_EDFPLUS, ns);
  if (handle < 0) throw SignalError(path + ": cannot create (" + edfError(handle) + ")");
  struct Closer {
    int h;
    ~Closer() { edfclose_file(h); }
  } closer{handle};
  const int dig = bdf ? 8388607 : 32767;
  for (int s = 0; s < ns; ++s) {
    const double peak =
        std::max(1.0, static_cast<double>(rec.data.row(s).cwiseAbs().maxCoeff()) * 1.001);
    if (edf_set_samplefrequency(handle, s, static_cast<int>(rate)) != 0 ||
        edf_set_physical_maximum(handle, s, peak) != 0 ||
        edf_set_physical_minimum(handle, s, -peak) != 0 ||
        edf_set_digital_maximum(handle, s, dig) != 0 ||
        edf_set_digital_minimum(handle, s, -dig - 1) != 0 ||
        edf_set_label(handle, s, rec.channels[static_cast<std::size_t>(s)].c_str()) != 0 ||
        edf_set_physical_dimension(handle, s, "uV") != 0) {
      throw SignalError(path + ": EDFlib rejects the parameters of signal " +
                        rec.channels[static_cast<std::size_t>(s)]);
    }
  }
  std::vector<double> buf(static_cast<std::size_t>(rate));
  const long records = (rec.samples() + rate - 1) / rate;
  for (long r = 0; r < records; ++r) {
    for (int s = 0; s < ns; ++s) {
      for (long k = 0; k < rate; ++k) {
        const long i = r * rate + k;
        buf[static_cast<std::size_t>(k)] = i < rec.samples() ? rec.data(s, i) : 0.0;
      }
      if (edfwrite_physical_samples(handle, buf.data()) != 0) {
        throw SignalError(path + ": write error in record " + std::to_string(r));
      }
    }
  }
  for (const Annotation& a : rec.annotations) {
    const auto onset = static_cast<long long>(std::llround(a.onset_s * 10000.0));
    const long long dur =
        a.duration_s < 0 ? -1 : static_cast<long long>(std::llround(a.duration_s * 10000.0));
    if (edfwrite_annotation_utf8(handle, onset, dur, a.text.c_str()) != 0) {
      throw SignalError(path + ": cannot write annotation '" + a.text + "'");
    }
  }
}

}  // namespace mobimo::bci
