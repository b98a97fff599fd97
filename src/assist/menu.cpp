#include "mobimo/assist/menu.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace mobimo::assist {

std::optional<MenuCommand> parseMenuCommand(std::string_view word) {
  if (word == "up" || word == "w") return MenuCommand::Up;
  if (word == "down" || word == "s") return MenuCommand::Down;
  if (word == "select" || word == "enter") return MenuCommand::Select;
  if (word == "back") return MenuCommand::Back;
  if (word == "rest") return MenuCommand::Rest;
  return std::nullopt;
}

GoalMenu::GoalMenu(GoalAssistant& assistant, const MenuOptions& options)
    : assistant_(&assistant), options_(options) {
  reset();
}

void GoalMenu::reset() {
  levels_.clear();
  buildRoot();
}

MenuEntry GoalMenu::schemaEntry(int schema) const {
  const CandidateSet& cands = assistant_->candidates(schema);
  MenuEntry e;
  e.kind = MenuEntry::Kind::Schema;
  e.label = assistant_->schemas()[static_cast<std::size_t>(schema)].name;
  e.schema = schema;
  e.subset.resize(cands.size());
  for (std::size_t k = 0; k < cands.size(); ++k) e.subset[k] = static_cast<int>(k);
  Level probe;
  probe.schema = schema;
  probe.any.assign(cands.width(), 0);
  e.fully_specified = completes(probe, e.subset);
  return e;
}

void GoalMenu::buildRoot() {
  const auto t0 = std::chrono::steady_clock::now();
  Level root;
  for (std::size_t s = 0; s < assistant_->schemas().size(); ++s) {
    if (assistant_->candidates(static_cast<int>(s)).empty()) continue;
    root.entries.push_back(schemaEntry(static_cast<int>(s)));
  }
  levels_.push_back(std::move(root));
  last_build_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

int GoalMenu::nextParam(const Level& level, const std::vector<int>& subset) const {
  const CandidateSet& cands = assistant_->candidates(level.schema);
  for (std::size_t p = 0; p < level.any.size(); ++p) {
    if (level.any[p] != 0) continue;
    const int first = cands.arg(static_cast<std::size_t>(subset.front()), p);
    for (const int c : subset) {
      if (cands.arg(static_cast<std::size_t>(c), p) != first) return static_cast<int>(p);
    }
  }
  return -1;
}

bool GoalMenu::completes(const Level& level, const std::vector<int>& subset) const {
  return !subset.empty() && nextParam(level, subset) < 0;
}

void GoalMenu::push(Level level) {
  const auto t0 = std::chrono::steady_clock::now();
  level.param = nextParam(level, level.remaining);
  level.finished = level.param < 0;
  level.entries.clear();
  level.cursor = 0;
  if (!level.finished) buildRefinement(level);
  MenuEntry back;
  back.kind = MenuEntry::Kind::Back;
  back.label = "back";
  level.entries.push_back(std::move(back));
  levels_.push_back(std::move(level));
  last_build_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

namespace {

// A way to split the objects of the refined parameter: each object gets one value (a block) or
// none ("other"); an object with several values makes the feature overlapping (not a partition).
struct Feature {
  int predicate = -1;         // -1: typename, -2: identity
  int position = 0;           // the refined object's position in the relation
  std::vector<int> value_of;  // per distinct object (index into `objects`): -1 none
  bool overlapping = false;
  std::map<int, double> block_weight;  // value -> candidates
  double other_weight = 0.0;
  double gain = 0.0;
  std::size_t numBlocks() const { return block_weight.size() + (other_weight > 0 ? 1 : 0); }
};

}  // namespace

void GoalMenu::buildRefinement(Level& level) {
  const CandidateSet& cands = assistant_->candidates(level.schema);
  const auto p = static_cast<std::size_t>(level.param);
  const Problem& problem = assistant_->problem();
  const Domain& domain = assistant_->domain();
  // distinct objects of the parameter and their candidate counts
  std::vector<int> slot(problem.objects.size(), -1);
  std::vector<int> objects;
  std::vector<double> weight;
  for (const int c : level.remaining) {
    const int o = cands.arg(static_cast<std::size_t>(c), p);
    int& s = slot[static_cast<std::size_t>(o)];
    if (s < 0) {
      s = static_cast<int>(objects.size());
      objects.push_back(o);
      weight.push_back(0.0);
    }
    weight[static_cast<std::size_t>(s)] += 1.0;
  }
  const std::size_t m = objects.size();
  // features: typename, binary relations of the current state, identity
  Feature type_feature;
  type_feature.value_of.assign(m, -1);
  Feature identity;
  identity.predicate = -2;
  identity.value_of.assign(m, -1);
  std::map<std::pair<int, int>, Feature> relations;
  const auto assign = [](Feature& f, std::size_t k, int value) {
    if (f.value_of[k] >= 0 && f.value_of[k] != value) f.overlapping = true;
    f.value_of[k] = value;
  };
  for (std::size_t k = 0; k < m; ++k) {
    const int o = objects[k];
    const auto& types = problem.objects[static_cast<std::size_t>(o)].types;
    type_feature.value_of[k] = types.empty() ? 0 : types.front();
    identity.value_of[k] = o;
    for (const GroundAtom& a : assistant_->state().atomsOf(o)) {
      if (a.args.size() != 2 || a.args[0] == a.args[1]) continue;
      const int pos = a.args[0] == o ? 0 : 1;
      Feature& f = relations[{a.predicate, pos}];
      if (f.value_of.empty()) {
        f.predicate = a.predicate;
        f.position = pos;
        f.value_of.assign(m, -1);
      }
      assign(f, k, a.args[static_cast<std::size_t>(1 - pos)]);
    }
  }
  const double n = static_cast<double>(level.remaining.size());
  const auto score = [&](Feature& f) {
    for (std::size_t k = 0; k < m; ++k) {
      if (f.value_of[k] < 0) {
        f.other_weight += weight[k];
      } else {
        f.block_weight[f.value_of[k]] += weight[k];
      }
    }
    double h = std::log2(n);
    for (const auto& [v, nb] : f.block_weight) h -= nb / n * std::log2(nb);
    if (f.other_weight > 0) h -= f.other_weight / n * std::log2(f.other_weight);
    f.gain = h;
  };
  std::vector<Feature*> features = {&type_feature};
  for (auto& [key, f] : relations) features.push_back(&f);
  features.push_back(&identity);
  Feature* best = nullptr;
  Feature* fewest = nullptr;
  for (Feature* f : features) {
    score(*f);
    if (f->numBlocks() < 2 || f->overlapping) continue;
    if (fewest == nullptr || f->numBlocks() < fewest->numBlocks()) fewest = f;
    if (f->numBlocks() > static_cast<std::size_t>(options_.max_entries)) continue;
    if (best == nullptr || f->gain > best->gain + 1e-9) best = f;
  }
  if (best == nullptr) best = fewest != nullptr ? fewest : &identity;

  // one entry per block (sorted by label), then other and any; subsets in candidate order
  ReferenceIndex& refs = assistant_->references();
  std::map<int, std::size_t> entry_of;  // value -> entry
  std::vector<MenuEntry> entries;
  for (const auto& [value, nb] : best->block_weight) {
    MenuEntry e;
    e.kind = MenuEntry::Kind::Refinement;
    if (best->predicate == -1) {
      e.label = domain.types[static_cast<std::size_t>(value)].name;
    } else if (best->predicate == -2) {
      e.label = refs.describe(value);
    } else {
      const std::string& pred = domain.predicates[static_cast<std::size_t>(best->predicate)].name;
      e.label = best->position == 0 ? pred + " " + refs.describe(value)
                                    : "(" + pred + " " + refs.describe(value) + " it)";
    }
    e.subset.reserve(static_cast<std::size_t>(nb));
    entry_of[value] = entries.size();
    entries.push_back(std::move(e));
  }
  MenuEntry other;
  other.kind = MenuEntry::Kind::Other;
  other.label = "other";
  for (const int c : level.remaining) {
    const int o = cands.arg(static_cast<std::size_t>(c), p);
    const int value = best->value_of[static_cast<std::size_t>(slot[static_cast<std::size_t>(o)])];
    (value < 0 ? other : entries[entry_of[value]]).subset.push_back(c);
  }
  for (MenuEntry& e : entries) e.fully_specified = completes(level, e.subset);
  std::sort(entries.begin(), entries.end(),
            [](const MenuEntry& a, const MenuEntry& b) { return a.label < b.label; });
  if (!other.subset.empty()) {
    other.fully_specified = completes(level, other.subset);
    entries.push_back(std::move(other));
  }
  MenuEntry any;
  any.kind = MenuEntry::Kind::Any;
  any.label = "any";
  any.subset = level.remaining;
  Level probe;
  probe.schema = level.schema;
  probe.any = level.any;
  probe.any[p] = 1;
  any.fully_specified = completes(probe, any.subset);
  entries.push_back(std::move(any));
  level.entries = std::move(entries);
}

bool GoalMenu::command(MenuCommand c) {
  Level& level = levels_.back();
  const int n = static_cast<int>(level.entries.size());
  switch (c) {
    case MenuCommand::Rest:
      return false;
    case MenuCommand::Up:
      if (n <= 1) return false;
      level.cursor = (level.cursor + n - 1) % n;
      return true;
    case MenuCommand::Down:
      if (n <= 1) return false;
      level.cursor = (level.cursor + 1) % n;
      return true;
    case MenuCommand::Back:
      if (levels_.size() <= 1) return false;
      levels_.pop_back();
      return true;
    case MenuCommand::Select:
      break;
  }
  if (n == 0) return false;
  const MenuEntry entry = level.entries[static_cast<std::size_t>(level.cursor)];
  switch (entry.kind) {
    case MenuEntry::Kind::Back:
      return command(MenuCommand::Back);
    case MenuEntry::Kind::Schema: {
      Level next;
      next.schema = entry.schema;
      next.remaining = entry.subset;
      next.any.assign(
          assistant_->schemas()[static_cast<std::size_t>(entry.schema)].parameters.size(), 0);
      next.label = entry.label;
      push(std::move(next));
      return true;
    }
    case MenuEntry::Kind::Any: {
      Level next = level;
      next.any[static_cast<std::size_t>(level.param)] = 1;
      next.label = "any";
      push(std::move(next));
      return true;
    }
    case MenuEntry::Kind::Refinement:
    case MenuEntry::Kind::Other: {
      Level next = level;
      next.remaining = entry.subset;
      next.label = entry.label;
      push(std::move(next));
      return true;
    }
  }
  return false;
}

std::vector<GoalCandidate> GoalMenu::result() const {
  const Level& level = levels_.back();
  std::vector<GoalCandidate> out;
  if (level.schema < 0) return out;
  const CandidateSet& cands = assistant_->candidates(level.schema);
  for (const int c : level.remaining) out.push_back(cands[static_cast<std::size_t>(c)]);
  return out;
}

std::vector<std::string> GoalMenu::path() const {
  std::vector<std::string> out;
  for (std::size_t k = 1; k < levels_.size(); ++k) out.push_back(levels_[k].label);
  return out;
}

std::string GoalMenu::goalText() const {
  const Level& level = levels_.back();
  if (level.schema < 0) return "";
  const GoalSchema& s = assistant_->schemas()[static_cast<std::size_t>(level.schema)];
  const Action& a = assistant_->domain().actions[static_cast<std::size_t>(s.action)];
  const CandidateSet& cands = assistant_->candidates(level.schema);
  std::string text = s.name;
  for (std::size_t p = 0; p < s.parameters.size(); ++p) {
    std::set<int> values;
    for (const int c : level.remaining) values.insert(cands.arg(static_cast<std::size_t>(c), p));
    const std::string& var = a.variables[static_cast<std::size_t>(s.parameters[p])].name;
    if (values.size() == 1) {
      const std::string d = assistant_->references().describe(*values.begin());
      text += d.find(' ') == std::string::npos ? " " + d : " (" + d + ")";
    } else if (level.any[p] != 0) {
      text += " any" + var;
    } else {
      text += " " + var;
    }
  }
  return text;
}

std::string GoalMenu::goalPddl() const {
  if (!finished()) return {};
  const Domain& domain = assistant_->domain();
  const Problem& problem = assistant_->problem();
  const auto object = [&](int o) { return problem.objects[static_cast<std::size_t>(o)].name; };
  std::vector<std::string> alternatives;
  for (const GoalCandidate& c : result()) {
    std::vector<std::string> atoms;
    for (const GroundAtom& g : assistant_->goalAtoms(c)) {
      const Predicate& p = domain.predicates[static_cast<std::size_t>(g.predicate)];
      std::string text = "(" + p.name;
      const std::size_t arity = p.is_fluent ? g.args.size() - 1 : g.args.size();
      for (std::size_t k = 0; k < arity; ++k) text += " " + object(g.args[k]);
      text += ")";
      if (p.is_fluent) text = "(= " + text + " " + object(g.args.back()) + ")";
      atoms.push_back(std::move(text));
    }
    if (atoms.empty()) continue;
    std::string conjunction = atoms.size() == 1 ? atoms.front() : "(and";
    if (atoms.size() > 1) {
      for (const std::string& a : atoms) conjunction += " " + a;
      conjunction += ")";
    }
    alternatives.push_back(std::move(conjunction));
  }
  if (alternatives.size() <= 1) return alternatives.empty() ? std::string() : alternatives.front();
  std::string disjunction = "(or";
  for (const std::string& a : alternatives) disjunction += " " + a;
  return disjunction + ")";
}

nlohmann::json GoalMenu::view() const {
  const Level& level = levels_.back();
  nlohmann::json entries = nlohmann::json::array();
  for (const MenuEntry& e : level.entries) {
    static const char* kinds[] = {"schema", "refinement", "other", "any", "back"};
    const bool arrow = !e.fully_specified && e.kind != MenuEntry::Kind::Back;
    entries.push_back({{"label", e.label},
                       {"kind", kinds[static_cast<int>(e.kind)]},
                       {"mark", e.fully_specified ? "check" : (arrow ? "arrow" : "")},
                       {"candidates", e.subset.size()}});
  }
  nlohmann::json j = {{"entries", entries},
                      {"cursor", level.cursor},
                      {"path", path()},
                      {"goal", goalText()},
                      {"fully_specified", level.finished},
                      {"candidates", level.remaining.size()}};
  if (level.schema >= 0 && level.param >= 0) {
    const GoalSchema& s = assistant_->schemas()[static_cast<std::size_t>(level.schema)];
    j["parameter"] = assistant_->domain()
                         .actions[static_cast<std::size_t>(s.action)]
                         .variables[static_cast<std::size_t>(
                             s.parameters[static_cast<std::size_t>(level.param)])]
                         .name;
  }
  if (level.finished) {
    nlohmann::json goals = nlohmann::json::array();
    for (const GoalCandidate& c : result()) goals.push_back(assistant_->candidateName(c));
    j["result"] = goals;
    j["goal_pddl"] = goalPddl();
  }
  return j;
}

std::string GoalMenu::render() const {
  std::ostringstream out;
  const Level& level = levels_.back();
  out << "goal: " << (level.schema < 0 ? std::string("(choose an action)") : goalText()) << "\n";
  for (std::size_t k = 0; k < level.entries.size(); ++k) {
    const MenuEntry& e = level.entries[k];
    const char* mark = e.fully_specified ? " [v]" : (e.kind == MenuEntry::Kind::Back ? "" : " ->");
    out << (static_cast<int>(k) == level.cursor ? "> " : "  ") << e.label << mark << "\n";
  }
  return out.str();
}

std::optional<std::vector<MenuCommand>> GoalMenu::descend(const std::vector<std::vector<char>>& ok,
                                                          int budget) const {
  const Level& level = levels_.back();
  if (level.finished) {
    const auto& mask = ok[static_cast<std::size_t>(level.schema)];
    const bool all = !level.remaining.empty() &&
                     std::all_of(level.remaining.begin(), level.remaining.end(),
                                 [&](int c) { return mask[static_cast<std::size_t>(c)] != 0; });
    return all ? std::optional<std::vector<MenuCommand>>(std::vector<MenuCommand>{}) : std::nullopt;
  }
  const int n = static_cast<int>(level.entries.size());
  std::optional<std::vector<MenuCommand>> best;
  for (int k = 0; k < n; ++k) {
    const MenuEntry& e = level.entries[static_cast<std::size_t>(k)];
    if (e.kind == MenuEntry::Kind::Back) continue;
    // results below an entry are subsets of its candidates
    const auto& mask = ok[static_cast<std::size_t>(level.schema < 0 ? e.schema : level.schema)];
    if (std::none_of(e.subset.begin(), e.subset.end(),
                     [&](int c) { return mask[static_cast<std::size_t>(c)] != 0; }))
      continue;
    const int down = (k - level.cursor + n) % n;
    const int up = (level.cursor - k + n) % n;
    const int moves = std::min(down, up);
    const int limit = best ? static_cast<int>(best->size()) : budget;
    if (moves + 1 >= limit) continue;
    GoalMenu child = *this;
    std::vector<MenuCommand> seq(static_cast<std::size_t>(moves),
                                 down <= up ? MenuCommand::Down : MenuCommand::Up);
    for (const MenuCommand c : seq) child.command(c);
    child.command(MenuCommand::Select);
    seq.push_back(MenuCommand::Select);
    auto rest = child.descend(ok, limit - moves - 1);
    if (!rest) continue;
    seq.insert(seq.end(), rest->begin(), rest->end());
    if (!best || seq.size() < best->size()) best = std::move(seq);
  }
  return best;
}

std::vector<MenuCommand> GoalMenu::shortestCommands(
    const std::function<bool(const GoalCandidate&)>& acceptable) const {
  std::vector<std::vector<char>> ok(assistant_->schemas().size());
  for (std::size_t s = 0; s < ok.size(); ++s) {
    const CandidateSet& cands = assistant_->candidates(static_cast<int>(s));
    ok[s].resize(cands.size());
    for (std::size_t k = 0; k < cands.size(); ++k) ok[s][k] = acceptable(cands[k]) ? 1 : 0;
  }
  // go back j levels (one command each), then down the refinement tree
  std::optional<std::vector<MenuCommand>> best;
  GoalMenu menu = *this;
  for (std::size_t j = 0; j < levels_.size(); ++j) {
    const int limit = best ? static_cast<int>(best->size()) : std::numeric_limits<int>::max();
    if (static_cast<int>(j) < limit) {
      if (auto down = menu.descend(ok, limit - static_cast<int>(j))) {
        std::vector<MenuCommand> seq(j, MenuCommand::Back);
        seq.insert(seq.end(), down->begin(), down->end());
        if (!best || seq.size() < best->size()) best = std::move(seq);
      }
    }
    menu.command(MenuCommand::Back);
  }
  return best ? *best : std::vector<MenuCommand>{};
}

int GoalMenu::refresh(const ChangeReport& report) {
  const auto changed = [&](int schema) {
    return std::binary_search(report.schemas_changed.begin(), report.schemas_changed.end(), schema);
  };
  if (levels_.size() > 1 && changed(levels_.back().schema)) levels_.resize(1);
  Level& root = levels_.front();
  std::vector<MenuEntry> entries;
  int rebuilt = 0;
  std::size_t old = 0;
  for (std::size_t s = 0; s < assistant_->schemas().size(); ++s) {
    const int schema = static_cast<int>(s);
    const bool had = old < root.entries.size() && root.entries[old].schema == schema;
    if (!changed(schema)) {
      if (had) entries.push_back(std::move(root.entries[old]));
    } else if (!assistant_->candidates(schema).empty()) {
      entries.push_back(schemaEntry(schema));
      ++rebuilt;
    }
    if (had) ++old;
  }
  root.entries = std::move(entries);
  root.cursor = std::min(root.cursor, std::max(0, static_cast<int>(root.entries.size()) - 1));
  return rebuilt;
}

}  // namespace mobimo::assist
