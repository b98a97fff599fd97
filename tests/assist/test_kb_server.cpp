// The knowledge base server in-process: auth, error statuses, 20 concurrent read-modify-write
// clients with If-Match (no lost update), long polls, the PDDL export, and the WebSocket feed
// (every change, in order, compared with GET /changes) including ping/pong and close.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <future>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "kb_test_support.hpp"
#include "mobimo/assist/kb_server.hpp"
#include "mobimo/assist/kb_websocket.hpp"
#include "mobimo/assist/knowledge_base.hpp"
#include "ws_frames.hpp"

namespace mobimo::assist {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using kb_test::kDomainFile;
using kb_test::kS5File;
constexpr const char* kToken = "test-token-6";

class KbServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_.emplace("mobimo-kbs");
    dir_ = scratch_->path();
    kb_ = kb_test::openS5KnowledgeBase(dir_);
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

  httplib::Client client() const {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_read_timeout(20, 0);
    return c;
  }
  static httplib::Headers auth() { return {{"Authorization", std::string("Bearer ") + kToken}}; }

  std::optional<kb_test::ScratchDir> scratch_;
  fs::path dir_;
  std::unique_ptr<KnowledgeBase> kb_;
  std::unique_ptr<KbServer> server_;
};

TEST_F(KbServerTest, WritesNeedTheToken) {
  auto c = client();
  const std::int64_t before = kb_->revision();
  const std::string body = R"({"attributes":{"position":"couch-table"}})";
  const auto none = c.Patch("/objects/g2", body, "application/json");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401);
  EXPECT_NE(none->get_header_value("WWW-Authenticate").find("Bearer"), std::string::npos);
  const auto wrong =
      c.Patch("/objects/g2", {{"Authorization", "Bearer nope"}}, body, "application/json");
  EXPECT_EQ(wrong->status, 401);
  EXPECT_EQ(c.Delete("/objects/g2")->status, 401);
  EXPECT_EQ(c.Post("/objects", R"({"name":"c9","type":"cup"})", "application/json")->status, 401);
  EXPECT_EQ(c.Put("/objects/g2", R"({"type":"glass"})", "application/json")->status, 401);
  EXPECT_EQ(kb_->revision(), before);  // nothing was written
  EXPECT_EQ(kb_->get("g2")->facts[0], (KbFact{"position", {"g2", "shelf-right"}}));
  // reads need nothing; the authorized write goes through
  EXPECT_EQ(c.Get("/objects/g2")->status, 200);
  const auto ok = c.Patch("/objects/g2", auth(), body, "application/json");
  EXPECT_EQ(ok->status, 200);
  EXPECT_EQ(json::parse(ok->body)["revision"], before + 1);
}

TEST_F(KbServerTest, BadRequestsGetReasons) {
  auto c = client();
  const auto malformed =
      c.Post("/objects", auth(), R"({"name": "c9", "type": )", "application/json");
  EXPECT_EQ(malformed->status, 400);
  EXPECT_NE(json::parse(malformed->body)["error"].get<std::string>().find("malformed JSON"),
            std::string::npos);
  const auto type = c.Post("/objects", auth(), R"({"name":"c9","type":"mug"})", "application/json");
  EXPECT_EQ(type->status, 400);
  EXPECT_NE(json::parse(type->body)["error"].get<std::string>().find("unknown type 'mug'"),
            std::string::npos);
  const auto arity =
      c.Patch("/objects/g2", auth(), R"({"add":[["connected","g2"]]})", "application/json");
  EXPECT_EQ(arity->status, 400);
  EXPECT_EQ(c.Get("/objects/nothing")->status, 404);
  EXPECT_EQ(c.Delete("/objects/nothing", auth())->status, 404);
  EXPECT_EQ(c.Put("/objects/nothing", auth(), R"({"type":"cup"})", "application/json")->status,
            404);
  EXPECT_EQ(
      c.Post("/objects", auth(), R"({"name":"g2","type":"glass"})", "application/json")->status,
      409);
  const auto endpoint = c.Get("/nowhere");
  EXPECT_EQ(endpoint->status, 404);
  EXPECT_EQ(json::parse(endpoint->body)["status"], 404);
  EXPECT_EQ(c.Patch("/objects/g2",
                    {{"Authorization", std::string("Bearer ") + kToken}, {"If-Match", "abc"}}, "{}",
                    "application/json")
                ->status,
            400);
  EXPECT_EQ(c.Get("/changes?since=-1")->status, 400);
  EXPECT_EQ(c.Get("/problem.pddl?goal=(on-top%20g2%20friend)")->status, 400);
}

TEST_F(KbServerTest, TwentyConcurrentClientsLoseNoIncrement) {
  auto setup = client();
  ASSERT_EQ(setup
                .Post("/objects", auth(),
                      R"({"name":"counter-table","type":"table","attributes":{"in-room":"kitchen"},
                           "properties":{"count":0}})",
                      "application/json")
                ->status,
            201);
  constexpr int kClients = 20;
  constexpr int kIncrements = 10;
  std::atomic<int> conflicts{0};
  std::atomic<int> transport_errors{0};
  std::atomic<int> failures{0};
  std::mutex failure_mutex;
  std::string first_failure;
  const auto failed = [&](const std::string& what) {
    std::lock_guard lock(failure_mutex);
    if (first_failure.empty()) first_failure = what;
    ++failures;
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < kClients; ++t) {
    threads.emplace_back([&] {
      httplib::Client c("127.0.0.1", server_->port());
      c.set_read_timeout(20, 0);
      for (int i = 0; i < kIncrements; ++i) {
        for (int attempt = 0; attempt < 10000; ++attempt) {
          const auto got = c.Get("/objects/counter-table");
          // a transport error (the server closed an idle keep-alive connection under load) is
          // retried like a conflict: re-read, re-send; If-Match makes a repeated PUT harmless
          if (!got && transport_errors++ < 50) continue;
          if (!got || got->status != 200) {
            failed(got ? "GET status " + std::to_string(got->status) + ": " + got->body
                       : "GET error " + httplib::to_string(got.error()));
            return;
          }
          json object = json::parse(got->body);
          object["properties"]["count"] = object["properties"]["count"].get<int>() + 1;
          httplib::Headers headers = auth();
          headers.emplace("If-Match", got->get_header_value("ETag"));
          const auto put =
              c.Put("/objects/counter-table", headers, object.dump(), "application/json");
          if (!put && transport_errors++ < 50) continue;
          if (!put) {
            failed("PUT error " + httplib::to_string(put.error()));
            return;
          }
          if (put->status == 200) break;
          if (put->status != 409) {
            failed("PUT status " + std::to_string(put->status) + ": " + put->body);
            return;
          }
          ++conflicts;
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(failures.load(), 0) << first_failure;
  const json final_state = json::parse(setup.Get("/objects/counter-table")->body);
  EXPECT_EQ(final_state["properties"]["count"], kClients * kIncrements);
  // every increment is one update in the change log
  int updates = 0;
  for (const KbChange& c : kb_->changesSince(0, 100000)) {
    if (c.object == "counter-table" && c.op == KbChange::Op::Update) ++updates;
  }
  EXPECT_EQ(updates, kClients * kIncrements);
  std::cout << "[ info ] " << conflicts.load() << " conflicts (409) and " << transport_errors.load()
            << " transport errors were retried\n";
}

TEST_F(KbServerTest, LongPollReturnsTheNextChange) {
  const std::int64_t now = kb_->revision();
  auto waiter = std::async(std::launch::async, [&] {
    auto c = client();
    return c.Get("/changes?since=" + std::to_string(now) + "&wait=10");
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto c = client();
  ASSERT_EQ(c.Patch("/objects/g5", auth(), R"({"attributes":{"content":null}})", "application/json")
                ->status,
            200);
  const auto res = waiter.get();
  ASSERT_TRUE(res);
  const json body = json::parse(res->body);
  ASSERT_EQ(body["changes"].size(), 1u);
  EXPECT_EQ(body["changes"][0]["revision"], now + 1);
  EXPECT_EQ(body["changes"][0]["removed"], json::parse(R"([["content","g5","water"]])"));
  // without wait the call returns at once with nothing new
  const json empty = json::parse(c.Get("/changes?since=" + std::to_string(now + 1))->body);
  EXPECT_TRUE(empty["changes"].empty());
}

TEST_F(KbServerTest, ProblemExportParsesAndNamesTheGoal) {
  auto c = client();
  const auto res = c.Get("/problem.pddl?name=kb-s1&goal=" +
                         httplib::detail::encode_query_param("(= (in-room omnirob) garden)"));
  ASSERT_EQ(res->status, 200);
  const Problem p = parseProblem(res->body, kb_->domain(), "problem.pddl");
  EXPECT_EQ(p.name, "kb-s1");
  EXPECT_EQ(p.init.size(), kb_->toProblem().init.size());
  EXPECT_EQ(c.Get("/domain.pddl")->status, 404);  // started without the domain text
}

// Reads every message until `count` changes arrived.
std::vector<json> receiveChanges(WebSocketClient& ws, std::size_t count) {
  std::vector<json> changes;
  while (changes.size() < count) {
    const auto text = ws.receiveText(std::chrono::seconds(10));
    if (!text) break;
    json m = json::parse(*text);
    if (m["op"] != "hello") changes.push_back(std::move(m));
  }
  return changes;
}

TEST_F(KbServerTest, WebSocketSubscribersReceiveEveryChangeInOrder) {
  const std::int64_t start = kb_->revision();
  WebSocketClient live("127.0.0.1", server_->wsPort(), "/changes");
  const json hello = json::parse(live.receiveText(std::chrono::seconds(5)).value());
  EXPECT_EQ(hello["op"], "hello");
  EXPECT_EQ(hello["revision"], start);
  ASSERT_TRUE(live.ping("are you there", std::chrono::seconds(5)));

  // four writers in parallel, 25 moves each
  constexpr int kWriters = 4;
  constexpr int kMoves = 25;
  const char* places[] = {"dining-table", "couch-table", "shelf-left", "shelf-right"};
  std::vector<std::thread> writers;
  for (int w = 0; w < kWriters; ++w) {
    writers.emplace_back([&, w] {
      auto c = client();
      for (int i = 0; i < kMoves; ++i) {
        const json body = {{"attributes", {{"position", places[(w + i) % 4]}}}};
        // a transport error under load is retried; a repeated move is just one more change
        for (int attempt = 0; attempt < 5; ++attempt) {
          if (c.Patch("/objects/b" + std::to_string(w + 1), auth(), body.dump(),
                      "application/json")) {
            break;
          }
        }
      }
    });
  }
  // a late subscriber asks for the backlog since `start` and must see the same sequence
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  WebSocketClient late("127.0.0.1", server_->wsPort(), "/changes?since=" + std::to_string(start));
  for (auto& t : writers) t.join();
  const auto total = static_cast<std::size_t>(kb_->revision() - start);
  ASSERT_GE(total, static_cast<std::size_t>(kWriters * kMoves));

  const std::vector<json> seen = receiveChanges(live, total);
  const std::vector<json> seen_late = receiveChanges(late, total);
  ASSERT_EQ(seen.size(), total);
  ASSERT_EQ(seen_late.size(), total);
  auto c = client();
  const json log =
      json::parse(c.Get("/changes?since=" + std::to_string(start) + "&limit=1000")->body);
  ASSERT_EQ(log["changes"].size(), total);
  for (std::size_t i = 0; i < total; ++i) {
    EXPECT_EQ(seen[i]["revision"], start + static_cast<std::int64_t>(i) + 1);
    EXPECT_EQ(seen[i], log["changes"][i]);
    EXPECT_EQ(seen_late[i], log["changes"][i]);
  }
  // the last change of each bottle is its current state
  for (int w = 1; w <= kWriters; ++w) {
    const std::string name = "b" + std::to_string(w);
    json last;
    for (const json& m : seen) {
      if (m["object"] == name) last = m["state"];
    }
    EXPECT_EQ(last, json::parse(c.Get("/objects/" + name)->body)) << name;
  }
  late.close();
  live.close(1000);
  EXPECT_TRUE(live.closed());
  EXPECT_EQ(live.closeCode(), 1000);  // the server echoes the status code
}

using test::connectRaw;
using test::readAll;

TEST_F(KbServerTest, WebSocketRejectsBadHandshakesAndUnmaskedFrames) {
  // wrong version: 426 with the supported version
  int fd = connectRaw(server_->wsPort());
  const std::string bad_version =
      "GET /changes HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 8\r\n\r\n";
  ::send(fd, bad_version.data(), bad_version.size(), 0);
  std::string reply = readAll(fd, std::chrono::seconds(2));
  EXPECT_EQ(reply.rfind("HTTP/1.1 426", 0), 0u) << reply;
  EXPECT_NE(reply.find("Sec-WebSocket-Version: 13"), std::string::npos);
  ::close(fd);
  // plain HTTP on the WebSocket port
  fd = connectRaw(server_->wsPort());
  const std::string plain = "GET / HTTP/1.1\r\nHost: x\r\n\r\n";
  ::send(fd, plain.data(), plain.size(), 0);
  reply = readAll(fd, std::chrono::seconds(2));
  EXPECT_EQ(reply.rfind("HTTP/1.1 426", 0), 0u) << reply;
  ::close(fd);
  // the RFC's sample key gets the RFC's accept value; an unmasked frame gets close 1002
  fd = connectRaw(server_->wsPort());
  const std::string good =
      "GET /changes HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: keep-alive, "
      "Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
  ::send(fd, good.data(), good.size(), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const std::string unmasked = test::encodeWsFrame(test::WsOpcode::Text, "hi");
  ::send(fd, unmasked.data(), unmasked.size(), 0);
  reply = readAll(fd, std::chrono::seconds(2));
  EXPECT_NE(reply.find("Sec-WebSocket-Accept: s3pPLMBiTxaQ9kYGzzhZRbK+xOo="), std::string::npos);
  const std::size_t frames = reply.find("\r\n\r\n") + 4;
  std::string_view rest = std::string_view(reply).substr(frames);
  EXPECT_EQ(test::firstCloseCode(rest), 1002);
  ::close(fd);
  // a client for an unknown path is closed with 1008
  WebSocketClient wrong("127.0.0.1", server_->wsPort(), "/other");
  EXPECT_FALSE(wrong.receiveText(std::chrono::seconds(5)).has_value());
  EXPECT_EQ(wrong.closeCode(), 1008);
}

TEST_F(KbServerTest, StopClosesSubscribersWithGoingAway) {
  WebSocketClient ws("127.0.0.1", server_->wsPort(), "/changes");
  ASSERT_TRUE(ws.receiveText(std::chrono::seconds(5)).has_value());  // hello
  server_->stop();
  EXPECT_FALSE(ws.receiveText(std::chrono::seconds(5)).has_value());
  EXPECT_EQ(ws.closeCode(), 1001);
}

}  // namespace
}  // namespace mobimo::assist
