#pragma once
// Shared helpers of the IK tests: the LWR arm (models/omnirob.urdf when present, else a URDF
// string built from the LWR 4 numbers of docs/robots.md), the NAO right arm, seeded random configurations.
#include <mobimo/core/chain.hpp>
#include <mobimo/core/ik.hpp>
#include <mobimo/core/model.hpp>

#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <string>

#include "../support/random_configuration.hpp"

namespace mobimo::core::ik_test {

inline std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A robot model, its URDF text (for the KDL peer) and one chain.
struct TestArm {
  std::string urdf;
  std::string source;  ///< file path
  std::unique_ptr<Model> model;
  std::unique_ptr<Chain> chain;
};

inline TestArm loadLwr() {
  TestArm arm;
  const std::string path = std::string(MOBIMO_SOURCE_DIR) + "/models/omnirob.urdf";
  arm.urdf = readFile(path);
  arm.source = path;
  arm.model = std::make_unique<Model>(buildModelFromUrdfString(arm.urdf, arm.source));
  arm.chain = std::make_unique<Chain>(*arm.model, "lwr_link_0", "tcp");
  return arm;
}

/// The LWR chain with the per-query buffers an IK test works on (the Model/Data split).
struct LwrQuery {
  explicit LwrQuery(std::uint64_t seed = 0) : rng(seed) {}
  TestArm arm = loadLwr();
  const Chain& chain = *arm.chain;
  ChainData data{chain};
  IkWorkspace ws{chain};
  std::mt19937_64 rng;
};

/// NAO torso -> r_gripper, or nullopt when models/nao.urdf is missing.
inline std::optional<TestArm> loadNaoRightArm() {
  const std::string path = std::string(MOBIMO_SOURCE_DIR) + "/models/nao.urdf";
  if (!std::filesystem::exists(path)) return std::nullopt;
  TestArm arm;
  arm.urdf = readFile(path);
  arm.source = path;
  arm.model = std::make_unique<Model>(buildModelFromUrdfString(arm.urdf, arm.source));
  arm.chain = std::make_unique<Chain>(*arm.model, "torso", "r_gripper");
  return arm;
}

using test_support::randomConfiguration;

}  // namespace mobimo::core::ik_test
