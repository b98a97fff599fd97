#pragma once
// A small WebSocket (RFC 6455) server endpoint and client over plain TCP sockets, for the
// knowledge base's change notifications (cpp-httplib 0.11 has no WebSocket support).
//
// Server: one I/O thread polls the listening socket and every connection; it answers the opening
// handshake (section 4.2), reads masked client frames (text, binary, continuation, ping, pong,
// close), answers pings with pongs and closes with the close handshake (section 5.5.1). Messages
// to clients are unmasked text frames queued per connection, so a slow subscriber never blocks
// the writer that broadcasts; a connection whose queue outgrows `max_queued_bytes` is closed with
// 1008 (it can catch up over HTTP `GET /changes?since=`). Protocol errors close with 1002, too
// large messages with 1009.
#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace mobimo::assist {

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

/// Encodes one frame; with `mask` the payload is masked (required from clients, section 5.3).
std::string encodeWsFrame(WsOpcode opcode, std::string_view payload,
                          const std::optional<std::array<std::uint8_t, 4>>& mask = std::nullopt,
                          bool fin = true);

/// Result of decoding the front of a byte buffer.
struct WsDecodeResult {
  enum class Status : std::uint8_t { Frame, NeedMore, ProtocolError, TooLarge };
  Status status = Status::NeedMore;
  WsFrame frame;
  std::size_t consumed = 0;  ///< bytes of the buffer the frame took (Status::Frame)
  std::string error;         ///< ProtocolError/TooLarge: why
};

/// Decodes the first frame of `buffer`: reserved bits, unknown opcodes, control frames longer
/// than 125 bytes or fragmented, and non-minimal lengths are protocol errors.
WsDecodeResult decodeWsFrame(std::string_view buffer, std::size_t max_payload);

/// Close frame payload: 2-byte status code then UTF-8 reason.
std::string wsClosePayload(std::uint16_t code, std::string_view reason);

/// The server endpoint.
class WebSocketServer {
 public:
  struct Options {
    std::string bind_address = "127.0.0.1";
    int port = 0;                              ///< 0: any free port (see port())
    std::size_t max_message = 1u << 20;        ///< bytes of one client message
    std::size_t max_queued_bytes = 64u << 20;  ///< per connection, then close 1008
    std::size_t max_connections = 256;         ///< further connections are closed at once
    /// A connection that has not completed the opening handshake by then is dropped.
    std::chrono::milliseconds handshake_timeout{10000};
    /// After our close frame is queued, the peer has this long to read it.
    std::chrono::milliseconds close_timeout{5000};
  };
  /// Called from the I/O thread after a successful handshake with the request target (e.g.
  /// "/changes?since=12"). The handler may call send/subscribe/close for `client`.
  using OpenHandler = std::function<void(std::uint64_t client, const std::string& target)>;
  /// Called for each complete text message from a client.
  using MessageHandler = std::function<void(std::uint64_t client, const std::string& text)>;

  /// Binds and listens; throws std::runtime_error naming the address when it cannot.
  explicit WebSocketServer(Options options);
  ~WebSocketServer();  ///< stop()
  WebSocketServer(const WebSocketServer&) = delete;
  WebSocketServer& operator=(const WebSocketServer&) = delete;

  void onOpen(OpenHandler handler);
  void onMessage(MessageHandler handler);
  /// Starts the I/O thread.
  void start();
  /// Sends close 1001 (going away) to every connection, stops the thread. Idempotent.
  void stop();
  int port() const;

  /// Queues a text message for one connection (ignored when it is gone).
  void send(std::uint64_t client, const std::string& text);
  /// Marks a connection as a subscriber of `channel`: broadcast() to that channel reaches it
  /// from now on (channel 0: the change feed; others: services hosted beside it).
  void subscribe(std::uint64_t client, int channel = 0);
  /// Queues a text message for every subscriber of `channel`.
  void broadcast(const std::string& text, int channel = 0);
  /// Starts the close handshake with `code` and `reason`.
  void close(std::uint64_t client, std::uint16_t code, const std::string& reason);
  std::size_t subscriberCount(int channel = 0) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A blocking client, for tests and command-line tools.
class WebSocketClient {
 public:
  /// Connects to host:port (IPv4 dotted or "localhost") and does the opening handshake for
  /// `target`; throws std::runtime_error with the reason (e.g. the server's HTTP status line)
  /// when the handshake fails or the Sec-WebSocket-Accept is wrong.
  WebSocketClient(const std::string& host, int port, const std::string& target,
                  std::chrono::milliseconds timeout = std::chrono::seconds(5));
  ~WebSocketClient();
  WebSocketClient(const WebSocketClient&) = delete;
  WebSocketClient& operator=(const WebSocketClient&) = delete;

  /// Next text message; answers pings on the way. nullopt on timeout or when the server closed
  /// (see closed(), closeCode()).
  std::optional<std::string> receiveText(std::chrono::milliseconds timeout);
  void sendText(std::string_view text);
  /// Sends a ping and waits for the matching pong (text messages that arrive meanwhile are kept
  /// for receiveText). Returns false on timeout.
  bool ping(std::string_view payload, std::chrono::milliseconds timeout);
  /// Close handshake: sends close `code` and waits for the server's close.
  void close(std::uint16_t code = 1000,
             std::chrono::milliseconds timeout = std::chrono::seconds(2));
  bool closed() const { return closed_; }
  /// Status code of the server's close frame (0 when none was received).
  std::uint16_t closeCode() const { return close_code_; }

 private:
  // Reads one frame (control frames handled); nullopt on timeout/close.
  std::optional<WsFrame> readFrame(std::chrono::steady_clock::time_point deadline);
  void writeAll(const std::string& bytes);
  std::array<std::uint8_t, 4> nextMask();

  int fd_ = -1;
  std::string buffer_;
  std::deque<std::string> pending_text_;
  std::string fragments_;
  bool closed_ = false;
  std::uint16_t close_code_ = 0;
  std::uint64_t mask_state_;
};

}  // namespace mobimo::assist
