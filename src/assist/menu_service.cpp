#include "mobimo/assist/menu_service.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <optional>
#include <stdexcept>

namespace mobimo::assist {

namespace {

ObjectFact toObjectFact(const KbFact& f) {
  return {f.predicate, f.args};
}

// The revision toPddl records in its first line ("; state of the knowledge base at revision N").
std::int64_t recordedRevision(const std::string& pddl) {
  const std::string marker = "at revision ";
  const std::size_t at = pddl.find(marker);
  const std::size_t line_end = pddl.find('\n');
  if (at == std::string::npos || (line_end != std::string::npos && at > line_end)) {
    throw std::runtime_error("knowledge base export does not record its revision");
  }
  std::int64_t revision = 0;
  const char* begin = pddl.data() + at + marker.size();
  const auto [end, ec] = std::from_chars(begin, pddl.data() + pddl.size(), revision);
  if (ec != std::errc() || end == begin) {
    throw std::runtime_error("knowledge base export has a malformed revision");
  }
  return revision;
}

}  // namespace

KbSnapshot snapshotOf(const KnowledgeBase& kb) {
  const std::string text = kb.toPddl();
  return {parseProblem(text, kb.domain(), "<knowledge base>"), recordedRevision(text)};
}

ObjectChange toObjectChange(const KbChange& change) {
  ObjectChange c;
  c.op = change.op == KbChange::Op::Add      ? ObjectChange::Op::Add
         : change.op == KbChange::Op::Remove ? ObjectChange::Op::Remove
                                             : ObjectChange::Op::Update;
  c.name = change.object;
  c.type = change.type;
  for (const KbFact& f : change.added) c.added.push_back(toObjectFact(f));
  // A remove's facts are every fact naming the object, which applyObjectChange drops itself.
  if (change.op == KbChange::Op::Remove) return c;
  for (const KbFact& f : change.removed) {
    // an old fluent value is replaced by the new one in `added` already (listing it twice would
    // count it twice)
    const bool replaced = std::any_of(change.added.begin(), change.added.end(), [&](const auto& a) {
      return a.predicate == f.predicate && a.args.size() == f.args.size() && !a.args.empty() &&
             std::equal(a.args.begin(), a.args.end() - 1, f.args.begin());
    });
    if (!replaced) c.removed.push_back(toObjectFact(f));
  }
  return c;
}

struct MenuService::State {
  std::unique_ptr<GoalAssistant> assistant;
  std::unique_ptr<GoalMenu> menu;
  std::int64_t revision = 0;
  bool stale = false;
  std::string stale_reason;
  std::map<std::int64_t, KbChange> held;  ///< changes ahead of revision + 1
  nlohmann::json last_change;             ///< null until the first change
  std::optional<nlohmann::json> plan;     ///< of the finished goal, until the next change
  std::uint64_t generation = 0;           ///< counts menu moves and state changes
  double last_change_ms = 0.0;
};

MenuService::MenuService(const Domain& domain, const Problem& problem, std::int64_t revision,
                         MenuServiceOptions options)
    : domain_(domain), options_(std::move(options)), state_(std::make_unique<State>()) {
  resync(problem, revision);
}

MenuService::~MenuService() = default;

void MenuService::resync(const Problem& problem, std::int64_t revision) {
  auto assistant = std::make_unique<GoalAssistant>(domain_, problem, options_.assistant);
  auto menu = std::make_unique<GoalMenu>(*assistant, options_.menu);
  const std::lock_guard lock(mutex_);
  State& s = *state_;
  // the menu points at the assistant: replace the menu first
  s.menu = std::move(menu);
  s.assistant = std::move(assistant);
  s.revision = revision;
  s.stale = false;
  s.stale_reason.clear();
  s.plan.reset();
  ++s.generation;
  s.held.erase(s.held.begin(), s.held.upper_bound(revision));
  while (!s.stale && !s.held.empty() && s.held.begin()->first == s.revision + 1) {
    const KbChange next = std::move(s.held.begin()->second);
    s.held.erase(s.held.begin());
    MenuChangeResult ignored;
    try {
      applyOne(next, ignored);
    } catch (const std::exception&) {
      // marked stale by applyOne; the next resync starts over
    }
    s.revision = next.revision;
  }
}

std::int64_t MenuService::revision() const {
  const std::lock_guard lock(mutex_);
  return state_->revision;
}

double MenuService::lastChangeMs() const {
  const std::lock_guard lock(mutex_);
  return state_->last_change_ms;
}

bool MenuService::stale() const {
  const std::lock_guard lock(mutex_);
  return state_->stale;
}

nlohmann::json MenuService::command(std::string_view name) {
  const auto c = parseMenuCommand(name);
  if (!c) {
    throw std::invalid_argument("unknown menu command '" + std::string(name) +
                                "' (use up, down, select, back or rest)");
  }
  std::unique_lock lock(mutex_);
  const bool applied = state_->menu->command(*c);
  if (applied) {
    state_->plan.reset();
    ++state_->generation;
  }
  nlohmann::json j = viewWithPlan(lock);
  j["applied"] = applied;
  return j;
}

nlohmann::json MenuService::view() {
  std::unique_lock lock(mutex_);
  return viewWithPlan(lock);
}

nlohmann::json MenuService::viewWithPlan(std::unique_lock<std::mutex>& lock) {
  State& s = *state_;
  nlohmann::json j = s.menu->view();
  j["kb_revision"] = s.revision;
  j["generation"] = s.generation;  // orders views: a client keeps the one of highest generation
  j["stale"] = s.stale;
  if (s.stale) j["stale_reason"] = s.stale_reason;
  j["last_change"] = s.last_change;
  if (!s.menu->finished() || !options_.plan_when_finished) return j;
  if (s.plan) {
    j["plan"] = *s.plan;
    return j;
  }
  // Plan without the lock: the knowledge base's change listener must not wait for a search.
  const Problem goal_problem = s.assistant->goalProblem(s.menu->result());
  const std::uint64_t generation = s.generation;
  lock.unlock();
  const PlanResult r = planProblem(domain_, goal_problem, options_.planner);
  const nlohmann::json plan = {
      {"status", toString(r.status)}, {"steps", r.plan},          {"cost", r.cost},
      {"length", r.plan.size()},      {"search_ms", r.search_ms}, {"ground_ms", r.ground_ms}};
  lock.lock();
  if (s.generation == generation) s.plan = plan;  // else the menu or the state moved on
  j["plan"] = plan;
  return j;
}

nlohmann::json MenuService::candidates() const {
  const std::lock_guard lock(mutex_);
  const GoalAssistant& a = *state_->assistant;
  nlohmann::json out = nlohmann::json::object();
  for (std::size_t s = 0; s < a.schemas().size(); ++s) {
    const CandidateSet& set = a.candidates(static_cast<int>(s));
    if (set.empty()) continue;
    std::vector<std::string> names;
    for (const GoalCandidate& c : set) names.push_back(a.candidateName(c));
    std::sort(names.begin(), names.end());
    out[a.schemas()[s].name] = names;
  }
  return out;
}

MenuChangeResult MenuService::applyKbChange(const nlohmann::json& change) {
  return applyKbChange(changeFromJson(change));
}

MenuChangeResult MenuService::applyKbChange(const KbChange& change) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::lock_guard lock(mutex_);
  MenuChangeResult result = applyInOrder(change);
  result.revision = state_->revision;
  result.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  state_->last_change_ms = result.ms;
  return result;
}

MenuChangeResult MenuService::applyInOrder(const KbChange& change) {
  State& s = *state_;
  MenuChangeResult result;
  // stale: the next resync takes a snapshot that contains this change or replays it
  if (s.stale) return result;
  if (change.revision <= 0) {  // a change without a revision (not from a knowledge base)
    applyOne(change, result);
    return result;
  }
  if (change.revision <= s.revision) return result;
  if (change.revision > s.revision + 1) {
    s.held.emplace(change.revision, change);
    return result;
  }
  applyOne(change, result);
  s.revision = change.revision;
  while (!s.stale && !s.held.empty() && s.held.begin()->first == s.revision + 1) {
    const KbChange next = std::move(s.held.begin()->second);
    s.held.erase(s.held.begin());
    applyOne(next, result);
    s.revision = next.revision;
  }
  return result;
}

void MenuService::applyOne(const KbChange& change, MenuChangeResult& result) {
  State& s = *state_;
  const auto markStale = [&](const std::string& reason) {
    s.stale = true;
    s.stale_reason = "revision " + std::to_string(change.revision) + ": " + reason;
    s.held.clear();
  };
  if (change.op == KbChange::Op::Update) {
    if (change.added.empty() && change.removed.empty()) {  // properties only: no state change
      result.changes_applied += 1;
      return;
    }
    // a PUT may change the type, which the assistant's objects cannot: rebuild from a snapshot
    const auto o = s.assistant->problem().findObject(change.object);
    if (o && s.assistant->present(*o) && !change.type.empty()) {
      const auto& types = s.assistant->problem().objects[static_cast<std::size_t>(*o)].types;
      if (types.empty() ||
          domain_.types[static_cast<std::size_t>(types.front())].name != change.type) {
        markStale("the type of '" + change.object + "' changed to '" + change.type + "'");
        return;
      }
    }
  }
  ChangeReport report;
  try {
    report = s.assistant->applyObjectChange(toObjectChange(change));
  } catch (const std::exception& e) {
    markStale(e.what());
    throw std::invalid_argument("menu: change " + std::to_string(change.revision) + " of '" +
                                change.object + "': " + e.what());
  }
  const int rebuilt = s.menu->refresh(report);
  s.plan.reset();
  ++s.generation;
  result.applied = true;
  result.changes_applied += 1;
  result.references_invalidated += report.references_invalidated;
  result.root_entries_rebuilt += rebuilt;
  result.assistant_ms += report.ms;
  for (const int schema : report.schemas_changed) {
    if (std::find(result.schemas_changed.begin(), result.schemas_changed.end(), schema) ==
        result.schemas_changed.end())
      result.schemas_changed.push_back(schema);
  }
  std::sort(result.schemas_changed.begin(), result.schemas_changed.end());
  nlohmann::json schemas = nlohmann::json::array();
  for (const int schema : report.schemas_changed) {
    schemas.push_back(s.assistant->schemas()[static_cast<std::size_t>(schema)].name);
  }
  s.last_change = {
      {"revision", change.revision}, {"op", toString(change.op)},
      {"object", change.object},     {"references_invalidated", report.references_invalidated},
      {"schemas_changed", schemas},  {"root_entries_rebuilt", rebuilt},
      {"assistant_ms", report.ms}};
}

}  // namespace mobimo::assist
