#pragma once
// RFC 6455 frames written and read byte by byte, for the tests that talk to the WebSocket
// endpoint over a raw socket: a second implementation beside Boost.Beast's, so that the tests
// see exactly what the server puts on the wire (unmasked frames, close codes, fragments).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace mobimo::assist::test {

enum class WsOpcode : std::uint8_t {
  Continuation = 0x0,
  Text = 0x1,
  Binary = 0x2,
  Close = 0x8,
  Ping = 0x9,
  Pong = 0xA,
};

struct WsFrame {
  bool fin = true;
  WsOpcode opcode = WsOpcode::Text;
  bool masked = false;
  std::string payload;  ///< unmasked
};

/// Result of decoding the front of a byte buffer.
struct WsDecodeResult {
  enum class Status : std::uint8_t { Frame, NeedMore, ProtocolError, TooLarge };
  Status status = Status::NeedMore;
  WsFrame frame;
  std::size_t consumed = 0;  ///< bytes of the buffer the frame took (Status::Frame)
  std::string error;         ///< ProtocolError/TooLarge: why
};

/// Encodes one frame; with `mask` the payload is masked (required from clients, section 5.3).
inline std::string encodeWsFrame(
    WsOpcode opcode, std::string_view payload,
    const std::optional<std::array<std::uint8_t, 4>>& mask = std::nullopt, bool fin = true) {
  std::string out;
  out.reserve(payload.size() + 14);
  out.push_back(static_cast<char>((fin ? 0x80 : 0x00) | static_cast<std::uint8_t>(opcode)));
  const std::uint8_t mask_bit = mask ? 0x80 : 0x00;
  const std::uint64_t n = payload.size();
  if (n < 126) {
    out.push_back(static_cast<char>(mask_bit | n));
  } else if (n <= 0xFFFF) {
    out.push_back(static_cast<char>(mask_bit | 126));
    out.push_back(static_cast<char>((n >> 8) & 0xFF));
    out.push_back(static_cast<char>(n & 0xFF));
  } else {
    out.push_back(static_cast<char>(mask_bit | 127));
    for (int i = 7; i >= 0; --i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xFF));
  }
  if (mask) {
    for (const std::uint8_t b : *mask) out.push_back(static_cast<char>(b));
    for (std::size_t i = 0; i < payload.size(); ++i) {
      out.push_back(static_cast<char>(static_cast<std::uint8_t>(payload[i]) ^ (*mask)[i % 4]));
    }
  } else {
    out.append(payload);
  }
  return out;
}

/// Decodes the first frame of `buffer`: reserved bits, unknown opcodes, control frames longer
/// than 125 bytes or fragmented, and non-minimal lengths are protocol errors.
inline WsDecodeResult decodeWsFrame(std::string_view buffer, std::size_t max_payload) {
  WsDecodeResult r;
  if (buffer.size() < 2) return r;
  const auto b0 = static_cast<std::uint8_t>(buffer[0]);
  const auto b1 = static_cast<std::uint8_t>(buffer[1]);
  if ((b0 & 0x70) != 0) {
    r.status = WsDecodeResult::Status::ProtocolError;
    r.error = "reserved bits set without a negotiated extension";
    return r;
  }
  const std::uint8_t opcode = b0 & 0x0F;
  const bool control = (opcode & 0x08) != 0;
  if (opcode != 0x0 && opcode != 0x1 && opcode != 0x2 && opcode != 0x8 && opcode != 0x9 &&
      opcode != 0xA) {
    r.status = WsDecodeResult::Status::ProtocolError;
    r.error = "unknown opcode " + std::to_string(opcode);
    return r;
  }
  r.frame.fin = (b0 & 0x80) != 0;
  r.frame.opcode = static_cast<WsOpcode>(opcode);
  r.frame.masked = (b1 & 0x80) != 0;
  std::uint64_t length = b1 & 0x7F;
  std::size_t header = 2;
  if (length == 126) {
    if (buffer.size() < 4) return r;
    length = (std::uint64_t{static_cast<std::uint8_t>(buffer[2])} << 8) |
             static_cast<std::uint8_t>(buffer[3]);
    header = 4;
    if (length < 126) {
      r.status = WsDecodeResult::Status::ProtocolError;
      r.error = "non-minimal 16-bit payload length";
      return r;
    }
  } else if (length == 127) {
    if (buffer.size() < 10) return r;
    length = 0;
    for (int i = 0; i < 8; ++i) length = (length << 8) | static_cast<std::uint8_t>(buffer[2 + i]);
    header = 10;
    if ((length >> 63) != 0 || length <= 0xFFFF) {
      r.status = WsDecodeResult::Status::ProtocolError;
      r.error = "invalid 64-bit payload length";
      return r;
    }
  }
  if (control && (length > 125 || !r.frame.fin)) {
    r.status = WsDecodeResult::Status::ProtocolError;
    r.error = "control frame fragmented or longer than 125 bytes";
    return r;
  }
  if (length > max_payload) {
    r.status = WsDecodeResult::Status::TooLarge;
    r.error =
        "frame of " + std::to_string(length) + " bytes exceeds " + std::to_string(max_payload);
    return r;
  }
  const std::size_t mask_bytes = r.frame.masked ? 4 : 0;
  if (buffer.size() < header + mask_bytes + length) return r;
  r.frame.payload.assign(buffer.substr(header + mask_bytes, static_cast<std::size_t>(length)));
  if (r.frame.masked) {
    for (std::size_t i = 0; i < r.frame.payload.size(); ++i) {
      r.frame.payload[i] = static_cast<char>(static_cast<std::uint8_t>(r.frame.payload[i]) ^
                                             static_cast<std::uint8_t>(buffer[header + i % 4]));
    }
  }
  r.consumed = header + mask_bytes + static_cast<std::size_t>(length);
  r.status = WsDecodeResult::Status::Frame;
  return r;
}

/// Close frame payload: 2-byte status code then UTF-8 reason.
inline std::string wsClosePayload(std::uint16_t code, std::string_view reason) {
  std::string p;
  p.push_back(static_cast<char>(code >> 8));
  p.push_back(static_cast<char>(code & 0xFF));
  p.append(reason.substr(0, 123));
  return p;
}

// A TCP connection to 127.0.0.1:port (-1 when refused).
inline int connectRaw(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Everything the peer sends until it closes or `timeout` passes.
inline std::string readAll(int fd, std::chrono::milliseconds timeout) {
  std::string out;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  char chunk[65536];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd p{fd, POLLIN, 0};
    if (left.count() <= 0 || ::poll(&p, 1, static_cast<int>(left.count())) <= 0) break;
    const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
    if (n <= 0) break;
    out.append(chunk, static_cast<std::size_t>(n));
  }
  return out;
}

// The status code of the first close frame in the frames of `bytes` (0 when there is none).
inline std::uint16_t firstCloseCode(std::string_view bytes) {
  while (!bytes.empty()) {
    const WsDecodeResult r = decodeWsFrame(bytes, 1 << 24);
    if (r.status != WsDecodeResult::Status::Frame) return 0;
    if (r.frame.opcode == WsOpcode::Close && r.frame.payload.size() >= 2) {
      return static_cast<std::uint16_t>((static_cast<std::uint8_t>(r.frame.payload[0]) << 8) |
                                        static_cast<std::uint8_t>(r.frame.payload[1]));
    }
    bytes.remove_prefix(r.consumed);
  }
  return 0;
}

}  // namespace mobimo::assist::test
