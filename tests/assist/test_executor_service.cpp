// The executor hosted by the knowledge base server: the routes with and without the token,
// malformed bodies, confirmations over HTTP, the event stream's sequence numbers for 50
// clients, and a replan after a client moved an object the task needs.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "executor_test_support.hpp"
#include "mobimo/assist/executor_service.hpp"
#include "mobimo/assist/kb_server.hpp"
#include "mobimo/assist/kb_websocket.hpp"

// after Eigen: <resolv.h> (through httplib) defines the macro _res, a parameter name in Eigen
#include <httplib.h>

namespace mobimo::assist {
namespace {

using executor_test::kbFacts;
using executor_test::kScenes;
using executor_test::worldFacts;
using kb_test::ScratchDir;
using nlohmann::json;

const std::string kToken = "s3cret";
const std::string kGoal = "(= (position c1) lab-table)";

struct Hosted {
  explicit Hosted(const std::filesystem::path& dir, double real_time_factor = 20.0,
                  bool auto_confirm = false) {
    Domain domain = loadDomain(kScenes / "domestic.pddl");
    const Problem problem = loadProblem(kScenes / "lab.pddl", domain);
    KnowledgeBaseOptions kb_options;
    kb_options.synchronous_full = false;
    kb = std::make_unique<KnowledgeBase>(std::move(domain), dir / "kb.sqlite", kb_options);
    kb->importProblem(problem);
    ExecutorServiceOptions o;
    o.household = executor_test::exactHousehold();
    o.household.real_time_factor = real_time_factor;
    o.auto_confirm = auto_confirm;
    service =
        std::make_unique<ExecutorService>(*kb, loadHouseholdLayout(kScenes / "lab.layout.json"), o);
    KbServerOptions so;
    so.token = kToken;
    so.extensions.push_back(service->extension());
    server = std::make_unique<KbServer>(*kb, so);
    server->start();
  }
  ~Hosted() {
    server.reset();  // first: it calls into the service
    service.reset();
  }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", server->port());
    c.set_read_timeout(10, 0);
    return c;
  }
  httplib::Result post(const std::string& path, const std::string& body,
                       const std::string& token = kToken) const {
    httplib::Headers headers;
    if (!token.empty()) headers.emplace("Authorization", "Bearer " + token);
    return client().Post(path.c_str(), headers, body, "application/json");
  }
  json status() const {
    auto r = client().Get("/executor");
    EXPECT_TRUE(r);
    return json::parse(r->body);
  }
  std::unique_ptr<KnowledgeBase> kb;
  std::unique_ptr<ExecutorService> service;
  std::unique_ptr<KbServer> server;
};

TEST(ExecutorServiceTest, WithoutTheTokenNothingChangesAndMalformedRequestsGet400) {
  ScratchDir dir("executor-service");
  Hosted h(dir.path());
  const auto revision = h.kb->revision();
  const auto facts = kbFacts(*h.kb);
  for (const char* path : {"/goal", "/confirm", "/interrupt", "/resume", "/pause", "/cancel"}) {
    auto none = h.post(path, R"j({"goal": "(= (position c1) lab-table)"})j", "");
    ASSERT_TRUE(none) << path;
    EXPECT_EQ(none->status, 401) << path;
    auto wrong = h.post(path, R"j({"goal": "(= (position c1) lab-table)"})j", "guess");
    EXPECT_EQ(wrong->status, 401) << path;
  }
  EXPECT_FALSE(h.status()["running"].get<bool>());
  EXPECT_EQ(h.kb->revision(), revision);
  EXPECT_EQ(kbFacts(*h.kb), facts);

  const auto reason = [](const httplib::Result& r) {
    return json::parse(r->body)["error"].get<std::string>();
  };
  auto bad = h.post("/goal", R"j({"goal": )j");
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(reason(bad).find("malformed JSON"), std::string::npos);
  bad = h.post("/goal", R"j({"gaol": "(and)"})j");
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(reason(bad).find("unknown member 'gaol'"), std::string::npos);
  bad = h.post("/goal", R"j({"goal": "(= (position c9) lab-table)"})j");
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(reason(bad).find("bad goal"), std::string::npos);
  bad = h.post("/goal", R"j(["(and)"])j");
  EXPECT_EQ(bad->status, 400);
  bad = h.post("/confirm", R"j({"accept": "yes"})j");
  EXPECT_EQ(bad->status, 400);
  bad = h.post("/interrupt", R"j({"now": true})j");
  EXPECT_EQ(bad->status, 400);
  // well-formed, but nothing to act on
  EXPECT_EQ(h.post("/confirm", "{}")->status, 409);
  EXPECT_EQ(h.post("/interrupt", "{}")->status, 409);
  EXPECT_FALSE(h.status()["running"].get<bool>());
  EXPECT_EQ(h.kb->revision(), revision);
}

// Waits until the executor asks; returns the action (empty when the task ended).
std::string waitForQuestion(const Hosted& h) {
  for (int i = 0; i < 2000; ++i) {
    const json s = h.status();
    if (!s["waiting_for_confirmation"].is_null()) return s["waiting_for_confirmation"];
    if (!s["running"].get<bool>()) return "";
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return "";
}

TEST(ExecutorServiceTest, EveryActionWaitsForItsConfirmationOverHttp) {
  ScratchDir dir("executor-service");
  Hosted h(dir.path());
  WebSocketClient events("127.0.0.1", h.server->wsPort(), "/events");
  const json hello = json::parse(*events.receiveText(std::chrono::seconds(5)));
  EXPECT_EQ(hello["op"], "hello");
  auto accepted = h.post("/goal", json{{"goal", kGoal}}.dump());
  ASSERT_EQ(accepted->status, 202) << accepted->body;
  EXPECT_EQ(h.post("/goal", json{{"goal", kGoal}}.dump())->status, 409);  // one task at a time
  std::vector<std::string> confirmed;
  for (;;) {
    const std::string action = waitForQuestion(h);
    if (action.empty()) break;
    // nothing moves while the question is open
    const auto calls_before = h.service->household().now();
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    EXPECT_EQ(h.service->household().now(), calls_before);
    // a confirmation for another action is refused
    EXPECT_EQ(h.post("/confirm", json{{"action", "(drop omnirob c2 lab-table)"}}.dump())->status,
              409);
    auto ok = h.post("/confirm", json{{"accept", true}, {"action", action}}.dump());
    ASSERT_EQ(ok->status, 200) << ok->body;
    confirmed.push_back(action);
  }
  ASSERT_TRUE(h.service->waitIdle(std::chrono::seconds(20)));
  const auto report = h.service->lastReport();
  ASSERT_TRUE(report);
  EXPECT_EQ(report->status, ExecutionStatus::kSucceeded) << report->message;
  std::vector<std::string> executed;
  for (const ActionRecord& a : report->actions) executed.push_back(a.action.text());
  EXPECT_EQ(executed, confirmed);
  EXPECT_EQ(kbFacts(*h.kb), worldFacts(h.service->household()));

  // the event stream: consecutive sequence numbers, each action's events in order
  std::uint64_t last = hello["seq"].get<std::uint64_t>();
  std::vector<std::string> types;
  for (;;) {
    const auto text = events.receiveText(std::chrono::milliseconds(500));
    ASSERT_TRUE(text);
    const json e = json::parse(*text);
    EXPECT_EQ(e["seq"].get<std::uint64_t>(), last + 1);
    last = e["seq"].get<std::uint64_t>();
    if (e["type"] != "pose") types.push_back(e["type"]);
    if (e["type"] == "finished") break;
  }
  EXPECT_EQ(types.front(), "planned");
  EXPECT_EQ(std::count(types.begin(), types.end(), "waiting_for_confirmation"), 4);
  EXPECT_EQ(std::count(types.begin(), types.end(), "action_succeeded"), 4);
  EXPECT_GT(std::count(types.begin(), types.end(), "progress"), 4 * 10);
}

TEST(ExecutorServiceTest, InterruptResumeAndCancelOverHttp) {
  ScratchDir dir("executor-service");
  Hosted h(dir.path(), 20.0, /*auto_confirm=*/true);
  ASSERT_EQ(h.post("/goal", json{{"goal", kGoal}}.dump())->status, 202);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // 8 s simulated: driving
  ASSERT_EQ(h.post("/interrupt", "{}")->status, 200);
  for (int i = 0; i < 200 && !h.status()["paused"].get<bool>(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const double t = h.service->household().now();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(h.service->household().now(), t);  // held
  EXPECT_EQ(h.service->household().baseSpeed(), 0.0);
  EXPECT_EQ(kbFacts(*h.kb), worldFacts(h.service->household()));
  ASSERT_EQ(h.post("/resume", "{}")->status, 200);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_GT(h.service->household().now(), t);  // going again
  ASSERT_EQ(h.post("/cancel", "{}")->status, 200);
  ASSERT_TRUE(h.service->waitIdle(std::chrono::seconds(10)));
  EXPECT_EQ(h.service->lastReport()->status, ExecutionStatus::kCancelled);
  EXPECT_EQ(h.service->household().baseSpeed(), 0.0);
  EXPECT_EQ(kbFacts(*h.kb), worldFacts(h.service->household()));
}

TEST(ExecutorServiceTest, AClientMovingTheCupMakesTheExecutorReplan) {
  ScratchDir dir("executor-service");
  Hosted h(dir.path(), 20.0, /*auto_confirm=*/true);
  ASSERT_EQ(h.post("/goal", json{{"goal", kGoal}}.dump())->status, 202);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // approaching shelf-left
  httplib::Headers auth = {{"Authorization", "Bearer " + kToken}};
  auto moved = h.client().Patch(
      "/objects/c1", auth, R"j({"attributes": {"position": "shelf-right"}})j", "application/json");
  ASSERT_EQ(moved->status, 200) << moved->body;
  ASSERT_TRUE(h.service->waitIdle(std::chrono::seconds(20)));
  const auto report = h.service->lastReport();
  EXPECT_EQ(report->status, ExecutionStatus::kSucceeded) << report->message;
  EXPECT_EQ(report->replans, 1);
  ASSERT_EQ(report->replan_latency_ms.size(), 1u);
  // the world followed what the client reported, and the cup is on the table in both
  EXPECT_EQ(kbFacts(*h.kb), worldFacts(h.service->household()));
  EXPECT_EQ(worldFacts(h.service->household()).count(KbFact{"position", {"c1", "lab-table"}}), 1u);
}

// 50 clients watch a whole task with poses at 20 Hz: every client gets every event, in order,
// without a gap.
TEST(ExecutorServiceTest, FiftyClientsLoseNoEvent) {
  ScratchDir dir("executor-service");
  Hosted h(dir.path(), 40.0, /*auto_confirm=*/true);
  std::vector<std::unique_ptr<WebSocketClient>> clients;
  std::vector<std::uint64_t> last;
  for (int i = 0; i < 50; ++i) {
    clients.push_back(
        std::make_unique<WebSocketClient>("127.0.0.1", h.server->wsPort(), "/events"));
    const json hello = json::parse(*clients.back()->receiveText(std::chrono::seconds(5)));
    last.push_back(hello["seq"].get<std::uint64_t>());
  }
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(h.post("/goal", json{{"goal", kGoal}}.dump())->status, 202);
  ASSERT_TRUE(h.service->waitIdle(std::chrono::seconds(30)));
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::uint64_t final_seq = h.status()["seq"].get<std::uint64_t>();
  for (std::size_t c = 0; c < clients.size(); ++c) {
    int poses = 0;
    bool finished = false;
    while (last[c] < final_seq) {
      const auto text = clients[c]->receiveText(std::chrono::seconds(2));
      ASSERT_TRUE(text) << "client " << c << " stopped at " << last[c];
      const json e = json::parse(*text);
      ASSERT_EQ(e["seq"].get<std::uint64_t>(), last[c] + 1) << "client " << c;
      last[c] = e["seq"].get<std::uint64_t>();
      poses += e["type"] == "pose" ? 1 : 0;
      finished = finished || e["type"] == "finished";
    }
    EXPECT_TRUE(finished) << "client " << c;
    EXPECT_GE(poses, static_cast<int>(10.0 * wall_s) - 2) << "client " << c;  // >= 10 Hz
  }
}

}  // namespace
}  // namespace mobimo::assist
