// The WebSocket endpoint (Boost.Beast) on the wire, seen through a second, byte-level frame
// implementation (ws_frames.hpp, checked first against RFC 6455's own examples): the opening
// handshake's accept value, what a server must do with fragments, pings, bad UTF-8, oversized
// and unmasked frames, and slow subscribers.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <thread>

#include "mobimo/assist/kb_websocket.hpp"
#include "ws_frames.hpp"

namespace mobimo::assist {
namespace {

using namespace test;

std::string bytes(std::initializer_list<int> values) {
  std::string s;
  for (const int v : values) s.push_back(static_cast<char>(v));
  return s;
}

constexpr std::array<std::uint8_t, 4> kMask{0x37, 0xfa, 0x21, 0x3d};

// A server whose clients' text messages are echoed back, and the raw connection of one client
// after its opening handshake with the RFC's sample key.
struct EchoServer {
  explicit EchoServer(WebSocketServer::Options options = {}) : server(options) {
    server.onMessage([this](std::uint64_t client, const std::string& text) {
      server.send(client, "echo:" + text);
    });
    server.start();
  }
  // Returns the socket and the server's handshake response.
  std::pair<int, std::string> handshake(const std::string& target = "/") {
    const int fd = connectRaw(server.port());
    const std::string request = "GET " + target +
                                " HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\n"
                                "Connection: Upgrade\r\nSec-WebSocket-Key: "
                                "dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
    ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
    std::string reply;
    while (reply.find("\r\n\r\n") == std::string::npos) {
      const std::string more = readAll(fd, std::chrono::milliseconds(200));
      if (more.empty()) break;
      reply += more;
    }
    return {fd, reply};
  }
  WebSocketServer server;
};

void sendBytes(int fd, const std::string& data) {
  ::send(fd, data.data(), data.size(), MSG_NOSIGNAL);
}

// The frames after the handshake response in `reply` (the response itself cut off).
std::string framesAfterHandshake(const std::string& reply) {
  const std::size_t end = reply.find("\r\n\r\n");
  return end == std::string::npos ? std::string() : reply.substr(end + 4);
}

TEST(WebSocketEndpoint, AnswersTheRfcSampleKeyWithTheRfcAcceptValue) {
  EchoServer echo;
  const auto [fd, reply] = echo.handshake();
  EXPECT_EQ(reply.rfind("HTTP/1.1 101", 0), 0u) << reply;
  // RFC 6455 section 1.3
  EXPECT_NE(reply.find("Sec-WebSocket-Accept: s3pPLMBiTxaQ9kYGzzhZRbK+xOo="), std::string::npos)
      << reply;
  ::close(fd);
}

TEST(WebSocketEndpoint, JoinsFragmentsAndAnswersPingsBetweenThem) {
  EchoServer echo;
  const auto [fd, reply] = echo.handshake();
  // "Hel", a ping in the middle of the message (allowed, section 5.4), then "lo"
  sendBytes(fd, encodeWsFrame(WsOpcode::Text, "Hel", kMask, false) +
                    encodeWsFrame(WsOpcode::Ping, "p1", kMask) +
                    encodeWsFrame(WsOpcode::Continuation, "lo", kMask, true));
  std::string wire = framesAfterHandshake(reply);
  for (int i = 0; i < 20 && wire.find("echo:Hello") == std::string::npos; ++i) {
    wire += readAll(fd, std::chrono::milliseconds(100));
  }
  std::string_view rest = wire;
  std::vector<WsFrame> frames;
  while (!rest.empty()) {
    const WsDecodeResult r = decodeWsFrame(rest, 1 << 20);
    ASSERT_EQ(r.status, WsDecodeResult::Status::Frame);
    EXPECT_FALSE(r.frame.masked);  // server frames are never masked (section 5.1)
    frames.push_back(r.frame);
    rest.remove_prefix(r.consumed);
  }
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].opcode, WsOpcode::Pong);
  EXPECT_EQ(frames[0].payload, "p1");
  EXPECT_EQ(frames[1].opcode, WsOpcode::Text);
  EXPECT_EQ(frames[1].payload, "echo:Hello");
  ::close(fd);
}

// Sends `frame` after the handshake and returns the close code the server answers with.
std::uint16_t closeCodeFor(const std::string& frame, WebSocketServer::Options options = {}) {
  EchoServer echo(options);
  const auto [fd, reply] = echo.handshake();
  sendBytes(fd, frame);
  const std::string wire = framesAfterHandshake(reply) + readAll(fd, std::chrono::seconds(2));
  ::close(fd);
  return firstCloseCode(wire);
}

TEST(WebSocketEndpoint, ClosesBadFramesWithTheCodeTheRfcNames) {
  EXPECT_EQ(closeCodeFor(encodeWsFrame(WsOpcode::Text, "hi")), 1002);  // unmasked
  EXPECT_EQ(closeCodeFor(bytes({0xC1, 0x80, 0, 0, 0, 0})), 1002);      // reserved bit
  EXPECT_EQ(closeCodeFor(bytes({0x83, 0x80, 0, 0, 0, 0})), 1002);      // unknown opcode
  EXPECT_EQ(closeCodeFor(encodeWsFrame(WsOpcode::Continuation, "x", kMask)), 1002);
  EXPECT_EQ(closeCodeFor(encodeWsFrame(WsOpcode::Text, "ab\xC0\xAF", kMask)), 1007);  // UTF-8
  WebSocketServer::Options small;
  small.max_message = 100;
  EXPECT_EQ(closeCodeFor(encodeWsFrame(WsOpcode::Text, std::string(300, 'y'), kMask), small), 1009);
}

TEST(WebSocketEndpoint, EchoesTheClientsCloseCode) {
  EXPECT_EQ(closeCodeFor(encodeWsFrame(WsOpcode::Close, wsClosePayload(4001, "bye"), kMask)), 4001);
}

TEST(WebSocketEndpoint, ClosesASubscriberThatDoesNotReadWith1008) {
  WebSocketServer::Options options;
  options.max_queued_bytes = 1 << 20;
  EchoServer echo(options);
  echo.server.onOpen(
      [&](std::uint64_t client, const std::string&) { echo.server.subscribe(client); });
  const auto [fd, reply] = echo.handshake();
  for (int i = 0; i < 200 && echo.server.subscriberCount() == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(echo.server.subscriberCount(), 1u);
  // 64 MB broadcast while the client reads nothing: the queue passes 1 MB and the server gives up
  const std::string chunk(64 * 1024, 'z');
  for (int i = 0; i < 1024; ++i) echo.server.broadcast(chunk);
  std::string wire = framesAfterHandshake(reply);
  wire += readAll(fd, std::chrono::seconds(3));
  std::string_view rest = wire;
  std::uint16_t code = 0;
  std::size_t messages = 0;
  while (!rest.empty()) {
    const WsDecodeResult r = decodeWsFrame(rest, 1 << 24);
    if (r.status != WsDecodeResult::Status::Frame) break;
    if (r.frame.opcode == WsOpcode::Text) ++messages;
    if (r.frame.opcode == WsOpcode::Close) {
      code = static_cast<std::uint16_t>((static_cast<std::uint8_t>(r.frame.payload[0]) << 8) |
                                        static_cast<std::uint8_t>(r.frame.payload[1]));
    }
    rest.remove_prefix(r.consumed);
  }
  EXPECT_EQ(code, 1008);
  EXPECT_LT(messages, 1024u);
  EXPECT_EQ(echo.server.subscriberCount(), 0u);
  ::close(fd);
}

// The byte-level frames the tests use, against RFC 6455's examples.
TEST(WebSocketTestFrames, FramesFromRfc6455Section57) {
  // a single-frame unmasked text message "Hello"
  EXPECT_EQ(encodeWsFrame(WsOpcode::Text, "Hello"),
            bytes({0x81, 0x05, 0x48, 0x65, 0x6c, 0x6c, 0x6f}));
  // a single-frame masked text message "Hello"
  const std::string masked =
      bytes({0x81, 0x85, 0x37, 0xfa, 0x21, 0x3d, 0x7f, 0x9f, 0x4d, 0x51, 0x58});
  EXPECT_EQ(
      encodeWsFrame(WsOpcode::Text, "Hello", std::array<std::uint8_t, 4>{0x37, 0xfa, 0x21, 0x3d}),
      masked);
  const WsDecodeResult r = decodeWsFrame(masked, 1 << 20);
  ASSERT_EQ(r.status, WsDecodeResult::Status::Frame);
  EXPECT_EQ(r.frame.payload, "Hello");
  EXPECT_TRUE(r.frame.masked);
  EXPECT_EQ(r.consumed, masked.size());
  // a fragmented unmasked text message: "Hel" then "lo"
  const WsDecodeResult first = decodeWsFrame(bytes({0x01, 0x03, 0x48, 0x65, 0x6c}), 100);
  ASSERT_EQ(first.status, WsDecodeResult::Status::Frame);
  EXPECT_FALSE(first.frame.fin);
  EXPECT_EQ(first.frame.opcode, WsOpcode::Text);
  const WsDecodeResult second = decodeWsFrame(bytes({0x80, 0x02, 0x6c, 0x6f}), 100);
  ASSERT_EQ(second.status, WsDecodeResult::Status::Frame);
  EXPECT_TRUE(second.frame.fin);
  EXPECT_EQ(second.frame.opcode, WsOpcode::Continuation);
  EXPECT_EQ(first.frame.payload + second.frame.payload, "Hello");
  // unmasked ping "Hello"
  EXPECT_EQ(encodeWsFrame(WsOpcode::Ping, "Hello"),
            bytes({0x89, 0x05, 0x48, 0x65, 0x6c, 0x6c, 0x6f}));
  // 256 bytes binary: 16-bit length; 64 KiB: 64-bit length
  EXPECT_EQ(encodeWsFrame(WsOpcode::Binary, std::string(256, 'x')).substr(0, 4),
            bytes({0x82, 0x7E, 0x01, 0x00}));
  EXPECT_EQ(encodeWsFrame(WsOpcode::Binary, std::string(65536, 'x')).substr(0, 10),
            bytes({0x82, 0x7F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00}));
}

TEST(WebSocketTestFrames, DecoderNeedsWholeFrameAndRejectsProtocolErrors) {
  const std::string frame = encodeWsFrame(WsOpcode::Text, std::string(300, 'y'));
  for (std::size_t cut = 0; cut < frame.size(); cut += 37) {
    EXPECT_EQ(decodeWsFrame(std::string_view(frame).substr(0, cut), 1 << 20).status,
              WsDecodeResult::Status::NeedMore);
  }
  EXPECT_EQ(decodeWsFrame(frame, 100).status, WsDecodeResult::Status::TooLarge);
  // reserved bit, unknown opcode, fragmented ping, ping longer than 125, non-minimal length
  EXPECT_EQ(decodeWsFrame(bytes({0xC1, 0x00}), 100).status, WsDecodeResult::Status::ProtocolError);
  EXPECT_EQ(decodeWsFrame(bytes({0x83, 0x00}), 100).status, WsDecodeResult::Status::ProtocolError);
  EXPECT_EQ(decodeWsFrame(bytes({0x09, 0x00}), 100).status, WsDecodeResult::Status::ProtocolError);
  EXPECT_EQ(decodeWsFrame(bytes({0x89, 0x7E, 0x00, 0x7E}), 1000).status,
            WsDecodeResult::Status::ProtocolError);
  EXPECT_EQ(decodeWsFrame(bytes({0x81, 0x7E, 0x00, 0x05}), 1000).status,
            WsDecodeResult::Status::ProtocolError);
}

TEST(WebSocketTestFrames, EncodeDecodeRoundTripWithRandomMasks) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = std::uniform_int_distribution<std::size_t>(0, 70000)(rng) >> (rng() % 9);
    std::string payload(n, '\0');
    for (char& c : payload) c = static_cast<char>(rng());
    const std::array<std::uint8_t, 4> mask{
        static_cast<std::uint8_t>(rng()), static_cast<std::uint8_t>(rng()),
        static_cast<std::uint8_t>(rng()), static_cast<std::uint8_t>(rng())};
    const std::string frame = encodeWsFrame(WsOpcode::Binary, payload, mask);
    const WsDecodeResult r = decodeWsFrame(frame + "trailing", 1 << 20);
    ASSERT_EQ(r.status, WsDecodeResult::Status::Frame);
    EXPECT_EQ(r.frame.payload, payload);
    EXPECT_EQ(r.consumed, frame.size());
  }
}

}  // namespace
}  // namespace mobimo::assist
