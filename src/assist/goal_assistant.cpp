#include "mobimo/assist/goal_assistant.hpp"

#include <time.h>
#include <algorithm>

#include <limits>
#include <map>
#include <set>
#include <stdexcept>

namespace mobimo::assist {

namespace {

// ------------------------------------------------------------------ rule extraction

struct Pattern {
  int predicate = -1;
  std::vector<Term> args;
};

// One Datalog rule: head :- body, inequalities, variable types.
struct RelaxedRule {
  std::vector<Pattern> body;
  std::vector<std::pair<Term, Term>> eq;
  std::vector<std::pair<Term, Term>> neq;
  Pattern head;
  const std::vector<Variable>* scope = nullptr;
  bool impossible = false;
};

void collect(const Formula& f, RelaxedRule& r) {
  switch (f.kind) {
    case Formula::Kind::And:
    case Formula::Kind::Exists:
      for (const Formula& c : f.children) collect(c, r);
      return;
    case Formula::Kind::Atom:
      r.body.push_back({f.predicate, f.args});
      return;
    case Formula::Kind::Equals:
      r.eq.emplace_back(f.args[0], f.args[1]);
      return;
    case Formula::Kind::Not:
      if (f.children[0].kind == Formula::Kind::Equals) {
        r.neq.emplace_back(f.children[0].args[0], f.children[0].args[1]);
      }
      return;
    case Formula::Kind::False:
      r.impossible = true;
      return;
    default:
      return;  // disjunctions, universal conditions: over-approximated as true
  }
}

// substitute equal terms (union of variables, or a variable and an object)
void resolveEqualities(RelaxedRule& r) {
  std::map<int, Term> rep;
  const auto find = [&](Term t) {
    while (t.isVariable()) {
      const auto it = rep.find(t.index);
      if (it == rep.end()) break;
      t = it->second;
    }
    return t;
  };
  for (const auto& [a0, b0] : r.eq) {
    const Term a = find(a0);
    const Term b = find(b0);
    if (a == b) continue;
    if (a.isVariable()) {
      rep[a.index] = b;
    } else if (b.isVariable()) {
      rep[b.index] = a;
    } else {
      r.impossible = true;  // two different objects
    }
  }
  const auto apply = [&](std::vector<Term>& args) {
    for (Term& t : args) t = find(t);
  };
  for (Pattern& p : r.body) apply(p.args);
  apply(r.head.args);
  for (auto& [a, b] : r.neq) {
    a = find(a);
    b = find(b);
    if (a == b) r.impossible = true;
  }
  r.eq.clear();
}

bool has(const std::vector<int>& v, int x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// ------------------------------------------------------------------ flat relations

std::uint64_t hashRow(const int* row, std::size_t n) {
  std::uint64_t h = 0x9e3779b97f4a7c15ULL ^ n;
  for (std::size_t k = 0; k < n; ++k) {
    h ^= static_cast<std::uint64_t>(static_cast<std::uint32_t>(row[k]));
    h *= 0xff51afd7ed558ccdULL;
    h ^= h >> 32U;
  }
  h *= 0xc4ceb9fe1a85ec53ULL;
  return h ^ (h >> 29U);
}

bool sameRow(const int* a, const int* b, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) {
    if (a[k] != b[k]) return false;
  }
  return true;
}

// A deduplicated set of rows of fixed arity, stored flat; ids are insertion order. Slots keep a
// hash tag beside the id so that probing rarely compares rows.
class RowTable {
 public:
  explicit RowTable(std::size_t arity = 0) : arity_(arity) {}

  std::size_t arity() const { return arity_; }
  int size() const { return size_; }
  const int* row(int id) const { return data_.data() + static_cast<std::size_t>(id) * arity_; }

  // id of `row`, inserting it when new (`inserted` says which)
  int insert(const int* row, bool& inserted) {
    inserted = false;
    if (arity_ == 0) {
      inserted = size_ == 0;
      size_ = 1;
      return 0;
    }
    if (static_cast<std::size_t>(size_ + 1) * 2 > slots_.size()) grow();
    const std::uint64_t h = hashRow(row, arity_);
    const auto tag = static_cast<std::uint32_t>(h >> 32U);
    std::size_t s = h & mask_;
    while (slots_[s].id >= 0) {
      if (slots_[s].tag == tag && sameRow(row, this->row(slots_[s].id), arity_)) {
        return slots_[s].id;
      }
      s = (s + 1) & mask_;
    }
    slots_[s] = {size_, tag};
    data_.insert(data_.end(), row, row + arity_);
    inserted = true;
    return size_++;
  }

  // appends a row known to be new (no deduplication; find() is unusable on such a table)
  void append(const int* row) {
    if (arity_ == 0) {
      size_ = 1;
      return;
    }
    data_.insert(data_.end(), row, row + arity_);
    ++size_;
  }

  int find(const int* row) const {
    if (arity_ == 0) return size_ > 0 ? 0 : -1;
    if (slots_.empty()) return -1;
    const std::uint64_t h = hashRow(row, arity_);
    const auto tag = static_cast<std::uint32_t>(h >> 32U);
    std::size_t s = h & mask_;
    while (slots_[s].id >= 0) {
      if (slots_[s].tag == tag && sameRow(row, this->row(slots_[s].id), arity_)) {
        return slots_[s].id;
      }
      s = (s + 1) & mask_;
    }
    return -1;
  }

  void clear() {
    size_ = 0;
    data_.clear();
    std::fill(slots_.begin(), slots_.end(), Slot{});
  }

 private:
  struct Slot {
    int id = -1;
    std::uint32_t tag = 0;
  };
  void grow() {
    const std::size_t cap = std::max<std::size_t>(64, slots_.size() * 2);
    slots_.assign(cap, Slot{});
    mask_ = cap - 1;
    data_.reserve(cap / 2 * arity_);
    for (int id = 0; id < size_; ++id) {
      const std::uint64_t h = hashRow(row(id), arity_);
      std::size_t s = h & mask_;
      while (slots_[s].id >= 0) s = (s + 1) & mask_;
      slots_[s] = {id, static_cast<std::uint32_t>(h >> 32U)};
    }
  }

  std::size_t arity_;
  int size_ = 0;
  std::vector<int> data_;
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
};

// Tuples of one relation grouped by the values of some key columns (chains in flat arrays).
class JoinIndex {
 public:
  explicit JoinIndex(std::size_t key_arity = 0) : keys_(key_arity) {}
  void add(const int* key, int tuple) {
    bool inserted = false;
    const int k = keys_.insert(key, inserted);
    if (inserted) head_.push_back(-1);
    next_.push_back(head_[static_cast<std::size_t>(k)]);
    tuple_.push_back(tuple);
    head_[static_cast<std::size_t>(k)] = static_cast<int>(tuple_.size()) - 1;
  }
  // first entry of the chain of `key`, -1 if none; walk with next()/tuple()
  int first(const int* key) const {
    const int k = keys_.find(key);
    return k < 0 ? -1 : head_[static_cast<std::size_t>(k)];
  }
  int next(int e) const { return next_[static_cast<std::size_t>(e)]; }
  int tuple(int e) const { return tuple_[static_cast<std::size_t>(e)]; }
  void clear() {
    keys_.clear();
    head_.clear();
    next_.clear();
    tuple_.clear();
  }

 private:
  RowTable keys_;
  std::vector<int> head_;
  std::vector<int> next_;
  std::vector<int> tuple_;
};

}  // namespace

// ------------------------------------------------------------------ relaxed exploration

// The rules of the relaxed task compiled into leaf steps (one body atom: filter by constants,
// repeated variables, types and inequalities, project) and binary join steps (with projection),
// connected by auxiliary relations; base relations are the domain's predicates. Evaluation is
// semi-naive: each tuple is processed once, joined with the already processed tuples of the
// other side, so every pair is tried exactly once.
class RelaxedExploration {
 public:
  RelaxedExploration(const Domain& d, const Problem& p) : domain_(d), problem_(p) {
    const std::size_t nt = d.types.size();
    subtype_.assign(nt * nt, 0);
    for (std::size_t a = 0; a < nt; ++a) {
      for (std::size_t b = 0; b < nt; ++b) {
        subtype_[a * nt + b] = d.isSubtype(static_cast<int>(a), static_cast<int>(b)) ? 1 : 0;
      }
    }
    for (const Predicate& pred : d.predicates) relations_.emplace_back(pred.parameters.size());
    limits_.resize(relations_.size());
    num_base_ = relations_.size();
    for (const Action& a : d.actions) {
      for (const Effect& e : a.effects) {
        if (e.kind != Effect::Kind::Add && e.kind != Effect::Kind::Assign) continue;
        RelaxedRule r;
        r.scope = &a.variables;
        collect(a.precondition, r);
        collect(e.condition, r);
        r.head = {e.predicate, e.args};
        resolveEqualities(r);
        if (!r.impossible) compile(r);
      }
    }
    consumers_.resize(relations_.size());
    for (std::size_t k = 0; k < leaves_.size(); ++k) {
      consumers_[static_cast<std::size_t>(leaves_[k].source)].push_back({static_cast<int>(k), -1});
    }
    for (std::size_t k = 0; k < joins_.size(); ++k) {
      for (int s = 0; s < 2; ++s) {
        consumers_[static_cast<std::size_t>(joins_[k].side[s].relation)].push_back(
            {static_cast<int>(k), s});
      }
    }
  }

  // fixpoint from `state`; objects with present[o] == 0 are never bound to a variable
  void run(const std::vector<GroundAtom>& state, const std::vector<char>& present) {
    refreshTypes(present);
    for (RowTable& r : relations_) r.clear();
    for (Limit& l : limits_) {
      l.groups.clear();
      l.counts.clear();
    }
    for (JoinStep& j : joins_) {
      j.side[0].index.clear();
      j.side[1].index.clear();
    }
    join_steps_ = 0;
    for (const GroundAtom& a : state) {
      bool inserted = false;
      relations_[static_cast<std::size_t>(a.predicate)].insert(a.args.data(), inserted);
    }
    init_size_.resize(num_base_);
    for (std::size_t k = 0; k < num_base_; ++k) init_size_[k] = relations_[k].size();
    for (const Emit& e : facts_) emit(e);
    std::vector<int> done(relations_.size(), 0);
    bool progress = true;
    while (progress) {
      progress = false;
      for (std::size_t r = 0; r < relations_.size(); ++r) {
        while (done[r] < relations_[r].size()) {
          process(static_cast<int>(r), done[r]++);
          progress = true;
        }
      }
    }
  }

  // Problem::matches through the cached subtype relation (empty `types`: any object)
  bool matches(int o, const std::vector<int>& types) const {
    if (types.empty()) return true;
    const std::size_t nt = domain_.types.size();
    for (const int declared : problem_.objects[static_cast<std::size_t>(o)].types) {
      for (const int t : types) {
        if (subtype_[static_cast<std::size_t>(declared) * nt + static_cast<std::size_t>(t)] != 0)
          return true;
      }
    }
    return false;
  }

  const RowTable& relation(int predicate) const {
    return relations_[static_cast<std::size_t>(predicate)];
  }
  // true when tuple `id` of base relation `predicate` was in the state the run started from
  bool initial(int predicate, int id) const {
    return id >= 0 && id < init_size_[static_cast<std::size_t>(predicate)];
  }
  std::int64_t joinSteps() const { return join_steps_; }
  std::size_t numAtoms() const {
    std::size_t n = 0;
    for (std::size_t k = 0; k < num_base_; ++k) n += static_cast<std::size_t>(relations_[k].size());
    return n;
  }

 private:
  // how to write a row of `target` from the variable values: objects, variables, and head
  // variables bound by no body atom (enumerated over their type)
  struct Emit {
    int target = -1;
    std::vector<Term> args;
    std::vector<int> free_vars;
    std::vector<std::pair<Term, Term>> neq;  // checked at emission (involve free variables)
    int rule = -1;
  };
  struct Leaf {
    int source = -1;
    // per argument: constant to match (>= 0 object) or variable; first occurrences bind
    std::vector<Term> args;
    std::vector<char> first;
    std::vector<std::pair<Term, Term>> neq;
    Emit out;
  };
  struct Side {
    int relation = -1;
    std::vector<int> vars;      // the relation's columns
    std::vector<int> key_cols;  // columns of the join key
    JoinIndex index;
  };
  struct JoinStep {
    Side side[2];
    std::vector<int> key_vars;
    std::vector<std::pair<Term, Term>> neq;
    Emit out;
  };
  struct Consumer {
    int step;
    int side;  // -1: leaf
  };
  // a relation keeping at most `limit` rows per value of `group_cols` (witness projection)
  struct Limit {
    bool append_only = false;  // rows are new by construction: no deduplication
    int limit = 0;             // 0: unlimited
    std::vector<int> group_cols;
    RowTable groups;
    std::vector<int> counts;
  };
  struct RuleInfo {
    const std::vector<Variable>* scope = nullptr;
    std::vector<int> vars;  // variables typed by the rule
  };

  int newRelation(std::size_t arity) {
    relations_.emplace_back(arity);
    limits_.emplace_back();
    return static_cast<int>(relations_.size()) - 1;
  }

  static bool bound(const Term& t, const std::vector<int>& vars) {
    return !t.isVariable() || has(vars, t.index);
  }

  // objects a variable of `scope` may take (for the join-order estimates)
  double domainSize(const std::vector<Variable>& scope, int v) const {
    const auto& types = scope[static_cast<std::size_t>(v)].types;
    if (types.empty()) return static_cast<double>(problem_.objects.size());
    double n = 0;
    for (std::size_t o = 0; o < problem_.objects.size(); ++o) {
      n += matches(static_cast<int>(o), types) ? 1.0 : 0.0;
    }
    return std::max(1.0, n);
  }

  void compile(const RelaxedRule& r) {
    const int rule = static_cast<int>(rules_.size());
    RuleInfo info;
    info.scope = r.scope;
    for (const Pattern& p : r.body) {
      for (const Term& t : p.args) {
        if (t.isVariable() && !has(info.vars, t.index)) info.vars.push_back(t.index);
      }
    }
    for (const Term& t : r.head.args) {
      if (t.isVariable() && !has(info.vars, t.index)) info.vars.push_back(t.index);
    }
    std::vector<double> dom(r.scope->size(), 1.0);
    for (const int v : info.vars) dom[static_cast<std::size_t>(v)] = domainSize(*r.scope, v);
    rules_.push_back(std::move(info));
    num_vars_ = std::max(num_vars_, r.scope->size());
    std::vector<char> neq_done(r.neq.size(), 0);
    // an intermediate relation; `witness` is a variable kept only for pending inequalities, of
    // which at most `limit` distinct values are kept per value of the other columns
    struct Node {
      int relation = -1;
      std::vector<int> vars;
      int witness = -1;
      int limit = 0;
    };
    const auto headEmit = [&](const std::vector<int>& bound_vars) {
      Emit e;
      e.target = r.head.predicate;
      e.args = r.head.args;
      e.rule = rule;
      for (const Term& t : r.head.args) {
        if (t.isVariable() && !has(bound_vars, t.index) && !has(e.free_vars, t.index)) {
          e.free_vars.push_back(t.index);
        }
      }
      // inequalities over variables bound nowhere are true (another object exists): dropped
      std::vector<int> known = bound_vars;
      known.insert(known.end(), e.free_vars.begin(), e.free_vars.end());
      for (std::size_t k = 0; k < r.neq.size(); ++k) {
        if (neq_done[k] == 0 && bound(r.neq[k].first, known) && bound(r.neq[k].second, known)) {
          e.neq.push_back(r.neq[k]);
        }
      }
      return e;
    };
    // variables needed by the other nodes or the head
    const auto neededStrict = [&](const std::vector<Node>& nodes, std::size_t skip_a,
                                  std::size_t skip_b) {
      std::vector<int> out;
      for (std::size_t k = 0; k < nodes.size(); ++k) {
        if (k == skip_a || k == skip_b) continue;
        out.insert(out.end(), nodes[k].vars.begin(), nodes[k].vars.end());
      }
      for (const Term& t : r.head.args) {
        if (t.isVariable()) out.push_back(t.index);
      }
      return out;
    };
    const auto pendingNeqOf = [&](int v) {
      int n = 0;
      for (std::size_t k = 0; k < r.neq.size(); ++k) {
        if (neq_done[k] != 0) continue;
        const Term a = r.neq[k].first;
        const Term b = r.neq[k].second;
        n += (a.isVariable() && a.index == v) || (b.isVariable() && b.index == v) ? 1 : 0;
      }
      return n;
    };
    // the columns a node over `vars` keeps when `strict` are needed elsewhere
    const auto project = [&](const std::vector<int>& vars, const std::vector<int>& strict) {
      Node n;
      std::vector<int> witnesses;
      for (const int v : vars) {
        if (has(strict, v)) {
          n.vars.push_back(v);
        } else if (pendingNeqOf(v) > 0) {
          n.vars.push_back(v);
          witnesses.push_back(v);
        }
      }
      if (witnesses.size() == 1) {
        n.witness = witnesses.front();
        n.limit = pendingNeqOf(n.witness) + 1;
      }
      return n;
    };
    const auto estimate = [&](const Node& n) {
      double size = 1.0;
      for (const int v : n.vars) {
        size *= v == n.witness ? static_cast<double>(n.limit) : dom[static_cast<std::size_t>(v)];
      }
      return size;
    };
    const auto takeNeq = [&](const std::vector<int>& vars) {
      std::vector<std::pair<Term, Term>> out;
      for (std::size_t k = 0; k < r.neq.size(); ++k) {
        if (neq_done[k] == 0 && bound(r.neq[k].first, vars) && bound(r.neq[k].second, vars)) {
          out.push_back(r.neq[k]);
          neq_done[k] = 1;
        }
      }
      return out;
    };
    const auto makeTarget = [&](const Node& n) {
      Emit e;
      e.target = newRelation(n.vars.size());
      e.rule = rule;
      for (const int v : n.vars) e.args.push_back(Term::variable(v));
      Limit& lim = limits_[static_cast<std::size_t>(e.target)];
      if (n.witness >= 0) {
        lim.limit = n.limit;
        for (std::size_t c = 0; c < n.vars.size(); ++c) {
          if (n.vars[c] != n.witness) lim.group_cols.push_back(static_cast<int>(c));
        }
        lim.groups = RowTable(lim.group_cols.size());
      }
      return e;
    };
    if (r.body.empty()) {
      facts_.push_back(headEmit({}));
      return;
    }
    // leaves
    std::vector<Node> nodes;
    std::vector<Leaf> leaves;
    for (const Pattern& p : r.body) {
      Leaf leaf;
      leaf.source = p.predicate;
      leaf.args = p.args;
      Node n;
      for (const Term& t : p.args) {
        const bool first = t.isVariable() && !has(n.vars, t.index);
        leaf.first.push_back(first ? 1 : 0);
        if (first) n.vars.push_back(t.index);
      }
      leaf.neq = takeNeq(n.vars);
      leaves.push_back(std::move(leaf));
      nodes.push_back(std::move(n));
    }
    if (nodes.size() == 1) {
      leaves[0].out = headEmit(nodes[0].vars);
      leaves_.push_back(std::move(leaves[0]));
      return;
    }
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      Node n = project(nodes[k].vars, neededStrict(nodes, k, k));
      leaves[k].out = makeTarget(n);
      // all of the source's variables kept: distinct source rows give distinct rows
      if (n.vars.size() == nodes[k].vars.size() && n.witness < 0) {
        limits_[static_cast<std::size_t>(leaves[k].out.target)].append_only = true;
      }
      n.relation = leaves[k].out.target;
      nodes[k] = std::move(n);
      leaves_.push_back(std::move(leaves[k]));
    }
    // binary joins, greedily: the pair with the smallest estimated result (type-domain sizes),
    // ties to pairs that share variables
    while (nodes.size() > 1) {
      std::size_t bi = 0;
      std::size_t bj = 1;
      double best_size = std::numeric_limits<double>::infinity();
      bool best_shared = false;
      for (std::size_t i = 0; i < nodes.size(); ++i) {
        for (std::size_t j = i + 1; j < nodes.size(); ++j) {
          bool shared = false;
          for (const int v : nodes[i].vars) shared = shared || has(nodes[j].vars, v);
          std::vector<int> all = nodes[i].vars;
          for (const int v : nodes[j].vars) {
            if (!has(all, v)) all.push_back(v);
          }
          const double size = estimate(project(all, neededStrict(nodes, i, j)));
          if (size < best_size * (1 - 1e-9) ||
              (size <= best_size * (1 + 1e-9) && shared && !best_shared)) {
            bi = i;
            bj = j;
            best_size = size;
            best_shared = shared;
          }
        }
      }
      JoinStep step;
      std::vector<int> all = nodes[bi].vars;
      for (const int v : nodes[bj].vars) {
        if (!has(all, v)) all.push_back(v);
      }
      for (const int v : nodes[bi].vars) {
        if (has(nodes[bj].vars, v)) step.key_vars.push_back(v);
      }
      for (int s = 0; s < 2; ++s) {
        const Node& n = nodes[s == 0 ? bi : bj];
        step.side[s].relation = n.relation;
        step.side[s].vars = n.vars;
        for (const int v : step.key_vars) {
          step.side[s].key_cols.push_back(
              static_cast<int>(std::find(n.vars.begin(), n.vars.end(), v) - n.vars.begin()));
        }
        step.side[s].index = JoinIndex(step.key_vars.size());
      }
      step.neq = takeNeq(all);
      Node joined;
      if (nodes.size() == 2) {
        step.out = headEmit(all);
      } else {
        joined = project(all, neededStrict(nodes, bi, bj));
        step.out = makeTarget(joined);
        joined.relation = step.out.target;
      }
      joins_.push_back(std::move(step));
      nodes.erase(nodes.begin() + static_cast<std::ptrdiff_t>(bj));
      nodes.erase(nodes.begin() + static_cast<std::ptrdiff_t>(bi));
      if (joined.relation >= 0) nodes.push_back(std::move(joined));
    }
  }

  // allowed_[rule][var][object], free-variable domains
  void refreshTypes(const std::vector<char>& present) {
    const std::size_t n = problem_.objects.size();
    allowed_.assign(rules_.size(), {});
    domains_.assign(rules_.size(), {});
    for (std::size_t ri = 0; ri < rules_.size(); ++ri) {
      const RuleInfo& info = rules_[ri];
      allowed_[ri].assign(info.scope->size(), {});
      domains_[ri].assign(info.scope->size(), {});
      for (const int v : info.vars) {
        const auto& types = (*info.scope)[static_cast<std::size_t>(v)].types;
        auto& mask = allowed_[ri][static_cast<std::size_t>(v)];
        mask.assign(n, 0);
        for (std::size_t o = 0; o < n; ++o) {
          const bool ok =
              (o >= present.size() || present[o] != 0) && matches(static_cast<int>(o), types);
          mask[o] = ok ? 1 : 0;
          if (ok) domains_[ri][static_cast<std::size_t>(v)].push_back(static_cast<int>(o));
        }
      }
    }
    vals_.assign(num_vars_, -1);
    row_.assign(16, 0);
    group_.assign(16, 0);
  }

  int value(const Term& t) const {
    return t.isVariable() ? vals_[static_cast<std::size_t>(t.index)] : t.index;
  }
  bool neqOk(const std::vector<std::pair<Term, Term>>& neq) const {
    for (const auto& [a, b] : neq) {
      if (value(a) == value(b)) return false;
    }
    return true;
  }

  void emit(const Emit& e) {
    if (e.free_vars.empty()) {
      if (!e.neq.empty() && !neqOk(e.neq)) return;
      write(e);
      return;
    }
    emitFree(e, 0);
  }
  void emitFree(const Emit& e, std::size_t k) {
    if (k == e.free_vars.size()) {
      if (neqOk(e.neq)) write(e);
      return;
    }
    const int v = e.free_vars[k];
    for (const int o : domains_[static_cast<std::size_t>(e.rule)][static_cast<std::size_t>(v)]) {
      vals_[static_cast<std::size_t>(v)] = o;
      emitFree(e, k + 1);
    }
  }
  void write(const Emit& e) {
    if (row_.size() < e.args.size()) row_.resize(e.args.size());
    for (std::size_t k = 0; k < e.args.size(); ++k) row_[k] = value(e.args[k]);
    RowTable& rel = relations_[static_cast<std::size_t>(e.target)];
    Limit& lim = limits_[static_cast<std::size_t>(e.target)];
    bool inserted = false;
    if (lim.append_only) {
      rel.append(row_.data());
      return;
    }
    if (lim.limit == 0) {
      rel.insert(row_.data(), inserted);
      return;
    }
    if (rel.find(row_.data()) >= 0) return;
    for (std::size_t c = 0; c < lim.group_cols.size(); ++c) {
      group_[c] = row_[static_cast<std::size_t>(lim.group_cols[c])];
    }
    const int g = lim.groups.insert(group_.data(), inserted);
    if (inserted) lim.counts.push_back(0);
    int& count = lim.counts[static_cast<std::size_t>(g)];
    if (count >= lim.limit) return;
    ++count;
    rel.insert(row_.data(), inserted);
  }

  void process(int relation, int id) {
    // a copy: a leaf may write into the relation it reads (the row storage may move)
    const RowTable& rel = relations_[static_cast<std::size_t>(relation)];
    tuple_.assign(rel.row(id), rel.row(id) + rel.arity());
    const int* tuple = tuple_.data();
    for (const Consumer& c : consumers_[static_cast<std::size_t>(relation)]) {
      if (c.side < 0) {
        processLeaf(leaves_[static_cast<std::size_t>(c.step)], tuple);
      } else {
        processJoin(joins_[static_cast<std::size_t>(c.step)], c.side, tuple, id);
      }
    }
  }

  void processLeaf(const Leaf& leaf, const int* tuple) {
    ++join_steps_;
    const auto& allowed = allowed_[static_cast<std::size_t>(leaf.out.rule)];
    for (std::size_t k = 0; k < leaf.args.size(); ++k) {
      const Term& t = leaf.args[k];
      const int o = tuple[k];
      if (!t.isVariable()) {
        if (t.index != o) return;
      } else if (leaf.first[k] != 0) {
        if (allowed[static_cast<std::size_t>(t.index)][static_cast<std::size_t>(o)] == 0) return;
        vals_[static_cast<std::size_t>(t.index)] = o;
      } else if (vals_[static_cast<std::size_t>(t.index)] != o) {
        return;
      }
    }
    if (!neqOk(leaf.neq)) return;
    emit(leaf.out);
  }

  void processJoin(JoinStep& step, int s, const int* tuple, int id) {
    Side& mine = step.side[s];
    const Side& other = step.side[1 - s];
    key_.resize(mine.key_cols.size());
    for (std::size_t k = 0; k < key_.size(); ++k) {
      key_[k] = tuple[static_cast<std::size_t>(mine.key_cols[k])];
    }
    mine.index.add(key_.data(), id);
    for (std::size_t k = 0; k < mine.vars.size(); ++k) {
      vals_[static_cast<std::size_t>(mine.vars[k])] = tuple[k];
    }
    const RowTable& other_rel = relations_[static_cast<std::size_t>(other.relation)];
    for (int e = other.index.first(key_.data()); e >= 0; e = other.index.next(e)) {
      ++join_steps_;
      const int* o = other_rel.row(other.index.tuple(e));
      for (std::size_t k = 0; k < other.vars.size(); ++k) {
        vals_[static_cast<std::size_t>(other.vars[k])] = o[k];
      }
      if (!neqOk(step.neq)) continue;
      emit(step.out);
    }
  }

  const Domain& domain_;
  const Problem& problem_;
  std::vector<RowTable> relations_;  // predicates first, then auxiliary relations
  std::vector<Limit> limits_;        // per relation
  std::vector<char> subtype_;        // [sub * types + super]
  std::size_t num_base_ = 0;
  std::vector<int> init_size_;
  std::vector<RuleInfo> rules_;
  std::vector<Leaf> leaves_;
  std::vector<JoinStep> joins_;
  std::vector<Emit> facts_;  // rules without body atoms
  std::vector<std::vector<Consumer>> consumers_;
  std::vector<std::vector<std::vector<char>>> allowed_;
  std::vector<std::vector<std::vector<int>>> domains_;
  std::size_t num_vars_ = 0;
  std::vector<int> vals_;
  std::vector<int> row_;
  std::vector<int> tuple_;
  std::vector<int> key_;
  std::vector<int> group_;
  std::int64_t join_steps_ = 0;
};

namespace {

// CPU time of this thread [ms]: on a shared machine wall time mostly measures the load
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

}  // namespace

std::vector<GroundAtom> relaxedReachableAtoms(const Domain& domain, const Problem& problem,
                                              const std::vector<GroundAtom>& state) {
  RelaxedExploration x(domain, problem);
  x.run(state, {});
  std::vector<GroundAtom> out;
  out.reserve(x.numAtoms());
  for (std::size_t p = 0; p < domain.predicates.size(); ++p) {
    const RowTable& rel = x.relation(static_cast<int>(p));
    for (int id = 0; id < rel.size(); ++id) {
      const int* row = rel.row(id);
      out.push_back({static_cast<int>(p), {row, row + rel.arity()}});
    }
  }
  return out;
}

// ------------------------------------------------------------------ assistant

GoalAssistant::GoalAssistant(const Domain& domain, const Problem& problem,
                             const AssistantOptions& options)
    : domain_(domain),
      problem_(problem),
      options_(options),
      present_(problem.objects.size(), 1),
      references_(domain, problem_),
      exploration_(std::make_unique<RelaxedExploration>(domain, problem_)) {
  for (std::size_t ai = 0; ai < domain.actions.size(); ++ai) {
    const Action& a = domain.actions[ai];
    GoalSchema s;
    s.action = static_cast<int>(ai);
    s.name = a.name;
    std::set<int> params;
    for (std::size_t ei = 0; ei < a.effects.size(); ++ei) {
      const Effect& e = a.effects[ei];
      if (e.kind != Effect::Kind::Add && e.kind != Effect::Kind::Assign) continue;
      s.effects.push_back(static_cast<int>(ei));
      for (const Term& t : e.args) {
        if (t.isVariable()) params.insert(t.index);
      }
    }
    if (s.effects.empty()) continue;
    s.parameters.assign(params.begin(), params.end());
    schemas_.push_back(std::move(s));
  }
  update();
}

GoalAssistant::~GoalAssistant() = default;

bool GoalAssistant::relaxedReachable(const GroundAtom& atom) const {
  if (atom.predicate < 0 || atom.predicate >= static_cast<int>(domain_.predicates.size()))
    return false;
  const RowTable& rel = exploration_->relation(atom.predicate);
  return atom.args.size() == rel.arity() && rel.find(atom.args.data()) >= 0;
}

ChangeReport GoalAssistant::applyChange(const std::vector<GroundAtom>& added,
                                        const std::vector<GroundAtom>& removed) {
  ChangeReport report;
  for (const GroundAtom& a : removed) report.atoms_removed += state().holds(a) ? 1 : 0;
  for (const GroundAtom& a : added) {
    const bool also_removed = std::find(removed.begin(), removed.end(), a) != removed.end();
    report.atoms_added += (!state().holds(a) || also_removed) ? 1 : 0;
  }
  if (options_.incremental_references) {
    report.references_invalidated = references_.applyChange(added, removed);
  } else {
    references_.applyChange(added, removed);
    report.references_invalidated = references_.invalidateAll();
  }
  const std::vector<CandidateSet> before = candidates_;
  const double t0 = threadCpuMs();
  update();
  report.ms = threadCpuMs() - t0;
  for (std::size_t s = 0; s < schemas_.size(); ++s) {
    if (before[s].data_ != candidates_[s].data_ || before[s].rows_ != candidates_[s].rows_) {
      report.schemas_changed.push_back(static_cast<int>(s));
    }
  }
  return report;
}

GroundAtom GoalAssistant::resolveFact(const ObjectFact& fact) const {
  const auto pred = domain_.findPredicate(fact.predicate);
  if (!pred) throw std::invalid_argument("unknown predicate '" + fact.predicate + "'");
  const Predicate& p = domain_.predicates[static_cast<std::size_t>(*pred)];
  if (fact.args.size() != p.parameters.size()) {
    throw std::invalid_argument("'" + fact.predicate + "' takes " +
                                std::to_string(p.parameters.size()) + " arguments, got " +
                                std::to_string(fact.args.size()));
  }
  GroundAtom atom{*pred, {}};
  for (std::size_t k = 0; k < fact.args.size(); ++k) {
    const auto o = problem_.findObject(fact.args[k]);
    if (!o || !present(*o)) {
      throw std::invalid_argument("unknown object '" + fact.args[k] + "' in '" + fact.predicate +
                                  "'");
    }
    const auto& types = p.parameters[k].types;
    if (!types.empty() && !problem_.matches(domain_, *o, types)) {
      throw std::invalid_argument("object '" + fact.args[k] + "' has the wrong type for '" +
                                  fact.predicate + "'");
    }
    atom.args.push_back(*o);
  }
  return atom;
}

ChangeReport GoalAssistant::applyObjectChange(const ObjectChange& change) {
  std::optional<int> o = problem_.findObject(change.name);
  if (change.op == ObjectChange::Op::Add) {
    const auto type = domain_.findType(change.type);
    if (!type) {
      throw std::invalid_argument("unknown type '" + change.type + "' for object '" + change.name +
                                  "'");
    }
    if (o && present(*o)) throw std::invalid_argument("object '" + change.name + "' exists");
    if (!o) {
      problem_.objects.push_back({change.name, {*type}});
      present_.push_back(1);
      o = static_cast<int>(problem_.objects.size()) - 1;
    } else {
      problem_.objects[static_cast<std::size_t>(*o)].types = {*type};
      present_[static_cast<std::size_t>(*o)] = 1;
    }
    references_.setPresent(*o, true);
  } else if (!o || !present(*o)) {
    throw std::invalid_argument("unknown object '" + change.name + "'");
  }
  std::vector<GroundAtom> added;
  std::vector<GroundAtom> removed;
  for (const ObjectFact& f : change.removed) removed.push_back(resolveFact(f));
  for (const ObjectFact& f : change.added) {
    GroundAtom a = resolveFact(f);
    // a new value of an object fluent replaces the previous one
    if (domain_.predicates[static_cast<std::size_t>(a.predicate)].is_fluent) {
      for (const GroundAtom& old : state().atomsOf(a.args.front())) {
        if (old.predicate == a.predicate && old != a &&
            std::equal(old.args.begin(), old.args.end() - 1, a.args.begin())) {
          removed.push_back(old);
        }
      }
    }
    added.push_back(std::move(a));
  }
  if (change.op == ObjectChange::Op::Remove) {
    for (const GroundAtom& a : state().atomsOf(*o)) removed.push_back(a);
    present_[static_cast<std::size_t>(*o)] = 0;
  }
  ChangeReport report = applyChange(added, removed);
  if (change.op == ObjectChange::Op::Remove) {
    report.references_invalidated += references_.setPresent(*o, false);
  }
  report.object = *o;
  return report;
}

void GoalAssistant::update() {
  double t0 = threadCpuMs();
  exploration_->run(references_.state().atoms(), present_);
  stats_.explore_ms = threadCpuMs() - t0;
  stats_.reachable_atoms = static_cast<int>(exploration_->numAtoms());
  stats_.join_steps = exploration_->joinSteps();
  t0 = threadCpuMs();
  candidates_.assign(schemas_.size(), {});
  stats_.candidates = 0;
  std::vector<int> binding;
  std::vector<int> row;
  for (std::size_t si = 0; si < schemas_.size(); ++si) {
    const GoalSchema& s = schemas_[si];
    const Action& a = domain_.actions[static_cast<std::size_t>(s.action)];
    CandidateSet& out = candidates_[si];
    out.schema_ = static_cast<int>(si);
    out.width_ = s.parameters.size();
    // effects from the smallest relation up: the first ones bind, the later ones mostly check
    std::vector<const Effect*> effects;
    for (const int ei : s.effects) effects.push_back(&a.effects[static_cast<std::size_t>(ei)]);
    std::stable_sort(effects.begin(), effects.end(), [&](const Effect* x, const Effect* y) {
      return exploration_->relation(x->predicate).size() <
             exploration_->relation(y->predicate).size();
    });
    std::vector<std::vector<char>> allowed(a.variables.size());
    for (const int v : s.parameters) {
      auto& mask = allowed[static_cast<std::size_t>(v)];
      mask.assign(problem_.objects.size(), 0);
      const auto& types = a.variables[static_cast<std::size_t>(v)].types;
      for (std::size_t o = 0; o < problem_.objects.size(); ++o) {
        mask[o] = present_[o] != 0 && exploration_->matches(static_cast<int>(o), types) ? 1 : 0;
      }
    }
    binding.assign(a.variables.size(), -1);
    // backtracking over the goal effects against the reachable atoms
    const auto bind = [&](const auto& self, std::size_t k, bool all_true) -> void {
      if (k == effects.size()) {
        if (all_true) return;  // already achieved
        if (out.width_ == 0) {
          out.rows_ = 1;
          return;
        }
        for (const int v : s.parameters) out.data_.push_back(binding[static_cast<std::size_t>(v)]);
        return;
      }
      const Effect& e = *effects[k];
      const RowTable& rel = exploration_->relation(e.predicate);
      bool all_bound = true;
      row.resize(e.args.size());
      for (std::size_t j = 0; j < e.args.size(); ++j) {
        const Term& t = e.args[j];
        const int v = t.isVariable() ? binding[static_cast<std::size_t>(t.index)] : t.index;
        all_bound = all_bound && v >= 0;
        row[j] = v;
      }
      if (all_bound) {
        const int id = rel.find(row.data());
        if (id >= 0) self(self, k + 1, all_true && exploration_->initial(e.predicate, id));
        return;
      }
      int set_here[8];
      for (int id = 0; id < rel.size(); ++id) {
        const int* atom = rel.row(id);
        int n_set = 0;
        bool ok = true;
        for (std::size_t j = 0; j < e.args.size() && ok; ++j) {
          const Term& t = e.args[j];
          if (!t.isVariable()) {
            ok = t.index == atom[j];
            continue;
          }
          int& slot = binding[static_cast<std::size_t>(t.index)];
          if (slot >= 0) {
            ok = slot == atom[j];
          } else if (allowed[static_cast<std::size_t>(t.index)]
                            [static_cast<std::size_t>(atom[j])] != 0 &&
                     n_set < 8) {
            slot = atom[j];
            set_here[n_set++] = t.index;
          } else {
            ok = false;
          }
        }
        if (ok) self(self, k + 1, all_true && exploration_->initial(e.predicate, id));
        for (int m = 0; m < n_set; ++m) binding[static_cast<std::size_t>(set_here[m])] = -1;
      }
    };
    bind(bind, 0, true);
    // sort rows lexicographically (canonical order, independent of the derivation order)
    const std::size_t w = out.width_;
    const std::size_t n = w == 0 ? 0 : out.data_.size() / w;
    if (w > 0 && w <= 3 && problem_.objects.size() < (1U << 21U)) {
      std::vector<std::uint64_t> keys(n);  // packed rows sort as integers
      for (std::size_t k = 0; k < n; ++k) {
        std::uint64_t key = 0;
        for (std::size_t c = 0; c < 3; ++c) {
          key = (key << 21U) | (c < w ? static_cast<std::uint64_t>(out.data_[k * w + c]) : 0U);
        }
        keys[k] = key;
      }
      std::sort(keys.begin(), keys.end());
      for (std::size_t k = 0; k < n; ++k) {
        for (std::size_t c = 0; c < w; ++c) {
          out.data_[k * w + c] = static_cast<int>((keys[k] >> (21U * (2U - c))) & 0x1FFFFFU);
        }
      }
    } else if (w > 0) {
      std::vector<int> order(n);
      for (std::size_t k = 0; k < n; ++k) order[k] = static_cast<int>(k);
      const int* data = out.data_.data();
      std::sort(order.begin(), order.end(), [&](int x, int y) {
        return std::lexicographical_compare(
            data + static_cast<std::size_t>(x) * w, data + static_cast<std::size_t>(x + 1) * w,
            data + static_cast<std::size_t>(y) * w, data + static_cast<std::size_t>(y + 1) * w);
      });
      std::vector<int> sorted;
      sorted.reserve(out.data_.size());
      for (const int k : order) {
        sorted.insert(sorted.end(), data + static_cast<std::size_t>(k) * w,
                      data + static_cast<std::size_t>(k + 1) * w);
      }
      out.data_ = std::move(sorted);
    }
    stats_.candidates += static_cast<int>(out.size());
  }
  stats_.candidates_ms = threadCpuMs() - t0;
}

std::vector<GroundAtom> GoalAssistant::goalAtoms(const GoalCandidate& c) const {
  const GoalSchema& s = schemas_[static_cast<std::size_t>(c.schema)];
  const Action& a = domain_.actions[static_cast<std::size_t>(s.action)];
  std::vector<GroundAtom> out;
  for (const int ei : s.effects) {
    const Effect& e = a.effects[static_cast<std::size_t>(ei)];
    GroundAtom g{e.predicate, {}};
    for (const Term& t : e.args) {
      if (!t.isVariable()) {
        g.args.push_back(t.index);
        continue;
      }
      const auto it = std::find(s.parameters.begin(), s.parameters.end(), t.index);
      g.args.push_back(c.args[static_cast<std::size_t>(it - s.parameters.begin())]);
    }
    if (std::find(out.begin(), out.end(), g) == out.end()) out.push_back(std::move(g));
  }
  return out;
}

std::string GoalAssistant::candidateName(const GoalCandidate& c) const {
  std::string text = "(" + schemas_[static_cast<std::size_t>(c.schema)].name;
  for (const int o : c.args) text += " " + problem_.objects[static_cast<std::size_t>(o)].name;
  return text + ")";
}

Problem GoalAssistant::goalProblem(const std::vector<GoalCandidate>& goals) const {
  Problem p = problem_;
  p.init = references_.state().atoms();
  std::sort(p.init.begin(), p.init.end());
  p.goal_variables.clear();
  const auto conj = [&](const GoalCandidate& c) {
    Formula f;
    f.kind = Formula::Kind::And;
    for (const GroundAtom& g : goalAtoms(c)) {
      Formula atom;
      atom.kind = Formula::Kind::Atom;
      atom.predicate = g.predicate;
      for (const int o : g.args) atom.args.push_back(Term::object(o));
      f.children.push_back(std::move(atom));
    }
    return f;
  };
  if (goals.size() == 1) {
    p.goal = conj(goals.front());
  } else {
    p.goal = Formula{};
    p.goal.kind = goals.empty() ? Formula::Kind::False : Formula::Kind::Or;
    for (const GoalCandidate& c : goals) p.goal.children.push_back(conj(c));
  }
  return p;
}

Problem GoalAssistant::currentProblem() const {
  Problem p;
  p.name = problem_.name;
  p.file = problem_.file;
  p.domain_name = problem_.domain_name;
  p.minimize_total_cost = problem_.minimize_total_cost;
  std::vector<int> index(problem_.objects.size(), -1);
  for (std::size_t o = 0; o < problem_.objects.size(); ++o) {
    if (present_[o] == 0) continue;
    index[o] = static_cast<int>(p.objects.size());
    p.objects.push_back(problem_.objects[o]);
  }
  for (GroundAtom a : references_.state().atoms()) {
    for (int& x : a.args) x = index[static_cast<std::size_t>(x)];
    p.init.push_back(std::move(a));
  }
  std::sort(p.init.begin(), p.init.end());
  for (NumericValue v : problem_.numeric_init) {
    bool ok = true;
    for (int& x : v.args) {
      x = index[static_cast<std::size_t>(x)];
      ok = ok && x >= 0;
    }
    if (ok) p.numeric_init.push_back(std::move(v));
  }
  return p;
}

PlanResult GoalAssistant::plan(const std::vector<GoalCandidate>& goals,
                               const PlannerOptions& options) const {
  return planProblem(domain_, goalProblem(goals), options);
}

}  // namespace mobimo::assist
