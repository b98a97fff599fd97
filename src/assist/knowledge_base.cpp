// Knowledge base: validation against the PDDL domain, SQLite persistence, change log, export.
#include "mobimo/assist/knowledge_base.hpp"
#include "mobimo/assist/kb_request.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>
#include <shared_mutex>
#include <sstream>
#include <utility>

namespace mobimo::assist {
namespace {

using nlohmann::json;

std::string lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// PDDL names: a letter, then letters, digits, '-' and '_' (lowercased like the parser does).
bool isPddlName(const std::string& s) {
  if (s.empty() || s.size() > kMaxKbNameLength) return false;
  if (!std::isalpha(static_cast<unsigned char>(s[0]))) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
  });
}

KbError badRequest(const std::string& message) {
  return KbError(KbError::Kind::BadRequest, message);
}

std::string factText(const KbFact& fact) {
  std::string s = "(" + fact.predicate;
  for (const auto& a : fact.args) s += " " + a;
  return s + ")";
}

// As the user wrote it: object fluents as "(= (position c1) shelf)".
std::string factText(const Domain& domain, const KbFact& fact) {
  const auto p = domain.findPredicate(fact.predicate);
  // a fact of the wrong arity prints as given
  if (!p || !domain.predicates[static_cast<std::size_t>(*p)].is_fluent ||
      fact.args.size() != domain.predicates[static_cast<std::size_t>(*p)].parameters.size()) {
    return factText(fact);
  }
  std::string s = "(= (" + fact.predicate;
  for (std::size_t i = 0; i + 1 < fact.args.size(); ++i) s += " " + fact.args[i];
  return s + ") " + fact.args.back() + ")";
}

bool isUnaryFluent(const Predicate& p) {
  return p.is_fluent && p.parameters.size() == 2;
}

// RFC 7386 merge patch.
json mergePatch(json target, const json& patch) {
  if (!patch.is_object()) return patch;
  if (!target.is_object()) target = json::object();
  for (const auto& [key, value] : patch.items()) {
    if (value.is_null()) {
      target.erase(key);
    } else {
      target[key] = mergePatch(target.contains(key) ? target[key] : json(), value);
    }
  }
  return target;
}

// ---------------------------------------------------------------------------------------------
// SQLite helpers (RAII)

class Statement {
 public:
  Statement(sqlite3* db, const char* sql, const std::string& where) : db_(db), where_(where) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) fail("prepare");
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, const std::string& v) {
    if (sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT) !=
        SQLITE_OK) {
      fail("bind");
    }
    return *this;
  }
  Statement& bind(int i, std::int64_t v) {
    if (sqlite3_bind_int64(stmt_, i, v) != SQLITE_OK) fail("bind");
    return *this;
  }
  /// true while a row is available
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail("step");
    return false;
  }
  void run() {
    step();
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  std::string text(int col) const {
    const auto* p = sqlite3_column_text(stmt_, col);
    return p == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(p));
  }
  std::int64_t integer(int col) const { return sqlite3_column_int64(stmt_, col); }

 private:
  [[noreturn]] void fail(const char* what) const {
    throw std::runtime_error(where_ + ": sqlite " + what + ": " + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string where_;
};

void exec(sqlite3* db, const char* sql, const std::string& where) {
  char* error = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error != nullptr ? error : "unknown error";
    sqlite3_free(error);
    throw std::runtime_error(where + ": sqlite: " + message + " (in " + sql + ")");
  }
}

}  // namespace

// -----------------------------------------------------------------------------------------------
// JSON

const char* toString(KbChange::Op op) {
  switch (op) {
    case KbChange::Op::Add:
      return "add";
    case KbChange::Op::Update:
      return "update";
    case KbChange::Op::Remove:
      return "remove";
  }
  return "?";
}

json toJson(const KbFact& fact) {
  json j = json::array({fact.predicate});
  for (const auto& a : fact.args) j.push_back(a);
  return j;
}

json toJson(const Domain& domain, const KbObject& object) {
  json attributes = json::object();
  json relations = json::array();
  for (const KbFact& f : object.facts) {
    const auto p = domain.findPredicate(f.predicate);
    if (p && isUnaryFluent(domain.predicates[static_cast<std::size_t>(*p)]) && f.args.size() == 2) {
      attributes[f.predicate] = f.args[1];
    } else {
      relations.push_back(toJson(f));
    }
  }
  return {{"name", object.name},
          {"type", object.type},
          {"constant", object.constant},
          {"revision", object.revision},
          {"attributes", attributes},
          {"relations", relations},
          {"properties", object.properties}};
}

KbFact parseFact(const json& j) {
  if (!j.is_array() || j.empty()) {
    throw badRequest("a fact is a JSON array [\"predicate\", \"arg\", ...], got " + j.dump());
  }
  KbFact f;
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_string())
      throw badRequest("fact " + j.dump() + ": element " + std::to_string(i) + " is not a string");
    std::string s = lowercase(j[i].get<std::string>());
    if (i == 0) {
      f.predicate = std::move(s);
    } else {
      f.args.push_back(std::move(s));
    }
  }
  return f;
}

namespace {

std::vector<KbFact> parseFactList(const json& j, const char* member) {
  if (!j.is_array()) throw badRequest(std::string("'") + member + "' must be an array of facts");
  std::vector<KbFact> facts;
  for (const auto& f : j) facts.push_back(parseFact(f));
  return facts;
}

KbFact attributeFact(const Domain& domain, const std::string& object, const std::string& key,
                     const std::string& value) {
  const std::string fluent = lowercase(key);
  const auto p = domain.findPredicate(fluent);
  if (!p || !isUnaryFluent(domain.predicates[static_cast<std::size_t>(*p)])) {
    throw badRequest("attribute '" + fluent + "' is not a unary object fluent of domain '" +
                     domain.name + "'");
  }
  return {fluent, {object, lowercase(value)}};
}

json factsToJson(const std::vector<KbFact>& facts) {
  json j = json::array();
  for (const auto& f : facts) j.push_back(toJson(f));
  return j;
}

}  // namespace

KbObjectSpec parseObjectSpec(const Domain& domain, const json& j, const std::string& default_name) {
  if (!j.is_object()) throw badRequest("expected a JSON object describing an object");
  KbObjectSpec spec;
  for (const auto& [key, value] : j.items()) {
    if (key != "name" && key != "type" && key != "attributes" && key != "relations" &&
        key != "properties" && key != "constant" && key != "revision") {
      throw badRequest("unknown member '" + key +
                       "' (expected name, type, attributes, relations, properties)");
    }
  }
  if (j.contains("name")) {
    if (!j["name"].is_string()) throw badRequest("'name' must be a string");
    spec.name = lowercase(j["name"].get<std::string>());
    if (!default_name.empty() && spec.name != lowercase(default_name)) {
      throw badRequest("name '" + spec.name + "' in the body differs from '" + default_name +
                       "' in the URL");
    }
  } else {
    spec.name = lowercase(default_name);
  }
  if (spec.name.empty()) throw badRequest("missing 'name'");
  if (!j.contains("type") || !j["type"].is_string()) throw badRequest("missing string 'type'");
  spec.type = lowercase(j["type"].get<std::string>());
  if (j.contains("attributes")) {
    const json& a = j["attributes"];
    if (!a.is_object()) throw badRequest("'attributes' must be an object {fluent: value}");
    for (const auto& [key, value] : a.items()) {
      if (value.is_null()) continue;
      if (!value.is_string()) throw badRequest("attribute '" + key + "' must be an object name");
      spec.facts.push_back(attributeFact(domain, spec.name, key, value.get<std::string>()));
    }
  }
  if (j.contains("relations")) {
    for (auto& f : parseFactList(j["relations"], "relations")) spec.facts.push_back(std::move(f));
  }
  if (j.contains("properties")) {
    if (!j["properties"].is_object()) throw badRequest("'properties' must be a JSON object");
    spec.properties = j["properties"];
  }
  return spec;
}

KbPatch parsePatch(const Domain& domain, const json& j) {
  if (!j.is_object())
    throw badRequest("expected a JSON object {attributes, add, remove, properties}");
  KbPatch patch;
  for (const auto& [key, value] : j.items()) {
    if (key == "attributes") {
      if (!value.is_object()) throw badRequest("'attributes' must be an object {fluent: value}");
      for (const auto& [fluent, v] : value.items()) {
        if (v.is_null()) {
          patch.attributes.emplace_back(lowercase(fluent), std::nullopt);
        } else if (v.is_string()) {
          patch.attributes.emplace_back(lowercase(fluent), lowercase(v.get<std::string>()));
        } else {
          throw badRequest("attribute '" + fluent + "' must be an object name or null");
        }
        const auto p = domain.findPredicate(lowercase(fluent));
        if (!p || !isUnaryFluent(domain.predicates[static_cast<std::size_t>(*p)])) {
          throw badRequest("attribute '" + lowercase(fluent) +
                           "' is not a unary object fluent of domain '" + domain.name + "'");
        }
      }
    } else if (key == "add") {
      patch.add = parseFactList(value, "add");
    } else if (key == "remove") {
      patch.remove = parseFactList(value, "remove");
    } else if (key == "properties") {
      if (!value.is_object()) throw badRequest("'properties' must be a JSON object");
      patch.properties = value;
    } else {
      throw badRequest("unknown member '" + key +
                       "' (expected attributes, add, remove, properties)");
    }
  }
  return patch;
}

json toJson(const Domain& domain, const KbChange& change) {
  std::set<std::string> predicates;
  std::set<std::string> objects{change.object};
  for (const auto* list : {&change.added, &change.removed}) {
    for (const KbFact& f : *list) {
      predicates.insert(f.predicate);
      objects.insert(f.args.begin(), f.args.end());
    }
  }
  return {{"revision", change.revision},
          {"op", toString(change.op)},
          {"object", change.object},
          {"type", change.type},
          {"added", factsToJson(change.added)},
          {"removed", factsToJson(change.removed)},
          {"predicates", predicates},
          {"objects", objects},
          {"properties_changed", change.properties_changed},
          {"state", change.state ? toJson(domain, *change.state) : json()}};
}

KbChange changeFromJson(const json& j) {
  KbChange c;
  c.revision = j.at("revision").get<std::int64_t>();
  const std::string op = j.at("op").get<std::string>();
  c.op = op == "add"      ? KbChange::Op::Add
         : op == "update" ? KbChange::Op::Update
                          : KbChange::Op::Remove;
  c.object = j.at("object").get<std::string>();
  c.type = j.at("type").get<std::string>();
  for (const auto& f : j.at("added")) c.added.push_back(parseFact(f));
  for (const auto& f : j.at("removed")) c.removed.push_back(parseFact(f));
  c.properties_changed = j.value("properties_changed", false);
  if (const json& s = j.at("state"); !s.is_null()) {
    KbObject o;
    o.name = s.at("name").get<std::string>();
    o.type = s.at("type").get<std::string>();
    o.constant = s.at("constant").get<bool>();
    o.revision = s.at("revision").get<std::int64_t>();
    for (const auto& [fluent, value] : s.at("attributes").items()) {
      o.facts.push_back({fluent, {o.name, value.get<std::string>()}});
    }
    for (const auto& f : s.at("relations")) o.facts.push_back(parseFact(f));
    std::sort(o.facts.begin(), o.facts.end());
    o.properties = s.at("properties");
    c.state = std::move(o);
  }
  return c;
}

// -----------------------------------------------------------------------------------------------
// KnowledgeBase

namespace {

struct ObjectRecord {
  std::string name;
  std::vector<int> types;  // declared types (domain indices)
  bool constant = false;
  std::int64_t revision = 0;
  std::set<KbFact> facts;  // facts whose first argument is this object
  json properties = json::object();

  KbObject view(const Domain& domain) const {
    KbObject o;
    o.name = name;
    o.type = domain.types[static_cast<std::size_t>(types.front())].name;
    o.constant = constant;
    o.revision = revision;
    o.facts.assign(facts.begin(), facts.end());
    o.properties = properties;
    return o;
  }
};

// A write being prepared: records to store, names to delete, the change to log.
struct PendingWrite {
  KbChange change;
  std::vector<ObjectRecord> upserts;
  std::vector<std::string> deletes;
};

}  // namespace

struct KnowledgeBase::Impl {
  sqlite3* db = nullptr;
  std::string where;  // database path, for messages
  mutable std::shared_mutex mutex;
  mutable std::condition_variable_any revision_changed;
  std::int64_t revision = 0;
  std::map<std::string, ObjectRecord> objects;  // includes the domain constants
  ChangeListener listener;

  int lock_fd = -1;  // flock on the database file: one KnowledgeBase per file

  ~Impl() {
    if (db != nullptr) sqlite3_close_v2(db);
    if (lock_fd >= 0) ::close(lock_fd);
  }

  bool matches(const Domain& domain, const std::vector<int>& declared,
               const std::vector<int>& admissible) const {
    return std::any_of(declared.begin(), declared.end(), [&](int t) {
      return std::any_of(admissible.begin(), admissible.end(),
                         [&](int a) { return domain.isSubtype(t, a); });
    });
  }

  // Types of `name`, looking first at the records being written.
  const std::vector<int>* typesOf(const std::string& name,
                                  const std::vector<ObjectRecord>& pending) const {
    for (const auto& r : pending) {
      if (r.name == name) return &r.types;
    }
    const auto it = objects.find(name);
    return it == objects.end() ? nullptr : &it->second.types;
  }

  // Checks one fact against the domain and the known objects; throws KbError (400).
  void validateFact(const Domain& domain, const KbFact& fact, const std::string& subject,
                    const std::vector<ObjectRecord>& pending,
                    const std::set<std::string>& deleted) const {
    const auto p = domain.findPredicate(fact.predicate);
    if (!p) {
      throw badRequest("unknown predicate '" + fact.predicate + "' in " + factText(domain, fact) +
                       " (domain '" + domain.name + "')");
    }
    const Predicate& predicate = domain.predicates[static_cast<std::size_t>(*p)];
    if (fact.args.size() != predicate.parameters.size()) {
      throw badRequest(factText(domain, fact) + ": '" + fact.predicate + "' takes " +
                       std::to_string(predicate.parameters.size()) + " argument" +
                       (predicate.parameters.size() == 1 ? "" : "s") +
                       (predicate.is_fluent ? " (object fluent: arguments, then the value)" : "") +
                       ", got " + std::to_string(fact.args.size()));
    }
    if (fact.args.empty()) {
      throw badRequest(factText(domain, fact) +
                       ": nullary predicates belong to no object and are not "
                       "supported by the knowledge base");
    }
    if (fact.args[0] != subject) {
      throw badRequest(factText(domain, fact) + ": the first argument must be the object '" +
                       subject + "'");
    }
    for (std::size_t i = 0; i < fact.args.size(); ++i) {
      const std::string& arg = fact.args[i];
      const std::vector<int>* types = deleted.count(arg) ? nullptr : typesOf(arg, pending);
      if (types == nullptr)
        throw badRequest(factText(domain, fact) + ": unknown object '" + arg + "'");
      if (!matches(domain, *types, predicate.parameters[i].types)) {
        std::string wanted;
        for (const int t : predicate.parameters[i].types) {
          wanted += (wanted.empty() ? "" : " or ") + domain.types[static_cast<std::size_t>(t)].name;
        }
        throw badRequest(factText(domain, fact) + ": argument " + std::to_string(i + 1) + " '" +
                         arg + "' is a " +
                         domain.types[static_cast<std::size_t>(types->front())].name + ", not a " +
                         wanted);
      }
    }
  }

  // Validates all facts of a record, including at most one value per object fluent.
  void validateRecord(const Domain& domain, const ObjectRecord& record,
                      const std::vector<ObjectRecord>& pending,
                      const std::set<std::string>& deleted = {}) const {
    std::map<std::pair<std::string, std::vector<std::string>>, std::string> fluent_values;
    for (const KbFact& f : record.facts) {
      validateFact(domain, f, record.name, pending, deleted);
      const Predicate& p =
          domain.predicates[static_cast<std::size_t>(*domain.findPredicate(f.predicate))];
      if (!p.is_fluent) continue;
      std::vector<std::string> key(f.args.begin(), f.args.end() - 1);
      const auto [it, inserted] = fluent_values.emplace(std::pair{f.predicate, key}, f.args.back());
      if (!inserted) {
        throw badRequest("object fluent (" + f.predicate + " " + record.name + "...) given two " +
                         "values: '" + it->second + "' and '" + f.args.back() + "'");
      }
    }
  }

  ObjectRecord recordFromSpec(const Domain& domain, const KbObjectSpec& spec) const {
    if (spec.name.size() > kMaxKbNameLength) {
      throw badRequest("object name '" + abbreviated(spec.name) + "' is longer than " +
                       std::to_string(kMaxKbNameLength) + " characters");
    }
    if (!isPddlName(spec.name)) {
      throw badRequest("object name '" + abbreviated(spec.name) +
                       "' is not a PDDL name (a letter, then letters, digits, '-', '_')");
    }
    const auto type = domain.findType(spec.type);
    if (!type) throw badRequest("unknown type '" + spec.type + "' (domain '" + domain.name + "')");
    ObjectRecord r;
    r.name = spec.name;
    r.types = {*type};
    r.facts.insert(spec.facts.begin(), spec.facts.end());
    if (!spec.properties.is_object()) throw badRequest("'properties' must be a JSON object");
    r.properties = spec.properties;
    return r;
  }

  const ObjectRecord& existing(const std::string& name,
                               std::optional<std::int64_t> expected_revision) const {
    const auto it = objects.find(name);
    if (it == objects.end())
      throw KbError(KbError::Kind::NotFound, "unknown object '" + name + "'");
    if (expected_revision && *expected_revision != it->second.revision) {
      throw KbError(KbError::Kind::Conflict,
                    "revision mismatch: object '" + name + "' is at revision " +
                        std::to_string(it->second.revision) + ", the request expected " +
                        std::to_string(*expected_revision));
    }
    return it->second;
  }

  // The change of replacing `before` (nullptr: new object) by `after`.
  static KbChange diff(const Domain& domain, const ObjectRecord* before, const ObjectRecord& after,
                       KbChange::Op op, std::int64_t revision) {
    KbChange c;
    c.revision = revision;
    c.op = op;
    c.object = after.name;
    c.type = domain.types[static_cast<std::size_t>(after.types.front())].name;
    const std::set<KbFact> empty;
    const std::set<KbFact>& old_facts = before != nullptr ? before->facts : empty;
    std::set_difference(after.facts.begin(), after.facts.end(), old_facts.begin(), old_facts.end(),
                        std::back_inserter(c.added));
    std::set_difference(old_facts.begin(), old_facts.end(), after.facts.begin(), after.facts.end(),
                        std::back_inserter(c.removed));
    c.properties_changed =
        before == nullptr ? !after.properties.empty() : before->properties != after.properties;
    c.state = after.view(domain);
    return c;
  }

  void storeRecord(const ObjectRecord& r, const Domain& domain) {
    Statement put(db,
                  "INSERT OR REPLACE INTO objects(name, type, constant, revision, properties) "
                  "VALUES(?, ?, ?, ?, ?)",
                  where);
    put.bind(1, r.name)
        .bind(2, domain.types[static_cast<std::size_t>(r.types.front())].name)
        .bind(3, std::int64_t{r.constant ? 1 : 0})
        .bind(4, r.revision)
        .bind(5, r.properties.dump())
        .run();
    Statement clear(db, "DELETE FROM facts WHERE subject = ?", where);
    clear.bind(1, r.name).run();
    Statement insert(db, "INSERT INTO facts(subject, predicate, args) VALUES(?, ?, ?)", where);
    for (const KbFact& f : r.facts) {
      insert.bind(1, r.name).bind(2, f.predicate).bind(3, json(f.args).dump()).run();
    }
  }

  // Commits the writes in one transaction, then applies them and notifies. Caller holds the
  // unique lock.
  void commit(const Domain& domain, std::vector<PendingWrite>& writes) {
    exec(db, "BEGIN IMMEDIATE", where);
    try {
      for (const PendingWrite& w : writes) {
        for (const std::string& name : w.deletes) {
          Statement del(db, "DELETE FROM objects WHERE name = ?", where);
          del.bind(1, name).run();
          Statement del_facts(db, "DELETE FROM facts WHERE subject = ?", where);
          del_facts.bind(1, name).run();
        }
        for (const ObjectRecord& r : w.upserts) storeRecord(r, domain);
        Statement log(db, "INSERT INTO changes(revision, change) VALUES(?, ?)", where);
        log.bind(1, w.change.revision).bind(2, toJson(domain, w.change).dump()).run();
      }
      exec(db, "COMMIT", where);
    } catch (...) {
      sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
    for (PendingWrite& w : writes) {
      for (const std::string& name : w.deletes) objects.erase(name);
      for (ObjectRecord& r : w.upserts) objects[r.name] = std::move(r);
      revision = w.change.revision;
      if (listener) listener(w.change);
    }
    revision_changed.notify_all();
  }
};

KnowledgeBase::KnowledgeBase(Domain domain, const std::filesystem::path& database,
                             KnowledgeBaseOptions options)
    : domain_(std::move(domain)), database_path_(database), impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.where = database.string();
  if (sqlite3_open_v2(s.where.c_str(), &s.db,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string message = s.db != nullptr ? sqlite3_errmsg(s.db) : "out of memory";
    throw std::runtime_error(s.where + ": cannot open the knowledge base: " + message);
  }
  // Two writers on one file would each serve their own cached state and lose each other's
  // writes, so the file is held exclusively (flock is released by the kernel if the process is
  // killed, and does not interfere with SQLite's own fcntl locks or with read-only inspection).
  s.lock_fd = ::open(s.where.c_str(), O_RDONLY | O_CLOEXEC);
  if (s.lock_fd < 0 || ::flock(s.lock_fd, LOCK_EX | LOCK_NB) != 0) {
    throw std::runtime_error(s.where + ": the knowledge base is in use by another process or " +
                             "object (one server per database file)");
  }
  sqlite3_busy_timeout(s.db, 5000);
  // WAL: readers never block the writer and a commit is one append to the log.
  {
    Statement mode(s.db, "PRAGMA journal_mode=WAL", s.where);
    if (!mode.step() || lowercase(mode.text(0)) != "wal") {
      throw std::runtime_error(s.where + ": cannot switch the database to WAL journal mode");
    }
  }
  exec(s.db, options.synchronous_full ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL",
       s.where);
  exec(s.db,
       "CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);"
       "CREATE TABLE IF NOT EXISTS objects(name TEXT PRIMARY KEY, type TEXT NOT NULL,"
       " constant INTEGER NOT NULL, revision INTEGER NOT NULL, properties TEXT NOT NULL);"
       "CREATE TABLE IF NOT EXISTS facts(subject TEXT NOT NULL, predicate TEXT NOT NULL,"
       " args TEXT NOT NULL, PRIMARY KEY(subject, predicate, args));"
       "CREATE TABLE IF NOT EXISTS changes(revision INTEGER PRIMARY KEY, change TEXT NOT NULL);",
       s.where);
  {
    Statement get(s.db, "SELECT value FROM meta WHERE key = 'domain'", s.where);
    if (get.step()) {
      if (get.text(0) != domain_.name) {
        throw std::runtime_error(s.where + ": the knowledge base belongs to domain '" +
                                 get.text(0) + "', not '" + domain_.name + "'");
      }
    } else {
      Statement put(s.db, "INSERT INTO meta(key, value) VALUES('domain', ?)", s.where);
      put.bind(1, domain_.name).run();
    }
  }
  // the constants exist from the start; stored rows override them
  for (const Object& c : domain_.constants) {
    ObjectRecord r;
    r.name = c.name;
    r.types = c.types.empty() ? std::vector<int>{0} : c.types;
    r.constant = true;
    s.objects[c.name] = std::move(r);
  }
  {
    Statement rows(s.db, "SELECT name, type, constant, revision, properties FROM objects", s.where);
    while (rows.step()) {
      const std::string name = rows.text(0);
      const auto type = domain_.findType(rows.text(1));
      if (!type) {
        throw std::runtime_error(s.where + ": object '" + name + "' has type '" + rows.text(1) +
                                 "' unknown to domain '" + domain_.name + "'");
      }
      ObjectRecord& r = s.objects[name];
      const bool is_constant = rows.integer(2) != 0;
      if (is_constant && r.types.empty()) {
        throw std::runtime_error(s.where + ": '" + name + "' is stored as a constant but the " +
                                 "domain has no such constant");
      }
      r.name = name;
      if (!is_constant) r.types = {*type};
      r.constant = is_constant;
      r.revision = rows.integer(3);
      r.properties = json::parse(rows.text(4));
    }
  }
  {
    Statement rows(s.db, "SELECT subject, predicate, args FROM facts", s.where);
    while (rows.step()) {
      const auto it = s.objects.find(rows.text(0));
      if (it == s.objects.end()) {
        throw std::runtime_error(s.where + ": fact of unknown object '" + rows.text(0) + "'");
      }
      it->second.facts.insert(
          KbFact{rows.text(1), json::parse(rows.text(2)).get<std::vector<std::string>>()});
    }
  }
  for (const auto& [name, record] : s.objects) {
    try {
      s.validateRecord(domain_, record, {});
    } catch (const KbError& e) {
      throw std::runtime_error(s.where + ": stored state does not fit domain '" + domain_.name +
                               "': " + e.what());
    }
  }
  {
    Statement max(s.db, "SELECT COALESCE(MAX(revision), 0) FROM changes", s.where);
    max.step();
    s.revision = max.integer(0);
  }
}

KnowledgeBase::~KnowledgeBase() = default;

std::int64_t KnowledgeBase::revision() const {
  std::shared_lock lock(impl_->mutex);
  return impl_->revision;
}

std::size_t KnowledgeBase::objectCount() const {
  std::shared_lock lock(impl_->mutex);
  return impl_->objects.size();
}

std::int64_t KnowledgeBase::importProblem(const Problem& problem) {
  std::unique_lock lock(impl_->mutex);
  Impl& s = *impl_;
  std::map<std::string, ObjectRecord> records;
  for (const Object& o : problem.objects) {
    const auto it = s.objects.find(o.name);
    if (it != s.objects.end()) {
      if (it->second.constant) {
        records[o.name] = it->second;  // constants get their facts added
        continue;
      }
      throw KbError(KbError::Kind::Conflict, "object '" + o.name + "' exists already");
    }
    ObjectRecord r;
    r.name = o.name;
    r.types = o.types.empty() ? std::vector<int>{0} : o.types;
    records[o.name] = std::move(r);
  }
  for (const GroundAtom& atom : problem.init) {
    KbFact f;
    f.predicate = domain_.predicates[static_cast<std::size_t>(atom.predicate)].name;
    for (const int a : atom.args)
      f.args.push_back(problem.objects[static_cast<std::size_t>(a)].name);
    if (f.args.empty()) {
      throw badRequest("problem '" + problem.name + "': nullary fact " + factText(domain_, f) +
                       " belongs to no object");
    }
    records.at(f.args[0]).facts.insert(f);
  }
  std::vector<ObjectRecord> pending;
  for (auto& [name, r] : records) pending.push_back(r);
  for (const ObjectRecord& r : pending) s.validateRecord(domain_, r, pending);
  std::vector<PendingWrite> writes;
  std::int64_t revision = s.revision;
  for (ObjectRecord& r : pending) {
    const auto it = s.objects.find(r.name);
    const bool is_constant = it != s.objects.end();
    if (is_constant && r.facts == it->second.facts) continue;
    r.revision = ++revision;
    PendingWrite w;
    w.change = Impl::diff(domain_, is_constant ? &it->second : nullptr, r,
                          is_constant ? KbChange::Op::Update : KbChange::Op::Add, revision);
    w.upserts.push_back(r);
    writes.push_back(std::move(w));
  }
  s.commit(domain_, writes);
  return s.revision;
}

KbChange KnowledgeBase::add(const KbObjectSpec& spec) {
  std::unique_lock lock(impl_->mutex);
  Impl& s = *impl_;
  ObjectRecord r = s.recordFromSpec(domain_, spec);
  if (s.objects.count(r.name)) {
    throw KbError(KbError::Kind::Conflict,
                  "object '" + r.name + "' exists already" +
                      (s.objects[r.name].constant ? " (a domain constant)" : ""));
  }
  s.validateRecord(domain_, r, {r});
  r.revision = s.revision + 1;
  std::vector<PendingWrite> writes(1);
  writes[0].change = Impl::diff(domain_, nullptr, r, KbChange::Op::Add, r.revision);
  writes[0].upserts.push_back(std::move(r));
  s.commit(domain_, writes);
  return writes[0].change;
}

KbChange KnowledgeBase::replace(const KbObjectSpec& spec,
                                std::optional<std::int64_t> expected_revision) {
  std::unique_lock lock(impl_->mutex);
  Impl& s = *impl_;
  const ObjectRecord& before = s.existing(lowercase(spec.name), expected_revision);
  ObjectRecord r = s.recordFromSpec(domain_, spec);
  if (before.constant) {
    if (!std::any_of(before.types.begin(), before.types.end(),
                     [&](int t) { return t == r.types.front(); })) {
      throw badRequest("'" + r.name + "' is a domain constant; its type cannot change");
    }
    r.types = before.types;
    r.constant = true;
  }
  s.validateRecord(domain_, r, {r});
  if (r.types != before.types) {
    // facts of other objects that name this one must still fit its new type
    for (const auto& [name, other] : s.objects) {
      if (name == r.name) continue;
      for (const KbFact& f : other.facts) {
        if (std::find(f.args.begin(), f.args.end(), r.name) != f.args.end()) {
          try {
            s.validateFact(domain_, f, name, {r}, {});
          } catch (const KbError& e) {
            throw badRequest("changing the type of '" + r.name + "' to '" + spec.type +
                             "' breaks a fact of '" + name + "': " + e.what());
          }
        }
      }
    }
  }
  r.revision = s.revision + 1;
  std::vector<PendingWrite> writes(1);
  writes[0].change = Impl::diff(domain_, &before, r, KbChange::Op::Update, r.revision);
  writes[0].upserts.push_back(std::move(r));
  s.commit(domain_, writes);
  return writes[0].change;
}

KbChange KnowledgeBase::patch(const std::string& name_in, const KbPatch& patch,
                              std::optional<std::int64_t> expected_revision) {
  std::unique_lock lock(impl_->mutex);
  Impl& s = *impl_;
  const std::string name = lowercase(name_in);
  const ObjectRecord& before = s.existing(name, expected_revision);
  ObjectRecord r = before;
  for (const auto& [fluent, value] : patch.attributes) {
    const std::string& predicate = fluent;  // clang 14 cannot capture a structured binding
    std::erase_if(r.facts, [&](const KbFact& f) { return f.predicate == predicate; });
    if (value) r.facts.insert(attributeFact(domain_, name, fluent, *value));
  }
  for (const KbFact& f : patch.remove) {
    if (r.facts.erase(f) == 0) {
      throw badRequest("cannot remove " + factText(domain_, f) + ": it is not a fact of '" + name +
                       "'");
    }
  }
  for (const KbFact& f : patch.add) {
    // a fluent value replaces the previous value of the same arguments
    const auto p = domain_.findPredicate(f.predicate);
    if (p && domain_.predicates[static_cast<std::size_t>(*p)].is_fluent && !f.args.empty()) {
      std::erase_if(r.facts, [&](const KbFact& g) {
        return g.predicate == f.predicate && g.args.size() == f.args.size() &&
               std::equal(g.args.begin(), g.args.end() - 1, f.args.begin());
      });
    }
    r.facts.insert(f);
  }
  r.properties = mergePatch(r.properties, patch.properties);
  s.validateRecord(domain_, r, {r});
  r.revision = s.revision + 1;
  std::vector<PendingWrite> writes(1);
  writes[0].change = Impl::diff(domain_, &before, r, KbChange::Op::Update, r.revision);
  writes[0].upserts.push_back(std::move(r));
  s.commit(domain_, writes);
  return writes[0].change;
}

KbChange KnowledgeBase::remove(const std::string& name_in,
                               std::optional<std::int64_t> expected_revision) {
  std::unique_lock lock(impl_->mutex);
  Impl& s = *impl_;
  const std::string name = lowercase(name_in);
  const ObjectRecord& before = s.existing(name, expected_revision);
  if (before.constant) {
    throw badRequest("'" + name + "' is a domain constant and cannot be removed");
  }
  const std::int64_t revision = s.revision + 1;
  std::vector<PendingWrite> writes(1);
  KbChange& c = writes[0].change;
  c.revision = revision;
  c.op = KbChange::Op::Remove;
  c.object = name;
  c.type = domain_.types[static_cast<std::size_t>(before.types.front())].name;
  c.removed.assign(before.facts.begin(), before.facts.end());
  c.properties_changed = !before.properties.empty();
  // facts of other objects that name the removed one go with it
  for (const auto& [other_name, other] : s.objects) {
    if (other_name == name) continue;
    ObjectRecord updated = other;
    const auto n = std::erase_if(updated.facts, [&](const KbFact& f) {
      return std::find(f.args.begin(), f.args.end(), name) != f.args.end();
    });
    if (n == 0) continue;
    for (const KbFact& f : other.facts) {
      if (!updated.facts.count(f)) c.removed.push_back(f);
    }
    updated.revision = revision;
    writes[0].upserts.push_back(std::move(updated));
  }
  std::sort(c.removed.begin(), c.removed.end());
  writes[0].deletes.push_back(name);
  s.commit(domain_, writes);
  return writes[0].change;
}

std::optional<KbObject> KnowledgeBase::get(const std::string& name) const {
  std::shared_lock lock(impl_->mutex);
  const auto it = impl_->objects.find(lowercase(name));
  if (it == impl_->objects.end()) return std::nullopt;
  return it->second.view(domain_);
}

std::vector<KbObject> KnowledgeBase::query(const KbQuery& q) const {
  std::optional<int> type;
  if (!q.type.empty()) {
    type = domain_.findType(lowercase(q.type));
    if (!type) throw badRequest("unknown type '" + q.type + "' (domain '" + domain_.name + "')");
  }
  const std::string attribute = lowercase(q.attribute);
  const std::string value = lowercase(q.value);
  const std::string mentions = lowercase(q.mentions);
  if (!attribute.empty() && !domain_.findPredicate(attribute)) {
    throw badRequest("unknown predicate '" + attribute + "' (domain '" + domain_.name + "')");
  }
  if (!value.empty() && attribute.empty()) throw badRequest("'value' needs 'attribute'");
  std::shared_lock lock(impl_->mutex);
  std::vector<KbObject> result;
  for (const auto& [name, r] : impl_->objects) {
    if (type && !impl_->matches(domain_, r.types, {*type})) continue;
    if (!attribute.empty() && std::none_of(r.facts.begin(), r.facts.end(), [&](const KbFact& f) {
          return f.predicate == attribute && (value.empty() || f.args.back() == value);
        })) {
      continue;
    }
    if (!mentions.empty()) {
      bool found = false;
      for (const KbFact& f : r.facts) {
        found = found || std::find(f.args.begin() + 1, f.args.end(), mentions) != f.args.end();
      }
      if (!found) continue;
    }
    result.push_back(r.view(domain_));
  }
  return result;
}

std::vector<KbChange> KnowledgeBase::changesSince(std::int64_t since, std::size_t limit) const {
  // the unique lock: one statement at a time on the connection
  std::unique_lock lock(impl_->mutex);
  std::vector<KbChange> result;
  Statement rows(impl_->db,
                 "SELECT change FROM changes WHERE revision > ? ORDER BY revision LIMIT ?",
                 impl_->where);
  rows.bind(1, since).bind(2, static_cast<std::int64_t>(limit));
  while (rows.step()) result.push_back(changeFromJson(json::parse(rows.text(0))));
  return result;
}

std::int64_t KnowledgeBase::waitForRevision(std::int64_t since,
                                            std::chrono::milliseconds timeout) const {
  std::shared_lock lock(impl_->mutex);
  impl_->revision_changed.wait_for(lock, timeout, [&] { return impl_->revision > since; });
  return impl_->revision;
}

void KnowledgeBase::setChangeListener(ChangeListener listener) {
  std::unique_lock lock(impl_->mutex);
  impl_->listener = std::move(listener);
}

void KnowledgeBase::withChangesSince(
    std::int64_t since,
    const std::function<void(const std::vector<KbChange>&, std::int64_t)>& fn) const {
  std::unique_lock lock(impl_->mutex);
  std::vector<KbChange> result;
  Statement rows(impl_->db, "SELECT change FROM changes WHERE revision > ? ORDER BY revision",
                 impl_->where);
  rows.bind(1, since);
  while (rows.step()) result.push_back(changeFromJson(json::parse(rows.text(0))));
  fn(result, impl_->revision);
}

std::string KnowledgeBase::toPddl(const std::string& problem_name, const std::string& goal) const {
  std::shared_lock lock(impl_->mutex);
  std::map<std::string, std::vector<std::string>> by_type;
  std::vector<const KbFact*> facts;
  for (const auto& [name, r] : impl_->objects) {
    if (!r.constant)
      by_type[domain_.types[static_cast<std::size_t>(r.types.front())].name].push_back(name);
    for (const KbFact& f : r.facts) facts.push_back(&f);
  }
  std::ostringstream out;
  out << "; state of the knowledge base at revision " << impl_->revision << "\n";
  out << "(define (problem " << problem_name << ")\n  (:domain " << domain_.name << ")\n";
  out << "  (:objects";
  for (const auto& [type, names] : by_type) {
    out << "\n   ";
    for (const auto& n : names) out << " " << n;
    out << " - " << type;
  }
  out << ")\n  (:init";
  for (const KbFact* f : facts) {
    const Predicate& p =
        domain_.predicates[static_cast<std::size_t>(*domain_.findPredicate(f->predicate))];
    out << "\n    ";
    if (p.is_fluent) {
      out << "(= (" << f->predicate;
      for (std::size_t i = 0; i + 1 < f->args.size(); ++i) out << " " << f->args[i];
      out << ") " << f->args.back() << ")";
    } else {
      out << factText(*f);
    }
  }
  out << ")\n  (:goal " << goal << ")";
  if (domain_.uses_action_costs) out << "\n  (:metric minimize (total-cost))";
  out << ")\n";
  return out.str();
}

Problem KnowledgeBase::toProblem(const std::string& problem_name, const std::string& goal) const {
  return parseProblem(toPddl(problem_name, goal), domain_, "<knowledge base>");
}

}  // namespace mobimo::assist
