#include "mobimo/assist/menu.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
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

void GoalMenu::buildRoot() {
  const auto t0 = std::chrono::steady_clock::now();
  Level root;
  for (std::size_t s = 0; s < assistant_->schemas().size(); ++s) {
    const auto& cands = assistant_->candidates(static_cast<int>(s));
    if (cands.empty()) continue;
    MenuEntry e;
    e.kind = MenuEntry::Kind::Schema;
    e.label = assistant_->schemas()[s].name;
    e.schema = static_cast<int>(s);
    e.subset.resize(cands.size());
    for (std::size_t k = 0; k < cands.size(); ++k) e.subset[k] = static_cast<int>(k);
    Level probe;
    probe.schema = e.schema;
    probe.any.assign(assistant_->schemas()[s].parameters.size(), 0);
    e.fully_specified = completes(probe, e.subset);
    root.entries.push_back(std::move(e));
  }
  levels_.push_back(std::move(root));
  last_build_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

int GoalMenu::nextParam(const Level& level, const std::vector<int>& subset) const {
  const auto& cands = assistant_->candidates(level.schema);
  for (std::size_t p = 0; p < level.any.size(); ++p) {
    if (level.any[p] != 0) continue;
    const int first = cands[static_cast<std::size_t>(subset.front())].args[p];
    for (const int c : subset) {
      if (cands[static_cast<std::size_t>(c)].args[p] != first) return static_cast<int>(p);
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

struct Feature {
  int predicate = -1;                   // -1: typename, -2: identity
  int position = 0;                     // the refined object's position in the relation
  std::map<int, std::set<int>> blocks;  // value -> objects
  std::set<int> other;
  double gain = 0.0;
  bool overlapping = false;  // an object in several blocks: not a partition
  std::size_t numBlocks() const { return blocks.size() + (other.empty() ? 0 : 1); }
};

}  // namespace

void GoalMenu::buildRefinement(Level& level) {
  const auto& cands = assistant_->candidates(level.schema);
  const auto p = static_cast<std::size_t>(level.param);
  std::map<int, std::vector<int>> by_object;
  for (const int c : level.remaining) {
    by_object[cands[static_cast<std::size_t>(c)].args[p]].push_back(c);
  }
  const Problem& problem = assistant_->problem();
  const Domain& domain = assistant_->domain();
  // features: typename, binary relations of the current state, identity
  Feature type_feature;
  std::map<std::pair<int, int>, Feature> relations;
  Feature identity;
  identity.predicate = -2;
  for (const auto& [o, list] : by_object) {
    const auto& types = problem.objects[static_cast<std::size_t>(o)].types;
    type_feature.blocks[types.empty() ? 0 : types.front()].insert(o);
    identity.blocks[o].insert(o);
    for (const GroundAtom& a : assistant_->state().atomsOf(o)) {
      if (a.args.size() != 2 || a.args[0] == a.args[1]) continue;
      const int pos = a.args[0] == o ? 0 : 1;
      Feature& f = relations[{a.predicate, pos}];
      f.predicate = a.predicate;
      f.position = pos;
      f.blocks[a.args[static_cast<std::size_t>(1 - pos)]].insert(o);
    }
  }
  const double n = static_cast<double>(level.remaining.size());
  const auto count = [&](const std::set<int>& objects) {
    std::size_t k = 0;
    for (const int o : objects) k += by_object[o].size();
    return static_cast<double>(k);
  };
  const auto score = [&](Feature& f) {
    for (const auto& [o, list] : by_object) {
      int in = 0;
      for (const auto& [v, objs] : f.blocks) in += static_cast<int>(objs.count(o));
      if (in == 0) f.other.insert(o);
      if (in > 1) f.overlapping = true;
    }
    double h = std::log2(n);
    for (const auto& [v, objs] : f.blocks) {
      const double nb = count(objs);
      if (nb > 0) h -= nb / n * std::log2(nb);
    }
    if (!f.other.empty()) {
      const double nb = count(f.other);
      h -= nb / n * std::log2(nb);
    }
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

  ReferenceIndex& refs = assistant_->references();
  const auto subsetOf = [&](const std::set<int>& objects) {
    std::vector<int> s;
    for (const int o : objects) s.insert(s.end(), by_object[o].begin(), by_object[o].end());
    std::sort(s.begin(), s.end());
    return s;
  };
  std::vector<MenuEntry> entries;
  for (const auto& [value, objects] : best->blocks) {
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
    e.subset = subsetOf(objects);
    e.fully_specified = completes(level, e.subset);
    entries.push_back(std::move(e));
  }
  std::sort(entries.begin(), entries.end(),
            [](const MenuEntry& a, const MenuEntry& b) { return a.label < b.label; });
  if (!best->other.empty()) {
    MenuEntry e;
    e.kind = MenuEntry::Kind::Other;
    e.label = "other";
    e.subset = subsetOf(best->other);
    e.fully_specified = completes(level, e.subset);
    entries.push_back(std::move(e));
  }
  MenuEntry any;
  any.kind = MenuEntry::Kind::Any;
  any.label = "any";
  any.subset = level.remaining;
  Level probe = level;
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
  const auto& cands = assistant_->candidates(level.schema);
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
  const auto& cands = assistant_->candidates(level.schema);
  std::string text = s.name;
  for (std::size_t p = 0; p < s.parameters.size(); ++p) {
    std::set<int> values;
    for (const int c : level.remaining) values.insert(cands[static_cast<std::size_t>(c)].args[p]);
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

}  // namespace mobimo::assist
