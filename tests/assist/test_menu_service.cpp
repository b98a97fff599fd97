// The goal menu served from the knowledge base: every KB change (move, add, remove, recolour, a
// type change) reaches the menu, which then equals a menu built from scratch on the KB's exported
// problem (the independent truth: a rebuild instead of the incremental path); changes arriving
// out of order are held until the gap closes. Over HTTP: a study-like command sequence (S1, "move
// the robot to the garden") ends in a fully specified goal whose plan the validator accepts on
// the KB's state with the study goal; unknown commands give 400, missing tokens 401.
#include <gtest/gtest.h>
#include <httplib.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "kb_test_support.hpp"
#include "mobimo/assist/kb_server.hpp"
#include "mobimo/assist/knowledge_base.hpp"
#include "mobimo/assist/menu_service.hpp"
#include "mobimo/assist/plan_validator.hpp"

namespace mobimo::assist {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using kb_test::kDomainFile;
using kb_test::kS5File;
constexpr const char* kToken = "menu-token";

class MenuServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_.emplace("mobimo-menu");
    dir_ = scratch_->path();
    kb_ = kb_test::openS5KnowledgeBase(dir_);
  }
  void TearDown() override {
    kb_.reset();
    scratch_.reset();
  }
  // what a GUI shows, without the bookkeeping members and the cursor (a GUI back at the root
  // keeps the cursor on the entry it left; a fresh menu starts at 0)
  static json rootOf(json view) {
    for (const char* key :
         {"kb_revision", "generation", "last_change", "stale", "applied", "plan", "cursor"})
      view.erase(key);
    return view;
  }
  // a menu built from scratch on the KB's exported problem
  std::unique_ptr<MenuService> fresh() const {
    const KbSnapshot s = snapshotOf(*kb_);
    return std::make_unique<MenuService>(kb_->domain(), s.problem, s.revision);
  }
  // the same feasible goals as a rebuild, and at the root (or inside a schema: after the same
  // choice) the same entries
  void expectSameAsFresh(MenuService& service, const std::string& what) const {
    const auto truth = fresh();
    EXPECT_EQ(service.revision(), kb_->revision()) << what;
    EXPECT_EQ(service.candidates(), truth->candidates()) << what;
    const json view = service.view();
    if (!view["path"].empty()) {
      const json root = truth->view();
      int k = 0;
      while (k < static_cast<int>(root["entries"].size()) &&
             root["entries"][static_cast<std::size_t>(k)]["label"] != view["path"][0])
        ++k;
      ASSERT_LT(k, static_cast<int>(root["entries"].size())) << what;
      for (int m = 0; m < k; ++m) truth->command("down");
      truth->command("select");
    }
    EXPECT_EQ(rootOf(view), rootOf(truth->view())) << what;
  }

  std::optional<kb_test::ScratchDir> scratch_;
  fs::path dir_;
  std::unique_ptr<KnowledgeBase> kb_;
};

KbPatch setAttribute(const std::string& fluent, const std::optional<std::string>& value) {
  KbPatch p;
  p.attributes.emplace_back(fluent, value);
  return p;
}

TEST_F(MenuServiceTest, KbChangesGiveTheMenuOfARebuildFromScratch) {
  const KbSnapshot start = snapshotOf(*kb_);
  EXPECT_EQ(start.revision, kb_->revision());
  MenuService service(kb_->domain(), start.problem, start.revision);
  std::vector<MenuChangeResult> results;
  kb_->setChangeListener([&](const KbChange& c) { results.push_back(service.applyKbChange(c)); });
  expectSameAsFresh(service, "start");
  const json before = service.candidates();
  // a GUI inside the "give" refinement while the world changes
  json v = service.view();
  int give = -1;
  for (std::size_t k = 0; k < v["entries"].size(); ++k) {
    if (v["entries"][k]["label"] == "give") give = static_cast<int>(k);
  }
  ASSERT_GE(give, 0) << v.dump();
  for (int k = 0; k < give; ++k) service.command("down");
  EXPECT_TRUE(service.command("select")["applied"].get<bool>());

  struct Step {
    std::string what;
    std::function<void()> write;
  };
  const std::vector<Step> steps = {
      {"move g2 to the couch table",
       [&] { kb_->patch("g2", setAttribute("position", "couch-table")); }},
      {"the balloon glass g5 emptied",
       [&] { kb_->patch("g5", setAttribute("content", std::nullopt)); }},
      {"vase v2 (holding rose r1) removed", [&] { kb_->remove("v2"); }},
      {"a new balloon glass in the bathroom",
       [&] {
         kb_->add({"g9",
                   "glass",
                   {{"position", {"g9", "bathroom-shelf"}}, {"shape", {"g9", "balloon"}}},
                   json::object()});
       }},
      {"a pose only (no fact)",
       [&] {
         KbPatch p;
         p.properties = {{"pose", {1.0, 2.0, 0.0}}};
         kb_->patch("g9", p);
       }},
      {"the robot goes to the garden",
       [&] { kb_->patch("omnirob", setAttribute("in-room", "garden")); }},
      {"c2 becomes a glass (PUT with another type)",
       [&] {
         kb_->replace({"c2",
                       "glass",
                       {{"position", {"c2", "couch-table"}}, {"shape", {"c2", "cylinder"}}},
                       json::object()});
       }},
  };
  for (const Step& step : steps) {
    results.clear();
    step.write();
    ASSERT_EQ(results.size(), 1u) << step.what;
    const MenuChangeResult& r = results.front();
    std::cout << step.what << ": applied " << r.applied << ", references invalidated "
              << r.references_invalidated << ", root entries rebuilt " << r.root_entries_rebuilt
              << ", schemas changed " << r.schemas_changed.size() << ", " << r.ms
              << " ms (assistant " << r.assistant_ms << " ms CPU)\n";
    if (service.stale()) {
      // the type change: the assistant cannot retype an object, the service says so
      EXPECT_NE(step.what.find("another type"), std::string::npos) << step.what;
      EXPECT_NE(service.view()["stale_reason"].get<std::string>().find("c2"), std::string::npos);
      const KbSnapshot s = snapshotOf(*kb_);
      service.resync(s.problem, s.revision);
    } else {
      EXPECT_EQ(r.applied, step.what.find("pose") == std::string::npos) << step.what;
    }
    expectSameAsFresh(service, step.what);
    // the GUI leaves whatever level it is on: the root equals the rebuilt root
    while (service.command("back")["applied"].get<bool>()) {
    }
    EXPECT_EQ(rootOf(service.view()), rootOf(fresh()->view())) << step.what;
  }
  EXPECT_NE(service.candidates(), before);  // the changes did change the feasible goals
  // removed objects never appear again
  EXPECT_EQ(service.candidates().dump().find("v2"), std::string::npos);
  kb_->setChangeListener(nullptr);
}

TEST_F(MenuServiceTest, ChangesOutOfOrderAreHeldUntilTheGapCloses) {
  const KbSnapshot start = snapshotOf(*kb_);
  MenuService service(kb_->domain(), start.problem, start.revision);
  kb_->patch("g2", setAttribute("position", "couch-table"));
  kb_->remove("v3");
  kb_->patch("r2", setAttribute("position", "v1"));
  const auto changes = kb_->changesSince(start.revision);
  ASSERT_EQ(changes.size(), 3u);
  // the JSON form (GET /changes, WebSocket), last first
  const MenuChangeResult r3 = service.applyKbChange(toJson(kb_->domain(), changes[2]));
  EXPECT_FALSE(r3.applied);
  EXPECT_EQ(service.revision(), start.revision);
  const MenuChangeResult r2 = service.applyKbChange(toJson(kb_->domain(), changes[1]));
  EXPECT_FALSE(r2.applied);
  const MenuChangeResult r1 = service.applyKbChange(toJson(kb_->domain(), changes[0]));
  EXPECT_TRUE(r1.applied);
  EXPECT_EQ(r1.changes_applied, 3);
  EXPECT_EQ(service.revision(), kb_->revision());
  // a duplicate is ignored
  EXPECT_FALSE(service.applyKbChange(changes[1]).applied);
  expectSameAsFresh(service, "after the replay");

  // a resync applies the held changes after its snapshot: the service misses N, holds N + 1 and
  // N + 2, and is resynced on a snapshot at N
  kb_->patch("g4", setAttribute("position", "dining-table"));  // N, never given to the service
  const KbSnapshot at = snapshotOf(*kb_);
  kb_->patch("g4", setAttribute("content", std::nullopt));
  kb_->remove("c1");
  const auto later = kb_->changesSince(at.revision);
  ASSERT_EQ(later.size(), 2u);
  EXPECT_FALSE(service.applyKbChange(later[0]).applied);
  EXPECT_FALSE(service.applyKbChange(later[1]).applied);
  EXPECT_EQ(service.revision(), at.revision - 1);
  service.resync(at.problem, at.revision);
  expectSameAsFresh(service, "after a resync with a held change");
}

TEST_F(MenuServiceTest, UnknownCommandsAreRejected) {
  const KbSnapshot start = snapshotOf(*kb_);
  MenuService service(kb_->domain(), start.problem, start.revision);
  EXPECT_THROW(service.command("jump"), std::invalid_argument);
  EXPECT_FALSE(service.command("rest")["applied"].get<bool>());
  EXPECT_FALSE(service.command("back")["applied"].get<bool>());  // at the root
}

// the candidate achieves S1 ("the robot is in the garden")
bool robotToGarden(const GoalAssistant& a, const GoalCandidate& c) {
  const Problem& p = a.problem();
  for (const GroundAtom& g : a.goalAtoms(c)) {
    if (a.domain().predicates[static_cast<std::size_t>(g.predicate)].name == "in-room" &&
        p.objects[static_cast<std::size_t>(g.args[0])].name == "omnirob" &&
        p.objects[static_cast<std::size_t>(g.args[1])].name == "garden")
      return true;
  }
  return false;
}

TEST_F(MenuServiceTest, HttpStudySequenceEndsInAValidatedPlan) {
  KbServerOptions options;
  options.token = kToken;
  options.ws_port = -1;
  options.menu = true;
  KbServer server(*kb_, options);
  ASSERT_NE(server.menu(), nullptr) << server.menuError();
  server.start();
  httplib::Client c("127.0.0.1", server.port());
  c.set_read_timeout(20, 0);
  const httplib::Headers auth = {{"Authorization", std::string("Bearer ") + kToken}};
  const auto post = [&](const std::string& body, const httplib::Headers& headers) {
    return c.Post("/menu/command", headers, body, "application/json");
  };

  const auto root = c.Get("/menu");
  ASSERT_TRUE(root);
  ASSERT_EQ(root->status, 200) << root->body;
  const json root_view = json::parse(root->body);
  EXPECT_EQ(root_view["kb_revision"], kb_->revision());
  EXPECT_FALSE(root_view["fully_specified"].get<bool>());

  // the route a user of the menu takes, from a separate assistant on the exported problem
  const Problem exported = kb_->toProblem();
  GoalAssistant assistant(kb_->domain(), exported);
  GoalMenu local(assistant);
  EXPECT_EQ(rootOf(root_view), rootOf(local.view()));
  const auto route =
      local.shortestCommands([&](const GoalCandidate& g) { return robotToGarden(assistant, g); });
  ASSERT_FALSE(route.empty());

  // writes of the menu need the token; an unknown command changes nothing
  EXPECT_EQ(post(R"({"command":"select"})", {})->status, 401);
  EXPECT_EQ(post(R"({"command":"select"})", {{"Authorization", "Bearer nope"}})->status, 401);
  const auto jump = post(R"({"command":"jump"})", auth);
  EXPECT_EQ(jump->status, 400);
  EXPECT_NE(jump->body.find("jump"), std::string::npos);
  EXPECT_EQ(post(R"({"verb":"select"})", auth)->status, 400);
  EXPECT_EQ(post("not json", auth)->status, 400);
  EXPECT_EQ(rootOf(json::parse(c.Get("/menu")->body)), rootOf(root_view));

  const char* names[] = {"up", "down", "select", "back", "rest"};
  json view;
  for (const MenuCommand m : route) {
    const auto r = post(json{{"command", names[static_cast<int>(m)]}}.dump(), auth);
    ASSERT_EQ(r->status, 200) << r->body;
    view = json::parse(r->body);
    EXPECT_TRUE(view["applied"].get<bool>());
    local.command(m);
    EXPECT_EQ(view["entries"], local.view()["entries"]);
    EXPECT_EQ(view["path"], local.view()["path"]);
  }
  ASSERT_TRUE(view["fully_specified"].get<bool>()) << view.dump(2);
  ASSERT_FALSE(view["result"].empty());
  ASSERT_TRUE(view.contains("plan")) << view.dump(2);
  EXPECT_EQ(view["plan"]["status"], "solved");
  // the plan reaches the study goal on the KB's state (plan validator, lifted semantics)
  std::string plan_text;
  for (const auto& step : view["plan"]["steps"]) plan_text += step.get<std::string>() + "\n";
  const Problem s1 =
      parseProblem(kb_->toPddl("s1", "(= (in-room omnirob) garden)"), kb_->domain(), "s1");
  const ValidationResult valid = validatePlan(kb_->domain(), s1, parsePlan(plan_text));
  EXPECT_TRUE(valid.valid) << valid.reason << "\n" << plan_text;
  EXPECT_EQ(json::parse(c.Get("/menu")->body)["plan"], view["plan"]);  // cached

  // a write through the API reaches the menu before its reply: the goal holds now, so "move to
  // the garden" is no longer offered
  const auto moved = c.Patch("/objects/omnirob", auth, R"({"attributes":{"in-room":"garden"}})",
                             "application/json");
  ASSERT_EQ(moved->status, 200) << moved->body;
  const json after = json::parse(c.Get("/menu")->body);
  EXPECT_EQ(after["kb_revision"], kb_->revision());
  EXPECT_EQ(after["last_change"]["object"], "omnirob");
  EXPECT_FALSE(after["fully_specified"].get<bool>()) << after.dump(2);
  const json candidates = json::parse(c.Get("/menu/candidates")->body);
  EXPECT_EQ(candidates["candidates"], fresh()->candidates());
  EXPECT_EQ(rootOf(after), rootOf(fresh()->view()));
  EXPECT_EQ(candidates["candidates"].dump().find("garden)"), std::string::npos)
      << candidates.dump();

  // a PUT that retypes an object leaves the menu stale; the next menu request rebuilds it
  const auto retyped =
      c.Put("/objects/c2", auth,
            R"({"type":"glass","attributes":{"position":"couch-table","shape":"cylinder"}})",
            "application/json");
  ASSERT_EQ(retyped->status, 200) << retyped->body;
  EXPECT_TRUE(server.menu()->stale());
  const json rebuilt = json::parse(c.Get("/menu")->body);
  EXPECT_FALSE(rebuilt["stale"].get<bool>());
  EXPECT_EQ(rebuilt["kb_revision"], kb_->revision());
  EXPECT_EQ(rootOf(rebuilt), rootOf(fresh()->view()));
  EXPECT_EQ(server.menu()->candidates(), fresh()->candidates());
  server.stop();
}

// Writers through HTTP and a GUI sending commands at the same time: the menu ends at the last
// revision with the feasible goals of a rebuild.
TEST_F(MenuServiceTest, ConcurrentWritesAndCommandsEndConsistent) {
  KbServerOptions options;
  options.token = kToken;
  options.ws_port = -1;
  options.menu = true;
  KbServer server(*kb_, options);
  ASSERT_NE(server.menu(), nullptr) << server.menuError();
  server.start();
  const httplib::Headers auth = {{"Authorization", std::string("Bearer ") + kToken}};
  const std::vector<std::string> movers = {"g1", "g2", "b1", "c3"};
  const std::vector<std::string> places = {"couch-table", "dining-table", "shelf-left",
                                           "bathroom-shelf"};
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (std::size_t w = 0; w < movers.size(); ++w) {
    threads.emplace_back([&, w] {
      httplib::Client c("127.0.0.1", server.port());
      c.set_read_timeout(20, 0);
      for (int i = 0; i < 10; ++i) {
        const std::string body =
            json{{"attributes", {{"position", places[(w + static_cast<std::size_t>(i)) % 4]}}}}
                .dump();
        const auto r = c.Patch("/objects/" + movers[w], auth, body, "application/json");
        if (!r || r->status != 200) ++failures;
      }
    });
  }
  threads.emplace_back([&] {
    httplib::Client c("127.0.0.1", server.port());
    c.set_read_timeout(20, 0);
    const char* commands[] = {"down", "select", "down", "select", "back", "back", "up"};
    for (int i = 0; i < 40; ++i) {
      const auto r = c.Post("/menu/command", auth, json{{"command", commands[i % 7]}}.dump(),
                            "application/json");
      if (!r || r->status != 200) ++failures;
    }
  });
  for (auto& t : threads) t.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(server.menu()->revision(), kb_->revision());
  EXPECT_EQ(server.menu()->candidates(), fresh()->candidates());
  server.stop();
}

TEST_F(MenuServiceTest, ServerWithoutTheMenuAnswers404) {
  KbServerOptions options;
  options.token = kToken;
  options.ws_port = -1;
  KbServer server(*kb_, options);
  server.start();
  httplib::Client c("127.0.0.1", server.port());
  const auto r = c.Get("/menu");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 404);
  EXPECT_NE(r->body.find("--menu"), std::string::npos);
  server.stop();
}

}  // namespace
}  // namespace mobimo::assist
