// RFC 6455 server endpoint (one poll() I/O thread) and blocking client.
#include "mobimo/assist/kb_websocket.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <map>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include "mobimo/assist/kb_codec.hpp"
#include "mobimo/assist/kb_request.hpp"

namespace mobimo::assist {
namespace {

std::string lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return std::string(s);
}

// True when the comma-separated header value contains `token` (case-insensitive).
bool headerHasToken(const std::string& value, const std::string& token) {
  std::size_t start = 0;
  while (start <= value.size()) {
    const std::size_t end = std::min(value.find(',', start), value.size());
    if (lowercase(trim(std::string_view(value).substr(start, end - start))) == token) return true;
    start = end + 1;
  }
  return false;
}

struct HttpHead {
  std::string first_line;
  std::map<std::string, std::string> headers;  // lowercased names
};

HttpHead parseHead(const std::string& text) {
  HttpHead head;
  std::size_t pos = 0;
  bool first = true;
  while (pos < text.size()) {
    std::size_t end = text.find("\r\n", pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    pos = end + 2;
    if (first) {
      head.first_line = line;
      first = false;
      continue;
    }
    if (line.empty()) break;
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    head.headers[lowercase(trim(line.substr(0, colon)))] = trim(line.substr(colon + 1));
  }
  return head;
}

void setNonBlocking(int fd) {
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL, 0) | O_NONBLOCK);
}

}  // namespace

std::string encodeWsFrame(WsOpcode opcode, std::string_view payload,
                          const std::optional<std::array<std::uint8_t, 4>>& mask, bool fin) {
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

WsDecodeResult decodeWsFrame(std::string_view buffer, std::size_t max_payload) {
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

std::string wsClosePayload(std::uint16_t code, std::string_view reason) {
  std::string p;
  p.push_back(static_cast<char>(code >> 8));
  p.push_back(static_cast<char>(code & 0xFF));
  p.append(reason.substr(0, 123));
  return p;
}

// -----------------------------------------------------------------------------------------------
// Server

namespace {

struct Connection {
  int fd = -1;
  bool open = false;        // handshake done
  int channel = -1;         // receives broadcasts of this channel (-1: none)
  bool close_sent = false;  // our close frame is queued
  bool close_after_flush = false;
  std::string in;       // unread bytes
  std::string out;      // bytes to write
  std::string message;  // fragments of a message in progress
  bool in_message = false;
  WsOpcode message_opcode = WsOpcode::Text;
  // dropped when this passes: set on accept (handshake), cleared once open, set again when our
  // close frame is queued (the peer must read it), so no socket lingers however the peer behaves
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
};

}  // namespace

struct WebSocketServer::Impl {
  using Clock = std::chrono::steady_clock;
  Options options;
  int listen_fd = -1;
  int wake_fd = -1;
  int port = 0;
  std::thread thread;
  std::atomic<bool> stopping{false};
  bool started = false;
  mutable std::mutex mutex;  // connections
  std::map<std::uint64_t, Connection> connections;
  std::uint64_t next_id = 1;
  OpenHandler on_open;
  MessageHandler on_message;

  void wake() const {
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto n = ::write(wake_fd, &one, sizeof one);
  }

  // Caller holds `mutex`.
  void queue(Connection& c, const std::string& bytes) {
    if (c.close_sent || c.fd < 0) return;
    if (c.out.size() + bytes.size() > options.max_queued_bytes) {
      c.out.clear();
      queueClose(c, 1008, "subscriber too slow; catch up with GET /changes?since=");
      return;
    }
    c.out += bytes;
  }
  void queueClose(Connection& c, std::uint16_t code, const std::string& reason) {
    if (c.close_sent) return;
    c.out += encodeWsFrame(WsOpcode::Close, wsClosePayload(code, reason));
    c.close_sent = true;
    c.close_after_flush = true;
    c.deadline = std::min(c.deadline, std::chrono::steady_clock::now() + options.close_timeout);
  }

  // Handles the handshake request in c.in; returns the target when it succeeded.
  std::optional<std::string> handshake(Connection& c) {
    const std::size_t end = c.in.find("\r\n\r\n");
    if (end == std::string::npos) {
      if (c.in.size() > 16384)
        reject(c, "431 Request Header Fields Too Large", "headers too large");
      return std::nullopt;
    }
    const HttpHead head = parseHead(c.in.substr(0, end + 2));
    c.in.erase(0, end + 4);
    // "GET /target HTTP/1.1"
    const std::size_t sp1 = head.first_line.find(' ');
    const std::size_t sp2 = head.first_line.rfind(' ');
    if (sp1 == std::string::npos || sp2 == sp1 || head.first_line.substr(0, sp1) != "GET" ||
        head.first_line.substr(sp2 + 1) != "HTTP/1.1") {
      reject(c, "400 Bad Request", "expected GET <target> HTTP/1.1");
      return std::nullopt;
    }
    const auto header = [&](const char* name) {
      const auto it = head.headers.find(name);
      return it == head.headers.end() ? std::string() : it->second;
    };
    if (!headerHasToken(header("upgrade"), "websocket") ||
        !headerHasToken(header("connection"), "upgrade")) {
      reject(c, "426 Upgrade Required", "this port speaks WebSocket only (Upgrade: websocket)");
      return std::nullopt;
    }
    if (header("sec-websocket-version") != "13") {
      reject(c, "426 Upgrade Required", "unsupported Sec-WebSocket-Version (need 13)",
             "Sec-WebSocket-Version: 13\r\n");
      return std::nullopt;
    }
    const std::string key = header("sec-websocket-key");
    const auto decoded = base64Decode(key);
    if (!decoded || decoded->size() != 16) {
      reject(c, "400 Bad Request", "Sec-WebSocket-Key must be 16 bytes in base64");
      return std::nullopt;
    }
    c.out +=
        "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        "Sec-WebSocket-Accept: " +
        webSocketAccept(key) + "\r\n\r\n";
    c.open = true;
    return head.first_line.substr(sp1 + 1, sp2 - sp1 - 1);
  }

  void reject(Connection& c, const std::string& status, const std::string& reason,
              const std::string& extra_headers = "") {
    const std::string body = reason + "\n";
    c.out += "HTTP/1.1 " + status +
             "\r\nContent-Type: text/plain\r\nContent-Length: " + std::to_string(body.size()) +
             "\r\nConnection: close\r\n" + extra_headers + "\r\n" + body;
    c.close_after_flush = true;
    c.close_sent = true;
  }

  // Processes the frames in c.in; collects complete text messages. Caller holds `mutex`.
  void readFrames(Connection& c, std::vector<std::string>& messages) {
    while (!c.close_sent) {
      const WsDecodeResult r = decodeWsFrame(c.in, options.max_message);
      if (r.status == WsDecodeResult::Status::NeedMore) return;
      if (r.status == WsDecodeResult::Status::ProtocolError) {
        queueClose(c, 1002, r.error);
        return;
      }
      if (r.status == WsDecodeResult::Status::TooLarge) {
        queueClose(c, 1009, r.error);
        return;
      }
      c.in.erase(0, r.consumed);
      const WsFrame& f = r.frame;
      if (!f.masked) {
        queueClose(c, 1002, "client frames must be masked");
        return;
      }
      switch (f.opcode) {
        case WsOpcode::Ping:
          c.out += encodeWsFrame(WsOpcode::Pong, f.payload);
          break;
        case WsOpcode::Pong:
          break;
        case WsOpcode::Close: {
          std::uint16_t code = 1000;
          if (f.payload.size() == 1) {
            queueClose(c, 1002, "close payload of one byte");
            return;
          }
          if (f.payload.size() >= 2) {
            code = static_cast<std::uint16_t>((static_cast<std::uint8_t>(f.payload[0]) << 8) |
                                              static_cast<std::uint8_t>(f.payload[1]));
          }
          // echo the status code (section 5.5.1), then close the TCP connection
          queueClose(c, f.payload.size() >= 2 ? code : 1000, "");
          return;
        }
        case WsOpcode::Text:
        case WsOpcode::Binary:
          if (c.in_message) {
            queueClose(c, 1002, "new message before the previous one was finished");
            return;
          }
          c.message = f.payload;
          c.message_opcode = f.opcode;
          c.in_message = !f.fin;
          if (f.fin) finishMessage(c, messages);
          break;
        case WsOpcode::Continuation:
          if (!c.in_message) {
            queueClose(c, 1002, "continuation frame without a message");
            return;
          }
          if (c.message.size() + f.payload.size() > options.max_message) {
            queueClose(c, 1009, "message too large");
            return;
          }
          c.message += f.payload;
          if (f.fin) {
            c.in_message = false;
            finishMessage(c, messages);
          }
          break;
      }
    }
  }

  void finishMessage(Connection& c, std::vector<std::string>& messages) {
    if (c.message_opcode == WsOpcode::Text) {
      if (firstInvalidUtf8(c.message) != std::string_view::npos) {
        queueClose(c, 1007, "text message is not valid UTF-8");
        return;
      }
      messages.push_back(std::move(c.message));
    }
    c.message.clear();
  }

  void run() {
    std::vector<pollfd> fds;
    std::vector<std::uint64_t> ids;
    while (!stopping) {
      fds.clear();
      ids.clear();
      fds.push_back({listen_fd, POLLIN, 0});
      fds.push_back({wake_fd, POLLIN, 0});
      {
        std::lock_guard lock(mutex);
        for (auto& [id, c] : connections) {
          short events = POLLIN;
          if (!c.out.empty()) events |= POLLOUT;
          fds.push_back({c.fd, events, 0});
          ids.push_back(id);
        }
      }
      if (::poll(fds.data(), fds.size(), 1000) < 0) {
        if (errno == EINTR) continue;
        break;
      }
      if ((fds[1].revents & POLLIN) != 0) {
        std::uint64_t value = 0;
        [[maybe_unused]] const auto n = ::read(wake_fd, &value, sizeof value);
      }
      if ((fds[0].revents & POLLIN) != 0) acceptAll();
      std::vector<std::pair<std::uint64_t, std::string>> opened;
      std::vector<std::pair<std::uint64_t, std::string>> received;
      {
        std::lock_guard lock(mutex);
        for (std::size_t i = 0; i < ids.size(); ++i) {
          const auto it = connections.find(ids[i]);
          if (it == connections.end()) continue;
          Connection& c = it->second;
          const short revents = fds[i + 2].revents;
          bool drop = (revents & (POLLERR | POLLNVAL)) != 0;
          if (!drop && (revents & (POLLIN | POLLHUP)) != 0) {
            char chunk[65536];
            const ssize_t n = ::recv(c.fd, chunk, sizeof chunk, 0);
            if (n > 0) {
              if (!c.close_sent) c.in.append(chunk, static_cast<std::size_t>(n));
              if (!c.open && !c.close_sent) {
                if (auto target = handshake(c)) opened.emplace_back(it->first, *target);
              }
              if (c.open) {
                std::vector<std::string> messages;
                readFrames(c, messages);
                for (auto& m : messages) received.emplace_back(it->first, std::move(m));
              }
            } else if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
              drop = true;
            }
          }
          if (!drop && !c.out.empty()) {
            const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL);
            if (n > 0) {
              c.out.erase(0, static_cast<std::size_t>(n));
            } else if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
              drop = true;
            }
          }
          if (!drop && c.close_after_flush && c.out.empty()) drop = true;
          if (!drop && c.open && !c.close_sent) c.deadline = Clock::time_point::max();
          if (!drop && Clock::now() > c.deadline) drop = true;  // silent or stuck peer
          if (drop) {
            ::close(c.fd);
            connections.erase(it);
          }
        }
      }
      // handlers run without the lock: they call send/subscribe (and the knowledge base)
      for (const auto& [id, target] : opened) {
        if (on_open) on_open(id, target);
      }
      for (const auto& [id, text] : received) {
        if (on_message) on_message(id, text);
      }
    }
    // going away: best-effort close frames, then the sockets
    std::lock_guard lock(mutex);
    for (auto& [id, c] : connections) {
      if (c.open) queueClose(c, 1001, "server shutting down");
      if (!c.out.empty()) {
        [[maybe_unused]] const auto n = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL);
      }
      ::shutdown(c.fd, SHUT_RDWR);
      ::close(c.fd);
    }
    connections.clear();
  }

  void acceptAll() {
    while (true) {
      const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_CLOEXEC);
      if (fd < 0) return;
      {
        std::lock_guard lock(mutex);
        if (connections.size() >= options.max_connections) {  // refuse, do not queue
          ::close(fd);
          continue;
        }
      }
      setNonBlocking(fd);
      const int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      std::lock_guard lock(mutex);
      Connection c;
      c.fd = fd;
      c.deadline = Clock::now() + options.handshake_timeout;
      connections.emplace(next_id++, std::move(c));
    }
  }
};

WebSocketServer::WebSocketServer(Options options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = std::move(options);
  const std::string where =
      "WebSocket endpoint " + s.options.bind_address + ":" + std::to_string(s.options.port);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(s.options.port));
  const std::string host =
      s.options.bind_address == "localhost" ? "127.0.0.1" : s.options.bind_address;
  if (::inet_pton(AF_INET, host.c_str(), &address.sin_addr) != 1) {
    throw std::runtime_error(where + ": not an IPv4 address");
  }
  s.listen_fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (s.listen_fd < 0) throw std::runtime_error(where + ": socket: " + std::strerror(errno));
  const int one = 1;
  ::setsockopt(s.listen_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(s.listen_fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      ::listen(s.listen_fd, 64) != 0) {
    const std::string message = std::strerror(errno);
    ::close(s.listen_fd);
    throw std::runtime_error(where + ": cannot listen: " + message);
  }
  socklen_t length = sizeof address;
  ::getsockname(s.listen_fd, reinterpret_cast<sockaddr*>(&address), &length);
  s.port = ntohs(address.sin_port);
  setNonBlocking(s.listen_fd);
  s.wake_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (s.wake_fd < 0) {
    ::close(s.listen_fd);
    throw std::runtime_error(where + ": eventfd: " + std::strerror(errno));
  }
}

WebSocketServer::~WebSocketServer() {
  stop();
  ::close(impl_->listen_fd);
  ::close(impl_->wake_fd);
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
  impl_->thread = std::thread([this] { impl_->run(); });
}

void WebSocketServer::stop() {
  impl_->stopping = true;
  impl_->wake();
  if (impl_->thread.joinable()) impl_->thread.join();
}

int WebSocketServer::port() const {
  return impl_->port;
}

void WebSocketServer::send(std::uint64_t client, const std::string& text) {
  {
    std::lock_guard lock(impl_->mutex);
    const auto it = impl_->connections.find(client);
    if (it == impl_->connections.end() || !it->second.open) return;
    impl_->queue(it->second, encodeWsFrame(WsOpcode::Text, text));
  }
  impl_->wake();
}

void WebSocketServer::subscribe(std::uint64_t client, int channel) {
  std::lock_guard lock(impl_->mutex);
  const auto it = impl_->connections.find(client);
  if (it != impl_->connections.end()) it->second.channel = channel;
}

void WebSocketServer::broadcast(const std::string& text, int channel) {
  const std::string frame = encodeWsFrame(WsOpcode::Text, text);
  {
    std::lock_guard lock(impl_->mutex);
    for (auto& [id, c] : impl_->connections) {
      if (c.open && c.channel == channel) impl_->queue(c, frame);
    }
  }
  impl_->wake();
}

void WebSocketServer::close(std::uint64_t client, std::uint16_t code, const std::string& reason) {
  {
    std::lock_guard lock(impl_->mutex);
    const auto it = impl_->connections.find(client);
    if (it == impl_->connections.end()) return;
    impl_->queueClose(it->second, code, reason);
  }
  impl_->wake();
}

std::size_t WebSocketServer::subscriberCount(int channel) const {
  std::lock_guard lock(impl_->mutex);
  return static_cast<std::size_t>(std::count_if(
      impl_->connections.begin(), impl_->connections.end(), [channel](const auto& entry) {
        return entry.second.open && entry.second.channel == channel;
      }));
}

// -----------------------------------------------------------------------------------------------
// Client

WebSocketClient::WebSocketClient(const std::string& host, int port, const std::string& target,
                                 std::chrono::milliseconds timeout)
    : mask_state_(std::random_device{}()) {
  const std::string where = "ws://" + host + ":" + std::to_string(port) + target;
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  const std::string ip = host == "localhost" ? "127.0.0.1" : host;
  if (::inet_pton(AF_INET, ip.c_str(), &address.sin_addr) != 1) {
    throw std::runtime_error(where + ": not an IPv4 address");
  }
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(where + ": socket: " + std::strerror(errno));
  if (::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    const std::string message = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(where + ": cannot connect: " + message);
  }
  const int one = 1;
  ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  std::string nonce(16, '\0');
  for (char& c : nonce) c = static_cast<char>(nextMask()[0]);
  const std::string key = base64Encode(nonce);
  writeAll("GET " + target + " HTTP/1.1\r\nHost: " + host + ":" + std::to_string(port) +
           "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: " + key +
           "\r\nSec-WebSocket-Version: 13\r\n\r\n");
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (buffer_.find("\r\n\r\n") == std::string::npos) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd p{fd_, POLLIN, 0};
    if (left.count() <= 0 || ::poll(&p, 1, static_cast<int>(left.count())) <= 0) {
      ::close(fd_);
      fd_ = -1;
      throw std::runtime_error(where + ": no handshake response");
    }
    char chunk[4096];
    const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
    if (n <= 0) {
      const std::string first = buffer_.substr(0, buffer_.find("\r\n"));
      ::close(fd_);
      fd_ = -1;
      throw std::runtime_error(where + ": connection closed during handshake" +
                               (first.empty() ? "" : " (" + first + ")"));
    }
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
  const std::size_t end = buffer_.find("\r\n\r\n");
  const HttpHead head = parseHead(buffer_.substr(0, end + 2));
  buffer_.erase(0, end + 4);
  const auto accept = head.headers.find("sec-websocket-accept");
  if (head.first_line.rfind("HTTP/1.1 101", 0) != 0 || accept == head.headers.end() ||
      accept->second != webSocketAccept(key)) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(where + ": handshake refused: " + head.first_line);
  }
}

WebSocketClient::~WebSocketClient() {
  if (fd_ >= 0) ::close(fd_);
}

std::array<std::uint8_t, 4> WebSocketClient::nextMask() {
  // splitmix64: masks must be unpredictable to intermediaries, not cryptographic here
  mask_state_ += 0x9E3779B97F4A7C15ull;
  std::uint64_t z = mask_state_;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return {static_cast<std::uint8_t>(z), static_cast<std::uint8_t>(z >> 8),
          static_cast<std::uint8_t>(z >> 16), static_cast<std::uint8_t>(z >> 24)};
}

void WebSocketClient::writeAll(const std::string& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) {
      if (n < 0 && errno == EINTR) continue;
      throw std::runtime_error(std::string("WebSocket send: ") + std::strerror(errno));
    }
    sent += static_cast<std::size_t>(n);
  }
}

std::optional<WsFrame> WebSocketClient::readFrame(std::chrono::steady_clock::time_point deadline) {
  while (!closed_) {
    const WsDecodeResult r = decodeWsFrame(buffer_, std::size_t{1} << 30);
    if (r.status == WsDecodeResult::Status::Frame) {
      buffer_.erase(0, r.consumed);
      if (r.frame.masked) throw std::runtime_error("WebSocket: server frames must not be masked");
      return r.frame;
    }
    if (r.status != WsDecodeResult::Status::NeedMore) {
      throw std::runtime_error("WebSocket: bad frame from the server: " + r.error);
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return std::nullopt;
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(left.count()));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) return std::nullopt;
    char chunk[65536];
    const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
    if (n <= 0) {
      closed_ = true;
      return std::nullopt;
    }
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
  return std::nullopt;
}

std::optional<std::string> WebSocketClient::receiveText(std::chrono::milliseconds timeout) {
  if (!pending_text_.empty()) {
    std::string text = std::move(pending_text_.front());
    pending_text_.pop_front();
    return text;
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (auto frame = readFrame(deadline)) {
    switch (frame->opcode) {
      case WsOpcode::Ping:
        writeAll(encodeWsFrame(WsOpcode::Pong, frame->payload, nextMask()));
        break;
      case WsOpcode::Close:
        close_code_ =
            frame->payload.size() >= 2
                ? static_cast<std::uint16_t>((static_cast<std::uint8_t>(frame->payload[0]) << 8) |
                                             static_cast<std::uint8_t>(frame->payload[1]))
                : 1005;
        try {
          writeAll(encodeWsFrame(WsOpcode::Close, frame->payload.substr(0, 2), nextMask()));
        } catch (const std::runtime_error&) {
          // the server may have closed the TCP connection already
        }
        closed_ = true;
        return std::nullopt;
      case WsOpcode::Text:
      case WsOpcode::Continuation:
        fragments_ += frame->payload;
        if (frame->fin) {
          std::string text = std::move(fragments_);
          fragments_.clear();
          return text;
        }
        break;
      default:
        break;
    }
  }
  return std::nullopt;
}

void WebSocketClient::sendText(std::string_view text) {
  writeAll(encodeWsFrame(WsOpcode::Text, text, nextMask()));
}

bool WebSocketClient::ping(std::string_view payload, std::chrono::milliseconds timeout) {
  writeAll(encodeWsFrame(WsOpcode::Ping, payload, nextMask()));
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (auto frame = readFrame(deadline)) {
    if (frame->opcode == WsOpcode::Pong && frame->payload == payload) return true;
    if (frame->opcode == WsOpcode::Text || frame->opcode == WsOpcode::Continuation) {
      fragments_ += frame->payload;
      if (frame->fin) {
        pending_text_.push_back(std::move(fragments_));
        fragments_.clear();
      }
    }
    if (frame->opcode == WsOpcode::Close) {
      closed_ = true;
      return false;
    }
  }
  return false;
}

void WebSocketClient::close(std::uint16_t code, std::chrono::milliseconds timeout) {
  if (closed_ || fd_ < 0) return;
  writeAll(encodeWsFrame(WsOpcode::Close, wsClosePayload(code, ""), nextMask()));
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (auto frame = readFrame(deadline)) {
    if (frame->opcode == WsOpcode::Close) {
      close_code_ =
          frame->payload.size() >= 2
              ? static_cast<std::uint16_t>((static_cast<std::uint8_t>(frame->payload[0]) << 8) |
                                           static_cast<std::uint8_t>(frame->payload[1]))
              : 1005;
      break;
    }
  }
  closed_ = true;
}

}  // namespace mobimo::assist
