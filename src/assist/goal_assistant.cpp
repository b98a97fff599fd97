#include "mobimo/assist/goal_assistant.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <map>
#include <set>
#include <unordered_map>

namespace mobimo::assist {

namespace {

// ------------------------------------------------------------------ relaxed exploration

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

// deduplicating set of rows (packed when small)
class RowSet {
 public:
  bool insert(const int* row, std::size_t n) {
    if (n <= 3) {
      std::uint64_t key = n;
      for (std::size_t k = 0; k < n; ++k) {
        key = (key << 21U) | (static_cast<std::uint64_t>(row[k]) & 0x1FFFFFU);
      }
      return packed_.insert(key).second;
    }
    return wide_.insert(std::vector<int>(row, row + n)).second;
  }

 private:
  std::unordered_set<std::uint64_t> packed_;
  std::set<std::vector<int>> wide_;
};

struct Rel {
  std::vector<int> vars;
  std::vector<int> data;
  std::size_t rows = 0;
};

std::uint64_t keyHash(const int* row, const std::vector<int>& cols) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const int c : cols) {
    h ^= static_cast<std::uint64_t>(row[static_cast<std::size_t>(c)]) + 0x9e3779b97f4a7c15ULL;
    h *= 1099511628211ULL;
  }
  return h;
}

class Explorer {
 public:
  Explorer(const Domain& d, const Problem& p) : domain_(d), problem_(p) {
    by_type_ = p.objectsByType(d);
    for (const Action& a : d.actions) {
      for (const Effect& e : a.effects) {
        if (e.kind != Effect::Kind::Add && e.kind != Effect::Kind::Assign) continue;
        RelaxedRule r;
        r.scope = &a.variables;
        collect(a.precondition, r);
        collect(e.condition, r);
        r.head = {e.predicate, e.args};
        resolveEqualities(r);
        if (!r.impossible) rules_.push_back(std::move(r));
      }
    }
  }

  std::vector<GroundAtom> run(const std::vector<GroundAtom>& state) {
    tuples_.assign(domain_.predicates.size(), {});
    for (const GroundAtom& a : state) addAtom(a);
    std::vector<std::vector<std::size_t>> seen(rules_.size());
    bool changed = true;
    while (changed) {
      changed = false;
      for (std::size_t ri = 0; ri < rules_.size(); ++ri) {
        const RelaxedRule& r = rules_[ri];
        std::vector<std::size_t> sizes;
        for (const Pattern& p : r.body)
          sizes.push_back(tuples_[static_cast<std::size_t>(p.predicate)].size());
        if (!seen[ri].empty() && sizes == seen[ri]) continue;
        seen[ri] = sizes;
        for (GroundAtom& a : evaluate(r)) changed = addAtom(a) || changed;
      }
    }
    return {atoms_.begin(), atoms_.end()};
  }

 private:
  bool addAtom(const GroundAtom& a) {
    if (!atoms_.insert(a).second) return false;
    tuples_[static_cast<std::size_t>(a.predicate)].push_back(a.args);
    return true;
  }

  bool allowed(const RelaxedRule& r, int var, int o) const {
    const auto& types = (*r.scope)[static_cast<std::size_t>(var)].types;
    return types.empty() || problem_.matches(domain_, o, types);
  }

  static bool has(const std::vector<int>& v, int x) {
    return std::find(v.begin(), v.end(), x) != v.end();
  }

  // variables still needed outside relation `skip` (other relations, head, pending constraints)
  std::vector<int> needed(const RelaxedRule& r, const std::vector<Rel>& rels, std::size_t skip_a,
                          std::size_t skip_b, const std::vector<char>& neq_done) const {
    std::vector<int> out;
    for (std::size_t k = 0; k < rels.size(); ++k) {
      if (k == skip_a || k == skip_b) continue;
      out.insert(out.end(), rels[k].vars.begin(), rels[k].vars.end());
    }
    for (const Term& t : r.head.args) {
      if (t.isVariable()) out.push_back(t.index);
    }
    for (std::size_t k = 0; k < r.neq.size(); ++k) {
      if (neq_done[k] != 0) continue;
      for (const Term& t : {r.neq[k].first, r.neq[k].second}) {
        if (t.isVariable()) out.push_back(t.index);
      }
    }
    return out;
  }

  // apply the inequalities over `vars` to a row; marks them done when `mark`
  static bool rowOk(const RelaxedRule& r, const std::vector<int>& vars, const int* row,
                    const std::vector<char>& neq_done) {
    for (std::size_t k = 0; k < r.neq.size(); ++k) {
      if (neq_done[k] != 0) continue;
      int vals[2];
      bool bound = true;
      const Term terms[2] = {r.neq[k].first, r.neq[k].second};
      for (int s = 0; s < 2; ++s) {
        if (!terms[s].isVariable()) {
          vals[s] = terms[s].index;
          continue;
        }
        const auto it = std::find(vars.begin(), vars.end(), terms[s].index);
        if (it == vars.end()) {
          bound = false;
          break;
        }
        vals[s] = row[it - vars.begin()];
      }
      if (bound && vals[0] == vals[1]) return false;
    }
    return true;
  }

  static void markNeq(const RelaxedRule& r, const std::vector<int>& vars,
                      std::vector<char>& neq_done) {
    for (std::size_t k = 0; k < r.neq.size(); ++k) {
      bool bound = true;
      for (const Term& t : {r.neq[k].first, r.neq[k].second}) {
        if (t.isVariable() && !has(vars, t.index)) bound = false;
      }
      if (bound) neq_done[k] = 1;
    }
  }

  // project `full` rows (over `vars`) to `keep`, deduplicated
  static Rel project(const std::vector<int>& vars, const std::vector<int>& rows_data,
                     std::size_t rows, const std::vector<int>& keep_all) {
    Rel out;
    std::vector<int> cols;
    for (std::size_t k = 0; k < vars.size(); ++k) {
      if (has(keep_all, vars[k]) && !has(out.vars, vars[k])) {
        out.vars.push_back(vars[k]);
        cols.push_back(static_cast<int>(k));
      }
    }
    RowSet set;
    std::vector<int> row(cols.size());
    for (std::size_t i = 0; i < rows; ++i) {
      for (std::size_t c = 0; c < cols.size(); ++c) {
        row[c] = rows_data[i * vars.size() + static_cast<std::size_t>(cols[c])];
      }
      if (!set.insert(row.data(), row.size())) continue;
      out.data.insert(out.data.end(), row.begin(), row.end());
      ++out.rows;
    }
    return out;
  }

  std::vector<GroundAtom> evaluate(const RelaxedRule& r) {
    std::vector<char> neq_done(r.neq.size(), 0);
    // leaf relations
    std::vector<Rel> rels;
    for (const Pattern& p : r.body) {
      Rel leaf;
      for (const Term& t : p.args) {
        if (t.isVariable() && !has(leaf.vars, t.index)) leaf.vars.push_back(t.index);
      }
      std::vector<int> row(leaf.vars.size());
      for (const auto& args : tuples_[static_cast<std::size_t>(p.predicate)]) {
        std::fill(row.begin(), row.end(), -1);
        bool ok = true;
        for (std::size_t k = 0; k < p.args.size() && ok; ++k) {
          const Term& t = p.args[k];
          if (!t.isVariable()) {
            ok = t.index == args[k];
            continue;
          }
          const auto pos = static_cast<std::size_t>(
              std::find(leaf.vars.begin(), leaf.vars.end(), t.index) - leaf.vars.begin());
          if (row[pos] >= 0) {
            ok = row[pos] == args[k];
          } else {
            ok = allowed(r, t.index, args[k]);
            row[pos] = args[k];
          }
        }
        if (ok && rowOk(r, leaf.vars, row.data(), neq_done)) {
          leaf.data.insert(leaf.data.end(), row.begin(), row.end());
          ++leaf.rows;
        }
      }
      if (leaf.rows == 0) return {};
      rels.push_back(std::move(leaf));
    }
    for (const Rel& rel : rels) markNeq(r, rel.vars, neq_done);
    // project each leaf to what is needed elsewhere
    for (std::size_t k = 0; k < rels.size(); ++k) {
      std::vector<int> keep = needed(r, rels, k, k, neq_done);
      rels[k] = project(rels[k].vars, rels[k].data, rels[k].rows, keep);
    }
    // binary joins with early projection
    while (rels.size() > 1) {
      std::size_t bi = 0;
      std::size_t bj = 1;
      std::size_t best_vars = SIZE_MAX;
      std::size_t best_rows = SIZE_MAX;
      bool best_shared = false;
      for (std::size_t i = 0; i < rels.size(); ++i) {
        for (std::size_t j = i + 1; j < rels.size(); ++j) {
          bool shared = false;
          for (const int v : rels[i].vars) shared = shared || has(rels[j].vars, v);
          const std::vector<int> keep = needed(r, rels, i, j, neq_done);
          std::set<int> result;
          for (const int v : rels[i].vars) {
            if (has(keep, v)) result.insert(v);
          }
          for (const int v : rels[j].vars) {
            if (has(keep, v)) result.insert(v);
          }
          const std::size_t rows = rels[i].rows + rels[j].rows;
          const bool better =
              (shared && !best_shared) ||
              (shared == best_shared &&
               (result.size() < best_vars || (result.size() == best_vars && rows < best_rows)));
          if (better) {
            bi = i;
            bj = j;
            best_vars = result.size();
            best_rows = rows;
            best_shared = shared;
          }
        }
      }
      Rel joined = join(r, rels, bi, bj, neq_done);
      if (joined.rows == 0) return {};
      rels.erase(rels.begin() + static_cast<std::ptrdiff_t>(bj));
      rels.erase(rels.begin() + static_cast<std::ptrdiff_t>(bi));
      rels.push_back(std::move(joined));
    }
    Rel final_rel;
    if (rels.empty()) {
      final_rel.rows = 1;
    } else {
      final_rel = std::move(rels.front());
    }
    // head variables bound by no body atom range over their type
    std::vector<int> free_vars;
    for (const Term& t : r.head.args) {
      if (t.isVariable() && !has(final_rel.vars, t.index) && !has(free_vars, t.index)) {
        free_vars.push_back(t.index);
      }
    }
    std::vector<GroundAtom> out;
    std::vector<int> vars = final_rel.vars;
    vars.insert(vars.end(), free_vars.begin(), free_vars.end());
    std::vector<int> row(vars.size());
    const std::size_t width = final_rel.vars.size();
    const auto emit = [&] {
      if (!rowOk(r, vars, row.data(), std::vector<char>(r.neq.size(), 0))) return;
      GroundAtom a{r.head.predicate, {}};
      for (const Term& t : r.head.args) {
        a.args.push_back(t.isVariable()
                             ? row[static_cast<std::size_t>(
                                   std::find(vars.begin(), vars.end(), t.index) - vars.begin())]
                             : t.index);
      }
      if (atoms_.count(a) == 0) out.push_back(std::move(a));
    };
    for (std::size_t i = 0; i < final_rel.rows; ++i) {
      for (std::size_t c = 0; c < width; ++c) row[c] = final_rel.data[i * width + c];
      // enumerate the free variables
      std::vector<std::size_t> idx(free_vars.size(), 0);
      std::vector<std::vector<int>> domains;
      bool empty = false;
      for (const int v : free_vars) {
        std::vector<int> dom;
        for (std::size_t o = 0; o < problem_.objects.size(); ++o) {
          if (allowed(r, v, static_cast<int>(o))) dom.push_back(static_cast<int>(o));
        }
        empty = empty || dom.empty();
        domains.push_back(std::move(dom));
      }
      if (empty) continue;
      while (true) {
        for (std::size_t k = 0; k < free_vars.size(); ++k) row[width + k] = domains[k][idx[k]];
        emit();
        std::size_t k = 0;
        while (k < idx.size() && ++idx[k] == domains[k].size()) idx[k++] = 0;
        if (k == idx.size()) break;
      }
    }
    return out;
  }

  Rel join(const RelaxedRule& r, const std::vector<Rel>& rels, std::size_t i, std::size_t j,
           std::vector<char>& neq_done) const {
    const Rel& a = rels[i].rows <= rels[j].rows ? rels[i] : rels[j];  // build side
    const Rel& b = rels[i].rows <= rels[j].rows ? rels[j] : rels[i];  // probe side
    std::vector<int> a_cols;
    std::vector<int> b_cols;
    for (std::size_t k = 0; k < a.vars.size(); ++k) {
      const auto it = std::find(b.vars.begin(), b.vars.end(), a.vars[k]);
      if (it != b.vars.end()) {
        a_cols.push_back(static_cast<int>(k));
        b_cols.push_back(static_cast<int>(it - b.vars.begin()));
      }
    }
    std::vector<int> vars = a.vars;
    std::vector<int> b_extra;
    for (std::size_t k = 0; k < b.vars.size(); ++k) {
      if (!has(a.vars, b.vars[k])) {
        vars.push_back(b.vars[k]);
        b_extra.push_back(static_cast<int>(k));
      }
    }
    std::unordered_multimap<std::uint64_t, std::size_t> index;
    index.reserve(a.rows);
    const std::size_t aw = a.vars.size();
    const std::size_t bw = b.vars.size();
    for (std::size_t x = 0; x < a.rows; ++x) index.emplace(keyHash(&a.data[x * aw], a_cols), x);
    std::vector<int> data;
    std::size_t rows = 0;
    std::vector<int> row(vars.size());
    for (std::size_t y = 0; y < b.rows; ++y) {
      const int* brow = &b.data[y * bw];
      const auto range = index.equal_range(keyHash(brow, b_cols));
      for (auto it = range.first; it != range.second; ++it) {
        const int* arow = &a.data[it->second * aw];
        bool eq = true;
        for (std::size_t c = 0; c < a_cols.size() && eq; ++c) {
          eq = arow[a_cols[c]] == brow[b_cols[c]];
        }
        if (!eq) continue;
        std::copy(arow, arow + aw, row.begin());
        for (std::size_t c = 0; c < b_extra.size(); ++c) row[aw + c] = brow[b_extra[c]];
        if (!rowOk(r, vars, row.data(), neq_done)) continue;
        data.insert(data.end(), row.begin(), row.end());
        ++rows;
      }
    }
    markNeq(r, vars, neq_done);
    const std::vector<int> keep = needed(r, rels, i, j, neq_done);
    return project(vars, data, rows, keep);
  }

  const Domain& domain_;
  const Problem& problem_;
  std::vector<std::vector<int>> by_type_;
  std::vector<RelaxedRule> rules_;
  std::vector<std::vector<std::vector<int>>> tuples_;
  std::unordered_set<GroundAtom, GroundAtomHash> atoms_;
};

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::vector<GroundAtom> relaxedReachableAtoms(const Domain& domain, const Problem& problem,
                                              const std::vector<GroundAtom>& state) {
  return Explorer(domain, problem).run(state);
}

// ------------------------------------------------------------------ assistant

GoalAssistant::GoalAssistant(const Domain& domain, const Problem& problem)
    : domain_(domain), problem_(problem), references_(domain, problem) {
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

void GoalAssistant::applyChange(const std::vector<GroundAtom>& added,
                                const std::vector<GroundAtom>& removed) {
  references_.applyChange(added, removed);
  update();
}

void GoalAssistant::update() {
  auto t0 = std::chrono::steady_clock::now();
  const std::vector<GroundAtom> state = references_.state().atoms();
  const std::vector<GroundAtom> reach = relaxedReachableAtoms(domain_, problem_, state);
  reachable_ = {reach.begin(), reach.end()};
  std::vector<std::vector<const GroundAtom*>> by_pred(domain_.predicates.size());
  for (const GroundAtom& a : reachable_) {
    by_pred[static_cast<std::size_t>(a.predicate)].push_back(&a);
  }
  stats_.explore_ms = msSince(t0);
  stats_.reachable_atoms = static_cast<int>(reachable_.size());
  t0 = std::chrono::steady_clock::now();
  candidates_.assign(schemas_.size(), {});
  stats_.candidates = 0;
  for (std::size_t si = 0; si < schemas_.size(); ++si) {
    const GoalSchema& s = schemas_[si];
    const Action& a = domain_.actions[static_cast<std::size_t>(s.action)];
    std::vector<int> binding(a.variables.size(), -1);
    auto& out = candidates_[si];
    std::set<std::vector<int>> seen;
    // backtracking over the goal effects against the reachable atoms
    std::function<void(std::size_t)> bind = [&](std::size_t k) {
      if (k == s.effects.size()) {
        GoalCandidate c{static_cast<int>(si), {}};
        for (const int v : s.parameters) c.args.push_back(binding[static_cast<std::size_t>(v)]);
        if (!seen.insert(c.args).second) return;
        bool all_true = true;
        for (const GroundAtom& g : goalAtoms(c))
          all_true = all_true && references_.state().holds(g);
        if (!all_true) out.push_back(std::move(c));
        return;
      }
      const Effect& e = a.effects[static_cast<std::size_t>(s.effects[k])];
      const auto tryAtom = [&](const GroundAtom& atom) {
        std::vector<int> set_here;
        bool ok = true;
        for (std::size_t j = 0; j < e.args.size() && ok; ++j) {
          const Term& t = e.args[j];
          if (!t.isVariable()) {
            ok = t.index == atom.args[j];
            continue;
          }
          int& slot = binding[static_cast<std::size_t>(t.index)];
          if (slot >= 0) {
            ok = slot == atom.args[j];
          } else if (problem_.matches(domain_, atom.args[j],
                                      a.variables[static_cast<std::size_t>(t.index)].types)) {
            slot = atom.args[j];
            set_here.push_back(t.index);
          } else {
            ok = false;
          }
        }
        if (ok) bind(k + 1);
        for (const int v : set_here) binding[static_cast<std::size_t>(v)] = -1;
      };
      bool all_bound = true;
      GroundAtom probe{e.predicate, {}};
      for (const Term& t : e.args) {
        const int v = t.isVariable() ? binding[static_cast<std::size_t>(t.index)] : t.index;
        all_bound = all_bound && v >= 0;
        probe.args.push_back(v);
      }
      if (all_bound) {
        if (reachable_.count(probe) != 0) bind(k + 1);
        return;
      }
      for (const GroundAtom* atom : by_pred[static_cast<std::size_t>(e.predicate)]) tryAtom(*atom);
    };
    bind(0);
    std::sort(out.begin(), out.end(),
              [](const GoalCandidate& x, const GoalCandidate& y) { return x.args < y.args; });
    stats_.candidates += static_cast<int>(out.size());
  }
  stats_.candidates_ms = msSince(t0);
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

PlanResult GoalAssistant::plan(const std::vector<GoalCandidate>& goals,
                               const PlannerOptions& options) const {
  return planProblem(domain_, goalProblem(goals), options);
}

}  // namespace mobimo::assist
