#pragma once
// Reading fields of a YAML file with yaml-cpp so that every bad value becomes `Error` with
// "source:line: reason" (scene files, world files). Header-only; include it from .cpp files
// that parse YAML (it brings in yaml-cpp's headers).
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <initializer_list>
#include <set>
#include <sstream>
#include <string>

namespace mobimo::scene {

template <class Error>
struct YamlFields {
  std::string source;  ///< the file as given, first part of every message

  [[noreturn]] void fail(const YAML::Node& node, const std::string& reason) const {
    std::ostringstream os;
    os << source;
    if (node.IsDefined() && node.Mark().line >= 0) os << ":" << node.Mark().line + 1;
    os << ": " << reason;
    throw Error(os.str());
  }

  /// `node` is a mapping whose keys are all in `allowed`.
  void checkKeys(const YAML::Node& node, const std::string& what,
                 std::initializer_list<const char*> allowed) const {
    if (!node.IsMap()) fail(node, what + " must be a mapping");
    const std::set<std::string> keys(allowed.begin(), allowed.end());
    for (const auto& item : node) {
      const std::string key = item.first.as<std::string>();
      if (!keys.count(key)) fail(item.first, "unknown key '" + key + "' in " + what);
    }
  }

  YAML::Node require(const YAML::Node& node, const char* key, const std::string& what) const {
    const YAML::Node child = node[key];
    if (!child) fail(node, what + " needs '" + key + "'");
    return child;
  }

  /// A finite number.
  double number(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) fail(node, what + " must be a number");
    try {
      const double v = node.as<double>();
      if (!std::isfinite(v)) fail(node, what + " must be finite");
      return v;
    } catch (const YAML::Exception&) {
      fail(node, what + " must be a number");
    }
  }
};

}  // namespace mobimo::scene
