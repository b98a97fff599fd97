#include <mobimo/imitation/imitation_config.hpp>

#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

namespace mobimo::imitation {
namespace {

// A YAML subset: nested block mappings by indentation, scalars, inline [a, b] lists and
// inline {k: v} maps, '#' comments. Enough for the robot configs; errors name file and line.
struct Node {
  std::string scalar;
  std::vector<std::string> list;
  std::vector<std::pair<std::string, std::unique_ptr<Node>>> map;
  bool is_list = false;
  int line = 0;
  const Node* find(const std::string& key) const {
    for (const auto& [k, v] : map)
      if (k == key) return v.get();
    return nullptr;
  }
};

std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> splitComma(const std::string& s) {
  std::vector<std::string> parts;
  std::string current;
  for (char c : s) {
    if (c == ',') {
      parts.push_back(trim(current));
      current.clear();
    } else {
      current += c;
    }
  }
  if (!trim(current).empty()) parts.push_back(trim(current));
  return parts;
}

class Parser {
 public:
  Parser(const std::string& text, std::string source) : source_(std::move(source)) {
    std::istringstream in(text);
    std::string raw;
    int number = 0;
    while (std::getline(in, raw)) {
      ++number;
      const size_t hash = raw.find('#');
      if (hash != std::string::npos) raw = raw.substr(0, hash);
      if (trim(raw).empty()) continue;
      if (raw.find('\t') != std::string::npos) fail(number, "tabs are not allowed");
      size_t indent = 0;
      while (indent < raw.size() && raw[indent] == ' ') ++indent;
      lines_.push_back({static_cast<int>(indent), trim(raw), number});
    }
  }

  std::unique_ptr<Node> parse() {
    auto root = std::make_unique<Node>();
    size_t i = 0;
    parseBlock(*root, i, 0);
    if (i != lines_.size()) fail(lines_[i].number, "unexpected indentation");
    return root;
  }

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw ImitationError(source_ + ":" + std::to_string(line) + ": " + what);
  }

 private:
  struct Line {
    int indent;
    std::string text;
    int number;
  };

  void parseValue(Node& node, const std::string& value, int line) {
    node.line = line;
    if (value.front() == '[') {
      if (value.back() != ']') fail(line, "unterminated list '" + value + "'");
      node.is_list = true;
      node.list = splitComma(value.substr(1, value.size() - 2));
    } else if (value.front() == '{') {
      if (value.back() != '}') fail(line, "unterminated map '" + value + "'");
      for (const std::string& item : splitComma(value.substr(1, value.size() - 2))) {
        const size_t colon = item.find(':');
        if (colon == std::string::npos) fail(line, "expected 'key: value' in '" + item + "'");
        auto child = std::make_unique<Node>();
        child->line = line;
        child->scalar = trim(item.substr(colon + 1));
        node.map.emplace_back(trim(item.substr(0, colon)), std::move(child));
      }
    } else {
      node.scalar = value;
    }
  }

  void parseBlock(Node& node, size_t& i, int indent) {
    while (i < lines_.size() && lines_[i].indent == indent) {
      const Line& line = lines_[i];
      const size_t colon = line.text.find(':');
      if (colon == std::string::npos) fail(line.number, "expected 'key: value'");
      const std::string key = trim(line.text.substr(0, colon));
      const std::string value = trim(line.text.substr(colon + 1));
      if (key.empty()) fail(line.number, "empty key");
      if (node.find(key)) fail(line.number, "duplicate key '" + key + "'");
      auto child = std::make_unique<Node>();
      child->line = line.number;
      ++i;
      if (!value.empty()) {
        parseValue(*child, value, line.number);
      } else if (i < lines_.size() && lines_[i].indent > indent) {
        parseBlock(*child, i, lines_[i].indent);
      }
      node.map.emplace_back(key, std::move(child));
    }
  }

  std::string source_;
  std::vector<Line> lines_;
};

JointValues jointValues(const Node& node, const Parser& parser) {
  JointValues values;
  for (const auto& [joint, value] : node.map) {
    char* end = nullptr;
    const double v = std::strtod(value->scalar.c_str(), &end);
    if (value->scalar.empty() || *end != '\0' || !std::isfinite(v))
      parser.fail(value->line,
                  "joint '" + joint + "': expected a number, got '" + value->scalar + "'");
    values.emplace_back(joint, v);
  }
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
  Parser parser(text, source);
  const std::unique_ptr<Node> root = parser.parse();
  RobotImitationConfig config;
  config.source = source;
  const auto required = [&](const Node& node, const std::string& key,
                            const std::string& where) -> const Node& {
    const Node* child = node.find(key);
    if (!child) parser.fail(node.line, where + ": missing '" + key + "'");
    return *child;
  };
  if (const Node* robot = root->find("robot")) config.robot = robot->scalar;
  for (size_t l = 0; l < kLimbCount; ++l) {
    const std::string name = limbName(static_cast<Limb>(l));
    const Node& limb = required(*root, name, "config");
    LimbConfig& out = config.limbs[l];
    out.root = required(limb, "root", name).scalar;
    out.tip = required(limb, "tip", name).scalar;
    out.base = required(limb, "base", name).scalar;
    if (const Node* end = limb.find("end")) out.end = end->scalar;
    if (const Node* locked = limb.find("locked")) {
      if (locked->is_list)
        out.locked = locked->list;
      else if (!locked->scalar.empty())
        out.locked = {locked->scalar};
    }
    if (out.root.empty() || out.tip.empty() || out.base.empty())
      parser.fail(limb.line, name + ": root, tip and base must not be empty");
  }
  const Node& soles = required(*root, "soles", "config");
  if (!soles.is_list || soles.list.size() != 2)
    parser.fail(soles.line, "soles: expected [left_sole, right_sole]");
  config.soles = {soles.list[0], soles.list[1]};
  if (const Node* reference = root->find("reference"))
    config.reference = jointValues(*reference, parser);
  if (const Node* stance = root->find("stance")) config.stance = jointValues(*stance, parser);
  return config;
}

RobotImitationConfig loadRobotImitationConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ImitationError(path + ": cannot open robot imitation config");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parseRobotImitationConfig(buffer.str(), path);
}

}  // namespace mobimo::imitation
