// Reachability-driven grounding (see grounding.hpp).
#include "mobimo/assist/grounding.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

namespace mobimo::assist {

int GroundTask::numRealActions() const {
  return static_cast<int>(std::count_if(actions.begin(), actions.end(),
                                        [](const GroundAction& a) { return a.schema >= 0; }));
}

bool GroundTask::mutex(int p, int q) const {
  if (mutex_rows.empty()) return false;
  const auto words = (atoms.size() + 63) / 64;
  const auto qu = static_cast<std::size_t>(q);
  return ((mutex_rows[static_cast<std::size_t>(p) * words + (qu >> 6U)] >> (qu & 63U)) & 1U) != 0;
}

std::string GroundTask::atomName(int atom) const {
  const GroundAtom& a = atoms[static_cast<std::size_t>(atom)];
  if (a.predicate < 0) return "(goal-reached)";
  const auto np = static_cast<int>(domain->predicates.size());
  if (a.predicate >= np) {
    // auxiliary "fluent has a value" atom
    std::string s =
        "(defined " + domain->predicates[static_cast<std::size_t>(a.predicate - np)].name;
    for (const int o : a.args) s += " " + problem->objects[static_cast<std::size_t>(o)].name;
    return s + ")";
  }
  return toString(*domain, *problem, a);
}

namespace {

constexpr std::size_t kMaxDisjuncts = 100000;

// ------------------------------------------------------------------ atom table

class AtomTable {
 public:
  std::optional<int> find(int predicate, const int* args, std::size_t n) const {
    encode(predicate, args, n);
    const auto it = ids_.find(key_);
    if (it == ids_.end()) return std::nullopt;
    return it->second;
  }
  // returns (id, inserted)
  std::pair<int, bool> intern(int predicate, const int* args, std::size_t n) {
    encode(predicate, args, n);
    const auto [it, inserted] = ids_.try_emplace(key_, static_cast<int>(atoms.size()));
    if (inserted) atoms.push_back({predicate, std::vector<int>(args, args + n)});
    return {it->second, inserted};
  }
  std::vector<GroundAtom> atoms;

 private:
  void encode(int predicate, const int* args, std::size_t n) const {
    key_.resize(sizeof(int) * (n + 1));
    std::memcpy(key_.data(), &predicate, sizeof(int));
    if (n > 0) std::memcpy(key_.data() + sizeof(int), args, sizeof(int) * n);
  }
  std::unordered_map<std::string, int> ids_;
  mutable std::string key_;
};

// Open-addressing set of non-zero 64-bit keys (dedupes action instances quickly).
class FlatSet64 {
 public:
  bool contains(std::uint64_t key) const {
    if (slots_.empty()) return false;
    std::size_t i = mix(key) & (slots_.size() - 1);
    while (slots_[i] != 0) {
      if (slots_[i] == key) return true;
      i = (i + 1) & (slots_.size() - 1);
    }
    return false;
  }
  // true when inserted (was absent)
  bool insert(std::uint64_t key) {
    if ((size_ + 1) * 2 > slots_.size()) grow();
    std::size_t i = mix(key) & (slots_.size() - 1);
    while (slots_[i] != 0) {
      if (slots_[i] == key) return false;
      i = (i + 1) & (slots_.size() - 1);
    }
    slots_[i] = key;
    ++size_;
    return true;
  }

 private:
  static std::size_t mix(std::uint64_t x) {
    x ^= x >> 33U;
    x *= 0xFF51AFD7ED558CCDULL;
    x ^= x >> 33U;
    return static_cast<std::size_t>(x);
  }
  void grow() {
    std::vector<std::uint64_t> old(std::max<std::size_t>(64, slots_.size() * 2), 0);
    old.swap(slots_);
    size_ = 0;
    for (const std::uint64_t k : old) {
      if (k != 0) insert(k);
    }
  }
  std::vector<std::uint64_t> slots_;
  std::size_t size_ = 0;
};

// ------------------------------------------------------------------ rules

struct RuleAtom {
  int predicate;
  std::vector<Term> args;
};

struct Rule {
  enum class Kind { Action, Effect, Goal };
  Kind kind = Kind::Action;
  int action = -1;
  int effect = -1;
  std::vector<RuleAtom> body;
  std::vector<int> vars;                   // variables to bind (scope indices)
  std::vector<std::pair<Term, Term>> eq;   // must be equal
  std::vector<std::pair<Term, Term>> neq;  // must differ
  std::vector<RuleAtom> static_neg;        // static atoms that must be false
  std::vector<int> heads;                  // effects (indices) whose atom this rule adds
  std::vector<char> relevant;              // per scope variable: part of the rule's result
  bool has_effect_rules = false;           // action rule: record instances as atoms
  bool fired = false;                      // goal rule: satisfied
};

// Positive part of a condition: atoms, equalities, existential variables.
void relaxedPattern(const Formula& f, const std::vector<bool>& is_static, Rule& rule) {
  switch (f.kind) {
    case Formula::Kind::And:
      for (const auto& c : f.children) relaxedPattern(c, is_static, rule);
      return;
    case Formula::Kind::Exists:
      rule.vars.insert(rule.vars.end(), f.variables.begin(), f.variables.end());
      relaxedPattern(f.children[0], is_static, rule);
      return;
    case Formula::Kind::Atom:
      rule.body.push_back({f.predicate, f.args});
      return;
    case Formula::Kind::Equals:
      rule.eq.emplace_back(f.args[0], f.args[1]);
      return;
    case Formula::Kind::Not: {
      const Formula& c = f.children[0];
      if (c.kind == Formula::Kind::Equals) rule.neq.emplace_back(c.args[0], c.args[1]);
      if (c.kind == Formula::Kind::Atom && is_static[static_cast<std::size_t>(c.predicate)]) {
        rule.static_neg.push_back({c.predicate, c.args});
      }
      return;
    }
    default:
      return;  // disjunctions, universal conditions: over-approximated as true
  }
}

// ------------------------------------------------------------------ ground formulas

struct Conj {
  std::vector<int> pos;
  std::vector<int> neg;
};

using Dnf = std::vector<Conj>;  // empty = false; one empty conj = true

Dnf dnfTrue() {
  return Dnf{Conj{}};
}

void normalize(Conj& c) {
  std::sort(c.pos.begin(), c.pos.end());
  c.pos.erase(std::unique(c.pos.begin(), c.pos.end()), c.pos.end());
  std::sort(c.neg.begin(), c.neg.end());
  c.neg.erase(std::unique(c.neg.begin(), c.neg.end()), c.neg.end());
}

bool contradictory(const Conj& c) {
  std::size_t i = 0;
  std::size_t j = 0;
  while (i < c.pos.size() && j < c.neg.size()) {
    if (c.pos[i] == c.neg[j]) return true;
    if (c.pos[i] < c.neg[j]) {
      ++i;
    } else {
      ++j;
    }
  }
  return false;
}

Dnf dnfAnd(const Dnf& a, const Dnf& b) {
  Dnf out;
  if (a.size() * b.size() > kMaxDisjuncts) {
    throw std::invalid_argument("a precondition or goal has too many disjuncts to compile");
  }
  for (const Conj& x : a) {
    for (const Conj& y : b) {
      Conj c = x;
      c.pos.insert(c.pos.end(), y.pos.begin(), y.pos.end());
      c.neg.insert(c.neg.end(), y.neg.begin(), y.neg.end());
      normalize(c);
      if (!contradictory(c)) out.push_back(std::move(c));
    }
  }
  return out;
}

class Grounder {
 public:
  Grounder(const Domain& d, const Problem& p, const GroundingOptions& o)
      : domain_(d), problem_(p), options_(o), by_type_(p.objectsByType(d)) {}

  GroundTask run() {
    const auto t0 = std::chrono::steady_clock::now();
    GroundTask task;
    task.domain = &domain_;
    task.problem = &problem_;
    setup();
    explore(task.stats);
    if (options_.instantiate) build(task);
    task.stats.ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return task;
  }

 private:
  // ---------------------------------------------------------------- setup

  void setup() {
    const std::size_t np = domain_.predicates.size();
    is_static_.assign(np, true);
    for (const Action& a : domain_.actions) {
      for (const Effect& e : a.effects) is_static_[static_cast<std::size_t>(e.predicate)] = false;
    }
    for (const GroundAtom& g : problem_.init) {
      const auto [id, inserted] = table_.intern(g.predicate, g.args.data(), g.args.size());
      if (inserted) layer_.push_back(0);
      static_init_.insert(id);
    }
    // predicate slots: domain predicates, [np, 2 np) "has a value" atoms (instantiation only),
    // [2 np, 2 np + actions) action instances (they trigger the conditional-effect rules)
    const std::size_t slots = 2 * np + domain_.actions.size();
    by_pred_.assign(slots, {});
    by_arg_.assign(slots, {});
    for (std::size_t p = 0; p < np; ++p) {
      by_arg_[p].assign(domain_.predicates[p].parameters.size(),
                        std::vector<std::vector<int>>(problem_.objects.size()));
    }
    for (std::size_t ai = 0; ai < domain_.actions.size(); ++ai) {
      by_arg_[2 * np + ai].assign(static_cast<std::size_t>(domain_.actions[ai].num_parameters),
                                  std::vector<std::vector<int>>(problem_.objects.size()));
    }
    for (std::size_t id = 0; id < table_.atoms.size(); ++id) indexAtom(static_cast<int>(id));

    // rules: one per action, one per conditional/quantified effect, one for the goal
    for (std::size_t ai = 0; ai < domain_.actions.size(); ++ai) {
      const Action& a = domain_.actions[ai];
      Rule base;
      base.kind = Rule::Kind::Action;
      base.action = static_cast<int>(ai);
      for (int v = 0; v < a.num_parameters; ++v) base.vars.push_back(v);
      relaxedPattern(a.precondition, is_static_, base);
      const std::size_t base_index = rules_.size();
      rules_.push_back(base);
      for (std::size_t ei = 0; ei < a.effects.size(); ++ei) {
        const Effect& e = a.effects[ei];
        if (e.kind == Effect::Kind::Delete || e.kind == Effect::Kind::Unassign) continue;
        if (e.forall_variables.empty() && e.condition.kind == Formula::Kind::True) {
          rules_[base_index].heads.push_back(static_cast<int>(ei));
          continue;
        }
        // body: the action instance (reached once the precondition is) and the effect condition
        Rule r;
        r.kind = Rule::Kind::Effect;
        r.action = static_cast<int>(ai);
        r.effect = static_cast<int>(ei);
        RuleAtom instance{instancePredicate(static_cast<int>(ai)), {}};
        for (int v = 0; v < a.num_parameters; ++v) {
          r.vars.push_back(v);
          instance.args.push_back(Term::variable(v));
        }
        r.body.push_back(std::move(instance));
        rules_[base_index].has_effect_rules = true;
        r.vars.insert(r.vars.end(), e.forall_variables.begin(), e.forall_variables.end());
        relaxedPattern(e.condition, is_static_, r);
        r.heads = {static_cast<int>(ei)};
        rules_.push_back(std::move(r));
      }
    }
    Rule goal;
    goal.kind = Rule::Kind::Goal;
    relaxedPattern(problem_.goal, is_static_, goal);
    goal_rule_ = rules_.size();
    rules_.push_back(std::move(goal));

    // allowed objects per rule variable, per scope
    const std::size_t no = problem_.objects.size();
    allowed_.resize(rules_.size());
    for (std::size_t ri = 0; ri < rules_.size(); ++ri) {
      const auto& vars = scopeOf(rules_[ri]);
      allowed_[ri].assign(vars.size(), {});
      for (const int v : rules_[ri].vars) {
        auto& mask = allowed_[ri][static_cast<std::size_t>(v)];
        mask.assign(no, 0);
        for (const int t : vars[static_cast<std::size_t>(v)].types) {
          for (const int o : by_type_[static_cast<std::size_t>(t)])
            mask[static_cast<std::size_t>(o)] = 1;
        }
      }
    }
    packable_ = problem_.objects.size() < (1U << 21U) &&
                std::all_of(domain_.actions.begin(), domain_.actions.end(),
                            [](const Action& a) { return a.num_parameters <= 3; });
    // variables whose values matter (the others only need one witness)
    for (Rule& r : rules_) {
      r.relevant.assign(scopeOf(r).size(), 0);
      if (r.kind == Rule::Kind::Goal) continue;
      const Action& a = domain_.actions[static_cast<std::size_t>(r.action)];
      for (int v = 0; v < a.num_parameters; ++v) r.relevant[static_cast<std::size_t>(v)] = 1;
      if (r.kind == Rule::Kind::Effect) {
        for (const int v : a.effects[static_cast<std::size_t>(r.effect)].forall_variables) {
          r.relevant[static_cast<std::size_t>(v)] = 1;
        }
      }
    }
    // which (rule, body position) pairs each predicate triggers
    triggers_.assign(slots, {});
    for (std::size_t ri = 0; ri < rules_.size(); ++ri) {
      for (std::size_t bi = 0; bi < rules_[ri].body.size(); ++bi) {
        triggers_[static_cast<std::size_t>(rules_[ri].body[bi].predicate)].emplace_back(ri, bi);
      }
    }
  }

  const std::vector<Variable>& scopeOf(const Rule& r) const {
    return r.kind == Rule::Kind::Goal
               ? problem_.goal_variables
               : domain_.actions[static_cast<std::size_t>(r.action)].variables;
  }

  void indexAtom(int id) {
    const GroundAtom& a = table_.atoms[static_cast<std::size_t>(id)];
    if (a.predicate < 0) return;
    const auto p = static_cast<std::size_t>(a.predicate);
    by_pred_[p].push_back(id);
    for (std::size_t k = 0; k < a.args.size(); ++k) {
      by_arg_[p][k][static_cast<std::size_t>(a.args[k])].push_back(id);
    }
  }

  // ---------------------------------------------------------------- exploration

  void explore(GroundingStats& stats) {
    int k = 0;
    std::vector<int> delta;
    for (std::size_t id = 0; id < table_.atoms.size(); ++id) delta.push_back(static_cast<int>(id));
    bool goal_done = false;
    int goal_round = -1;
    while (true) {
      round_ = k;
      new_atoms_.clear();
      // round k: bindings that use at least one atom of layer k (all bindings in round 0)
      for (std::size_t ri = 0; ri < rules_.size(); ++ri) {
        if (ri == goal_rule_) continue;
        if (k == 0) fireRule(ri, -1, -1);
      }
      if (k > 0) {
        for (const int id : delta) {
          const auto p =
              static_cast<std::size_t>(table_.atoms[static_cast<std::size_t>(id)].predicate);
          for (const auto& [ri, bi] : triggers_[p]) {
            if (ri != goal_rule_) fireRule(ri, static_cast<int>(bi), id);
          }
        }
      }
      // action instances of this round trigger their conditional effects in the same round
      for (const int id : pending_instances_) indexAtom(id);
      for (const int id : pending_instances_) {
        const auto p =
            static_cast<std::size_t>(table_.atoms[static_cast<std::size_t>(id)].predicate);
        for (const auto& [ri, bi] : triggers_[p]) fireRule(ri, static_cast<int>(bi), id);
      }
      pending_instances_.clear();
      for (const int id : new_atoms_) indexAtom(id);
      delta = new_atoms_;
      ++k;
      stats.layers = k;
      // goal check against the atoms up to layer k
      if (!goal_done) {
        round_ = k;
        if (k == 1) {
          fireRule(goal_rule_, -1, -1);
        }
        for (const int id : delta) {
          const auto p =
              static_cast<std::size_t>(table_.atoms[static_cast<std::size_t>(id)].predicate);
          for (const auto& [ri, bi] : triggers_[p]) {
            if (ri == goal_rule_) fireRule(ri, static_cast<int>(bi), id);
          }
        }
        if (rules_[goal_rule_].fired) {
          goal_done = true;
          goal_round = k;
        }
      }
      if (delta.empty()) break;
      if (options_.stop_at_goal_layer && goal_done && k >= goal_round + options_.extra_layers) {
        stats.complete = false;
        break;
      }
    }
    stats.goal_relaxed_reachable = goal_done;
    stats.join_steps = join_steps_;
    stats.action_instances = static_cast<int>(instances_.size());
  }

  // Fire rule `ri`; with `seed_body` >= 0 the body atom at that position is bound to `seed_atom`.
  void fireRule(std::size_t ri, int seed_body, int seed_atom) {
    const Rule& r = rules_[ri];
    if (r.kind == Rule::Kind::Goal && r.fired) return;
    binding_.assign(scopeOf(r).size(), -1);
    bound_stack_.clear();
    done_.assign(r.body.size(), 0);
    std::size_t remaining = r.body.size();
    if (seed_body >= 0) {
      if (!bindAtom(ri, r.body[static_cast<std::size_t>(seed_body)], seed_atom)) return;
      done_[static_cast<std::size_t>(seed_body)] = 1;
      --remaining;
    }
    join(ri, remaining);
  }

  // bind the variables of `pattern` to the atom's arguments; pushes newly bound vars
  bool bindAtom(std::size_t ri, const RuleAtom& pattern, int atom) {
    const GroundAtom& a = table_.atoms[static_cast<std::size_t>(atom)];
    const std::size_t mark = bound_stack_.size();
    for (std::size_t k = 0; k < pattern.args.size(); ++k) {
      const Term& t = pattern.args[k];
      const int o = a.args[k];
      if (!t.isVariable()) {
        if (t.index != o) return unbindTo(mark), false;
        continue;
      }
      int& slot = binding_[static_cast<std::size_t>(t.index)];
      if (slot >= 0) {
        if (slot != o) return unbindTo(mark), false;
        continue;
      }
      if (allowed_[ri][static_cast<std::size_t>(t.index)][static_cast<std::size_t>(o)] == 0) {
        return unbindTo(mark), false;
      }
      slot = o;
      bound_stack_.push_back(t.index);
    }
    return true;
  }

  void unbindTo(std::size_t mark) {
    while (bound_stack_.size() > mark) {
      binding_[static_cast<std::size_t>(bound_stack_.back())] = -1;
      bound_stack_.pop_back();
    }
  }

  bool allRelevantBound(const Rule& r) const {
    for (const int v : r.vars) {
      const auto vu = static_cast<std::size_t>(v);
      if (r.relevant[vu] != 0 && binding_[vu] < 0) return false;
    }
    return true;
  }

  // true when `bi`'s unbound variables only need a witness and occur in no other pending atom
  bool dangling(const Rule& r, std::size_t bi) const {
    for (const Term& t : r.body[bi].args) {
      if (!t.isVariable() || binding_[static_cast<std::size_t>(t.index)] >= 0) continue;
      if (r.relevant[static_cast<std::size_t>(t.index)] != 0) return false;
      for (std::size_t bj = 0; bj < r.body.size(); ++bj) {
        if (bj == bi || done_[bj] != 0) continue;
        for (const Term& u : r.body[bj].args) {
          if (u == t) return false;
        }
      }
    }
    return true;
  }

  // Bind the pending body atoms one by one; returns true when some complete binding was emitted.
  // Once every relevant variable is bound, one witness for the rest is enough.
  bool join(std::size_t ri, std::size_t remaining) {
    const Rule& r = rules_[ri];
    if (remaining == 0) return enumerateFree(ri, 0);
    const bool existence = allRelevantBound(r);
    if (existence && knownInstance(r)) return true;
    // pick the body atom with the fewest candidates given the bound variables; atoms that only
    // need a witness go last
    std::size_t best = r.body.size();
    const std::vector<int>* best_list = nullptr;
    bool best_dangling = true;
    for (std::size_t bi = 0; bi < r.body.size(); ++bi) {
      if (done_[bi] != 0) continue;
      const RuleAtom& pa = r.body[bi];
      const auto p = static_cast<std::size_t>(pa.predicate);
      const std::vector<int>* list = &by_pred_[p];
      for (std::size_t k = 0; k < pa.args.size(); ++k) {
        const Term& t = pa.args[k];
        const int o = t.isVariable() ? binding_[static_cast<std::size_t>(t.index)] : t.index;
        if (o < 0) continue;
        const auto* cand = &by_arg_[p][k][static_cast<std::size_t>(o)];
        if (cand->size() < list->size()) list = cand;
      }
      const bool is_dangling = !existence && dangling(r, bi);
      const bool better = best_list == nullptr || (best_dangling && !is_dangling) ||
                          (best_dangling == is_dangling && list->size() < best_list->size());
      if (better) {
        best = bi;
        best_list = list;
        best_dangling = is_dangling;
      }
    }
    done_[best] = 1;
    bool found = false;
    for (const int id : *best_list) {
      if (layer_[static_cast<std::size_t>(id)] > round_) break;  // lists grow in layer order
      ++join_steps_;
      const std::size_t mark = bound_stack_.size();
      if (!bindAtom(ri, r.body[best], id)) continue;
      const bool sub = join(ri, remaining - 1);
      unbindTo(mark);
      if (sub) {
        found = true;
        if (existence) break;
      }
    }
    done_[best] = 0;
    return found;
  }

  int termValue(const Term& t) const {
    return t.isVariable() ? binding_[static_cast<std::size_t>(t.index)] : t.index;
  }

  bool enumerateFree(std::size_t ri, std::size_t vi) {
    const Rule& r = rules_[ri];
    for (; vi < r.vars.size(); ++vi) {
      if (binding_[static_cast<std::size_t>(r.vars[vi])] < 0) break;
    }
    if (vi == r.vars.size()) return emit(ri);
    const int v = r.vars[vi];
    const bool existence = allRelevantBound(r);
    const auto& mask = allowed_[ri][static_cast<std::size_t>(v)];
    bool found = false;
    for (std::size_t o = 0; o < mask.size(); ++o) {
      if (mask[o] == 0) continue;
      binding_[static_cast<std::size_t>(v)] = static_cast<int>(o);
      if (enumerateFree(ri, vi + 1)) {
        found = true;
        if (existence) break;
      }
    }
    binding_[static_cast<std::size_t>(v)] = -1;
    return found;
  }

  // a complete binding: check the filters, then record the instance / reached atoms
  bool emit(std::size_t ri) {
    Rule& r = rules_[ri];
    for (const auto& [a, b] : r.eq) {
      if (termValue(a) != termValue(b)) return false;
    }
    for (const auto& [a, b] : r.neq) {
      if (termValue(a) == termValue(b)) return false;
    }
    for (const RuleAtom& s : r.static_neg) {
      scratch_.clear();
      for (const Term& t : s.args) scratch_.push_back(termValue(t));
      const auto id = table_.find(s.predicate, scratch_.data(), scratch_.size());
      if (id && static_init_.count(*id) != 0) return false;
    }
    if (r.kind == Rule::Kind::Goal) {
      r.fired = true;
      return true;
    }
    const Action& action = domain_.actions[static_cast<std::size_t>(r.action)];
    if (r.kind == Rule::Kind::Action) {
      // known instance: its (unconditional, parameter-only) heads are reached already
      if (!newInstance(r.action, action.num_parameters)) return true;
      instances_.emplace_back(
          r.action, std::vector<int>(binding_.begin(), binding_.begin() + action.num_parameters));
      if (r.has_effect_rules) {
        const auto& args = instances_.back().second;
        const int id = table_.intern(instancePredicate(r.action), args.data(), args.size()).first;
        layer_.push_back(round_);  // usable in this round (see explore)
        pending_instances_.push_back(id);
      }
    }
    for (const int ei : r.heads) {
      const Effect& e = action.effects[static_cast<std::size_t>(ei)];
      scratch_.clear();
      for (const Term& t : e.args) scratch_.push_back(termValue(t));
      addReached(e.predicate, scratch_);
    }
    return true;
  }

  void addReached(int predicate, const std::vector<int>& args) {
    const auto [id, inserted] = table_.intern(predicate, args.data(), args.size());
    if (!inserted) return;
    layer_.push_back(round_ + 1);
    new_atoms_.push_back(id);
  }

  // ---------------------------------------------------------------- instantiation

  bool isStatic(int predicate) const { return is_static_[static_cast<std::size_t>(predicate)]; }

  // ground `f` under binding_ with polarity; atoms not in the table are false
  Dnf groundDnf(const Formula& f, bool positive, const std::vector<Variable>& vars) {
    switch (f.kind) {
      case Formula::Kind::True:
        return positive ? dnfTrue() : Dnf{};
      case Formula::Kind::False:
        return positive ? Dnf{} : dnfTrue();
      case Formula::Kind::Atom: {
        std::vector<int> args;
        args.reserve(f.args.size());
        for (const Term& t : f.args) args.push_back(termValue(t));
        const auto id = table_.find(f.predicate, args.data(), args.size());
        bool known_value = false;
        bool value = false;
        if (!id) {
          known_value = true;  // never true in any reachable state
        } else if (isStatic(f.predicate)) {
          known_value = true;
          value = static_init_.count(*id) != 0;
        }
        if (known_value) return (value == positive) ? dnfTrue() : Dnf{};
        Conj c;
        (positive ? c.pos : c.neg).push_back(used(*id));
        return Dnf{c};
      }
      case Formula::Kind::Equals: {
        const bool eq = termValue(f.args[0]) == termValue(f.args[1]);
        return (eq == positive) ? dnfTrue() : Dnf{};
      }
      case Formula::Kind::Not:
        return groundDnf(f.children[0], !positive, vars);
      case Formula::Kind::And:
      case Formula::Kind::Or: {
        const bool conj = (f.kind == Formula::Kind::And) == positive;
        Dnf acc = conj ? dnfTrue() : Dnf{};
        for (const Formula& c : f.children) {
          Dnf d = groundDnf(c, positive, vars);
          if (conj) {
            acc = dnfAnd(acc, d);
            if (acc.empty()) return acc;
          } else {
            if (d.size() == 1 && d[0].pos.empty() && d[0].neg.empty()) return dnfTrue();
            acc.insert(acc.end(), std::make_move_iterator(d.begin()),
                       std::make_move_iterator(d.end()));
            if (acc.size() > kMaxDisjuncts) {
              throw std::invalid_argument(
                  "a precondition or goal has too many disjuncts to compile");
            }
          }
        }
        return acc;
      }
      case Formula::Kind::Imply: {
        // a -> b  ==  not a or b
        Formula alt;
        alt.kind = Formula::Kind::Or;
        Formula na;
        na.kind = Formula::Kind::Not;
        na.children.push_back(f.children[0]);
        alt.children.push_back(std::move(na));
        alt.children.push_back(f.children[1]);
        return groundDnf(alt, positive, vars);
      }
      case Formula::Kind::Exists:
      case Formula::Kind::Forall: {
        if (const auto d = definedPattern(f, vars)) {
          // (exists (?v) (= (f args) ?v)): the fluent has a value
          if (!d->has_value) return positive ? Dnf{} : dnfTrue();
          if (d->is_static) return positive ? dnfTrue() : Dnf{};
          Conj c;
          (positive ? c.pos : c.neg).push_back(used(d->atom));
          return Dnf{c};
        }
        const bool disjunctive = (f.kind == Formula::Kind::Exists) == positive;
        Dnf acc = disjunctive ? Dnf{} : dnfTrue();
        quantify(f, 0, vars, [&] {
          if (!disjunctive && acc.empty()) return;
          Dnf d = groundDnf(f.children[0], positive, vars);
          if (disjunctive) {
            acc.insert(acc.end(), std::make_move_iterator(d.begin()),
                       std::make_move_iterator(d.end()));
            if (acc.size() > kMaxDisjuncts) {
              throw std::invalid_argument(
                  "a precondition or goal has too many disjuncts to compile");
            }
          } else {
            acc = dnfAnd(acc, d);
          }
        });
        if (disjunctive) {
          for (Conj& c : acc) normalize(c);
          std::sort(acc.begin(), acc.end(), [](const Conj& a, const Conj& b) {
            return std::tie(a.pos, a.neg) < std::tie(b.pos, b.neg);
          });
          acc.erase(std::unique(acc.begin(), acc.end(),
                                [](const Conj& a, const Conj& b) {
                                  return a.pos == b.pos && a.neg == b.neg;
                                }),
                    acc.end());
        }
        return acc;
      }
    }
    return {};
  }

  struct DefinedLiteral {
    bool has_value = false;  // the defined-atom exists (can be true)
    bool is_static = false;
    int atom = -1;
  };

  // `(exists (?v) (f args ?v))` where ?v covers the fluent's value type and occurs nowhere else:
  // compiled to the auxiliary atom "f has a value" instead of one disjunct per value
  std::optional<DefinedLiteral> definedPattern(const Formula& f,
                                               const std::vector<Variable>& vars) {
    if (f.kind != Formula::Kind::Exists || f.variables.size() != 1) return std::nullopt;
    const Formula& atom = f.children[0];
    if (atom.kind != Formula::Kind::Atom) return std::nullopt;
    const Predicate& pred = domain_.predicates[static_cast<std::size_t>(atom.predicate)];
    const Term v = Term::variable(f.variables[0]);
    if (!pred.is_fluent || !(atom.args.back() == v)) return std::nullopt;
    for (std::size_t k = 0; k + 1 < atom.args.size(); ++k) {
      if (atom.args[k] == v) return std::nullopt;
    }
    const int value_type = pred.parameters.back().types.front();
    const auto& types = vars[static_cast<std::size_t>(f.variables[0])].types;
    if (std::none_of(types.begin(), types.end(),
                     [&](int t) { return domain_.isSubtype(value_type, t); })) {
      return std::nullopt;
    }
    scratch_.clear();
    for (std::size_t k = 0; k + 1 < atom.args.size(); ++k)
      scratch_.push_back(termValue(atom.args[k]));
    DefinedLiteral d;
    d.is_static = isStatic(atom.predicate);
    const auto id = table_.find(definedPredicate(atom.predicate), scratch_.data(), scratch_.size());
    d.has_value = id.has_value();
    d.atom = id.value_or(-1);
    return d;
  }

  // dedupe (action, parameters): packed 64-bit keys when they fit, strings otherwise
  std::uint64_t packedKey(int num_parameters) const {
    std::uint64_t key = 1;  // never 0
    for (int k = 0; k < num_parameters; ++k) {
      key = (key << 21U) | static_cast<std::uint64_t>(binding_[static_cast<std::size_t>(k)]);
    }
    return key;
  }

  // an action rule whose parameters are all bound and whose instance is known: nothing to find
  bool knownInstance(const Rule& r) const {
    if (!packable_ || r.kind != Rule::Kind::Action || instance_sets_.empty()) return false;
    const int n = domain_.actions[static_cast<std::size_t>(r.action)].num_parameters;
    return instance_sets_[static_cast<std::size_t>(r.action)].contains(packedKey(n));
  }

  bool newInstance(int action, int num_parameters) {
    if (packable_) {
      if (instance_sets_.empty()) instance_sets_.resize(domain_.actions.size());
      return instance_sets_[static_cast<std::size_t>(action)].insert(packedKey(num_parameters));
    }
    key_.resize(sizeof(int) * static_cast<std::size_t>(num_parameters + 1));
    std::memcpy(key_.data(), &action, sizeof(int));
    std::memcpy(key_.data() + sizeof(int), binding_.data(),
                sizeof(int) * static_cast<std::size_t>(num_parameters));
    if (instance_keys_.count(key_) != 0) return false;
    instance_keys_.insert(key_);
    return true;
  }

  int instancePredicate(int action) const {
    return 2 * static_cast<int>(domain_.predicates.size()) + action;
  }

  int definedPredicate(int fluent) const {
    return static_cast<int>(domain_.predicates.size()) + fluent;
  }

  template <typename F>
  void quantify(const Formula& f, std::size_t k, const std::vector<Variable>& vars, const F& body) {
    if (k == f.variables.size()) {
      body();
      return;
    }
    const auto v = static_cast<std::size_t>(f.variables[k]);
    for (const int t : vars[v].types) {
      for (const int o : by_type_[static_cast<std::size_t>(t)]) {
        if (vars[v].types.size() > 1 && seenEarlierType(vars[v].types, t, o)) continue;
        binding_[v] = o;
        quantify(f, k + 1, vars, body);
      }
    }
    binding_[v] = -1;
  }

  // for `either` types: visit each object once
  bool seenEarlierType(const std::vector<int>& types, int current, int o) const {
    for (const int t : types) {
      if (t == current) return false;
      if (problem_.isOfType(domain_, o, t)) return true;
    }
    return false;
  }

  // map a table atom to its id in the task (atoms used by the task only)
  int used(int table_id) {
    auto [it, inserted] = remap_.try_emplace(table_id, static_cast<int>(task_atoms_->size()));
    if (inserted) task_atoms_->push_back(table_.atoms[static_cast<std::size_t>(table_id)]);
    return it->second;
  }

  double actionCost(const Action& a) const {
    return assist::actionCost(domain_, problem_, a, [this](const Term& t) { return termValue(t); });
  }

  template <typename F>
  void forEachForall(const Action& a, const Effect& e, std::size_t k, const F& body) {
    if (k == e.forall_variables.size()) {
      body();
      return;
    }
    const auto v = static_cast<std::size_t>(e.forall_variables[k]);
    std::vector<int> objects;
    for (const int t : a.variables[v].types) {
      const auto& objs = by_type_[static_cast<std::size_t>(t)];
      objects.insert(objects.end(), objs.begin(), objs.end());
    }
    std::sort(objects.begin(), objects.end());
    objects.erase(std::unique(objects.begin(), objects.end()), objects.end());
    for (const int o : objects) {
      binding_[v] = o;
      forEachForall(a, e, k + 1, body);
    }
    binding_[v] = -1;
  }

  void build(GroundTask& task) {
    task_atoms_ = &task.atoms;
    // "has a value" atoms of the fluents set initially
    std::vector<int> defined_init;
    for (const GroundAtom& g : problem_.init) {
      if (!domain_.predicates[static_cast<std::size_t>(g.predicate)].is_fluent) continue;
      const int id =
          table_.intern(definedPredicate(g.predicate), g.args.data(), g.args.size() - 1).first;
      if (!isStatic(g.predicate)) defined_init.push_back(id);
    }
    // pass 1: every atom an instantiated action may add is possible (keeps simplification sound)
    for (const auto& [ai, args] : instances_) {
      const Action& a = domain_.actions[static_cast<std::size_t>(ai)];
      binding_.assign(a.variables.size(), -1);
      std::copy(args.begin(), args.end(), binding_.begin());
      for (const Effect& e : a.effects) {
        if (e.kind != Effect::Kind::Add && e.kind != Effect::Kind::Assign) continue;
        forEachForall(a, e, 0, [&] {
          scratch_.clear();
          for (const Term& t : e.args) scratch_.push_back(termValue(t));
          table_.intern(e.predicate, scratch_.data(), scratch_.size());
          if (e.kind == Effect::Kind::Assign) {
            table_.intern(definedPredicate(e.predicate), scratch_.data(), scratch_.size() - 1);
          }
        });
      }
    }
    // init atoms of non-static predicates
    for (const GroundAtom& g : problem_.init) {
      if (isStatic(g.predicate)) continue;
      task.init.push_back(used(*table_.find(g.predicate, g.args.data(), g.args.size())));
    }
    for (const int id : defined_init) task.init.push_back(used(id));
    // pass 2: ground actions
    task.unit_cost = true;
    for (const auto& [ai, args] : instances_) {
      const Action& a = domain_.actions[static_cast<std::size_t>(ai)];
      binding_.assign(a.variables.size(), -1);
      std::copy(args.begin(), args.end(), binding_.begin());
      const Dnf pre = groundDnf(a.precondition, true, a.variables);
      if (pre.empty()) continue;
      std::vector<GroundEffect> effects = groundEffects(a);
      std::string name = "(" + a.name;
      for (const int o : args) name += " " + problem_.objects[static_cast<std::size_t>(o)].name;
      name += ")";
      const double cost = actionCost(a);
      if (cost != 1.0) task.unit_cost = false;
      for (const Conj& c : pre) {
        GroundAction g;
        g.schema = ai;
        g.args = args;
        g.name = name;
        g.cost = cost;
        g.pre_pos = c.pos;
        g.pre_neg = c.neg;
        g.effects = simplifyEffects(effects, c);
        if (g.effects.empty()) continue;  // no effect: useless
        task.actions.push_back(std::move(g));
      }
    }
    // goal
    binding_.assign(problem_.goal_variables.size(), -1);
    const Dnf goal = groundDnf(problem_.goal, true, problem_.goal_variables);
    if (goal.empty()) {
      task.goal_impossible = true;
    } else if (goal.size() == 1) {
      task.goal_pos = goal[0].pos;
      task.goal_neg = goal[0].neg;
    } else {
      const int goal_atom = static_cast<int>(task.atoms.size());
      task.atoms.push_back({-1, {}});
      for (const Conj& c : goal) {
        GroundAction g;
        g.name = "(reach-goal)";
        g.cost = 0.0;
        g.pre_pos = c.pos;
        g.pre_neg = c.neg;
        g.effects.push_back({{}, {}, {goal_atom}, {}});
        task.actions.push_back(std::move(g));
      }
      task.goal_pos = {goal_atom};
    }
    std::sort(task.init.begin(), task.init.end());
  }

  std::vector<GroundEffect> groundEffects(const Action& a) {
    std::vector<GroundEffect> out;
    GroundEffect plain;
    for (const Effect& e : a.effects) {
      forEachForall(a, e, 0, [&] {
        const Dnf cond = groundDnf(e.condition, true, a.variables);
        if (cond.empty()) return;
        scratch_.clear();
        for (const Term& t : e.args) scratch_.push_back(termValue(t));
        std::vector<int> add;
        std::vector<int> del;
        switch (e.kind) {
          case Effect::Kind::Add:
            add.push_back(used(*table_.find(e.predicate, scratch_.data(), scratch_.size())));
            break;
          case Effect::Kind::Delete:
            if (isStatic(e.predicate)) break;
            if (const auto id = table_.find(e.predicate, scratch_.data(), scratch_.size())) {
              del.push_back(used(*id));
            }
            break;
          case Effect::Kind::Assign:
          case Effect::Kind::Unassign: {
            const bool assign = e.kind == Effect::Kind::Assign;
            const std::size_t n = assign ? scratch_.size() - 1 : scratch_.size();
            const int new_value = assign ? scratch_.back() : -1;
            if (assign) {
              add.push_back(used(*table_.find(e.predicate, scratch_.data(), scratch_.size())));
              add.push_back(used(*table_.find(definedPredicate(e.predicate), scratch_.data(), n)));
            } else if (const auto id =
                           table_.find(definedPredicate(e.predicate), scratch_.data(), n)) {
              del.push_back(used(*id));
            }
            const auto& pred = domain_.predicates[static_cast<std::size_t>(e.predicate)];
            std::vector<int> key(scratch_.begin(),
                                 scratch_.begin() + static_cast<std::ptrdiff_t>(n));
            key.push_back(-1);
            for (const int t : pred.parameters.back().types) {
              for (const int o : by_type_[static_cast<std::size_t>(t)]) {
                if (o == new_value) continue;
                key.back() = o;
                if (const auto id = table_.find(e.predicate, key.data(), key.size())) {
                  del.push_back(used(*id));
                }
              }
            }
            break;
          }
        }
        if (add.empty() && del.empty()) return;
        for (const Conj& c : cond) {
          if (c.pos.empty() && c.neg.empty()) {
            plain.add.insert(plain.add.end(), add.begin(), add.end());
            plain.del.insert(plain.del.end(), del.begin(), del.end());
          } else {
            out.push_back({c.pos, c.neg, add, del});
          }
        }
      });
    }
    if (!plain.add.empty() || !plain.del.empty()) out.insert(out.begin(), std::move(plain));
    return out;
  }

  // drop conditions implied by the precondition, effects that cannot fire, deletes of added atoms
  static std::vector<GroundEffect> simplifyEffects(const std::vector<GroundEffect>& effects,
                                                   const Conj& pre) {
    auto in = [](const std::vector<int>& v, int x) {
      return std::binary_search(v.begin(), v.end(), x);
    };
    std::vector<GroundEffect> out;
    for (GroundEffect e : effects) {
      bool impossible = false;
      std::vector<int> pos;
      std::vector<int> neg;
      for (const int p : e.condition_pos) {
        if (in(pre.neg, p)) impossible = true;
        if (!in(pre.pos, p)) pos.push_back(p);
      }
      for (const int q : e.condition_neg) {
        if (in(pre.pos, q)) impossible = true;
        if (!in(pre.neg, q)) neg.push_back(q);
      }
      if (impossible) continue;
      e.condition_pos = std::move(pos);
      e.condition_neg = std::move(neg);
      std::sort(e.add.begin(), e.add.end());
      e.add.erase(std::unique(e.add.begin(), e.add.end()), e.add.end());
      std::sort(e.del.begin(), e.del.end());
      e.del.erase(std::unique(e.del.begin(), e.del.end()), e.del.end());
      // adds that already hold (unconditional effect, atom in precondition) change nothing
      // deleting an atom the same effect adds, or one the precondition requires false, is a no-op
      std::erase_if(e.del, [&](int x) { return in(e.add, x) || in(pre.neg, x); });
      if (e.add.empty() && e.del.empty()) continue;
      out.push_back(std::move(e));
    }
    // the unconditional effect first (merge several)
    std::stable_partition(out.begin(), out.end(), [](const GroundEffect& e) {
      return e.condition_pos.empty() && e.condition_neg.empty();
    });
    return out;
  }

  const Domain& domain_;
  const Problem& problem_;
  const GroundingOptions options_;
  const std::vector<std::vector<int>> by_type_;

  AtomTable table_;
  std::vector<int> layer_;  // per table atom
  std::unordered_set<int> static_init_;
  std::vector<bool> is_static_;
  std::vector<std::vector<int>> by_pred_;
  std::vector<std::vector<std::vector<std::vector<int>>>> by_arg_;  // [pred][pos][object]
  std::vector<Rule> rules_;
  std::size_t goal_rule_ = 0;
  std::vector<std::vector<std::vector<char>>> allowed_;  // [rule][var][object]
  std::vector<std::vector<std::pair<std::size_t, std::size_t>>> triggers_;

  int round_ = 0;
  std::vector<int> new_atoms_;
  std::vector<int> pending_instances_;
  std::vector<int> binding_;
  std::vector<char> done_;
  std::vector<int> bound_stack_;
  std::vector<int> scratch_;
  std::int64_t join_steps_ = 0;
  std::unordered_set<std::string> instance_keys_;
  std::string key_;  // scratch key of instance_keys_
  std::vector<FlatSet64> instance_sets_;
  bool packable_ = false;  // every action has <= 3 parameters and there are < 2^21 objects
  std::vector<std::pair<int, std::vector<int>>> instances_;

  std::vector<GroundAtom>* task_atoms_ = nullptr;
  std::unordered_map<int, int> remap_;
};

}  // namespace

bool goalRelaxedReachable(const Domain& domain, const Problem& problem) {
  GroundingOptions options;
  options.stop_at_goal_layer = true;
  options.instantiate = false;
  return Grounder(domain, problem, options).run().stats.goal_relaxed_reachable;
}

namespace {

// h^2 reachability over atom pairs (an over-approximation of the pairs true together in some
// reachable state: negative preconditions ignored, conditional effects may all fire, and only
// deletes that surely happen remove a pair). The matrix is filled one-sidedly during a pass and
// symmetrised after it; passes repeat until nothing changes. Then actions whose preconditions
// hold an unreachable pair are dropped, and an unreachable goal pair makes the goal impossible.
void pruneByMutexes(GroundTask& task, int max_atoms) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = static_cast<std::size_t>(task.numAtoms());
  if (!task.axioms.empty() || n == 0 || n > static_cast<std::size_t>(max_atoms)) return;
  const std::size_t words = (n + 63) / 64;
  std::vector<std::uint64_t> m(n * words, 0);
  const auto row = [&](std::size_t p) { return m.data() + p * words; };
  const auto has = [&](int p, int q) {
    const auto pu = static_cast<std::size_t>(p);
    const auto qu = static_cast<std::size_t>(q);
    return ((row(pu)[qu >> 6U] >> (qu & 63U)) & 1U) != 0;
  };
  const auto set = [&](int p, int q) {
    const auto qu = static_cast<std::size_t>(q);
    row(static_cast<std::size_t>(p))[qu >> 6U] |= 1ULL << (qu & 63U);
  };
  for (const int p : task.init) {
    for (const int q : task.init) set(p, q);
  }
  const auto compatible = [&](const std::vector<int>& a, const std::vector<int>& b) {
    for (const int p : a) {
      for (const int q : b) {
        if (!has(p, q)) return false;
      }
    }
    return true;
  };
  std::vector<std::uint64_t> survivors(words);
  std::vector<std::uint64_t> effect_survivors(words);
  std::vector<int> adds;
  std::vector<int> cond;
  bool changed = true;
  while (changed) {
    changed = false;
    for (const GroundAction& a : task.actions) {
      if (!compatible(a.pre_pos, a.pre_pos)) continue;
      // atoms that may hold together with the precondition and survive the sure deletes
      if (a.pre_pos.empty()) {
        for (std::size_t w = 0; w < words; ++w) survivors[w] = 0;
        for (std::size_t p = 0; p < n; ++p) {
          if (has(static_cast<int>(p), static_cast<int>(p)))
            survivors[p >> 6U] |= 1ULL << (p & 63U);
        }
      } else {
        std::copy(row(static_cast<std::size_t>(a.pre_pos[0])),
                  row(static_cast<std::size_t>(a.pre_pos[0])) + words, survivors.begin());
        for (std::size_t k = 1; k < a.pre_pos.size(); ++k) {
          const std::uint64_t* r = row(static_cast<std::size_t>(a.pre_pos[k]));
          for (std::size_t w = 0; w < words; ++w) survivors[w] &= r[w];
        }
      }
      for (const GroundEffect& e : a.effects) {
        if (!e.condition_pos.empty()) continue;
        for (const int d : e.del)
          survivors[static_cast<unsigned>(d) >> 6U] &= ~(1ULL << (static_cast<unsigned>(d) & 63U));
      }
      adds.clear();
      for (const GroundEffect& e : a.effects) {
        if (e.add.empty()) continue;
        cond = a.pre_pos;
        cond.insert(cond.end(), e.condition_pos.begin(), e.condition_pos.end());
        if (!compatible(e.condition_pos, cond)) continue;  // this effect never fires
        effect_survivors = survivors;
        for (const int c : e.condition_pos) {
          const std::uint64_t* r = row(static_cast<std::size_t>(c));
          for (std::size_t w = 0; w < words; ++w) effect_survivors[w] &= r[w];
        }
        for (const int d : e.del)
          effect_survivors[static_cast<unsigned>(d) >> 6U] &=
              ~(1ULL << (static_cast<unsigned>(d) & 63U));
        for (const int q : e.add) {
          std::uint64_t* r = row(static_cast<std::size_t>(q));
          for (std::size_t w = 0; w < words; ++w) {
            const std::uint64_t merged = r[w] | effect_survivors[w];
            if (merged != r[w]) {
              r[w] = merged;
              changed = true;
            }
          }
        }
        adds.insert(adds.end(), e.add.begin(), e.add.end());
      }
      for (const int p : adds) {
        for (const int q : adds) {
          if (!has(p, q)) {
            set(p, q);
            changed = true;
          }
        }
      }
    }
    // symmetrise
    for (std::size_t p = 0; p < n; ++p) {
      for (std::size_t q = p + 1; q < n; ++q) {
        const bool pq = has(static_cast<int>(p), static_cast<int>(q));
        const bool qp = has(static_cast<int>(q), static_cast<int>(p));
        if (pq != qp) {
          set(static_cast<int>(p), static_cast<int>(q));
          set(static_cast<int>(q), static_cast<int>(p));
          changed = true;
        }
      }
    }
  }
  int pairs = 0;
  task.mutex_rows.assign(n * words, 0);
  for (std::size_t p = 0; p < n; ++p) {
    const bool p_reachable = has(static_cast<int>(p), static_cast<int>(p));
    for (std::size_t q = 0; q < n; ++q) {
      if (q == p || has(static_cast<int>(p), static_cast<int>(q))) continue;
      if (q > p) ++pairs;
      if (p_reachable && has(static_cast<int>(q), static_cast<int>(q)))
        task.mutex_rows[p * words + (q >> 6U)] |= 1ULL << (q & 63U);
    }
  }
  const std::size_t before = task.actions.size();
  task.actions.erase(
      std::remove_if(task.actions.begin(), task.actions.end(),
                     [&](const GroundAction& a) { return !compatible(a.pre_pos, a.pre_pos); }),
      task.actions.end());
  if (!compatible(task.goal_pos, task.goal_pos)) task.goal_impossible = true;
  task.stats.mutex_pairs = pairs;
  task.stats.mutex_pruned_actions = static_cast<int>(before - task.actions.size());
  task.stats.mutex_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The domain with one action per derived-predicate rule, appended after the real actions.
Domain withAxiomActions(const Domain& domain) {
  Domain extended = domain;
  for (std::size_t i = 0; i < domain.axioms.size(); ++i) {
    const Axiom& ax = domain.axioms[i];
    Action a;
    a.name = "derive-" + domain.predicates[static_cast<std::size_t>(ax.predicate)].name;
    a.num_parameters = ax.num_parameters;
    a.variables = ax.variables;
    a.precondition = ax.body;
    Effect head;
    head.kind = Effect::Kind::Add;
    head.predicate = ax.predicate;
    for (int v = 0; v < ax.num_parameters; ++v) head.args.push_back(Term::variable(v));
    a.effects.push_back(std::move(head));
    extended.actions.push_back(std::move(a));
  }
  return extended;
}

// Moves the instances of the rule actions (schema >= real) out of task.actions into task.axioms.
void splitAxioms(GroundTask& task, const Domain& domain) {
  const auto real = static_cast<int>(domain.actions.size());
  std::vector<GroundAction> actions;
  task.unit_cost = true;
  for (GroundAction& a : task.actions) {
    if (a.schema < real) {
      if (a.schema >= 0 && a.cost != 1.0) task.unit_cost = false;
      actions.push_back(std::move(a));
      continue;
    }
    const Axiom& ax = domain.axioms[static_cast<std::size_t>(a.schema - real)];
    for (const GroundEffect& e : a.effects) {
      for (const int head : e.add) {
        task.axioms.push_back({head, a.pre_pos, a.pre_neg,
                               domain.predicates[static_cast<std::size_t>(ax.predicate)].stratum});
        task.derived_atoms.push_back(head);
      }
    }
  }
  task.actions = std::move(actions);
  std::stable_sort(
      task.axioms.begin(), task.axioms.end(),
      [](const GroundAxiom& x, const GroundAxiom& y) { return x.stratum < y.stratum; });
  std::sort(task.derived_atoms.begin(), task.derived_atoms.end());
  task.derived_atoms.erase(std::unique(task.derived_atoms.begin(), task.derived_atoms.end()),
                           task.derived_atoms.end());
}

}  // namespace

GroundTask ground(const Domain& domain, const Problem& problem, const GroundingOptions& options) {
  if (domain.axioms.empty()) {
    GroundTask task = Grounder(domain, problem, options).run();
    if (options.instantiate && options.mutex_pruning) {
      pruneByMutexes(task, options.mutex_max_atoms);
      task.stats.ms += task.stats.mutex_ms;
    }
    return task;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const Domain extended = withAxiomActions(domain);
  // a task restricted to the goal layer would miss rules, and a missing rule makes a negated
  // derived atom true: with axioms only the complete fixpoint is sound
  GroundingOptions complete = options;
  complete.stop_at_goal_layer = false;
  GroundTask task = Grounder(extended, problem, complete).run();
  task.domain = &domain;
  splitAxioms(task, domain);
  task.stats.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return task;
}

AxiomEvaluator::AxiomEvaluator(const GroundTask& task) : task_(task) {
  const auto na = static_cast<std::size_t>(task.numAtoms());
  atom_stratum_.assign(na, 0);
  std::vector<int>& stratum_of = atom_stratum_;
  for (const GroundAxiom& ax : task.axioms)
    stratum_of[static_cast<std::size_t>(ax.head)] = ax.stratum;
  const int top = task.axioms.empty() ? 0 : task.axioms.back().stratum;
  stratum_begin_.assign(static_cast<std::size_t>(top) + 2, 0);
  for (const GroundAxiom& ax : task.axioms)
    ++stratum_begin_[static_cast<std::size_t>(ax.stratum) + 1];
  for (std::size_t k = 1; k < stratum_begin_.size(); ++k)
    stratum_begin_[k] += stratum_begin_[k - 1];
  std::vector<std::vector<int>> by_atom(na);
  for (std::size_t i = 0; i < task.axioms.size(); ++i) {
    const GroundAxiom& ax = task.axioms[i];
    for (const int p : ax.body_pos) {
      if (stratum_of[static_cast<std::size_t>(p)] == ax.stratum) {
        by_atom[static_cast<std::size_t>(p)].push_back(static_cast<int>(i));
      }
    }
  }
  trigger_begin_.push_back(0);
  for (const auto& list : by_atom) {
    triggers_.insert(triggers_.end(), list.begin(), list.end());
    trigger_begin_.push_back(static_cast<int>(triggers_.size()));
  }
  unsatisfied_.assign(task.axioms.size(), 0);
  queue_.reserve(na);
}

void AxiomEvaluator::evaluate(std::uint64_t* state) {
  if (task_.axioms.empty()) return;
  const auto test = [&](int p) {
    return ((state[static_cast<unsigned>(p) >> 6U] >> (static_cast<unsigned>(p) & 63U)) & 1U) != 0;
  };
  const auto set = [&](int p) {
    state[static_cast<unsigned>(p) >> 6U] |= 1ULL << (static_cast<unsigned>(p) & 63U);
  };
  for (const int p : task_.derived_atoms) {
    state[static_cast<unsigned>(p) >> 6U] &= ~(1ULL << (static_cast<unsigned>(p) & 63U));
  }
  for (std::size_t k = 1; k + 1 < stratum_begin_.size(); ++k) {
    queue_.clear();
    // lower strata and basic atoms are final: count only this stratum's (still false) atoms
    for (int i = stratum_begin_[k]; i < stratum_begin_[k + 1]; ++i) {
      const GroundAxiom& ax = task_.axioms[static_cast<std::size_t>(i)];
      bool blocked = false;
      for (const int p : ax.body_neg) blocked = blocked || test(p);
      int missing = 0;
      for (const int p : ax.body_pos) {
        if (!test(p)) ++missing;
      }
      // a false atom of a lower stratum or a basic one can never become true here
      if (!blocked) {
        for (const int p : ax.body_pos) {
          if (!test(p) && atom_stratum_[static_cast<std::size_t>(p)] != static_cast<int>(k)) {
            blocked = true;
            break;
          }
        }
      }
      unsatisfied_[static_cast<std::size_t>(i)] = blocked ? -1 : missing;
    }
    // fire only after every count is taken: a head set now is counted once, by the queue
    for (int i = stratum_begin_[k]; i < stratum_begin_[k + 1]; ++i) {
      const GroundAxiom& ax = task_.axioms[static_cast<std::size_t>(i)];
      if (unsatisfied_[static_cast<std::size_t>(i)] == 0 && !test(ax.head)) {
        set(ax.head);
        queue_.push_back(ax.head);
      }
    }
    for (std::size_t q = 0; q < queue_.size(); ++q) {
      const auto p = static_cast<std::size_t>(queue_[q]);
      for (int t = trigger_begin_[p]; t < trigger_begin_[p + 1]; ++t) {
        const auto i = static_cast<std::size_t>(triggers_[static_cast<std::size_t>(t)]);
        if (unsatisfied_[i] <= 0) continue;
        if (--unsatisfied_[i] == 0) {
          const int head = task_.axioms[i].head;
          if (!test(head)) {
            set(head);
            queue_.push_back(head);
          }
        }
      }
    }
  }
}

}  // namespace mobimo::assist
