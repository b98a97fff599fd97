// Strict request bodies for the knowledge base server (see kb_request.hpp).
#include "mobimo/assist/kb_request.hpp"

#include <set>
#include <vector>

#include "mobimo/assist/knowledge_base.hpp"

namespace mobimo::assist {
namespace {

KbError badRequest(const std::string& message) {
  return KbError(KbError::Kind::BadRequest, message);
}

// Deepest nesting of arrays and objects, outside strings; stops early past `limit`. Offsets are
// of the bracket that went too deep.
struct DepthScan {
  int depth = 0;
  std::size_t offset = 0;
};
DepthScan scanDepth(std::string_view text, int limit) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      if (++depth > limit) return {depth, i};
    } else if (c == '}' || c == ']') {
      --depth;
    }
  }
  return {0, 0};
}

}  // namespace

std::size_t firstInvalidUtf8(std::string_view text) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  std::size_t i = 0;
  while (i < text.size()) {
    const unsigned char lead = byte(i);
    if (lead < 0x80) {
      ++i;
      continue;
    }
    std::size_t length = 0;
    std::uint32_t code = 0;
    if (lead >= 0xC2 && lead <= 0xDF) {
      length = 2;
      code = lead & 0x1Fu;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
      length = 3;
      code = lead & 0x0Fu;
    } else if (lead >= 0xF0 && lead <= 0xF4) {
      length = 4;
      code = lead & 0x07u;
    } else {
      return i;  // continuation byte, overlong 2-byte lead (C0, C1) or F5..FF
    }
    if (i + length > text.size()) return i;
    for (std::size_t k = 1; k < length; ++k) {
      if ((byte(i + k) & 0xC0u) != 0x80u) return i;
      code = (code << 6) | (byte(i + k) & 0x3Fu);
    }
    const bool overlong = (length == 3 && code < 0x800) || (length == 4 && code < 0x10000);
    if (overlong || (code >= 0xD800 && code <= 0xDFFF) || code > 0x10FFFF) return i;
    i += length;
  }
  return std::string_view::npos;
}

std::string abbreviated(std::string_view text, std::size_t max_chars) {
  if (text.size() <= max_chars) return std::string(text);
  std::size_t cut = max_chars;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0u) == 0x80u) --cut;
  return std::string(text.substr(0, cut)) + "... (" + std::to_string(text.size()) + " bytes)";
}

nlohmann::json parseRequestJson(std::string_view text, const JsonLimits& limits) {
  if (text.empty()) throw badRequest("empty body: expected JSON");
  // the JSON parser takes a NUL byte for the end of input and would ignore what follows it
  if (const std::size_t nul = text.find('\0'); nul != std::string_view::npos)
    throw badRequest("the body contains a NUL byte (byte " + std::to_string(nul) +
                     "): JSON text has none");
  if (const std::size_t bad = firstInvalidUtf8(text); bad != std::string_view::npos)
    throw badRequest("the body is not valid UTF-8 (byte " + std::to_string(bad) + ")");
  if (const DepthScan scan = scanDepth(text, limits.max_depth); scan.depth > limits.max_depth)
    throw badRequest("JSON nested deeper than " + std::to_string(limits.max_depth) +
                     " levels (byte " + std::to_string(scan.offset) + ")");
  // duplicate keys: one set of keys per open object
  std::vector<std::set<std::string>> keys;
  const nlohmann::json::parser_callback_t check = [&](int, nlohmann::json::parse_event_t event,
                                                      nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) {
      keys.emplace_back();
    } else if (event == Event::object_end) {
      if (!keys.empty()) keys.pop_back();
    } else if (event == Event::key && !keys.empty()) {
      const std::string& key = parsed.get_ref<const std::string&>();
      if (!keys.back().insert(key).second)
        throw badRequest("duplicate key '" + abbreviated(key) + "' in a JSON object");
    }
    return true;
  };
  try {
    // strict: one value, then only whitespace to the end
    return nlohmann::json::parse(text.begin(), text.end(), check, /*allow_exceptions=*/true,
                                 /*ignore_comments=*/false);
  } catch (const nlohmann::json::parse_error& e) {
    throw badRequest(std::string("malformed JSON: ") + e.what());
  }
}

}  // namespace mobimo::assist
