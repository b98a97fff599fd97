#include <mobimo/core/model.hpp>
#include <mobimo/core/semantic.hpp>

#include <pugixml.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace mobimo::core {
namespace {

int lineOf(const std::string& text, std::ptrdiff_t offset) {
  int line = 1;
  for (std::ptrdiff_t i = 0; i < offset && i < static_cast<std::ptrdiff_t>(text.size()); ++i)
    if (text[static_cast<size_t>(i)] == '\n') ++line;
  return line;
}

}  // namespace

SemanticDescription loadSemanticDescription(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ModelError(path + ": is a directory, not a semantic description (SRDF)");
  std::ifstream in(path);
  if (!in) throw ModelError(path + ": cannot open the semantic description (SRDF)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parseSemanticDescription(buffer.str(), path);
}

SemanticDescription parseSemanticDescription(const std::string& text, const std::string& path) {
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_string(text.c_str());
  if (!parsed)
    throw ModelError(path + ":" + std::to_string(lineOf(text, parsed.offset)) +
                     ": malformed XML: " + parsed.description());
  const pugi::xml_node robot = doc.child("robot");
  if (!robot) throw ModelError(path + ": not an SRDF: no <robot> element");
  const auto where = [&](const pugi::xml_node& node) {
    return path + ":" + std::to_string(lineOf(text, node.offset_debug()));
  };
  const auto required = [&](const pugi::xml_node& node, const char* name) {
    const pugi::xml_attribute attribute = node.attribute(name);
    if (!attribute || std::string(attribute.as_string()).empty())
      throw ModelError(where(node) + ": <" + node.name() + "> needs attribute '" + name + "'");
    return std::string(attribute.as_string());
  };
  const auto number = [&](const pugi::xml_node& node, const char* name) {
    const std::string value = required(node, name);
    try {
      size_t used = 0;
      const double parsed_value = std::stod(value, &used);
      if (used != value.size()) throw std::invalid_argument(value);
      return parsed_value;
    } catch (const std::exception&) {
      throw ModelError(where(node) + ": attribute '" + name + "' is not a number: '" + value + "'");
    }
  };

  SemanticDescription description;
  description.robot_name = robot.attribute("name").as_string();
  for (const pugi::xml_node& node : robot.children("disable_collisions"))
    description.disabled_collisions.push_back(
        {required(node, "link1"), required(node, "link2"), node.attribute("reason").as_string()});
  for (const pugi::xml_node& node : robot.children("sole"))
    description.soles.push_back({required(node, "link"), number(node, "min_x"),
                                 number(node, "max_x"), number(node, "min_y"),
                                 number(node, "max_y")});
  for (const pugi::xml_node& group : robot.children("group"))
    for (const pugi::xml_node& chain : group.children("chain"))
      description.groups.push_back(
          {required(group, "name"), required(chain, "base_link"), required(chain, "tip_link")});
  return description;
}

SemanticDescription loadSemanticDescriptionFor(const std::string& urdf_path) {
  std::filesystem::path srdf(urdf_path);
  srdf.replace_extension(".srdf");
  if (!std::filesystem::exists(srdf)) return {};
  return loadSemanticDescription(srdf.string());
}

}  // namespace mobimo::core
