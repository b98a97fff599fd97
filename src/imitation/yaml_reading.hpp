#pragma once
// Reading the imitation's small YAML files (robot configs, BVH mappings) with yaml-cpp: every
// failure, yaml-cpp's own included, becomes `Error` with "source:line: reason".
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace mobimo::imitation::detail {

template <class Error>
class YamlReading {
 public:
  explicit YamlReading(std::string source) : source_(std::move(source)) {}

  /// The document's root, which must be a mapping (an empty document is an empty mapping).
  YAML::Node load(const std::string& text) const {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      fail(e);
    }
    if (root.IsNull()) return YAML::Node(YAML::NodeType::Map);
    if (!root.IsMap()) fail(root, "expected a mapping of 'key: value' lines");
    return root;
  }

  [[noreturn]] void fail(const YAML::Node& node, const std::string& reason) const {
    throw Error(at(node.Mark()) + ": " + reason);
  }
  /// For yaml-cpp's own exceptions: "source:line: message", the line when the mark has one.
  [[noreturn]] void fail(const YAML::Exception& e) const { throw Error(at(e.mark) + ": " + e.msg); }

  /// The keys of mapping `node` in file order; fails on a key that is not a plain scalar, on a
  /// key given twice, and (when `allowed` is not empty) on a key outside `allowed`.
  std::vector<std::string> keys(const YAML::Node& node, std::string_view what,
                                const std::vector<std::string>& allowed = {}) const {
    if (!node.IsMap()) fail(node, std::string(what) + " must be a mapping");
    std::vector<std::string> out;
    std::set<std::string> seen;
    for (const auto& item : node) {
      if (!item.first.IsScalar()) fail(item.first, std::string(what) + ": a key must be a name");
      const std::string key = item.first.Scalar();
      if (!seen.insert(key).second) fail(item.first, "duplicate key '" + key + "'");
      if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(item.first,
             "unknown key '" + key + "' in " + std::string(what) + " (expected " + list + ")");
      }
      out.push_back(key);
    }
    return out;
  }

  /// Fails at the line of `key` in mapping `node`.
  [[noreturn]] void failAtKey(const YAML::Node& node, const std::string& key,
                              const std::string& reason) const {
    for (const auto& item : node)
      if (item.first.IsScalar() && item.first.Scalar() == key) fail(item.first, reason);
    fail(node, reason);
  }

  /// A non-empty scalar.
  std::string text(const YAML::Node& node, std::string_view what) const {
    if (!node.IsScalar() || node.Scalar().empty())
      fail(node, std::string(what) + " must be a name");
    return node.Scalar();
  }

  /// A list of names: a sequence of scalars, or one scalar of space-separated words.
  std::vector<std::string> names(const YAML::Node& node, std::string_view what) const {
    std::vector<std::string> out;
    if (node.IsNull()) return out;
    if (node.IsSequence()) {
      for (const YAML::Node& item : node) out.push_back(text(item, what));
      return out;
    }
    const std::string words = text(node, what);
    std::string word;
    for (const char c : words + " ") {
      if (c == ' ' || c == '\t') {
        if (!word.empty()) out.push_back(word);
        word.clear();
      } else {
        word += c;
      }
    }
    return out;
  }

  /// A finite number.
  double number(const YAML::Node& node, std::string_view what) const {
    if (!node.IsScalar()) fail(node, std::string(what) + ": expected a number");
    std::string_view s = node.Scalar();
    if (s.starts_with('+')) s.remove_prefix(1);
    double value = 0.0;
    const auto result = std::from_chars(s.data(), s.data() + s.size(), value);
    if (result.ec != std::errc() || result.ptr != s.data() + s.size() || !std::isfinite(value))
      fail(node, std::string(what) + ": expected a finite number, got '" + node.Scalar() + "'");
    return value;
  }

 private:
  std::string at(const YAML::Mark& mark) const {
    return source_ + (mark.line >= 0 ? ":" + std::to_string(mark.line + 1) : "");
  }
  std::string source_;
};

}  // namespace mobimo::imitation::detail
