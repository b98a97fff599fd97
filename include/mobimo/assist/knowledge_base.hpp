#pragma once
// The dynamic knowledge base of the service assistant (seed, Section 6.3): the objects of the
// world, each with a PDDL type of the loaded domain, the facts (predicates and object fluents of
// the domain) whose first argument it is, and free properties outside the domain (e.g. a pose for
// navigation, as the seed's knowledge base stored "arbitrary attribute information").
//
// Every write is validated against the domain, committed to SQLite (WAL journal,
// synchronous=FULL) in one transaction together with its change record, and only then applied to
// the in-memory state and reported to the change listener. Each write gets the next revision
// number (1, 2, 3, ...); an object carries the revision of the last change that touched it, which
// is what optimistic concurrency (`expected_revision`, HTTP If-Match) compares. Opening the same
// database again restores the state of the last committed write.
//
// Facts are kept in the compiled predicate form of pddl.hpp: an object fluent `(position c1)` with
// value `shelf` is the fact `position(c1, shelf)`, at most one value per argument tuple.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mobimo/assist/pddl.hpp"

namespace mobimo::assist {

/// A rejected request; `status()` is the HTTP status the server answers with.
class KbError : public std::runtime_error {
 public:
  enum class Kind : std::uint8_t {
    BadRequest,  ///< 400: malformed or invalid against the domain
    NotFound,    ///< 404: unknown object
    Conflict,    ///< 409: object exists already, or revision mismatch (optimistic concurrency)
  };
  KbError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }
  int status() const {
    return kind_ == Kind::BadRequest ? 400 : kind_ == Kind::NotFound ? 404 : 409;
  }

 private:
  Kind kind_;
};

/// One fact in compiled predicate form (an object fluent's value is the last argument), names
/// lowercased as the PDDL parser does. JSON: ["position", "c1", "shelf"].
struct KbFact {
  std::string predicate;
  std::vector<std::string> args;
  auto operator<=>(const KbFact&) const = default;
  bool operator==(const KbFact&) const = default;
};

/// An object with its facts (those whose first argument is the object).
struct KbObject {
  std::string name;
  std::string type;
  bool constant = false;      ///< a domain constant: cannot be added or removed; facts may change
  std::int64_t revision = 0;  ///< revision of the last change to it (0: unchanged since start)
  std::vector<KbFact> facts;  ///< sorted
  nlohmann::json properties = nlohmann::json::object();  ///< free data outside the domain
};

/// What a write asks for. `facts` are the object's facts in compiled form (the first argument
/// must be the object); a unary object fluent may instead be given as `attributes[fluent]`.
struct KbObjectSpec {
  std::string name;
  std::string type;
  std::vector<KbFact> facts;
  nlohmann::json properties = nlohmann::json::object();
};

/// A partial update (HTTP PATCH): set or unset unary fluents, add or remove facts, merge
/// properties (RFC 7386: a null member deletes).
struct KbPatch {
  std::vector<std::pair<std::string, std::optional<std::string>>> attributes;  ///< nullopt: unset
  std::vector<KbFact> add;
  std::vector<KbFact> remove;
  nlohmann::json properties = nlohmann::json::object();
};

/// One acknowledged write.
struct KbChange {
  enum class Op : std::uint8_t { Add, Update, Remove };
  std::int64_t revision = 0;
  Op op = Op::Add;
  std::string object;           ///< the object written
  std::string type;             ///< its type (before removal for Remove)
  std::vector<KbFact> added;    ///< facts that became true (sorted)
  std::vector<KbFact> removed;  ///< facts that became false, incl. facts of other objects that
                                ///< named a removed object (sorted)
  bool properties_changed = false;
  std::optional<KbObject> state;  ///< the object after the change (none after Remove)
};

const char* toString(KbChange::Op op);

/// Selects objects; empty fields match everything.
struct KbQuery {
  std::string type;       ///< objects of this type or a subtype
  std::string attribute;  ///< objects with a fact of this predicate/fluent as first argument
  std::string value;      ///< with `attribute`: whose fact's last argument is this object
  std::string mentions;   ///< objects having a fact that names this object
};

struct KnowledgeBaseOptions {
  /// true: synchronous=FULL (a commit survives power loss); false: NORMAL (survives a killed
  /// process, not power loss; faster). Acknowledged writes are committed in both cases.
  bool synchronous_full = true;
};

/// JSON of an object: {name, type, constant, revision, attributes:{fluent: value},
/// relations:[[predicate, args...]], properties}. Unary fluents appear in `attributes`, all
/// other facts in `relations`.
nlohmann::json toJson(const Domain& domain, const KbObject& object);
nlohmann::json toJson(const KbFact& fact);
/// {revision, op, object, type, added, removed, predicates, objects, properties_changed, state};
/// `predicates` and `objects` list every predicate and object named by the added and removed
/// facts (plus the object itself), so a subscriber can tell whether it is affected.
nlohmann::json toJson(const Domain& domain, const KbChange& change);
KbChange changeFromJson(const nlohmann::json& j);
/// Parses {name, type, attributes, relations, properties}; throws KbError (400) on bad shape.
/// `name` is taken from `default_name` when the JSON has none.
KbObjectSpec parseObjectSpec(const Domain& domain, const nlohmann::json& j,
                             const std::string& default_name = "");
/// Parses {attributes, add, remove, properties}; throws KbError (400) on bad shape.
KbPatch parsePatch(const Domain& domain, const nlohmann::json& j);
/// Parses ["predicate", "arg", ...]; throws KbError (400).
KbFact parseFact(const nlohmann::json& j);

/// The knowledge base over one SQLite file and one domain. Thread-safe: reads share a lock,
/// writes are serialized.
class KnowledgeBase {
 public:
  using ChangeListener = std::function<void(const KbChange&)>;

  /// Opens (or creates) `database` for `domain`; loads the stored state. Throws
  /// std::runtime_error naming the file when it cannot be opened, belongs to another domain, or
  /// holds facts the domain does not allow.
  KnowledgeBase(Domain domain, const std::filesystem::path& database,
                KnowledgeBaseOptions options = {});
  ~KnowledgeBase();
  KnowledgeBase(const KnowledgeBase&) = delete;
  KnowledgeBase& operator=(const KnowledgeBase&) = delete;

  const Domain& domain() const { return domain_; }
  const std::filesystem::path& databasePath() const { return database_path_; }
  /// Revision of the last committed change (0 for an empty database).
  std::int64_t revision() const;
  std::size_t objectCount() const;

  /// Adds every object and initial fact of `problem` (one Add change per problem object,
  /// Update changes for constants with facts), all in one transaction. Returns the revision.
  std::int64_t importProblem(const Problem& problem);

  /// Adds an object. Throws KbError: 400 invalid, 409 exists. Returns the change.
  KbChange add(const KbObjectSpec& spec);
  /// Replaces an object's type, facts and properties. `expected_revision`: fail with 409 unless
  /// the object is at this revision. Throws KbError 400/404/409.
  KbChange replace(const KbObjectSpec& spec, std::optional<std::int64_t> expected_revision = {});
  /// Applies a partial update. Throws KbError 400/404/409.
  KbChange patch(const std::string& name, const KbPatch& patch,
                 std::optional<std::int64_t> expected_revision = {});
  /// Removes an object and every fact that names it. Throws KbError 400 (constant), 404, 409.
  KbChange remove(const std::string& name, std::optional<std::int64_t> expected_revision = {});

  std::optional<KbObject> get(const std::string& name) const;
  std::vector<KbObject> query(const KbQuery& query) const;
  /// Changes with revision > since, oldest first, at most `limit`.
  std::vector<KbChange> changesSince(std::int64_t since, std::size_t limit = 1000) const;
  /// Blocks until revision() > since or `timeout` passed; returns revision().
  std::int64_t waitForRevision(std::int64_t since, std::chrono::milliseconds timeout) const;

  /// Called after each commit, in revision order, while writes are held off.
  void setChangeListener(ChangeListener listener);
  /// Runs `fn(changes since `since`, current revision)` while writes are held off, so a
  /// subscriber can take the backlog and register for live changes without a gap or a duplicate.
  void withChangesSince(
      std::int64_t since,
      const std::function<void(const std::vector<KbChange>&, std::int64_t)>& fn) const;

  /// The current state as PDDL problem text: problem objects by type, every fact in :init
  /// (fluents as `(= (f a) v)`), the given goal (default `(and)`), and `(:metric minimize
  /// (total-cost))` when the domain has action costs.
  std::string toPddl(const std::string& problem_name = "kb-state",
                     const std::string& goal = "(and)") const;
  /// The current state as a parsed Problem (parses toPddl; throws PddlError on a bad goal).
  Problem toProblem(const std::string& problem_name = "kb-state",
                    const std::string& goal = "(and)") const;

 private:
  struct Impl;
  Domain domain_;
  std::filesystem::path database_path_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mobimo::assist
