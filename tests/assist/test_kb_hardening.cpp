// The knowledge base server under mutated requests (issue 13), over raw sockets so that every
// byte is as sent: a token with a NUL appended, invalid UTF-8, trailing bytes, duplicate keys,
// huge names, deep nesting, oversize bodies; the WebSocket endpoint's handshake deadline and
// connection limit; stop() after a flood of half-sent requests.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "kb_test_support.hpp"
#include "mobimo/assist/kb_request.hpp"
#include "mobimo/assist/kb_server.hpp"
#include "mobimo/assist/kb_websocket.hpp"
#include "ws_frames.hpp"

namespace mobimo::assist {
namespace {

using nlohmann::json;
constexpr const char* kToken = "test-token-13";

using test::readAll;
const auto connectTo = test::connectRaw;

struct RawReply {
  int status = 0;
  std::string head, body;
};

// Sends one request byte for byte (Connection: close) and reads the whole reply.
RawReply request(int port, const std::string& method, const std::string& target,
                 const std::string& authorization, const std::string& body) {
  std::string text =
      method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n";
  if (!authorization.empty()) text += "Authorization: " + authorization + "\r\n";
  text += "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
          "\r\n\r\n" + body;
  const int fd = connectTo(port);
  EXPECT_GE(fd, 0);
  for (std::size_t sent = 0; sent < text.size();) {
    const ssize_t n = ::send(fd, text.data() + sent, text.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  const std::string reply = readAll(fd, std::chrono::seconds(10));
  ::close(fd);
  RawReply r;
  const std::size_t end = reply.find("\r\n\r\n");
  r.head = reply.substr(0, end);
  r.body = end == std::string::npos ? "" : reply.substr(end + 4);
  if (reply.rfind("HTTP/1.1 ", 0) == 0) r.status = std::stoi(reply.substr(9, 3));
  return r;
}

std::string errorOf(const RawReply& r) {
  try {
    return json::parse(r.body).at("error").get<std::string>();
  } catch (const std::exception&) {
    return "(no JSON error: " + r.body + ")";
  }
}

class KbHardening : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_.emplace("mobimo-kbh");
    kb_ = kb_test::openS5KnowledgeBase(scratch_->path());
    KbServerOptions options;
    options.token = kToken;
    server_ = std::make_unique<KbServer>(*kb_, options);
    server_->start();
  }
  void TearDown() override {
    server_.reset();
    kb_.reset();
    scratch_.reset();
  }
  RawReply post(const std::string& body) {
    return request(server_->port(), "POST", "/objects", std::string("Bearer ") + kToken, body);
  }

  std::optional<kb_test::ScratchDir> scratch_;
  std::unique_ptr<KnowledgeBase> kb_;
  std::unique_ptr<KbServer> server_;
};

TEST_F(KbHardening, ATokenWithANulAppendedIsRefused) {
  const std::int64_t before = kb_->revision();
  const std::string bearer = std::string("Bearer ") + kToken;
  const std::string patch = R"({"attributes":{"position":"couch-table"}})";
  for (const std::string& forged :
       {bearer + std::string(1, '\0'), bearer + std::string("\0anything", 9),
        bearer.substr(0, bearer.size() - 1), bearer + "x"}) {
    const RawReply r = request(server_->port(), "PATCH", "/objects/g2", forged, patch);
    EXPECT_EQ(r.status, 401) << forged.size() << " bytes: " << r.head;
  }
  EXPECT_EQ(kb_->revision(), before);
  EXPECT_EQ(request(server_->port(), "PATCH", "/objects/g2", bearer, patch).status, 200);
}

TEST_F(KbHardening, InvalidUtf8IsABadRequestWithoutTheExceptionInAHeader) {
  const RawReply body = post(
      "{\"name\":\"c\xff"
      "9\",\"type\":\"cup\"}");
  EXPECT_EQ(body.status, 400) << body.head;
  EXPECT_NE(errorOf(body).find("not valid UTF-8 (byte 10)"), std::string::npos) << errorOf(body);
  EXPECT_EQ(body.head.find("EXCEPTION_WHAT"), std::string::npos) << body.head;
  // in the request target the bytes reach a message: still JSON, still not a 500
  const RawReply path = request(server_->port(), "GET", "/objects/c%FF%FE", "", "");
  EXPECT_EQ(path.status, 404) << path.head;
  EXPECT_EQ(path.head.find("EXCEPTION_WHAT"), std::string::npos) << path.head;
  EXPECT_TRUE(json::accept(path.body)) << path.body;
}

TEST_F(KbHardening, TrailingBytesAfterTheBodyAreRejected) {
  const std::string object = R"({"name":"c9","type":"cup"})";
  const RawReply nul = post(object + std::string("\0junk", 5));
  EXPECT_EQ(nul.status, 400);
  EXPECT_NE(errorOf(nul).find("NUL byte (byte 26)"), std::string::npos) << errorOf(nul);
  const RawReply junk = post(object + " {}");
  EXPECT_EQ(junk.status, 400);
  EXPECT_NE(errorOf(junk).find("malformed JSON"), std::string::npos) << errorOf(junk);
  EXPECT_FALSE(kb_->get("c9").has_value());
  EXPECT_EQ(post(object + " \n").status, 201);  // trailing whitespace is JSON
}

TEST_F(KbHardening, DuplicateKeysAreRejected) {
  const RawReply r = post(R"({"name":"c9","type":"cup","type":"glass"})");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(errorOf(r).find("duplicate key 'type'"), std::string::npos) << errorOf(r);
  const RawReply nested =
      post(R"({"name":"c9","type":"cup","properties":{"a":1,"b":{"a":2},"a":3}})");
  EXPECT_NE(errorOf(nested).find("duplicate key 'a'"), std::string::npos) << errorOf(nested);
  EXPECT_FALSE(kb_->get("c9").has_value());
}

TEST_F(KbHardening, AHugeObjectNameIsRejectedWithAShortMessage) {
  const std::string name = "c" + std::string(199999, 'x');
  const RawReply r = post(R"({"name":")" + name + R"(","type":"cup"})");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(errorOf(r).find("is longer than 128 characters"), std::string::npos) << errorOf(r);
  EXPECT_LT(r.body.size(), 400u);
  const std::string longest = "c" + std::string(kMaxKbNameLength - 1, 'x');
  EXPECT_EQ(post(R"({"name":")" + longest + R"(","type":"cup"})").status, 201);
}

TEST_F(KbHardening, DeepNestingIsRefusedAtTheFirstBracketTooDeep) {
  std::string deep;
  for (int i = 0; i < 50000; ++i) deep += "{\"a\":";
  const RawReply r = post(deep);
  EXPECT_EQ(r.status, 400);
  // the 33rd '{' is at byte 32 * 5: the scan stopped there, the parser never ran
  EXPECT_NE(errorOf(r).find("nested deeper than 32 levels (byte 160)"), std::string::npos)
      << errorOf(r);
}

TEST_F(KbHardening, BodiesOverOneMebibyteAre413) {
  const RawReply r = post(R"({"name":"c9","type":"cup","properties":{"blob":")" +
                          std::string(1100000, 'x') + R"("}})");
  EXPECT_EQ(r.status, 413) << r.head;
}

TEST_F(KbHardening, StopIsPromptAfterAFloodOfHalfSentRequests) {
  // 80 connections that sent half a request and went silent (more than the 32 workers), 40
  // malformed requests
  std::vector<int> silent;
  for (int i = 0; i < 80; ++i) {
    const int fd = connectTo(server_->port());
    ASSERT_GE(fd, 0);
    const std::string half = "POST /objects HTTP/1.1\r\nContent-Length: 1000\r\n\r\n{\"na";
    ::send(fd, half.data(), half.size(), MSG_NOSIGNAL);
    silent.push_back(fd);
  }
  for (int i = 0; i < 40; ++i) {
    const int fd = connectTo(server_->port());
    const std::string junk = "\x16\x03\x01 garbage \xff\xfe\r\n\r\n";
    ::send(fd, junk.data(), junk.size(), MSG_NOSIGNAL);
    ::close(fd);
  }
  const auto begin = std::chrono::steady_clock::now();
  server_->stop();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  // a silent client holds a worker for the read timeout (2 s) at most and at most 64 wait in the
  // queue: stop() takes a few read timeouts at most (measured 1.8 s; 10 s and more before)
  EXPECT_LT(seconds, 15.0);
  std::cout << "stop() after the flood: " << seconds << " s\n";
  for (const int fd : silent) ::close(fd);
}

TEST(KbWebSocketLimits, SilentConnectionsAreDroppedAndExtraOnesRefused) {
  WebSocketServer::Options options;
  options.max_connections = 2;
  options.handshake_timeout = std::chrono::milliseconds(300);
  WebSocketServer server(options);
  server.start();
  const int first = connectTo(server.port());
  const int second = connectTo(server.port());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const int third = connectTo(server.port());
  // the third is closed at once (no bytes, end of stream); the first two after the deadline
  EXPECT_EQ(readAll(third, std::chrono::seconds(2)), "");
  char byte = 0;
  EXPECT_EQ(::recv(third, &byte, 1, MSG_DONTWAIT), 0);
  for (const int fd : {first, second}) {
    EXPECT_EQ(readAll(fd, std::chrono::seconds(3)), "");  // until the server closes it
    EXPECT_EQ(::recv(fd, &byte, 1, MSG_DONTWAIT), 0);
  }
  for (const int fd : {first, second, third}) ::close(fd);
  // room again: a real client completes its handshake
  WebSocketClient client("127.0.0.1", server.port(), "/");
  EXPECT_FALSE(client.closed());
}

TEST(KbRequestJson, Utf8ValidatorAgreesWithTheStandardsExamples) {
  // RFC 3629 section 7 examples are valid; overlong, surrogate and out-of-range forms are not
  EXPECT_EQ(firstInvalidUtf8("A\xE2\x89\xA2\xCE\x91."), std::string_view::npos);
  EXPECT_EQ(firstInvalidUtf8("\xED\x95\x9C\xEA\xB5\xAD\xEC\x96\xB4"), std::string_view::npos);
  EXPECT_EQ(firstInvalidUtf8("\xEF\xBB\xBF\xE6\x97\xA5\xE6\x9C\xAC\xE8\xAA\x9E"),
            std::string_view::npos);
  EXPECT_EQ(firstInvalidUtf8("\xF0\xA3\x8E\xB4"), std::string_view::npos);
  EXPECT_EQ(firstInvalidUtf8("ab\xC0\xAF"), 2u);        // overlong '/'
  EXPECT_EQ(firstInvalidUtf8("\xE0\x80\xAF"), 0u);      // overlong, 3 bytes
  EXPECT_EQ(firstInvalidUtf8("x\xED\xA0\x80"), 1u);     // surrogate U+D800
  EXPECT_EQ(firstInvalidUtf8("\xF4\x90\x80\x80"), 0u);  // U+110000
  EXPECT_EQ(firstInvalidUtf8("abc\xE2\x82"), 3u);       // truncated
  EXPECT_EQ(firstInvalidUtf8("\x80"), 0u);              // lone continuation
}

}  // namespace
}  // namespace mobimo::assist
