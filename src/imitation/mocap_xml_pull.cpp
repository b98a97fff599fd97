// XML pull parser over a fixed buffer (see mocap_xml_pull.hpp).
#include "mocap_xml_pull.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <filesystem>

namespace mobimo::imitation::detail {
namespace {

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

}  // namespace

XmlPull::XmlPull(const std::string& path, std::size_t buffer_bytes)
    : path_(path), buffer_(std::max<std::size_t>(buffer_bytes, 4096)) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw MocapError(path + ": is a directory, not a motion-capture file");
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) throw MocapError(path + ": cannot open file");
}

XmlPull::~XmlPull() {
  if (file_ != nullptr) std::fclose(file_);
}

void XmlPull::fail(std::size_t line, const std::string& message) const {
  throw MocapError(path_ + ":" + std::to_string(line) + ": " + message);
}

bool XmlPull::readMore() {
  if (eof_) return false;
  if (pos_ > 0) {
    std::memmove(buffer_.data(), buffer_.data() + pos_, end_ - pos_);
    end_ -= pos_;
    pos_ = 0;
  }
  if (end_ == buffer_.size()) return false;
  const std::size_t got = std::fread(buffer_.data() + end_, 1, buffer_.size() - end_, file_);
  if (got == 0) {
    eof_ = true;
    return false;
  }
  consumed_ += got;
  end_ += got;
  return true;
}

bool XmlPull::ensure(std::size_t count) {
  while (end_ - pos_ < count)
    if (!readMore()) return false;
  return true;
}

void XmlPull::consume(std::size_t count) {
  line_ += static_cast<std::size_t>(
      std::count(buffer_.data() + pos_, buffer_.data() + pos_ + count, '\n'));
  pos_ += count;
}

void XmlPull::skipPast(std::string_view terminator, std::size_t start_line) {
  // comments and declarations may be longer than the buffer: drop what has been scanned
  for (;;) {
    const std::string_view window(buffer_.data() + pos_, end_ - pos_);
    const std::size_t at = window.find(terminator);
    if (at != std::string_view::npos) {
      consume(at + terminator.size());
      return;
    }
    const std::size_t keep = std::min(window.size(), terminator.size() - 1);
    consume(window.size() - keep);
    if (!readMore())
      fail(start_line,
           "truncated file: unterminated markup (missing '" + std::string(terminator) + "')");
  }
}

XmlPull::Event XmlPull::next() {
  for (;;) {
    // skip text up to the next '<'
    for (;;) {
      const char* begin = buffer_.data() + pos_;
      const void* lt = std::memchr(begin, '<', end_ - pos_);
      if (lt != nullptr) {
        consume(static_cast<std::size_t>(static_cast<const char*>(lt) - begin));
        break;
      }
      consume(end_ - pos_);
      if (!readMore()) return Event::Eof;
    }
    const std::size_t start_line = line_;
    ensure(4);
    const std::string_view head(buffer_.data() + pos_, std::min<std::size_t>(end_ - pos_, 4));
    if (head.starts_with("<!--")) {
      consume(4);
      skipPast("-->", start_line);
      continue;
    }
    if (head.starts_with("<?")) {
      consume(2);
      skipPast("?>", start_line);
      continue;
    }
    if (head.starts_with("<!")) {
      consume(2);
      skipPast(">", start_line);
      continue;
    }
    // a tag: it must fit in the buffer
    std::size_t scanned = 1;
    for (;;) {
      const char* from = buffer_.data() + pos_ + scanned;
      const void* gt = std::memchr(from, '>', end_ - pos_ - scanned);
      if (gt != nullptr) {
        const std::size_t length =
            static_cast<std::size_t>(static_cast<const char*>(gt) - (buffer_.data() + pos_));
        tag_.assign(buffer_.data() + pos_ + 1, length - 1);
        tag_line_ = start_line;
        consume(length + 1);
        parseTag();
        return name_.empty() ? (fail(start_line, "malformed tag '<" + tag_ + ">'"), Event::Eof)
                             : (tag_[0] == '/' ? Event::End : Event::Start);
      }
      scanned = end_ - pos_;
      if (!readMore()) {
        if (end_ - pos_ == buffer_.size())
          fail(start_line,
               "tag longer than the read buffer (" + std::to_string(buffer_.size()) + " bytes)");
        fail(start_line, "truncated file: unterminated tag");
      }
    }
  }
}

void XmlPull::parseTag() {
  std::string_view tag(tag_);
  self_closing_ = false;
  if (!tag.empty() && tag[0] == '/') tag.remove_prefix(1);
  if (!tag.empty() && tag.back() == '/') {
    self_closing_ = true;
    tag.remove_suffix(1);
  }
  std::size_t n = 0;
  while (n < tag.size() && !isSpace(tag[n])) ++n;
  name_ = tag.substr(0, n);
}

std::optional<std::string_view> XmlPull::attribute(std::string_view key) const {
  std::string_view rest = std::string_view(tag_).substr(name_.data() - tag_.data() + name_.size());
  while (!rest.empty()) {
    std::size_t i = 0;
    while (i < rest.size() && isSpace(rest[i])) ++i;
    const std::size_t key_begin = i;
    while (i < rest.size() && rest[i] != '=' && !isSpace(rest[i])) ++i;
    const std::string_view found = rest.substr(key_begin, i - key_begin);
    while (i < rest.size() && isSpace(rest[i])) ++i;
    if (i >= rest.size() || rest[i] != '=') return std::nullopt;
    ++i;
    while (i < rest.size() && isSpace(rest[i])) ++i;
    if (i >= rest.size() || (rest[i] != '"' && rest[i] != '\'')) return std::nullopt;
    const char quote = rest[i++];
    const std::size_t value_begin = i;
    while (i < rest.size() && rest[i] != quote) ++i;
    if (i >= rest.size()) return std::nullopt;
    if (found == key) return rest.substr(value_begin, i - value_begin);
    rest.remove_prefix(i + 1);
  }
  return std::nullopt;
}

std::optional<std::string> XmlPull::attributeDecoded(std::string_view key) const {
  const std::optional<std::string_view> raw = attribute(key);
  if (!raw) return std::nullopt;
  std::string out;
  out.reserve(raw->size());
  for (std::size_t i = 0; i < raw->size(); ++i) {
    if ((*raw)[i] != '&') {
      out.push_back((*raw)[i]);
      continue;
    }
    const std::size_t semi = raw->find(';', i);
    if (semi == std::string_view::npos) {
      out.push_back('&');
      continue;
    }
    const std::string_view entity = raw->substr(i + 1, semi - i - 1);
    unsigned code = 0;
    if (entity == "amp")
      code = '&';
    else if (entity == "lt")
      code = '<';
    else if (entity == "gt")
      code = '>';
    else if (entity == "quot")
      code = '"';
    else if (entity == "apos")
      code = '\'';
    else if (entity.size() > 1 && entity[0] == '#') {
      const bool hex = entity[1] == 'x' || entity[1] == 'X';
      const std::string_view digits = entity.substr(hex ? 2 : 1);
      std::from_chars(digits.data(), digits.data() + digits.size(), code, hex ? 16 : 10);
    }
    if (code == 0 || code > 0x7f) {  // keep non-ASCII references as written
      out.append(raw->substr(i, semi - i + 1));
    } else {
      out.push_back(static_cast<char>(code));
    }
    i = semi;
  }
  return out;
}

void XmlPull::readText(std::string& out) {
  out.clear();
  const std::size_t start_line = line_;
  for (;;) {
    const char* begin = buffer_.data() + pos_;
    const void* lt = std::memchr(begin, '<', end_ - pos_);
    if (lt != nullptr) {
      const auto length = static_cast<std::size_t>(static_cast<const char*>(lt) - begin);
      out.append(begin, length);
      consume(length);
      return;
    }
    out.append(begin, end_ - pos_);
    consume(end_ - pos_);
    if (!readMore()) fail(start_line, "truncated file: unterminated <" + std::string(name_) + ">");
  }
}

bool parseNumbers(std::string_view text, std::vector<double>& out, std::string& bad) {
  out.clear();
  const char* p = text.data();
  const char* const end = p + text.size();
  for (;;) {
    while (p < end && isSpace(*p)) ++p;
    if (p == end) return true;
    const char* token_end = p;
    while (token_end < end && !isSpace(*token_end)) ++token_end;
    const char* start = (*p == '+') ? p + 1 : p;
    double value = 0.0;
    const auto result = std::from_chars(start, token_end, value);
    if (result.ec != std::errc() || result.ptr != token_end) {
      bad.assign(p, token_end);
      return false;
    }
    out.push_back(value);
    p = token_end;
  }
}

}  // namespace mobimo::imitation::detail
