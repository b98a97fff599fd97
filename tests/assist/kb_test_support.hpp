#pragma once
// Shared by the knowledge-base tests: the domestic domain and the S5 study problem, a scratch
// folder per test, and a knowledge base seeded with S5.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>
#include <system_error>

#include "mobimo/assist/knowledge_base.hpp"
#include "mobimo/assist/pddl.hpp"

namespace mobimo::assist::kb_test {

inline const std::filesystem::path kDomainFile =
    std::filesystem::path(MOBIMO_SOURCE_DIR) / "scenes/assist/domestic.pddl";
inline const std::filesystem::path kS5File =
    std::filesystem::path(MOBIMO_SOURCE_DIR) / "scenes/assist/domestic-s5.pddl";

/// A fresh folder named after the process and the running test, removed on destruction.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            (prefix + "-" + std::to_string(::getpid()) + "-" + info->name());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// A knowledge base in `dir`/kb.sqlite seeded with the S5 study problem.
inline std::unique_ptr<KnowledgeBase> openS5KnowledgeBase(const std::filesystem::path& dir) {
  Domain domain = loadDomain(kDomainFile);
  const Problem problem = loadProblem(kS5File, domain);
  auto kb = std::make_unique<KnowledgeBase>(std::move(domain), dir / "kb.sqlite");
  kb->importProblem(problem);
  return kb;
}

}  // namespace mobimo::assist::kb_test
