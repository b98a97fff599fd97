#pragma once
// A small XML pull parser over a fixed read buffer, for files too large to load (MVNX).
//
// It yields start and end tags one at a time, skipping comments, processing instructions and
// DOCTYPE; the text of an element is read on request. Memory: the buffer plus the current tag.
// Line numbers are tracked for error messages. Not a validating parser: it knows enough XML for
// machine-written files (no CDATA inside data elements, no entities in element text).
#include <mobimo/imitation/mocap_frame.hpp>

#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mobimo::imitation::detail {

class XmlPull {
 public:
  enum class Event { Start, End, Eof };

  /// Opens `path`; throws MocapError when it cannot be read.
  XmlPull(const std::string& path, std::size_t buffer_bytes);
  ~XmlPull();
  XmlPull(const XmlPull&) = delete;
  XmlPull& operator=(const XmlPull&) = delete;

  /// Advances to the next start or end tag (text in between is skipped).
  Event next();
  std::string_view name() const { return name_; }
  bool selfClosing() const { return self_closing_; }
  /// Raw value of an attribute of the current start tag (entities not decoded).
  std::optional<std::string_view> attribute(std::string_view key) const;
  /// Attribute with the five XML entities and numeric references decoded.
  std::optional<std::string> attributeDecoded(std::string_view key) const;
  /// Line of the current tag's '<' (1-based).
  std::size_t line() const { return tag_line_; }
  /// After a non-self-closing start tag: replaces `out` with the text up to the next tag.
  void readText(std::string& out);

  std::size_t bytesRead() const { return static_cast<std::size_t>(consumed_) - (end_ - pos_); }
  const std::string& path() const { return path_; }
  /// Throws MocapError "path:line: message".
  [[noreturn]] void fail(std::size_t line, const std::string& message) const;

 private:
  bool ensure(std::size_t count);   // at least `count` bytes from pos_ (false at end of file)
  bool readMore();                  // compacts and reads; false when nothing more was read
  void consume(std::size_t count);  // advances pos_, counting newlines
  void skipPast(std::string_view terminator, std::size_t start_line);
  void parseTag();

  std::string path_;
  std::FILE* file_ = nullptr;
  std::vector<char> buffer_;
  std::size_t pos_ = 0;
  std::size_t end_ = 0;
  bool eof_ = false;
  unsigned long long consumed_ = 0;
  std::size_t line_ = 1;
  std::size_t tag_line_ = 1;
  std::string tag_;  // current tag without '<' and '>'
  std::string_view name_;
  bool self_closing_ = false;
};

/// Parses whitespace-separated numbers of `text` into `out` (cleared first); returns false and
/// sets `bad` to the offending token when one is not a number.
bool parseNumbers(std::string_view text, std::vector<double>& out, std::string& bad);

}  // namespace mobimo::imitation::detail
