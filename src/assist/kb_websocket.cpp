// The knowledge base's WebSocket endpoint and client over Boost.Beast: one io_context thread for
// the server, a private io_context per blocking client.
#include "mobimo/assist/kb_websocket.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <deque>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

namespace mobimo::assist {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using boost::system::error_code;

constexpr std::size_t kMaxHeaderBytes = 16384;

// The address to bind or connect to; throws naming `where` when it is not IPv4 or "localhost".
asio::ip::address_v4 ipv4(const std::string& host, const std::string& where) {
  error_code ec;
  const auto address = asio::ip::make_address_v4(host == "localhost" ? "127.0.0.1" : host, ec);
  if (ec) throw std::runtime_error(where + ": not an IPv4 address");
  return address;
}

// RFC 6455 section 4.1: the key is base64 of 16 bytes, i.e. 22 alphabet characters and "==".
bool wellFormedKey(std::string_view key) {
  const auto in_alphabet = [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '+' ||
           c == '/';
  };
  return key.size() == 24 && key.substr(22) == "==" &&
         std::all_of(key.begin(), key.begin() + 22, in_alphabet);
}

std::string_view view(beast::string_view text) {
  return {text.data(), text.size()};
}

bool equalsIgnoringCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

// True when the comma-separated header value lists `token` (case-insensitive).
bool listsToken(std::string_view value, std::string_view token) {
  while (!value.empty()) {
    const std::size_t comma = std::min(value.find(','), value.size());
    std::string_view item = value.substr(0, comma);
    while (!item.empty() && (item.front() == ' ' || item.front() == '\t')) item.remove_prefix(1);
    while (!item.empty() && (item.back() == ' ' || item.back() == '\t')) item.remove_suffix(1);
    if (equalsIgnoringCase(item, token)) return true;
    value.remove_prefix(std::min(comma + 1, value.size()));
  }
  return false;
}

}  // namespace

// -----------------------------------------------------------------------------------------------
// Server

struct WebSocketServer::Impl {
  // One connection; every member is touched on the I/O thread only.
  struct Session : std::enable_shared_from_this<Session> {
    Session(Impl& owner, std::uint64_t session_id, tcp::socket socket)
        : server(owner), id(session_id), ws(std::move(socket)) {}

    Impl& server;
    const std::uint64_t id;
    websocket::stream<beast::tcp_stream> ws;
    beast::flat_buffer buffer;
    std::optional<http::request_parser<http::empty_body>> parser;
    std::deque<std::shared_ptr<const std::string>> out;
    std::size_t queued_bytes = 0;
    bool open = false;
    bool writing = false;
    bool closing = false;  // no more messages; the close frame follows the queue
    std::optional<websocket::close_reason> close_reason;
    int channel = -1;

    void readRequest() {
      parser.emplace();
      parser->header_limit(kMaxHeaderBytes);
      beast::get_lowest_layer(ws).expires_after(server.options.handshake_timeout);
      http::async_read(
          ws.next_layer(), buffer, *parser,
          [self = shared_from_this()](error_code ec, std::size_t) { self->onRequest(ec); });
    }

    void onRequest(error_code ec) {
      if (ec == http::error::header_limit) {
        refuse(http::status::request_header_fields_too_large, "headers too large");
        return;
      }
      if (ec || server.stopping) {
        server.drop(id);
        return;
      }
      const auto& request = parser->get();
      if (request.method() != http::verb::get || request.version() != 11) {
        refuse(http::status::bad_request, "expected GET <target> HTTP/1.1");
        return;
      }
      if (!listsToken(view(request[http::field::upgrade]), "websocket") ||
          !listsToken(view(request[http::field::connection]), "upgrade")) {
        refuse(http::status::upgrade_required,
               "this port speaks WebSocket only (Upgrade: websocket)");
        return;
      }
      if (request[http::field::sec_websocket_version] != "13") {
        refuse(http::status::upgrade_required, "unsupported Sec-WebSocket-Version (need 13)", true);
        return;
      }
      if (!wellFormedKey(view(request[http::field::sec_websocket_key]))) {
        refuse(http::status::bad_request, "Sec-WebSocket-Key must be 16 bytes in base64");
        return;
      }
      beast::get_lowest_layer(ws).expires_never();
      // Beast's own timer from now on: the close handshake gets close_timeout, idle peers stay
      ws.set_option(websocket::stream_base::timeout{server.options.close_timeout,
                                                    websocket::stream_base::none(), false});
      ws.read_message_max(server.options.max_message);
      ws.auto_fragment(false);
      ws.async_accept(request,
                      [self = shared_from_this(), target = std::string(view(request.target()))](
                          error_code accept_ec) { self->onAccepted(accept_ec, target); });
    }

    void refuse(http::status status, const std::string& reason, bool name_version = false) {
      auto response = std::make_shared<http::response<http::string_body>>(status, 11);
      response->set(http::field::content_type, "text/plain");
      response->set(http::field::connection, "close");
      if (name_version) response->set(http::field::sec_websocket_version, "13");
      response->body() = reason + "\n";
      response->prepare_payload();
      beast::get_lowest_layer(ws).expires_after(server.options.close_timeout);
      http::async_write(ws.next_layer(), *response,
                        [self = shared_from_this(), response](error_code, std::size_t) {
                          error_code ignored;
                          beast::get_lowest_layer(self->ws).socket().shutdown(
                              tcp::socket::shutdown_send, ignored);
                          self->server.drop(self->id);
                        });
    }

    void onAccepted(error_code ec, const std::string& target) {
      if (ec || server.stopping) {
        server.drop(id);
        return;
      }
      open = true;
      parser.reset();
      readMessage();
      if (server.on_open) server.on_open(id, target);
    }

    void readMessage() {
      ws.async_read(
          buffer, [self = shared_from_this()](error_code ec, std::size_t) { self->onMessage(ec); });
    }

    void onMessage(error_code ec) {
      // a close from the peer (Beast echoes it), a protocol error, a too large message or
      // invalid UTF-8 (Beast sends 1002 / 1009 / 1007 first), or a dead socket
      if (ec) {
        server.drop(id);
        return;
      }
      if (ws.got_text()) {
        std::string text = beast::buffers_to_string(buffer.data());
        buffer.consume(buffer.size());
        if (server.on_message && !closing) server.on_message(id, text);
      } else {
        buffer.consume(buffer.size());
      }
      readMessage();
    }

    void queue(std::shared_ptr<const std::string> text) {
      if (!open || closing) return;
      if (queued_bytes + text->size() > server.options.max_queued_bytes) {
        // keep the message being written (a frame cannot be cut), drop the rest
        while (out.size() > (writing ? 1u : 0u)) {
          queued_bytes -= out.back()->size();
          out.pop_back();
        }
        startClose(websocket::close_code::policy_error,
                   "subscriber too slow; catch up with GET /changes?since=");
        return;
      }
      queued_bytes += text->size();
      out.push_back(std::move(text));
      if (!writing) writeNext();
    }

    void writeNext() {
      if (out.empty()) {
        writing = false;
        if (closing && close_reason) sendClose();
        return;
      }
      writing = true;
      ws.text(true);
      ws.async_write(asio::buffer(*out.front()),
                     [self = shared_from_this()](error_code ec, std::size_t) {
                       self->queued_bytes -= self->out.front()->size();
                       self->out.pop_front();
                       if (ec) {
                         self->server.drop(self->id);
                         return;
                       }
                       self->writeNext();
                     });
    }

    void startClose(websocket::close_code code, const std::string& reason) {
      if (closing) return;
      closing = true;
      if (!open) {  // still in the opening handshake: nothing to close but the socket
        server.drop(id);
        return;
      }
      server.setChannel(*this, -1);  // no more broadcasts
      close_reason = websocket::close_reason(code, reason);
      if (!writing) sendClose();
    }

    void sendClose() {
      const websocket::close_reason reason = *close_reason;
      close_reason.reset();
      ws.async_close(reason,
                     [self = shared_from_this()](error_code) { self->server.drop(self->id); });
    }

    void abort() {
      error_code ignored;
      beast::get_lowest_layer(ws).socket().close(ignored);
    }
  };

  Options options;
  asio::io_context io;
  tcp::acceptor acceptor{io};
  asio::steady_timer stop_deadline{io};
  std::thread thread;
  bool started = false;
  std::atomic<bool> stopping{false};
  std::map<std::uint64_t, std::shared_ptr<Session>> sessions;  // I/O thread only
  std::uint64_t next_id = 1;
  int port = 0;
  OpenHandler on_open;
  MessageHandler on_message;
  // Which connection receives which channel, as of the last subscribe or close. broadcast() takes
  // its recipients from here on the calling thread, so a change broadcast before a subscriber's
  // backlog was read (both happen under the knowledge base's lock) never reaches it twice.
  mutable std::mutex registry_mutex;
  std::map<std::uint64_t, int> channel_of;

  void accept() {
    acceptor.async_accept([this](error_code ec, tcp::socket socket) {
      if (ec) return;                                    // the acceptor was closed by stop()
      if (sessions.size() >= options.max_connections) {  // refuse, do not queue
        error_code ignored;
        socket.close(ignored);
      } else {
        error_code ignored;
        socket.set_option(tcp::no_delay(true), ignored);
        const std::uint64_t id = next_id++;
        auto session = std::make_shared<Session>(*this, id, std::move(socket));
        sessions.emplace(id, session);
        session->readRequest();
      }
      accept();
    });
  }

  Session* find(std::uint64_t id) {
    const auto it = sessions.find(id);
    return it == sessions.end() ? nullptr : it->second.get();
  }

  // Called on the I/O thread; the registry is what broadcast() reads on the caller's thread.
  void setChannel(Session& session, int channel) {
    std::lock_guard lock(registry_mutex);
    session.channel = channel;
    if (channel >= 0 && session.open) {
      channel_of[session.id] = channel;
    } else {
      channel_of.erase(session.id);
    }
  }

  void drop(std::uint64_t id) {
    const auto it = sessions.find(id);
    if (it == sessions.end()) return;
    setChannel(*it->second, -1);
    it->second->abort();
    sessions.erase(it);  // pending handlers keep the session alive until they have run
    if (stopping && sessions.empty()) stop_deadline.cancel();
  }

  // Runs `work` on the I/O thread: at once when called from it (the handlers), else queued.
  template <typename Work>
  void onIoThread(Work&& work) {
    asio::dispatch(io, std::forward<Work>(work));
  }

  void beginStop() {
    error_code ignored;
    acceptor.close(ignored);
    std::vector<std::shared_ptr<Session>> all;
    for (const auto& entry : sessions) all.push_back(entry.second);
    for (const auto& session : all) {
      session->startClose(websocket::close_code::going_away, "server shutting down");
    }
    if (sessions.empty()) return;
    // peers that do not answer the close are cut off after a second
    stop_deadline.expires_after(std::chrono::seconds(1));
    stop_deadline.async_wait([this](error_code ec) {
      if (ec) return;
      std::vector<std::uint64_t> ids;
      for (const auto& entry : sessions) ids.push_back(entry.first);
      for (const std::uint64_t id : ids) drop(id);
    });
  }
};

WebSocketServer::WebSocketServer(Options options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = std::move(options);
  const std::string where =
      "WebSocket endpoint " + s.options.bind_address + ":" + std::to_string(s.options.port);
  const tcp::endpoint endpoint(ipv4(s.options.bind_address, where),
                               static_cast<std::uint16_t>(s.options.port));
  error_code ec;
  s.acceptor.open(endpoint.protocol(), ec);
  if (!ec) s.acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(endpoint, ec);
  if (!ec) s.acceptor.listen(64, ec);
  if (ec) throw std::runtime_error(where + ": cannot listen: " + ec.message());
  s.port = s.acceptor.local_endpoint().port();
}

WebSocketServer::~WebSocketServer() {
  stop();
}

void WebSocketServer::onOpen(OpenHandler handler) {
  impl_->on_open = std::move(handler);
}
void WebSocketServer::onMessage(MessageHandler handler) {
  impl_->on_message = std::move(handler);
}

void WebSocketServer::start() {
  if (impl_->started) return;
  impl_->started = true;
  impl_->accept();
  impl_->thread = std::thread([this] { impl_->io.run(); });
}

void WebSocketServer::stop() {
  if (impl_->stopping.exchange(true)) {
    if (impl_->thread.joinable()) impl_->thread.join();
    return;
  }
  if (!impl_->started) return;
  asio::post(impl_->io, [this] { impl_->beginStop(); });
  // run() returns when the acceptor is closed and every session has ended
  if (impl_->thread.joinable()) impl_->thread.join();
}

int WebSocketServer::port() const {
  return impl_->port;
}

void WebSocketServer::send(std::uint64_t client, const std::string& text) {
  impl_->onIoThread(
      [impl = impl_.get(), client, message = std::make_shared<const std::string>(text)] {
        if (auto* session = impl->find(client)) session->queue(message);
      });
}

void WebSocketServer::subscribe(std::uint64_t client, int channel) {
  impl_->onIoThread([impl = impl_.get(), client, channel] {
    if (auto* session = impl->find(client)) impl->setChannel(*session, channel);
  });
}

void WebSocketServer::broadcast(const std::string& text, int channel) {
  std::vector<std::uint64_t> recipients;
  {
    std::lock_guard lock(impl_->registry_mutex);
    for (const auto& [client, subscribed] : impl_->channel_of) {
      if (subscribed == channel) recipients.push_back(client);
    }
  }
  if (recipients.empty()) return;
  impl_->onIoThread([impl = impl_.get(), recipients = std::move(recipients),
                     message = std::make_shared<const std::string>(text)] {
    for (const std::uint64_t client : recipients) {
      if (auto* session = impl->find(client)) session->queue(message);
    }
  });
}

void WebSocketServer::close(std::uint64_t client, std::uint16_t code, const std::string& reason) {
  impl_->onIoThread([impl = impl_.get(), client, code, reason] {
    if (auto* session = impl->find(client)) {
      session->startClose(static_cast<websocket::close_code>(code), reason);
    }
  });
}

std::size_t WebSocketServer::subscriberCount(int channel) const {
  std::lock_guard lock(impl_->registry_mutex);
  return static_cast<std::size_t>(
      std::count_if(impl_->channel_of.begin(), impl_->channel_of.end(),
                    [channel](const auto& entry) { return entry.second == channel; }));
}

// -----------------------------------------------------------------------------------------------
// Client: every operation runs the client's own io_context until it completes or times out; one
// read stays pending between calls, so pings are answered and messages kept while waiting.

struct WebSocketClient::Impl {
  asio::io_context io;
  websocket::stream<beast::tcp_stream> ws{io};
  beast::flat_buffer buffer;
  std::deque<std::string> pending_text;
  bool reading = false;
  bool closed = false;
  std::uint16_t close_code = 0;
  std::string expected_pong;
  bool pong_seen = false;

  // The result slot of one operation; shared with its handler, which may run after a timed-out
  // call has returned (during a later call).
  static std::shared_ptr<std::optional<error_code>> completion() {
    return std::make_shared<std::optional<error_code>>();
  }

  // Closes the socket and lets the aborted operations complete before the stream goes.
  void abort() {
    error_code ignored;
    beast::get_lowest_layer(ws).socket().close(ignored);
    io.restart();
    io.poll();
  }

  // Runs handlers until `done()` or the deadline; false on timeout.
  template <typename Done>
  bool runUntil(Done done, std::chrono::steady_clock::time_point deadline) {
    while (!done()) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) return false;
      io.restart();
      io.run_one_for(deadline - now);
    }
    return true;
  }

  void startRead() {
    if (reading || closed) return;
    reading = true;
    ws.async_read(buffer, [this](error_code ec, std::size_t) {
      reading = false;
      if (ec) {
        closed = true;
        close_code = static_cast<std::uint16_t>(ws.reason().code);
        return;
      }
      if (ws.got_text()) pending_text.push_back(beast::buffers_to_string(buffer.data()));
      buffer.consume(buffer.size());
      startRead();
    });
  }
};

WebSocketClient::WebSocketClient(const std::string& host, int port, const std::string& target,
                                 std::chrono::milliseconds timeout)
    : impl_(std::make_unique<Impl>()) {
  Impl& c = *impl_;
  const std::string where = "ws://" + host + ":" + std::to_string(port) + target;
  const tcp::endpoint endpoint(ipv4(host, where), static_cast<std::uint16_t>(port));
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  const auto fail = [&c](const std::string& message) {
    c.abort();
    throw std::runtime_error(message);
  };
  auto result = c.completion();
  beast::get_lowest_layer(c.ws).async_connect(endpoint, [result](error_code ec) { *result = ec; });
  if (!c.runUntil([&] { return result->has_value(); }, deadline)) {
    fail(where + ": cannot connect: timed out");
  }
  if (**result) fail(where + ": cannot connect: " + (*result)->message());
  error_code ignored;
  beast::get_lowest_layer(c.ws).socket().set_option(tcp::no_delay(true), ignored);
  auto response = std::make_shared<websocket::response_type>();
  result = c.completion();
  c.ws.async_handshake(*response, host + ":" + std::to_string(port), target,
                       [result, response](error_code ec) { *result = ec; });
  if (!c.runUntil([&] { return result->has_value(); }, deadline)) {
    fail(where + ": no handshake response");
  }
  if (**result) {
    const std::string status = response->result_int() == 0
                                   ? (*result)->message()
                                   : "HTTP/1.1 " + std::to_string(response->result_int()) + " " +
                                         std::string(view(response->reason()));
    fail(where + ": handshake refused: " + status);
  }
  c.ws.set_option(websocket::stream_base::timeout{std::chrono::seconds(5),
                                                  websocket::stream_base::none(), false});
  c.ws.control_callback([&c](websocket::frame_type kind, beast::string_view payload) {
    if (kind == websocket::frame_type::pong && payload == c.expected_pong) c.pong_seen = true;
  });
  c.startRead();
}

WebSocketClient::~WebSocketClient() {
  impl_->abort();
}

std::optional<std::string> WebSocketClient::receiveText(std::chrono::milliseconds timeout) {
  Impl& c = *impl_;
  c.startRead();
  c.runUntil([&] { return !c.pending_text.empty() || c.closed; },
             std::chrono::steady_clock::now() + timeout);
  if (c.pending_text.empty()) return std::nullopt;
  std::string text = std::move(c.pending_text.front());
  c.pending_text.pop_front();
  return text;
}

void WebSocketClient::sendText(std::string_view text) {
  Impl& c = *impl_;
  if (c.closed) throw std::runtime_error("WebSocket send: the connection is closed");
  auto result = c.completion();
  auto message = std::make_shared<const std::string>(text);
  c.ws.text(true);
  c.ws.async_write(asio::buffer(*message),
                   [result, message](error_code ec, std::size_t) { *result = ec; });
  if (!c.runUntil([&] { return result->has_value(); },
                  std::chrono::steady_clock::now() + std::chrono::seconds(10))) {
    throw std::runtime_error("WebSocket send: timed out");
  }
  if (**result) throw std::runtime_error("WebSocket send: " + (*result)->message());
}

bool WebSocketClient::ping(std::string_view payload, std::chrono::milliseconds timeout) {
  Impl& c = *impl_;
  if (c.closed) return false;
  c.expected_pong = std::string(payload);
  c.pong_seen = false;
  auto sent = c.completion();
  c.ws.async_ping(websocket::ping_data(beast::string_view(payload.data(), payload.size())),
                  [sent](error_code ec) { *sent = ec; });
  c.startRead();  // pongs are seen by the read
  return c.runUntil([&] { return (sent->has_value() && c.pong_seen) || c.closed; },
                    std::chrono::steady_clock::now() + timeout) &&
         c.pong_seen;
}

void WebSocketClient::close(std::uint16_t code, std::chrono::milliseconds timeout) {
  Impl& c = *impl_;
  if (c.closed) return;
  auto done = c.completion();
  c.ws.async_close(websocket::close_reason(code), [done](error_code ec) { *done = ec; });
  c.runUntil([&] { return done->has_value() && !c.reading; },
             std::chrono::steady_clock::now() + timeout);
  c.closed = true;
  if (c.close_code == 0) c.close_code = static_cast<std::uint16_t>(c.ws.reason().code);
}

bool WebSocketClient::closed() const {
  return impl_->closed;
}

std::uint16_t WebSocketClient::closeCode() const {
  return impl_->close_code;
}

}  // namespace mobimo::assist
