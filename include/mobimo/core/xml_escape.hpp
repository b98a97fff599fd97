#pragma once
// Text for HTML/SVG/XML written by the reports and pictures of every module.
#include <string>
#include <string_view>

namespace mobimo::core {

/// `text` with &, <, > and " replaced by their entities (safe in element text and attributes).
inline std::string escapeXml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace mobimo::core
