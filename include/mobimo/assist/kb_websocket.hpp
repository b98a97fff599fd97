#pragma once
// The knowledge base's WebSocket (RFC 6455) endpoint and a blocking client, over Boost.Beast
// (cpp-httplib 0.11 has no WebSocket support, so the endpoint has a port of its own).
//
// Server: one I/O thread (an asio::io_context) serves every connection. It reads the opening
// request itself (so that refusals name their cause: 426 for plain HTTP or a wrong version, 400
// for a malformed key, 431 for oversized headers) and lets Beast complete the handshake, frame
// the messages, answer pings and run the close handshake. Messages to clients are queued per
// connection, so a slow subscriber never blocks the writer that broadcasts; a connection whose
// queue outgrows `max_queued_bytes` is closed with 1008 (it can catch up over HTTP
// `GET /changes?since=`). Beast closes protocol errors with 1002, too large messages with 1009
// and text that is not UTF-8 with 1007.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace mobimo::assist {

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
  /// when the connection or the handshake fails.
  WebSocketClient(const std::string& host, int port, const std::string& target,
                  std::chrono::milliseconds timeout = std::chrono::seconds(5));
  ~WebSocketClient();
  WebSocketClient(const WebSocketClient&) = delete;
  WebSocketClient& operator=(const WebSocketClient&) = delete;

  /// Next text message; answers pings on the way. nullopt on timeout or when the server closed
  /// (see closed(), closeCode()).
  std::optional<std::string> receiveText(std::chrono::milliseconds timeout);
  /// Sends one text message; throws std::runtime_error when the connection is gone.
  void sendText(std::string_view text);
  /// Sends a ping and waits for the matching pong (text messages that arrive meanwhile are kept
  /// for receiveText). Returns false on timeout.
  bool ping(std::string_view payload, std::chrono::milliseconds timeout);
  /// Close handshake: sends close `code` and waits for the server's close.
  void close(std::uint16_t code = 1000,
             std::chrono::milliseconds timeout = std::chrono::seconds(2));
  bool closed() const;
  /// Status code of the server's close frame (0 when none was received).
  std::uint16_t closeCode() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mobimo::assist
