// KnowledgeBase: validation against the domestic domain, what lands in SQLite (read back with a
// second connection), revisions, reopening, and the PDDL export read back by the parser and
// planned on.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <set>
#include <string>

#include "kb_test_support.hpp"
#include "mobimo/assist/knowledge_base.hpp"
#include "mobimo/assist/pddl.hpp"
#include "mobimo/assist/plan_validator.hpp"
#include "mobimo/assist/task_search.hpp"

namespace mobimo::assist {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using kb_test::kDomainFile;
using kb_test::kS5File;

// A fresh database path per test, removed afterwards.
class KnowledgeBaseTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = loadDomain(kDomainFile);
    scratch_.emplace("mobimo-kb");
    dir_ = scratch_->path();
    db_ = dir_ / "kb.sqlite";
  }
  void TearDown() override { scratch_.reset(); }

  // Rows of a query on a second, independent connection.
  std::vector<std::vector<std::string>> rows(const std::string& sql) const {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open_v2(db_.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK)
        << sqlite3_errmsg(db);
    std::vector<std::vector<std::string>> result;
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      std::vector<std::string> row;
      for (int c = 0; c < sqlite3_column_count(stmt); ++c) {
        const auto* text = sqlite3_column_text(stmt, c);
        row.emplace_back(text != nullptr ? reinterpret_cast<const char*>(text) : "");
      }
      result.push_back(std::move(row));
    }
    sqlite3_finalize(stmt);
    sqlite3_close(db);
    return result;
  }

  static KbObjectSpec cup(const std::string& name, const std::string& on,
                          const std::string& color) {
    return {name, "cup", {{"position", {name, on}}, {"color", {name, color}}}, json::object()};
  }

  static int statusOf(const std::function<void()>& fn) {
    try {
      fn();
    } catch (const KbError& e) {
      return e.status();
    }
    return 200;
  }

  static std::string messageOf(const std::function<void()>& fn) {
    try {
      fn();
    } catch (const KbError& e) {
      return e.what();
    }
    return "";
  }

  Domain domain_;
  std::optional<kb_test::ScratchDir> scratch_;
  fs::path dir_;
  fs::path db_;
};

TEST_F(KnowledgeBaseTest, WritesLandInSqliteWithRevisions) {
  KnowledgeBase kb(domain_, db_);
  EXPECT_EQ(kb.revision(), 0);
  KbObjectSpec table{
      "t1", "table", {{"in-room", {"t1", "kitchen"}}}, json{{"pose", {1.0, 2.0, 0.5}}}};
  const KbChange a = kb.add(table);
  const KbChange b = kb.add(cup("c1", "t1", "red"));
  EXPECT_EQ(a.revision, 1);
  EXPECT_EQ(b.revision, 2);
  EXPECT_EQ(kb.revision(), 2);

  // journal mode and tables as a second connection sees them
  EXPECT_EQ(rows("PRAGMA journal_mode")[0][0], "wal");
  const auto objects =
      rows("SELECT name, type, constant, revision, properties FROM objects ORDER BY name");
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(objects[0], (std::vector<std::string>{"c1", "cup", "0", "2", "{}"}));
  EXPECT_EQ(objects[1][0], "t1");
  EXPECT_EQ(json::parse(objects[1][4]), json({{"pose", {1.0, 2.0, 0.5}}}));
  const auto facts = rows("SELECT subject, predicate, args FROM facts ORDER BY subject, predicate");
  ASSERT_EQ(facts.size(), 3u);
  EXPECT_EQ(facts[0], (std::vector<std::string>{"c1", "color", R"(["c1","red"])"}));
  EXPECT_EQ(facts[1], (std::vector<std::string>{"c1", "position", R"(["c1","t1"])"}));
  EXPECT_EQ(facts[2], (std::vector<std::string>{"t1", "in-room", R"(["t1","kitchen"])"}));
  const auto changes = rows("SELECT revision, change FROM changes ORDER BY revision");
  ASSERT_EQ(changes.size(), 2u);
  const json second = json::parse(changes[1][1]);
  EXPECT_EQ(second["op"], "add");
  EXPECT_EQ(second["object"], "c1");
  EXPECT_EQ(second["added"], json::parse(R"([["color","c1","red"],["position","c1","t1"]])"));
  EXPECT_EQ(second["objects"], json::parse(R"(["c1","red","t1"])"));
  EXPECT_EQ(second["predicates"], json::parse(R"(["color","position"])"));

  // a patch moves the cup: one change, the fluent's old value removed
  KbPatch move;
  move.attributes.emplace_back("position", "omnirob");
  const KbChange c = kb.patch("c1", move);
  EXPECT_EQ(c.revision, 3);
  EXPECT_EQ(c.added, (std::vector<KbFact>{{"position", {"c1", "omnirob"}}}));
  EXPECT_EQ(c.removed, (std::vector<KbFact>{{"position", {"c1", "t1"}}}));
  EXPECT_EQ(rows("SELECT args FROM facts WHERE subject='c1' AND predicate='position'")[0][0],
            R"(["c1","omnirob"])");
  EXPECT_EQ(kb.get("c1")->revision, 3);
  EXPECT_EQ(kb.get("t1")->revision, 1);
}

TEST_F(KnowledgeBaseTest, ValidatesAgainstTheDomain) {
  KnowledgeBase kb(domain_, db_);
  kb.add({"t1", "table", {}, json::object()});
  const auto add = [&](KbObjectSpec s) { return [&kb, s] { kb.add(s); }; };
  EXPECT_EQ(statusOf(add({"x", "spaceship", {}, json::object()})), 400);
  EXPECT_NE(messageOf(add({"x", "spaceship", {}, json::object()})).find("unknown type 'spaceship'"),
            std::string::npos);
  EXPECT_NE(messageOf(add({"x", "cup", {{"on-top", {"x", "t1"}}}, json::object()}))
                .find("unknown predicate 'on-top'"),
            std::string::npos);
  EXPECT_NE(messageOf(add({"x", "cup", {{"position", {"x"}}}, json::object()})).find("takes 2"),
            std::string::npos);
  // a room is not a holder
  EXPECT_NE(messageOf(add(cup("x", "kitchen", "red"))).find("'kitchen' is a room, not a holder"),
            std::string::npos);
  EXPECT_NE(messageOf(add(cup("x", "nowhere", "red"))).find("unknown object 'nowhere'"),
            std::string::npos);
  EXPECT_NE(messageOf(add({"x", "cup", {{"position", {"t1", "t1"}}}, json::object()}))
                .find("first argument must be the object 'x'"),
            std::string::npos);
  EXPECT_NE(messageOf(add({"x",
                           "cup",
                           {{"position", {"x", "t1"}}, {"position", {"x", "omnirob"}}},
                           json::object()}))
                .find("two values"),
            std::string::npos);
  EXPECT_EQ(statusOf(add({"2cups", "cup", {}, json::object()})), 400);
  // conflicts and unknown objects
  EXPECT_EQ(statusOf(add({"t1", "table", {}, json::object()})), 409);
  EXPECT_EQ(statusOf(add({"omnirob", "robot", {}, json::object()})), 409);
  EXPECT_EQ(statusOf([&] { kb.replace({"nope", "cup", {}, json::object()}); }), 404);
  EXPECT_EQ(statusOf([&] { kb.remove("nope"); }), 404);
  EXPECT_EQ(statusOf([&] { kb.remove("omnirob"); }), 400);
  EXPECT_EQ(statusOf([&] { kb.replace({"t1", "table", {}, json::object()}, 7); }), 409);
  // nothing of the rejected writes was stored
  EXPECT_EQ(kb.revision(), 1);
  EXPECT_EQ(rows("SELECT COUNT(*) FROM changes")[0][0], "1");
  EXPECT_EQ(rows("SELECT COUNT(*) FROM objects")[0][0], "1");
}

TEST_F(KnowledgeBaseTest, OptimisticConcurrencyComparesObjectRevisions) {
  KnowledgeBase kb(domain_, db_);
  kb.add({"t1", "table", {}, json{{"count", 0}}});
  kb.add({"t2", "table", {}, json::object()});
  const std::int64_t seen = kb.get("t1")->revision;
  EXPECT_EQ(seen, 1);
  KbObjectSpec next{"t1", "table", {}, json{{"count", 1}}};
  EXPECT_NO_THROW(kb.replace(next, seen));
  EXPECT_EQ(statusOf([&] { kb.replace(next, seen); }), 409);  // stale read
  // other objects' writes do not conflict
  KbPatch p;
  p.properties = json{{"note", "x"}};
  EXPECT_NO_THROW(kb.patch("t2", p, 2));
  EXPECT_EQ(kb.get("t1")->properties["count"], 1);
}

TEST_F(KnowledgeBaseTest, RemovingAnObjectRemovesFactsThatNameIt) {
  KnowledgeBase kb(domain_, db_);
  kb.add({"t1", "table", {{"in-room", {"t1", "kitchen"}}}, json::object()});
  kb.add(cup("c1", "t1", "red"));
  kb.add(cup("c2", "t1", "blue"));
  const KbChange r = kb.remove("t1");
  EXPECT_EQ(r.op, KbChange::Op::Remove);
  EXPECT_FALSE(r.state.has_value());
  EXPECT_EQ(r.removed, (std::vector<KbFact>{{"in-room", {"t1", "kitchen"}},
                                            {"position", {"c1", "t1"}},
                                            {"position", {"c2", "t1"}}}));
  EXPECT_EQ(rows("SELECT COUNT(*) FROM facts WHERE args LIKE '%\"t1\"%'")[0][0], "0");
  EXPECT_EQ(rows("SELECT COUNT(*) FROM objects WHERE name='t1'")[0][0], "0");
  EXPECT_EQ(kb.get("c1")->revision, r.revision);
  EXPECT_EQ(kb.get("c1")->facts, (std::vector<KbFact>{{"color", {"c1", "red"}}}));
}

TEST_F(KnowledgeBaseTest, ReopeningRestoresTheState) {
  std::string before;
  std::vector<KbChange> log;
  {
    KnowledgeBase kb(domain_, db_);
    kb.importProblem(loadProblem(kS5File, domain_));
    KbPatch p;
    p.attributes.emplace_back("content", std::nullopt);  // empty the cup
    kb.patch("c1", p);
    kb.remove("r2");
    before = kb.toPddl();
    log = kb.changesSince(0);
  }
  {
    KnowledgeBase again(domain_, db_);
    EXPECT_EQ(again.toPddl(), before);
    EXPECT_EQ(again.revision(), static_cast<std::int64_t>(log.size()));
    const auto reread = again.changesSince(0);
    ASSERT_EQ(reread.size(), log.size());
    for (std::size_t i = 0; i < log.size(); ++i) {
      EXPECT_EQ(reread[i].revision, static_cast<std::int64_t>(i + 1));
      EXPECT_EQ(toJson(domain_, reread[i]), toJson(domain_, log[i]));
    }
    // one knowledge base per file: a second one would serve a stale copy
    try {
      KnowledgeBase second(domain_, db_);
      ADD_FAILURE() << "a second KnowledgeBase opened the same file";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("in use"), std::string::npos) << e.what();
    }
  }
  // another domain refuses the file
  Domain other = domain_;
  other.name = "other";
  EXPECT_THROW(KnowledgeBase(other, db_), std::runtime_error);
}

TEST_F(KnowledgeBaseTest, ExportReadsBackAsTheImportedProblemAndPlans) {
  const Problem original = loadProblem(kS5File, domain_);
  KnowledgeBase kb(domain_, db_);
  kb.importProblem(original);
  // the goal of S5, written out
  const std::string goal =
      "(exists (?g - glass) (and (= (shape ?g) balloon) (= (content ?g) red-wine) "
      "(= (position ?g) friend)))";
  const Problem exported = kb.toProblem("s5-again", goal);
  const auto names = [](const Domain& d, const Problem& p) {
    std::set<std::string> atoms;
    for (const GroundAtom& a : p.init) atoms.insert(toString(d, p, a));
    return atoms;
  };
  EXPECT_EQ(names(domain_, exported), names(domain_, original));
  std::set<std::string> original_objects;
  std::set<std::string> exported_objects;
  for (const Object& o : original.objects)
    original_objects.insert(o.name + ":" + domain_.types[o.types[0]].name);
  for (const Object& o : exported.objects)
    exported_objects.insert(o.name + ":" + domain_.types[o.types[0]].name);
  EXPECT_EQ(exported_objects, original_objects);

  // the red wine moves to the couch table: the plan must fetch it from there
  KbPatch p;
  p.attributes.emplace_back("position", "couch-table");
  kb.patch("b2", p);
  const Problem moved = kb.toProblem("s5-moved", goal);
  const PlanResult plan = planProblem(domain_, moved);
  ASSERT_EQ(plan.status, SearchStatus::Solved);
  std::string text;
  for (const auto& step : plan.plan) text += step + "\n";
  EXPECT_TRUE(validatePlan(domain_, moved, parsePlan(text)).valid);
  EXPECT_NE(text.find("(grasp omnirob b2 couch-table)"), std::string::npos) << text;
  // a bad goal is a PDDL error of the export
  EXPECT_THROW(kb.toProblem("bad", "(on-top b2 couch-table)"), PddlError);
}

TEST_F(KnowledgeBaseTest, QueriesByTypeAttributeAndMention) {
  KnowledgeBase kb(domain_, db_);
  kb.importProblem(loadProblem(kS5File, domain_));
  const auto names = [](const std::vector<KbObject>& objects) {
    std::vector<std::string> n;
    for (const auto& o : objects) n.push_back(o.name);
    return n;
  };
  EXPECT_EQ(names(kb.query({"glass", "", "", ""})),
            (std::vector<std::string>{"g1", "g2", "g3", "g4", "g5"}));
  // flowers (rose, tulip, sunflower are subtypes)
  EXPECT_EQ(kb.query({"flower", "", "", ""}).size(), 5u);
  EXPECT_EQ(names(kb.query({"", "position", "couch-table", ""})),
            (std::vector<std::string>{"b5", "c2", "g4", "g5", "v3"}));
  EXPECT_EQ(names(kb.query({"glass", "content", "", ""})), (std::vector<std::string>{"g4", "g5"}));
  EXPECT_EQ(names(kb.query({"", "", "", "v2"})), (std::vector<std::string>{"r1"}));
  EXPECT_THROW(kb.query({"spaceship", "", "", ""}), KbError);
}

TEST_F(KnowledgeBaseTest, JsonShapesRoundTrip) {
  const json spec = json::parse(R"({"name":"C9","type":"cup","attributes":{"position":"omnirob",
      "color":"RED"},"relations":[],"properties":{"pose":[0,1,2]}})");
  const KbObjectSpec s = parseObjectSpec(domain_, spec);
  EXPECT_EQ(s.name, "c9");  // PDDL names are case-insensitive: lowercased like the parser
  KnowledgeBase kb(domain_, db_);
  const KbChange c = kb.add(s);
  const json object = toJson(domain_, *c.state);
  EXPECT_EQ(object["attributes"], json({{"color", "red"}, {"position", "omnirob"}}));
  EXPECT_EQ(object["relations"], json::array());
  const json change = toJson(domain_, c);
  EXPECT_EQ(toJson(domain_, changeFromJson(change)), change);
  // the connected relation of a constant room shows up as a relation
  KbPatch p;
  p.add.push_back({"connected", {"kitchen", "garden"}});
  const json kitchen = toJson(domain_, *kb.patch("kitchen", p).state);
  EXPECT_EQ(kitchen["relations"], json::parse(R"([["connected","kitchen","garden"]])"));
  EXPECT_TRUE(kitchen["constant"].get<bool>());
  EXPECT_THROW(parseObjectSpec(domain_, json::parse(R"({"name":"x","type":"cup","colour":"red"})")),
               KbError);
  EXPECT_THROW(
      parseObjectSpec(domain_,
                      json::parse(R"({"name":"x","type":"cup","attributes":{"connected":"y"}})")),
      KbError);
  EXPECT_THROW(parsePatch(domain_, json::parse(R"({"add":[["position",3]]})")), KbError);
}

}  // namespace
}  // namespace mobimo::assist
