#pragma once
// Shared pieces of the libFuzzer targets (fuzz/README.md).
//
// A reader may reject its input only by throwing its documented error type; anything else (a
// crash, a sanitizer report, another exception, a frame with a non-finite or absurd value)
// aborts the run, which libFuzzer reports as a crash and saves as crash-<hash>.
#include <unistd.h>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace mobimo::fuzz {

inline std::string_view asText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Aborts with a message: the fuzzer reports it as a crash.
[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "mobimo fuzz: %s\n", what.c_str());
  std::abort();
}

/// Runs `read`; returns normally when it succeeds or throws one of `Expected`; aborts on any
/// other exception: the reader let an undocumented error type escape.
template <class... Expected, class Read>
void expectOnly(Read&& read) {
  try {
    read();
  } catch (const std::exception& e) {
    if ((... || (dynamic_cast<const Expected*>(&e) != nullptr))) return;
    fail(std::string("unexpected exception type: ") + e.what());
  } catch (...) {
    fail("an exception not derived from std::exception");
  }
}

/// One scratch file per fuzzing process, for readers that take a path (MVNX, BVH, HDF5):
/// rewritten for every input, removed when the process ends.
class ScratchFile {
 public:
  explicit ScratchFile(const std::string& extension) {
    const char* dir = std::getenv("TMPDIR");
    std::filesystem::path base = dir != nullptr ? dir : "/tmp";
    if (std::filesystem::is_directory("/dev/shm")) base = "/dev/shm";
    path_ = (base / ("mobimo-fuzz-" + std::to_string(::getpid()) + extension)).string();
  }
  ~ScratchFile() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  const std::string& write(const std::uint8_t* data, std::size_t size) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) fail("cannot write the scratch file " + path_);
    return path_;
  }

 private:
  std::string path_;
};

/// True when every coefficient is finite and within `bound` in magnitude.
template <class Vector>
bool plausible(const Vector& v, double bound) {
  for (int i = 0; i < static_cast<int>(v.size()); ++i)
    if (!std::isfinite(v[i]) || std::abs(v[i]) > bound) return false;
  return true;
}

}  // namespace mobimo::fuzz
