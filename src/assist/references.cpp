#include "mobimo/assist/references.hpp"

#include <algorithm>
#include <map>
#include <set>

namespace mobimo::assist {

std::size_t GroundAtomHash::operator()(const GroundAtom& a) const noexcept {
  std::uint64_t h = 0x9e3779b97f4a7c15ULL ^ static_cast<std::uint64_t>(a.predicate);
  for (const int x : a.args) {
    h ^= static_cast<std::uint64_t>(x) + 0x9e3779b97f4a7c15ULL + (h << 6U) + (h >> 2U);
  }
  return static_cast<std::size_t>(h);
}

WorldState::WorldState(const std::vector<GroundAtom>& atoms, std::size_t /*num_objects*/) {
  for (const GroundAtom& a : atoms) add(a);
}

bool WorldState::add(const GroundAtom& atom) {
  if (!set_.insert(atom).second) return false;
  for (const int o : atom.args) {
    auto& list = by_object_[o];
    if (std::find(list.begin(), list.end(), atom) == list.end()) list.push_back(atom);
  }
  return true;
}

bool WorldState::remove(const GroundAtom& atom) {
  return set_.erase(atom) != 0;
}

std::vector<GroundAtom> WorldState::atomsOf(int o) const {
  std::vector<GroundAtom> out;
  const auto it = by_object_.find(o);
  if (it == by_object_.end()) return out;
  for (const GroundAtom& a : it->second) {
    if (holds(a)) out.push_back(a);
  }
  std::sort(out.begin(), out.end());  // canonical: independent of the insertion history
  return out;
}

std::vector<int> Reference::mentioned() const {
  std::vector<int> out;
  if (kind == Kind::Individual) return out;
  for (const ReferenceFact& f : facts) {
    for (const int x : f.args) {
      if (x != kSelf) out.push_back(x);
    }
  }
  return out;
}

ReferenceIndex::ReferenceIndex(const Domain& domain, const Problem& problem)
    : domain_(domain),
      problem_(problem),
      state_(problem.init, problem.objects.size()),
      by_type_(problem.objectsByType(domain)) {}

int ReferenceIndex::mainType(int o) const {
  const auto& types = problem_.objects[static_cast<std::size_t>(o)].types;
  return types.empty() ? 0 : types.front();
}

namespace {

GroundAtom substitute(const ReferenceFact& f, int self) {
  GroundAtom a{f.predicate, f.args};
  for (int& x : a.args) {
    if (x == Reference::kSelf) x = self;
  }
  return a;
}

}  // namespace

bool ReferenceIndex::satisfies(int o, const Reference& ref) const {
  if (ref.kind == Reference::Kind::Individual) return o == ref.object;
  if (!problem_.isOfType(domain_, o, ref.type)) return false;
  return std::all_of(ref.facts.begin(), ref.facts.end(),
                     [&](const ReferenceFact& f) { return state_.holds(substitute(f, o)); });
}

std::vector<int> ReferenceIndex::denotation(const Reference& ref) const {
  if (ref.kind == Reference::Kind::Individual) return {ref.object};
  std::vector<int> out;
  for (const int o : by_type_[static_cast<std::size_t>(ref.type)]) {
    if (satisfies(o, ref)) out.push_back(o);
  }
  std::sort(out.begin(), out.end());
  return out;
}

Reference ReferenceIndex::build(int o) const {
  Reference ref;
  ref.object = o;
  if (static_cast<std::size_t>(o) < domain_.constants.size()) return ref;  // named constant
  ref.type = mainType(o);
  std::vector<int> remaining = by_type_[static_cast<std::size_t>(ref.type)];
  if (remaining.size() == 1) {
    ref.kind = Reference::Kind::Typename;
    return ref;
  }
  // candidate facts: the true atoms mentioning o, with o replaced by the free variable
  std::vector<ReferenceFact> facts;
  for (const GroundAtom& a : state_.atomsOf(o)) {
    ReferenceFact f{a.predicate, a.args};
    for (int& x : f.args) {
      if (x == o) x = Reference::kSelf;
    }
    if (std::find(facts.begin(), facts.end(), f) == facts.end()) facts.push_back(std::move(f));
  }
  // greedy: add the fact that leaves the fewest objects of the type, up to three facts
  std::vector<ReferenceFact> chosen;
  for (int round = 0; round < 3 && remaining.size() > 1; ++round) {
    std::size_t best = facts.size();
    std::vector<int> best_left;
    for (std::size_t k = 0; k < facts.size(); ++k) {
      std::vector<int> left;
      for (const int x : remaining) {
        if (state_.holds(substitute(facts[k], x))) left.push_back(x);
      }
      if (left.size() < remaining.size() &&
          (best == facts.size() || left.size() < best_left.size())) {
        best = k;
        best_left = std::move(left);
      }
    }
    if (best == facts.size()) break;
    chosen.push_back(facts[best]);
    remaining = std::move(best_left);
  }
  if (remaining.size() != 1) return ref;  // not describable in three facts: use the name
  ref.kind = Reference::Kind::Relational;
  ref.facts = std::move(chosen);
  return ref;
}

const Reference& ReferenceIndex::reference(int o) {
  auto it = cache_.find(o);
  if (it == cache_.end()) {
    ++builds_;
    it = cache_.emplace(o, build(o)).first;
  }
  return it->second;
}

std::string ReferenceIndex::describe(const Reference& ref) {
  const auto name = [&](int o) { return problem_.objects[static_cast<std::size_t>(o)].name; };
  if (ref.kind == Reference::Kind::Individual) return name(ref.object);
  const std::string& type = domain_.types[static_cast<std::size_t>(ref.type)].name;
  if (ref.kind == Reference::Kind::Typename) {
    return (by_type_[static_cast<std::size_t>(ref.type)].size() == 1 ? "the " : "a ") + type;
  }
  std::string text = "the " + type;
  for (std::size_t k = 0; k < ref.facts.size(); ++k) {
    const ReferenceFact& f = ref.facts[k];
    const Predicate& p = domain_.predicates[static_cast<std::size_t>(f.predicate)];
    text += k == 0 ? " with " : ", ";
    if (p.is_fluent && !f.args.empty() && f.args.front() == Reference::kSelf &&
        f.args.size() == 2 && f.args.back() != Reference::kSelf) {
      text += p.name + " " + name(f.args.back());
    } else {
      text += "(" + p.name;
      for (const int x : f.args)
        text += " " + (x == Reference::kSelf ? std::string("it") : name(x));
      text += ")";
    }
  }
  return text;
}

int ReferenceIndex::applyChange(const std::vector<GroundAtom>& added,
                                const std::vector<GroundAtom>& removed) {
  // the atoms that really changed, filed under every object they mention
  std::map<int, std::vector<GroundAtom>> changed;
  const auto file = [&](const GroundAtom& a) {
    std::set<int> objects(a.args.begin(), a.args.end());
    for (const int o : objects) changed[o].push_back(a);
  };
  for (const GroundAtom& a : removed) {
    if (state_.remove(a)) file(a);
  }
  for (const GroundAtom& a : added) {
    if (state_.add(a)) file(a);
  }
  if (changed.empty()) return 0;
  const auto asFact = [](const GroundAtom& a, int self) {
    ReferenceFact f{a.predicate, a.args};
    for (int& x : f.args) {
      if (x == self) x = Reference::kSelf;
    }
    return f;
  };
  int invalidated = 0;
  for (auto it = cache_.begin(); it != cache_.end();) {
    const int o = it->first;
    bool stale = changed.count(o) != 0;  // its own facts changed
    if (!stale && static_cast<std::size_t>(o) >= domain_.constants.size()) {
      // another member x of its type changed a fact that o's candidate facts could test on x
      const int type = mainType(o);
      std::vector<ReferenceFact> facts;
      bool facts_ready = false;
      for (const auto& [x, atoms] : changed) {
        if (stale) break;
        if (!problem_.isOfType(domain_, x, type)) continue;
        if (!facts_ready) {
          for (const GroundAtom& a : state_.atomsOf(o)) facts.push_back(asFact(a, o));
          facts_ready = true;
        }
        for (const GroundAtom& a : atoms) {
          if (std::find(facts.begin(), facts.end(), asFact(a, x)) != facts.end()) stale = true;
        }
      }
    }
    if (stale) {
      it = cache_.erase(it);
      ++invalidated;
    } else {
      ++it;
    }
  }
  return invalidated;
}

int ReferenceIndex::invalidateAll() {
  const int n = static_cast<int>(cache_.size());
  cache_.clear();
  return n;
}

int ReferenceIndex::setPresent(int o, bool present) {
  for (std::size_t t = 0; t < by_type_.size(); ++t) {
    if (!problem_.isOfType(domain_, o, static_cast<int>(t))) continue;
    auto& list = by_type_[t];
    const auto pos = std::lower_bound(list.begin(), list.end(), o);
    const bool member = pos != list.end() && *pos == o;
    if (present && !member) list.insert(pos, o);
    if (!present && member) list.erase(pos);
  }
  // references of objects of the same main type: uniqueness and distinguishing facts change
  int invalidated = 0;
  for (auto it = cache_.begin(); it != cache_.end();) {
    const bool stale =
        it->first == o || (static_cast<std::size_t>(it->first) >= domain_.constants.size() &&
                           problem_.isOfType(domain_, o, mainType(it->first)));
    if (stale) {
      it = cache_.erase(it);
      ++invalidated;
    } else {
      ++it;
    }
  }
  return invalidated;
}

}  // namespace mobimo::assist
