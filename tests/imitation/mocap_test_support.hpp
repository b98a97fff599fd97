#pragma once
// Shared helpers of the imitation input tests: locating the shared recordings, temp files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace mobimo::imitation::test {

/// Path of a file in ../shared/data (MOBIMO_SHARED_DIR); "" when the folder is absent.
inline std::string sharedData(const std::string& relative) {
  const std::filesystem::path path = std::filesystem::path(MOBIMO_SHARED_DIR) / "data" / relative;
  return std::filesystem::exists(path) ? path.string() : std::string();
}

#define MOBIMO_REQUIRE_SHARED(var, relative)                               \
  const std::string var = ::mobimo::imitation::test::sharedData(relative); \
  if (var.empty()) GTEST_SKIP() << "shared data " << (relative) << " not available"

inline std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

inline std::size_t countOccurrences(const std::string& text, const std::string& needle) {
  std::size_t count = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size()))
    ++count;
  return count;
}

/// A file in a per-test temporary directory, removed with the object.
class TempFile {
 public:
  TempFile(const std::string& name, const std::string& content) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("mobimo_imitation_" + std::string(info->name()) + "_" +
            std::to_string(reinterpret_cast<std::uintptr_t>(this)));
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / name).string();
    std::ofstream(path_, std::ios::binary) << content;
  }
  ~TempFile() {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  const std::string& path() const { return path_; }

 private:
  std::filesystem::path dir_;
  std::string path_;
};

}  // namespace mobimo::imitation::test
