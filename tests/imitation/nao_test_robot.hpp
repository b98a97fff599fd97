#pragma once
// The NAO as the imitation tests use it (models/nao.urdf, its SRDF and
// config/robots/nao_imitation.yaml), and the shared recordings by file name.
#include <mobimo/core/model.hpp>
#include <mobimo/core/semantic.hpp>
#include <mobimo/imitation/imitation_config.hpp>
#include <mobimo/imitation/mocap_frame.hpp>

#include <filesystem>
#include <optional>
#include <string>

namespace mobimo::imitation::test {

struct NaoTestRobot {
  core::Model model =
      core::buildModelFromUrdfFile(std::string(MOBIMO_SOURCE_DIR) + "/models/nao.urdf");
  core::SemanticDescription semantic =
      core::loadSemanticDescriptionFor(std::string(MOBIMO_SOURCE_DIR) + "/models/nao.urdf");
  RobotImitationConfig config = loadRobotImitationConfig(std::string(MOBIMO_SOURCE_DIR) +
                                                         "/config/robots/nao_imitation.yaml");
};

/// Built once per test executable (parsing the URDF for every test would dominate them).
inline const NaoTestRobot& naoTestRobot() {
  static const NaoTestRobot robot;
  return robot;
}

/// ../shared/data/mocap/NAME (MOBIMO_SHARED_DIR), or nullopt when it is absent.
inline std::optional<MocapRecording> sharedRecording(const std::string& name) {
  const std::filesystem::path path =
      std::filesystem::path(MOBIMO_SHARED_DIR) / "data" / "mocap" / name;
  if (!std::filesystem::exists(path)) return std::nullopt;
  return loadMocapFile(path.string());
}

}  // namespace mobimo::imitation::test
