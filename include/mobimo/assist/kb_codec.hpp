#pragma once
// Codecs the knowledge base's WebSocket endpoint needs (RFC 6455 section 4.2.2): SHA-1 (RFC 3174)
// and base64 (RFC 4648 section 4). Written here because cpp-httplib 0.11 has no WebSocket support
// and the handshake must not depend on a TLS library being present.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace mobimo::assist {

/// SHA-1 digest of `data` (RFC 3174): 20 bytes.
std::array<std::uint8_t, 20> sha1(std::string_view data);

/// Lowercase hex of a byte string, e.g. for printing digests.
std::string toHex(std::string_view bytes);

/// Base64 (RFC 4648 section 4, with '=' padding) of `data`.
std::string base64Encode(std::string_view data);

/// Decodes padded base64; std::nullopt on characters outside the alphabet or a bad length.
std::optional<std::string> base64Decode(std::string_view text);

/// Sec-WebSocket-Accept for a client's Sec-WebSocket-Key:
/// base64(SHA-1(key + "258EAFA5-E914-47DA-95CA-C5AB0DC85B11")).
std::string webSocketAccept(std::string_view key);

}  // namespace mobimo::assist
