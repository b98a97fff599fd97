// Robot imitation configs (config/robots/*.yaml), read with yaml-cpp.
#include <mobimo/imitation/imitation_config.hpp>

#include "yaml_reading.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace mobimo::imitation {
namespace {

using Reading = detail::YamlReading<ImitationError>;

JointValues jointValues(const YAML::Node& node, const Reading& reading, const std::string& what) {
  JointValues values;
  for (const std::string& joint : reading.keys(node, what))
    values.emplace_back(joint, reading.number(node[joint], what + " joint '" + joint + "'"));
  return values;
}

}  // namespace

const char* limbName(Limb limb) {
  switch (limb) {
    case Limb::LeftArm:
      return "left_arm";
    case Limb::RightArm:
      return "right_arm";
    case Limb::LeftLeg:
      return "left_leg";
    case Limb::RightLeg:
      return "right_leg";
  }
  return "?";
}

RobotImitationConfig parseRobotImitationConfig(const std::string& text, const std::string& source) {
  const Reading reading(source);
  RobotImitationConfig config;
  config.source = source;
  try {
    const YAML::Node root = reading.load(text);
    std::vector<std::string> top = {"robot", "soles", "reference", "stance"};
    for (std::size_t l = 0; l < kLimbCount; ++l) top.push_back(limbName(static_cast<Limb>(l)));
    reading.keys(root, "the config", top);
    const auto required = [&](const YAML::Node& node, const std::string& key,
                              const std::string& where) {
      const YAML::Node child = node[key];
      if (!child) reading.fail(node, where + ": missing '" + key + "'");
      return child;
    };
    if (root["robot"]) config.robot = reading.text(root["robot"], "robot");
    for (std::size_t l = 0; l < kLimbCount; ++l) {
      const std::string name = limbName(static_cast<Limb>(l));
      const YAML::Node limb = required(root, name, "config");
      reading.keys(limb, name, {"root", "tip", "base", "end", "locked"});
      LimbConfig& out = config.limbs[l];
      out.root = reading.text(required(limb, "root", name), name + ".root");
      out.tip = reading.text(required(limb, "tip", name), name + ".tip");
      out.base = reading.text(required(limb, "base", name), name + ".base");
      if (limb["end"]) out.end = reading.text(limb["end"], name + ".end");
      if (limb["locked"]) out.locked = reading.names(limb["locked"], name + ".locked");
    }
    const YAML::Node soles = required(root, "soles", "config");
    const std::vector<std::string> sole_names = reading.names(soles, "soles");
    if (!soles.IsSequence() || sole_names.size() != 2)
      reading.fail(soles, "soles: expected [left_sole, right_sole]");
    config.soles = {sole_names[0], sole_names[1]};
    if (root["reference"]) config.reference = jointValues(root["reference"], reading, "reference");
    if (root["stance"]) config.stance = jointValues(root["stance"], reading, "stance");
  } catch (const YAML::Exception& e) {
    reading.fail(e);
  }
  return config;
}

RobotImitationConfig loadRobotImitationConfig(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ImitationError(path + ": is a directory, not a robot imitation config");
  std::ifstream in(path);
  if (!in) throw ImitationError(path + ": cannot open robot imitation config");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parseRobotImitationConfig(buffer.str(), path);
}

std::string defaultImitationConfigFor(const std::string& urdf_path) {
  const std::filesystem::path path(urdf_path);
  return (path.parent_path() / ".." / "config" / "robots" /
          (path.stem().string() + "_imitation.yaml"))
      .lexically_normal()
      .string();
}

std::vector<std::string> lockedJoints(const RobotImitationConfig& config) {
  std::vector<std::string> locked;
  for (const LimbConfig& limb : config.limbs)
    locked.insert(locked.end(), limb.locked.begin(), limb.locked.end());
  return locked;
}

}  // namespace mobimo::imitation
