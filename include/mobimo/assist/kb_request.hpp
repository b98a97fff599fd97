#pragma once
// Strict reading of the knowledge base server's request bodies and names.
//
// A body is checked before anything uses it: valid UTF-8 without NUL bytes, one JSON value with
// nothing after it but whitespace, no object with the same key twice, nesting within a depth bound
// (checked by a linear scan before the JSON parser runs, so 50,000 nested `{"a":` cost one pass and
// no allocation). Every rejection is a KbError of kind BadRequest (HTTP 400) naming the cause and
// the byte offset.
//
// Example:
//   const nlohmann::json body = parseRequestJson(req.body);  // throws KbError
#include <cstddef>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace mobimo::assist {

/// Longest object name the knowledge base accepts (PDDL names of real problems are < 40).
inline constexpr std::size_t kMaxKbNameLength = 128;

struct JsonLimits {
  int max_depth = 32;  ///< arrays and objects nested at most this deep
};

/// Byte offset of the first invalid UTF-8 sequence of `text` (overlong forms, surrogates and
/// code points above U+10FFFF are invalid), or std::string_view::npos when it is valid.
std::size_t firstInvalidUtf8(std::string_view text);

/// Parses a request body as described above; throws KbError (BadRequest).
nlohmann::json parseRequestJson(std::string_view text, const JsonLimits& limits = {});

/// `text` cut to at most `max_chars` bytes (on a UTF-8 boundary) with "..." and its length
/// appended when cut, for echoing client input in a message.
std::string abbreviated(std::string_view text, std::size_t max_chars = 40);

}  // namespace mobimo::assist
