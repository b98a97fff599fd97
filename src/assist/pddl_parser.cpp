// PDDL parser: text -> s-expressions with positions -> Domain / Problem (see pddl.hpp).
#include "mobimo/assist/pddl.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <unordered_map>
#include <utility>

namespace mobimo::assist {

PddlError::PddlError(std::string file, int line, int column, const std::string& message)
    : std::runtime_error(file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " +
                         message),
      file_(std::move(file)),
      line_(line),
      column_(column),
      message_(message) {}

std::optional<int> Domain::findType(std::string_view type_name) const {
  for (std::size_t i = 0; i < types.size(); ++i) {
    if (types[i].name == type_name) return static_cast<int>(i);
  }
  return std::nullopt;
}

std::optional<int> Domain::findPredicate(std::string_view predicate_name) const {
  for (std::size_t i = 0; i < predicates.size(); ++i) {
    if (predicates[i].name == predicate_name) return static_cast<int>(i);
  }
  return std::nullopt;
}

std::optional<int> Domain::findAction(std::string_view action_name) const {
  for (std::size_t i = 0; i < actions.size(); ++i) {
    if (actions[i].name == action_name) return static_cast<int>(i);
  }
  return std::nullopt;
}

bool Domain::isSubtype(int sub, int super) const {
  if (sub == super || super == 0) return true;
  // depth-first over parents; type graphs are small and acyclic (checked while parsing)
  for (const int parent : types[static_cast<std::size_t>(sub)].parents) {
    if (isSubtype(parent, super)) return true;
  }
  return false;
}

std::optional<int> Problem::findObject(std::string_view object_name) const {
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].name == object_name) return static_cast<int>(i);
  }
  return std::nullopt;
}

bool Problem::isOfType(const Domain& domain, int o, int type) const {
  const auto& declared = objects[static_cast<std::size_t>(o)].types;
  return std::any_of(declared.begin(), declared.end(),
                     [&](int t) { return domain.isSubtype(t, type); });
}

bool Problem::matches(const Domain& domain, int o, const std::vector<int>& types) const {
  return std::any_of(types.begin(), types.end(), [&](int t) { return isOfType(domain, o, t); });
}

std::vector<std::vector<int>> Problem::objectsByType(const Domain& domain) const {
  std::vector<std::vector<int>> result(domain.types.size());
  for (std::size_t t = 0; t < domain.types.size(); ++t) {
    for (std::size_t o = 0; o < objects.size(); ++o) {
      if (isOfType(domain, static_cast<int>(o), static_cast<int>(t))) {
        result[t].push_back(static_cast<int>(o));
      }
    }
  }
  return result;
}

namespace {

// ---------------------------------------------------------------- s-expressions

struct SExpr {
  bool is_list = false;
  std::string atom;  // lowercased symbol
  std::vector<SExpr> items;
  int line = 1;
  int column = 1;

  bool isSymbol(std::string_view s) const { return !is_list && atom == s; }
};

class Reader {
 public:
  Reader(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  SExpr readTop() {
    skipSpace();
    if (pos_ >= text_.size()) fail(line_, column_, "empty input, expected '(define ...)'");
    SExpr top = read();
    skipSpace();
    if (pos_ < text_.size()) fail(line_, column_, "unexpected text after the closing ')'");
    return top;
  }

 private:
  [[noreturn]] void fail(int line, int column, const std::string& message) const {
    throw PddlError(file_, line, column, message);
  }

  void advance() {
    if (text_[pos_] == '\n') {
      ++line_;
      column_ = 1;
    } else {
      ++column_;
    }
    ++pos_;
  }

  void skipSpace() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == ';') {
        while (pos_ < text_.size() && text_[pos_] != '\n') advance();
      } else if (std::isspace(static_cast<unsigned char>(c)) != 0) {
        advance();
      } else {
        return;
      }
    }
  }

  // Nesting bound: real PDDL nests a few dozen levels; the bound keeps the recursive reader and
  // the recursive passes after it (formulas, grounding, validation) within the stack.
  static constexpr int kMaxDepth = 1000;

  SExpr read(int depth = 0) {
    skipSpace();
    SExpr node;
    node.line = line_;
    node.column = column_;
    if (pos_ >= text_.size()) fail(line_, column_, "unexpected end of input");
    const char c = text_[pos_];
    if (c == ')') fail(line_, column_, "unexpected ')'");
    if (c == '(') {
      if (depth >= kMaxDepth) {
        fail(line_, column_, "nesting deeper than " + std::to_string(kMaxDepth) + " levels");
      }
      node.is_list = true;
      advance();
      while (true) {
        skipSpace();
        if (pos_ >= text_.size()) {
          fail(node.line, node.column, "unbalanced '(': missing ')'");
        }
        if (text_[pos_] == ')') {
          advance();
          break;
        }
        node.items.push_back(read(depth + 1));
      }
      return node;
    }
    while (pos_ < text_.size()) {
      const char d = text_[pos_];
      if (d == '(' || d == ')' || d == ';' || std::isspace(static_cast<unsigned char>(d)) != 0) {
        break;
      }
      if (d == '?' && !node.atom.empty()) break;  // `(aircraft?a)`: '?' starts a variable
      node.atom.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(d))));
      advance();
    }
    return node;
  }

  std::string_view text_;
  const std::string& file_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
};

// ---------------------------------------------------------------- shared parsing helpers

struct TypedName {
  const SExpr* name;
  const SExpr* type;  // nullptr: untyped (object / number)
};

// A variable scope: the variables vector of the action (or goal) and the visible names.
struct Scope {
  std::vector<Variable>* variables;
  std::vector<std::pair<std::string, int>> visible;

  std::optional<int> find(const std::string& name) const {
    for (auto it = visible.rbegin(); it != visible.rend(); ++it) {
      if (it->first == name) return it->second;
    }
    return std::nullopt;
  }
};

struct FluentInfo {
  int predicate = -1;
  int value_type = 0;
};

class Parser {
 public:
  Parser(const std::string& file) : file_(file) {}

  [[noreturn]] void fail(const SExpr& at, const std::string& message) const {
    throw PddlError(file_, at.line, at.column, message);
  }

  const SExpr& expectList(const SExpr& node, const std::string& what) const {
    if (!node.is_list) fail(node, "expected " + what + ", found '" + node.atom + "'");
    return node;
  }

  const std::string& expectSymbol(const SExpr& node, const std::string& what) const {
    if (node.is_list) fail(node, "expected " + what + ", found a list");
    return node.atom;
  }

  // `a b - t c - (either u v) d` -> names with their (optional) type node
  std::vector<TypedName> typedList(const std::vector<SExpr>& items, std::size_t begin) const {
    std::vector<TypedName> result;
    std::size_t pending_start = result.size();
    for (std::size_t i = begin; i < items.size(); ++i) {
      const SExpr& item = items[i];
      if (item.isSymbol("-")) {
        if (i + 1 >= items.size()) fail(item, "expected a type after '-'");
        if (pending_start == result.size()) fail(item, "'-' without names before it");
        for (std::size_t k = pending_start; k < result.size(); ++k) result[k].type = &items[i + 1];
        ++i;
        pending_start = result.size();
      } else {
        if (item.is_list) fail(item, "expected a name, found a list");
        result.push_back({&item, nullptr});
      }
    }
    return result;
  }

  // `t` or `(either t u)` -> type indices
  std::vector<int> typeSpec(const Domain& domain, const SExpr* node) const {
    if (node == nullptr) return {0};
    if (node->is_list) {
      if (node->items.empty() || !node->items[0].isSymbol("either")) {
        fail(*node, "expected a type or (either ...)");
      }
      std::vector<int> types;
      for (std::size_t i = 1; i < node->items.size(); ++i) {
        const auto sub = typeSpec(domain, &node->items[i]);
        types.insert(types.end(), sub.begin(), sub.end());
      }
      if (types.empty()) fail(*node, "empty (either)");
      return types;
    }
    const auto t = domain.findType(node->atom);
    if (!t) fail(*node, "unknown type '" + node->atom + "'");
    return {*t};
  }

  // `allow_duplicates`: predicate declarations only name argument slots, so `(in ?obj ?obj)` is
  // legal there (only the arity and types count); in a scope a name must be unique.
  std::vector<Variable> parameters(const Domain& domain, const SExpr& list,
                                   bool allow_duplicates = false) const {
    expectList(list, "a parameter list");
    std::vector<Variable> result;
    for (const auto& tn : typedList(list.items, 0)) {
      if (tn.name->atom.empty() || tn.name->atom[0] != '?') {
        fail(*tn.name, "expected a variable (starting with '?'), found '" + tn.name->atom + "'");
      }
      for (const auto& v : result) {
        if (!allow_duplicates && v.name == tn.name->atom) {
          fail(*tn.name, "duplicate variable '" + tn.name->atom + "'");
        }
      }
      result.push_back({tn.name->atom, typeSpec(domain, tn.type)});
    }
    return result;
  }

  // ------------------------------------------------------------ terms and formulas

  // Lookup context for object names: domain constants, or all problem objects.
  const std::vector<Object>* objects_ = nullptr;
  const Domain* domain_ = nullptr;
  std::unordered_map<std::string, FluentInfo> fluents_;
  std::unordered_map<std::string, int> numeric_;
  int fresh_counter_ = 0;

  int objectIndex(const SExpr& node) const {
    for (std::size_t i = 0; i < objects_->size(); ++i) {
      if ((*objects_)[i].name == node.atom) return static_cast<int>(i);
    }
    fail(node, "unknown object or constant '" + node.atom + "'");
  }

  int freshVariable(Scope& scope, int type) {
    const int index = static_cast<int>(scope.variables->size());
    scope.variables->push_back(
        {"?" + std::string("_fluent") + std::to_string(fresh_counter_++), std::vector<int>{type}});
    return index;
  }

  // A term; function terms add `(f args ?v)` to `pending` and return ?v.
  Term term(const SExpr& node, Scope& scope, std::vector<Formula>& pending) {
    if (node.is_list) {
      if (node.items.empty()) fail(node, "empty term");
      const std::string& name = expectSymbol(node.items[0], "a function name");
      const auto it = fluents_.find(name);
      if (it == fluents_.end()) {
        if (numeric_.count(name) != 0) fail(node, "numeric function '" + name + "' used as a term");
        fail(node.items[0], "unknown function '" + name + "'");
      }
      Formula atom;
      atom.kind = Formula::Kind::Atom;
      atom.predicate = it->second.predicate;
      atom.args = termArgs(node, 1, scope, pending, it->second.predicate, true);
      const int v = freshVariable(scope, it->second.value_type);
      atom.args.push_back(Term::variable(v));
      pending.push_back(std::move(atom));
      return Term::variable(v);
    }
    if (!node.atom.empty() && node.atom[0] == '?') {
      const auto v = scope.find(node.atom);
      if (!v) fail(node, "unknown variable '" + node.atom + "'");
      return Term::variable(*v);
    }
    return Term::object(objectIndex(node));
  }

  // Arguments of predicate `predicate` from node.items[begin..]; checks arity and constant types.
  std::vector<Term> termArgs(const SExpr& node, std::size_t begin, Scope& scope,
                             std::vector<Formula>& pending, int predicate, bool fluent_head) {
    const Predicate& p = domain_->predicates[static_cast<std::size_t>(predicate)];
    const std::size_t expected = p.parameters.size() - (fluent_head ? 1 : 0);
    const std::size_t given = node.items.size() - begin;
    if (given != expected) {
      fail(node, "'" + p.name + "' expects " + std::to_string(expected) + " argument" +
                     (expected == 1 ? "" : "s") + ", given " + std::to_string(given));
    }
    std::vector<Term> args;
    for (std::size_t i = begin; i < node.items.size(); ++i) {
      const Term t = term(node.items[i], scope, pending);
      const auto& want = p.parameters[i - begin].types;
      if (!t.isVariable()) {
        const bool ok = std::any_of(want.begin(), want.end(), [&](int ty) {
          const auto& declared = (*objects_)[static_cast<std::size_t>(t.index)].types;
          return std::any_of(declared.begin(), declared.end(),
                             [&](int d) { return domain_->isSubtype(d, ty); });
        });
        if (!ok) {
          fail(node.items[i],
               "object '" + node.items[i].atom + "' has the wrong type for '" + p.name + "'");
        }
      }
      args.push_back(t);
    }
    return args;
  }

  static Formula wrapPending(Formula f, std::vector<Formula>& pending, const Scope& scope,
                             std::size_t first_fresh) {
    if (pending.empty()) return f;
    Formula conj;
    conj.kind = Formula::Kind::And;
    conj.children = std::move(pending);
    pending.clear();
    conj.children.push_back(std::move(f));
    Formula ex;
    ex.kind = Formula::Kind::Exists;
    for (std::size_t v = first_fresh; v < scope.variables->size(); ++v) {
      ex.variables.push_back(static_cast<int>(v));
    }
    ex.children.push_back(std::move(conj));
    return ex;
  }

  Formula condition(const SExpr& node, Scope& scope) {
    expectList(node, "a condition");
    Formula f;
    if (node.items.empty()) return f;  // () = true
    const std::string& head = expectSymbol(node.items[0], "a connective or predicate");
    if (head == "and" || head == "or") {
      f.kind = head == "and" ? Formula::Kind::And : Formula::Kind::Or;
      for (std::size_t i = 1; i < node.items.size(); ++i) {
        f.children.push_back(condition(node.items[i], scope));
      }
      return f;
    }
    if (head == "not") {
      if (node.items.size() != 2) fail(node, "'not' takes one condition");
      f.kind = Formula::Kind::Not;
      f.children.push_back(condition(node.items[1], scope));
      return f;
    }
    if (head == "imply") {
      if (node.items.size() != 3) fail(node, "'imply' takes two conditions");
      f.kind = Formula::Kind::Imply;
      f.children.push_back(condition(node.items[1], scope));
      f.children.push_back(condition(node.items[2], scope));
      return f;
    }
    if (head == "exists" || head == "forall") {
      if (node.items.size() != 3)
        fail(node, "'" + head + "' takes a variable list and a condition");
      f.kind = head == "exists" ? Formula::Kind::Exists : Formula::Kind::Forall;
      const std::size_t visible_before = scope.visible.size();
      for (auto& v : parameters(*domain_, node.items[1])) {
        const int index = static_cast<int>(scope.variables->size());
        scope.visible.emplace_back(v.name, index);
        scope.variables->push_back(std::move(v));
        f.variables.push_back(index);
      }
      f.children.push_back(condition(node.items[2], scope));
      scope.visible.resize(visible_before);
      return f;
    }
    const std::size_t first_fresh = scope.variables->size();
    std::vector<Formula> pending;
    if (head == "=") {
      if (node.items.size() != 3) fail(node, "'=' takes two terms");
      const SExpr& lhs = node.items[1];
      const SExpr& rhs = node.items[2];
      // (= (f args) t) -> the fluent atom (f args t)
      const SExpr* fun = nullptr;
      const SExpr* other = nullptr;
      if (lhs.is_list && !lhs.items.empty()) {
        fun = &lhs;
        other = &rhs;
      } else if (rhs.is_list && !rhs.items.empty()) {
        fun = &rhs;
        other = &lhs;
      }
      if (fun != nullptr) {
        const std::string& name = expectSymbol(fun->items[0], "a function name");
        const auto it = fluents_.find(name);
        if (it == fluents_.end()) {
          if (numeric_.count(name) != 0) {
            fail(*fun, "numeric conditions are not supported ('" + name + "')");
          }
          fail(fun->items[0], "unknown function '" + name + "'");
        }
        f.kind = Formula::Kind::Atom;
        f.predicate = it->second.predicate;
        f.args = termArgs(*fun, 1, scope, pending, it->second.predicate, true);
        f.args.push_back(term(*other, scope, pending));
        return wrapPending(std::move(f), pending, scope, first_fresh);
      }
      f.kind = Formula::Kind::Equals;
      f.args.push_back(term(lhs, scope, pending));
      f.args.push_back(term(rhs, scope, pending));
      return wrapPending(std::move(f), pending, scope, first_fresh);
    }
    const auto p = domain_->findPredicate(head);
    if (!p || domain_->predicates[static_cast<std::size_t>(*p)].is_fluent) {
      if (p || numeric_.count(head) != 0) {
        fail(node.items[0], "function '" + head + "' used as a predicate (compare it with '=')");
      }
      fail(node.items[0], "unknown predicate '" + head + "'");
    }
    f.kind = Formula::Kind::Atom;
    f.predicate = *p;
    f.args = termArgs(node, 1, scope, pending, *p, false);
    return wrapPending(std::move(f), pending, scope, first_fresh);
  }

  // ------------------------------------------------------------ effects

  void effect(const SExpr& node, Scope& scope, std::vector<int> forall_vars, Formula cond,
              Action& action, bool top_level) {
    expectList(node, "an effect");
    if (node.items.empty()) return;
    const std::string& head = expectSymbol(node.items[0], "an effect");
    if (head == "and") {
      for (std::size_t i = 1; i < node.items.size(); ++i) {
        effect(node.items[i], scope, forall_vars, cond, action, top_level);
      }
      return;
    }
    if (head == "forall") {
      if (node.items.size() != 3) fail(node, "'forall' takes a variable list and an effect");
      const std::size_t visible_before = scope.visible.size();
      for (auto& v : parameters(*domain_, node.items[1])) {
        const int index = static_cast<int>(scope.variables->size());
        scope.visible.emplace_back(v.name, index);
        scope.variables->push_back(std::move(v));
        forall_vars.push_back(index);
      }
      effect(node.items[2], scope, forall_vars, cond, action, false);
      scope.visible.resize(visible_before);
      return;
    }
    if (head == "when") {
      if (node.items.size() != 3) fail(node, "'when' takes a condition and an effect");
      Formula c = condition(node.items[1], scope);
      effect(node.items[2], scope, forall_vars, conjoin(std::move(cond), std::move(c)), action,
             false);
      return;
    }
    if (head == "increase") {
      if (node.items.size() != 3) fail(node, "'increase' takes a function and a value");
      const SExpr& target = node.items[1];
      if (!target.is_list || target.items.size() != 1 || !target.items[0].isSymbol("total-cost")) {
        fail(target, "only (increase (total-cost) ...) is supported");
      }
      if (!top_level) fail(node, "conditional or quantified cost effects are not supported");
      action.costs.push_back(costTerm(node.items[2], scope));
      return;
    }
    if (head == "decrease" || head == "scale-up" || head == "scale-down") {
      fail(node.items[0], "numeric effect '" + head + "' is not supported");
    }
    const std::size_t first_fresh = scope.variables->size();
    std::vector<Formula> pending;
    Effect e;
    if (head == "assign") {
      if (node.items.size() != 3) fail(node, "'assign' takes a function and a value");
      const SExpr& target = node.items[1];
      if (!target.is_list || target.items.empty()) fail(target, "expected a function term");
      const std::string& name = expectSymbol(target.items[0], "a function name");
      const auto it = fluents_.find(name);
      if (it == fluents_.end()) {
        if (numeric_.count(name) != 0) fail(target, "numeric assignment is not supported");
        fail(target.items[0], "unknown function '" + name + "'");
      }
      e.predicate = it->second.predicate;
      e.args = termArgs(target, 1, scope, pending, it->second.predicate, true);
      if (node.items[2].isSymbol("undefined")) {
        e.kind = Effect::Kind::Unassign;
      } else {
        e.kind = Effect::Kind::Assign;
        const Term value = term(node.items[2], scope, pending);
        if (!value.isVariable()) {
          const auto& o = (*objects_)[static_cast<std::size_t>(value.index)];
          const int want = it->second.value_type;
          const bool ok = std::any_of(o.types.begin(), o.types.end(),
                                      [&](int d) { return domain_->isSubtype(d, want); });
          if (!ok)
            fail(node.items[2], "object '" + o.name + "' has the wrong type for '" + name + "'");
        }
        e.args.push_back(value);
      }
    } else {
      const SExpr* atom = &node;
      e.kind = Effect::Kind::Add;
      if (head == "not") {
        if (node.items.size() != 2) fail(node, "'not' takes one atom");
        atom = &expectList(node.items[1], "an atom");
        e.kind = Effect::Kind::Delete;
        if (atom->items.empty()) fail(*atom, "empty atom");
      }
      const std::string& name = expectSymbol(atom->items[0], "a predicate");
      const auto p = domain_->findPredicate(name);
      if (!p || domain_->predicates[static_cast<std::size_t>(*p)].is_fluent) {
        if (p) fail(atom->items[0], "function '" + name + "' must be changed with 'assign'");
        fail(atom->items[0], "unknown predicate '" + name + "'");
      }
      e.predicate = *p;
      e.args = termArgs(*atom, 1, scope, pending, *p, false);
    }
    // function terms inside the effect: quantify the value and condition on it
    for (std::size_t v = first_fresh; v < scope.variables->size(); ++v) {
      forall_vars.push_back(static_cast<int>(v));
    }
    for (auto& p : pending) cond = conjoin(std::move(cond), std::move(p));
    e.forall_variables = std::move(forall_vars);
    e.condition = std::move(cond);
    action.effects.push_back(std::move(e));
  }

  static Formula conjoin(Formula a, Formula b) {
    if (a.kind == Formula::Kind::True) return b;
    if (b.kind == Formula::Kind::True) return a;
    Formula f;
    f.kind = Formula::Kind::And;
    if (a.kind == Formula::Kind::And) {
      f.children = std::move(a.children);
    } else {
      f.children.push_back(std::move(a));
    }
    f.children.push_back(std::move(b));
    return f;
  }

  // A cost: a finite, non-negative decimal number (`nan`, `inf`, `1e309` are bad input).
  double costNumber(const SExpr& node) const {
    if (node.is_list) fail(node, "expected a number, found a list");
    double value = 0.0;
    try {
      std::size_t used = 0;
      value = std::stod(node.atom, &used);
      if (used != node.atom.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      fail(node, "expected a number, found '" + node.atom + "'");
    }
    if (!std::isfinite(value)) fail(node, "action costs must be finite, found '" + node.atom + "'");
    if (value < 0) fail(node, "action costs must be non-negative, found '" + node.atom + "'");
    return value;
  }

  CostTerm costTerm(const SExpr& node, Scope& scope) {
    CostTerm c;
    if (!node.is_list) {
      c.constant = costNumber(node);
      return c;
    }
    if (node.items.empty()) fail(node, "empty cost expression");
    const std::string& name = expectSymbol(node.items[0], "a numeric function");
    const auto it = numeric_.find(name);
    if (it == numeric_.end()) fail(node.items[0], "unknown numeric function '" + name + "'");
    c.function = it->second;
    const auto& fn = domain_->numeric_functions[static_cast<std::size_t>(it->second)];
    if (node.items.size() - 1 != fn.parameters.size()) {
      fail(node, "'" + name + "' expects " + std::to_string(fn.parameters.size()) + " arguments");
    }
    std::vector<Formula> pending;
    for (std::size_t i = 1; i < node.items.size(); ++i) {
      c.args.push_back(term(node.items[i], scope, pending));
    }
    if (!pending.empty()) fail(node, "object fluents inside cost expressions are not supported");
    return c;
  }

  void indexFunctions(const Domain& domain) {
    fluents_.clear();
    numeric_.clear();
    for (std::size_t i = 0; i < domain.predicates.size(); ++i) {
      const auto& p = domain.predicates[i];
      if (p.is_fluent) {
        fluents_[p.name] = {static_cast<int>(i), p.parameters.back().types.front()};
      }
    }
    for (std::size_t i = 0; i < domain.numeric_functions.size(); ++i) {
      numeric_[domain.numeric_functions[i].name] = static_cast<int>(i);
    }
  }

  // ------------------------------------------------------------ domain

  Domain domain(const SExpr& top) {
    Domain d;
    d.file = file_;
    d.types.push_back({"object", {}});
    domain_ = &d;
    objects_ = &d.constants;
    checkDefine(top, "domain", d.name);
    static const std::set<std::string> supported = {":strips",
                                                    ":typing",
                                                    ":negative-preconditions",
                                                    ":disjunctive-preconditions",
                                                    ":equality",
                                                    ":existential-preconditions",
                                                    ":universal-preconditions",
                                                    ":quantified-preconditions",
                                                    ":conditional-effects",
                                                    ":adl",
                                                    ":action-costs",
                                                    ":object-fluents",
                                                    ":derived-predicates"};
    for (std::size_t i = 2; i < top.items.size(); ++i) {
      const SExpr& section = expectList(top.items[i], "a domain section");
      if (section.items.empty()) fail(section, "empty section");
      const std::string& key = expectSymbol(section.items[0], "a section keyword");
      if (key == ":requirements") {
        for (std::size_t k = 1; k < section.items.size(); ++k) {
          const std::string& r = expectSymbol(section.items[k], "a requirement");
          if (supported.count(r) == 0)
            fail(section.items[k], "unsupported requirement '" + r + "'");
          d.requirements.push_back(r);
        }
      } else if (key == ":types") {
        types(d, section);
      } else if (key == ":constants") {
        for (const auto& tn : typedList(section.items, 1)) {
          for (const auto& o : d.constants) {
            if (o.name == tn.name->atom) fail(*tn.name, "duplicate constant '" + o.name + "'");
          }
          d.constants.push_back({tn.name->atom, typeSpec(d, tn.type)});
        }
      } else if (key == ":predicates") {
        for (std::size_t k = 1; k < section.items.size(); ++k) {
          const SExpr& decl = expectList(section.items[k], "a predicate declaration");
          if (decl.items.empty()) fail(decl, "empty predicate declaration");
          const std::string& name = expectSymbol(decl.items[0], "a predicate name");
          if (d.findPredicate(name)) fail(decl.items[0], "duplicate predicate '" + name + "'");
          SExpr params = decl;
          params.items.erase(params.items.begin());
          d.predicates.push_back({name, parameters(d, params, true), false});
        }
      } else if (key == ":functions") {
        functions(d, section);
      } else if (key == ":action") {
        indexFunctions(d);
        d.actions.push_back(action(d, section));
      } else if (key == ":derived") {
        indexFunctions(d);
        d.axioms.push_back(axiom(d, section));
      } else if (key == ":durative-action") {
        fail(section.items[0], "'" + key + "' (temporal planning) is not supported");
      } else {
        fail(section.items[0], "unknown domain section '" + key + "'");
      }
    }
    for (const auto& a : d.actions) {
      if (!a.costs.empty()) d.uses_action_costs = true;
    }
    checkDerived(d, top);
    return d;
  }

  // (:derived (p ?x - t ...) BODY): p must be declared in :predicates; the head's variables are
  // the rule's first variables, the body's quantifiers add the rest.
  Axiom axiom(const Domain& d, const SExpr& section) {
    if (section.items.size() != 3) fail(section, "expected (:derived (PREDICATE ARGS) CONDITION)");
    const SExpr& head = expectList(section.items[1], "(PREDICATE ARGS)");
    if (head.items.empty()) fail(head, "empty derived-predicate head");
    const std::string& name = expectSymbol(head.items[0], "a predicate name");
    const auto p = d.findPredicate(name);
    if (!p) fail(head.items[0], "derived predicate '" + name + "' is not declared in :predicates");
    const Predicate& declared = d.predicates[static_cast<std::size_t>(*p)];
    if (declared.is_fluent) fail(head.items[0], "function '" + name + "' cannot be derived");
    SExpr params = head;
    params.items.erase(params.items.begin());
    Axiom ax;
    ax.predicate = *p;
    ax.variables = parameters(d, params);
    if (ax.variables.size() != declared.parameters.size()) {
      fail(head, "'" + name + "' is declared with " + std::to_string(declared.parameters.size()) +
                     " arguments, the rule has " + std::to_string(ax.variables.size()));
    }
    // an untyped head variable takes the declared argument's type
    for (std::size_t i = 0; i < ax.variables.size(); ++i) {
      if (ax.variables[i].types == std::vector<int>{0}) {
        ax.variables[i].types = declared.parameters[i].types;
      }
    }
    ax.num_parameters = static_cast<int>(ax.variables.size());
    Scope scope{&ax.variables, {}};
    for (int v = 0; v < ax.num_parameters; ++v) {
      scope.visible.emplace_back(ax.variables[static_cast<std::size_t>(v)].name, v);
    }
    ax.body = condition(section.items[2], scope);
    return ax;
  }

  // Marks derived predicates, rejects them in effects, and stratifies the rules: a derived
  // predicate used negatively in a rule of p must be complete before p is evaluated
  // (PDDL 2.2, Edelkamp & Hoffmann 2004); a rule set without such an order is refused.
  void checkDerived(Domain& d, const SExpr& top) const {
    if (d.axioms.empty()) return;
    for (const Axiom& ax : d.axioms) {
      d.predicates[static_cast<std::size_t>(ax.predicate)].is_derived = true;
    }
    for (const Action& a : d.actions) {
      for (const Effect& e : a.effects) {
        const Predicate& p = d.predicates[static_cast<std::size_t>(e.predicate)];
        if (p.is_derived) {
          fail(top, "action '" + a.name + "' changes the derived predicate '" + p.name + "'");
        }
      }
    }
    // edges (head, used, negative)
    struct Edge {
      int head, used;
      bool negative;
    };
    std::vector<Edge> edges;
    const std::function<void(const Formula&, int, bool)> walk = [&](const Formula& f, int head,
                                                                    bool negative) {
      switch (f.kind) {
        case Formula::Kind::Atom:
          if (d.predicates[static_cast<std::size_t>(f.predicate)].is_derived) {
            edges.push_back({head, f.predicate, negative});
          }
          return;
        case Formula::Kind::Not:
          walk(f.children[0], head, !negative);
          return;
        case Formula::Kind::Imply:
          walk(f.children[0], head, !negative);
          walk(f.children[1], head, negative);
          return;
        default:
          for (const Formula& c : f.children) walk(c, head, negative);
      }
    };
    for (const Axiom& ax : d.axioms) walk(ax.body, ax.predicate, false);
    const int derived = static_cast<int>(std::count_if(
        d.predicates.begin(), d.predicates.end(), [](const Predicate& p) { return p.is_derived; }));
    for (Predicate& p : d.predicates) p.stratum = p.is_derived ? 1 : 0;
    for (bool changed = true; changed;) {
      changed = false;
      for (const Edge& e : edges) {
        Predicate& head = d.predicates[static_cast<std::size_t>(e.head)];
        const int need =
            d.predicates[static_cast<std::size_t>(e.used)].stratum + (e.negative ? 1 : 0);
        if (head.stratum >= need) continue;
        head.stratum = need;
        changed = true;
        if (need > derived) {
          fail(top, "the derived predicates are not stratified: '" + head.name +
                        "' depends negatively on itself");
        }
      }
    }
  }

  void checkDefine(const SExpr& top, const std::string& kind, std::string& name) const {
    expectList(top, "(define ...)");
    if (top.items.size() < 2 || !top.items[0].isSymbol("define")) {
      fail(top, "expected (define (" + kind + " NAME) ...)");
    }
    const SExpr& head = expectList(top.items[1], "(" + kind + " NAME)");
    if (head.items.size() != 2 || !head.items[0].isSymbol(kind)) {
      fail(head, "expected (" + kind + " NAME)");
    }
    name = expectSymbol(head.items[1], "a name");
  }

  void types(Domain& d, const SExpr& section) const {
    const auto list = typedList(section.items, 1);
    auto ensure = [&](const SExpr& n) {
      if (n.is_list) fail(n, "expected a type name");
      if (const auto t = d.findType(n.atom)) return *t;
      d.types.push_back({n.atom, {0}});
      return static_cast<int>(d.types.size()) - 1;
    };
    for (const auto& tn : list) ensure(*tn.name);
    for (const auto& tn : list) {
      if (tn.type == nullptr) continue;
      const int t = *d.findType(tn.name->atom);
      std::vector<const SExpr*> parents;
      if (tn.type->is_list) {
        if (tn.type->items.empty() || !tn.type->items[0].isSymbol("either")) {
          fail(*tn.type, "expected a type or (either ...)");
        }
        for (std::size_t k = 1; k < tn.type->items.size(); ++k) {
          parents.push_back(&tn.type->items[k]);
        }
      } else {
        parents.push_back(tn.type);
      }
      // ensure() may add types (and so move d.types): resolve every parent before holding a
      // reference into d.types (found by fuzz_pddl_domain: a use after free)
      std::vector<int> parent_ids;
      for (const SExpr* p : parents) {
        const int parent = ensure(*p);
        if (parent == t || d.isSubtype(parent, t)) {
          fail(*p, "cyclic type hierarchy at '" + tn.name->atom + "'");
        }
        parent_ids.push_back(parent);
      }
      auto& own = d.types[static_cast<std::size_t>(t)].parents;
      if (own.size() == 1 && own[0] == 0) own.clear();
      for (const int parent : parent_ids)
        if (std::find(own.begin(), own.end(), parent) == own.end()) own.push_back(parent);
      if (own.empty()) own.push_back(0);
    }
  }

  void functions(Domain& d, const SExpr& section) const {
    // (f ?a - t) - type  ... ; untyped functions are numeric
    const auto& items = section.items;
    std::vector<const SExpr*> heads;
    for (std::size_t k = 1; k < items.size(); ++k) {
      const SExpr& item = items[k];
      if (item.isSymbol("-")) {
        if (k + 1 >= items.size() || heads.empty()) fail(item, "misplaced '-' in :functions");
        const SExpr& type = items[k + 1];
        ++k;
        for (const SExpr* h : heads) declareFunction(d, *h, &type);
        heads.clear();
      } else {
        expectList(item, "a function declaration");
        if (item.items.empty()) fail(item, "empty function declaration");
        heads.push_back(&item);
      }
    }
    for (const SExpr* h : heads) declareFunction(d, *h, nullptr);
  }

  void declareFunction(Domain& d, const SExpr& head, const SExpr* type) const {
    const std::string& name = expectSymbol(head.items[0], "a function name");
    if (d.findPredicate(name)) fail(head.items[0], "'" + name + "' is already declared");
    for (const auto& f : d.numeric_functions) {
      if (f.name == name) fail(head.items[0], "duplicate function '" + name + "'");
    }
    SExpr params = head;
    params.items.erase(params.items.begin());
    auto vars = parameters(d, params);
    if (type == nullptr || type->isSymbol("number")) {
      d.numeric_functions.push_back({name, std::move(vars)});
      return;
    }
    if (type->is_list) fail(*type, "object fluents need a single value type");
    const auto t = d.findType(type->atom);
    if (!t) fail(*type, "unknown type '" + type->atom + "'");
    vars.push_back({"?value", {*t}});
    d.predicates.push_back({name, std::move(vars), true});
  }

  Action action(const Domain& d, const SExpr& section) {
    Action a;
    if (section.items.size() < 2) fail(section, "expected an action name");
    a.name = expectSymbol(section.items[1], "an action name");
    if (d.findAction(a.name)) fail(section.items[1], "duplicate action '" + a.name + "'");
    Scope scope{&a.variables, {}};
    const SExpr* pre = nullptr;
    const SExpr* eff = nullptr;
    for (std::size_t k = 2; k < section.items.size(); k += 2) {
      const std::string& key =
          expectSymbol(section.items[k], "':parameters', ':precondition' or ':effect'");
      if (k + 1 >= section.items.size())
        fail(section.items[k], "missing value after '" + key + "'");
      const SExpr& value = section.items[k + 1];
      if (key == ":parameters") {
        a.variables = parameters(d, value);
        a.num_parameters = static_cast<int>(a.variables.size());
        for (int v = 0; v < a.num_parameters; ++v) {
          scope.visible.emplace_back(a.variables[static_cast<std::size_t>(v)].name, v);
        }
      } else if (key == ":precondition") {
        pre = &value;
      } else if (key == ":effect") {
        eff = &value;
      } else {
        fail(section.items[k], "unknown action keyword '" + key + "'");
      }
    }
    if (pre != nullptr) a.precondition = condition(*pre, scope);
    if (eff != nullptr) effect(*eff, scope, {}, Formula{}, a, true);
    return a;
  }

  // ------------------------------------------------------------ problem

  Problem problem(const SExpr& top, const Domain& d) {
    Problem p;
    p.file = file_;
    domain_ = &d;
    p.objects = d.constants;
    objects_ = &p.objects;
    indexFunctions(d);
    checkDefine(top, "problem", p.name);
    const SExpr* init = nullptr;
    const SExpr* goal = nullptr;
    for (std::size_t i = 2; i < top.items.size(); ++i) {
      const SExpr& section = expectList(top.items[i], "a problem section");
      if (section.items.empty()) fail(section, "empty section");
      const std::string& key = expectSymbol(section.items[0], "a section keyword");
      if (key == ":domain") {
        if (section.items.size() != 2) fail(section, "expected (:domain NAME)");
        p.domain_name = expectSymbol(section.items[1], "a domain name");
        if (p.domain_name != d.name) {
          fail(section.items[1],
               "problem is for domain '" + p.domain_name + "', not '" + d.name + "'");
        }
      } else if (key == ":objects") {
        for (const auto& tn : typedList(section.items, 1)) {
          for (const auto& o : p.objects) {
            if (o.name == tn.name->atom) fail(*tn.name, "duplicate object '" + o.name + "'");
          }
          p.objects.push_back({tn.name->atom, typeSpec(d, tn.type)});
        }
      } else if (key == ":init") {
        init = &section;
      } else if (key == ":goal") {
        if (section.items.size() != 2) fail(section, "expected (:goal CONDITION)");
        goal = &section.items[1];
      } else if (key == ":metric") {
        if (section.items.size() != 3 || !section.items[1].isSymbol("minimize") ||
            !section.items[2].is_list || section.items[2].items.size() != 1 ||
            !section.items[2].items[0].isSymbol("total-cost")) {
          fail(section, "only (:metric minimize (total-cost)) is supported");
        }
        p.minimize_total_cost = true;
      } else if (key == ":requirements") {
        // accepted and ignored (the domain's requirements apply)
      } else {
        fail(section.items[0], "unknown problem section '" + key + "'");
      }
    }
    if (init != nullptr) initSection(p, *init);
    if (goal == nullptr) fail(top, "problem has no :goal");
    Scope scope{&p.goal_variables, {}};
    p.goal = condition(*goal, scope);
    return p;
  }

  void initSection(Problem& p, const SExpr& section) {
    std::set<std::vector<int>> fluent_keys;  // predicate + args (without value): one value each
    for (std::size_t k = 1; k < section.items.size(); ++k) {
      const SExpr& item = expectList(section.items[k], "an initial fact");
      if (item.items.empty()) fail(item, "empty fact");
      const std::string& head = expectSymbol(item.items[0], "a predicate");
      std::vector<Variable> none;
      Scope scope{&none, {}};
      std::vector<Formula> pending;
      if (head == "=") {
        if (item.items.size() != 3 || !item.items[1].is_list || item.items[1].items.empty()) {
          fail(item, "expected (= (FUNCTION ARGS) VALUE)");
        }
        const SExpr& fun = item.items[1];
        const std::string& name = expectSymbol(fun.items[0], "a function name");
        if (const auto it = fluents_.find(name); it != fluents_.end()) {
          GroundAtom atom{it->second.predicate, {}};
          for (const Term& t : termArgs(fun, 1, scope, pending, it->second.predicate, true)) {
            if (t.isVariable()) fail(fun, "variables are not allowed in :init");
            atom.args.push_back(t.index);
          }
          if (!pending.empty()) fail(fun, "nested function terms are not allowed in :init");
          std::vector<int> key = atom.args;
          key.insert(key.begin(), atom.predicate);
          if (!fluent_keys.insert(key).second) fail(item, "'" + name + "' is assigned twice");
          if (item.items[2].isSymbol("undefined")) continue;
          const SExpr& value_node = item.items[2];
          if (value_node.is_list) fail(value_node, "expected an object");
          const int value = objectIndex(value_node);
          if (!p.isOfType(*domain_, value, it->second.value_type)) {
            fail(item.items[2],
                 "object '" + item.items[2].atom + "' has the wrong type for '" + name + "'");
          }
          atom.args.push_back(value);
          p.init.push_back(std::move(atom));
        } else if (const auto nt = numeric_.find(name); nt != numeric_.end()) {
          NumericValue v;
          v.function = nt->second;
          for (std::size_t a = 1; a < fun.items.size(); ++a) {
            v.args.push_back(objectIndex(fun.items[a]));
          }
          const auto& fn = domain_->numeric_functions[static_cast<std::size_t>(v.function)];
          if (v.args.size() != fn.parameters.size()) {
            fail(fun,
                 "'" + name + "' expects " + std::to_string(fn.parameters.size()) + " arguments");
          }
          v.value = costNumber(item.items[2]);
          p.numeric_init.push_back(std::move(v));
        } else {
          fail(fun.items[0], "unknown function '" + name + "'");
        }
        continue;
      }
      const auto pred = domain_->findPredicate(head);
      if (!pred || domain_->predicates[static_cast<std::size_t>(*pred)].is_fluent) {
        if (pred) fail(item.items[0], "function '" + head + "' needs (= (" + head + " ...) VALUE)");
        fail(item.items[0], "unknown predicate '" + head + "'");
      }
      if (domain_->predicates[static_cast<std::size_t>(*pred)].is_derived) {
        fail(item.items[0], "derived predicate '" + head + "' cannot be set in :init");
      }
      GroundAtom atom{*pred, {}};
      for (const Term& t : termArgs(item, 1, scope, pending, *pred, false)) {
        if (t.isVariable()) fail(item, "variables are not allowed in :init");
        atom.args.push_back(t.index);
      }
      if (!pending.empty()) fail(item, "function terms are not allowed in :init facts");
      p.init.push_back(std::move(atom));
    }
    std::sort(p.init.begin(), p.init.end());
    p.init.erase(std::unique(p.init.begin(), p.init.end()), p.init.end());
  }

 private:
  const std::string& file_;
};

std::string readFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw PddlError(path.string(), 0, 0, "cannot open file '" + path.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

Domain parseDomain(std::string_view text, const std::string& file) {
  const SExpr top = Reader(text, file).readTop();
  return Parser(file).domain(top);
}

Problem parseProblem(std::string_view text, const Domain& domain, const std::string& file) {
  const SExpr top = Reader(text, file).readTop();
  return Parser(file).problem(top, domain);
}

Domain loadDomain(const std::filesystem::path& path) {
  return parseDomain(readFile(path), path.string());
}

Problem loadProblem(const std::filesystem::path& path, const Domain& domain) {
  return parseProblem(readFile(path), domain, path.string());
}

std::string toString(const Domain& domain, const Problem& problem, const GroundAtom& atom) {
  const Predicate& p = domain.predicates[static_cast<std::size_t>(atom.predicate)];
  std::string s;
  const std::size_t n = p.is_fluent ? atom.args.size() - 1 : atom.args.size();
  s += p.is_fluent ? "(= (" : "(";
  s += p.name;
  for (std::size_t i = 0; i < n; ++i) {
    s += ' ';
    s += problem.objects[static_cast<std::size_t>(atom.args[i])].name;
  }
  if (p.is_fluent) {
    s += ") ";
    s += problem.objects[static_cast<std::size_t>(atom.args.back())].name;
  }
  s += ')';
  return s;
}

namespace {

// Prints formulas; variables introduced for function terms print as the function term again.
class FormulaPrinter {
 public:
  FormulaPrinter(const Domain& d, const Problem& p, const std::vector<Variable>& variables,
                 const std::vector<int>& binding)
      : d_(d), p_(p), variables_(variables), binding_(binding), names_(variables.size()) {}

  std::string term(const Term& t) const {
    if (!t.isVariable()) return p_.objects[static_cast<std::size_t>(t.index)].name;
    const auto i = static_cast<std::size_t>(t.index);
    if (i < binding_.size() && binding_[i] >= 0) {
      return p_.objects[static_cast<std::size_t>(binding_[i])].name;
    }
    if (!names_[i].empty()) return names_[i];
    return variables_[i].name;
  }

  std::string print(const Formula& f) {
    switch (f.kind) {
      case Formula::Kind::True:
        return "(and)";
      case Formula::Kind::False:
        return "(or)";
      case Formula::Kind::Atom: {
        const Predicate& pred = d_.predicates[static_cast<std::size_t>(f.predicate)];
        const std::size_t n = pred.is_fluent ? f.args.size() - 1 : f.args.size();
        std::string s = pred.is_fluent ? "(= (" + pred.name : "(" + pred.name;
        for (std::size_t i = 0; i < n; ++i) s += " " + term(f.args[i]);
        if (pred.is_fluent) s += ") " + term(f.args.back());
        return s + ")";
      }
      case Formula::Kind::Equals:
        return "(= " + term(f.args[0]) + " " + term(f.args[1]) + ")";
      case Formula::Kind::Not:
        return list("not", f.children);
      case Formula::Kind::And:
        return list("and", f.children);
      case Formula::Kind::Or:
        return list("or", f.children);
      case Formula::Kind::Imply:
        return list("imply", f.children);
      case Formula::Kind::Exists:
      case Formula::Kind::Forall: {
        if (const auto folded = foldFunctionTerms(f)) return *folded;
        std::string s = f.kind == Formula::Kind::Exists ? "(exists (" : "(forall (";
        for (std::size_t i = 0; i < f.variables.size(); ++i) {
          const auto& v = variables_[static_cast<std::size_t>(f.variables[i])];
          s += (i > 0 ? " " : "") + v.name;
        }
        return s + ") " + print(f.children[0]) + ")";
      }
    }
    return "";
  }

 private:
  std::string list(const char* head, const std::vector<Formula>& children) {
    std::string s = std::string("(") + head;
    for (const auto& c : children) s += " " + print(c);
    return s + ")";
  }

  static bool isFresh(const Variable& v) { return v.name.rfind("?_fluent", 0) == 0; }

  // (exists (?_fluentN) (and (f args ?_fluentN) rest...)) -> rest with (f args) for ?_fluentN
  std::optional<std::string> foldFunctionTerms(const Formula& f) {
    if (f.kind != Formula::Kind::Exists) return std::nullopt;
    for (const int v : f.variables) {
      if (!isFresh(variables_[static_cast<std::size_t>(v)])) return std::nullopt;
    }
    const Formula& body = f.children[0];
    if (body.kind != Formula::Kind::And) return std::nullopt;
    std::vector<char> definitional(body.children.size(), 0);
    for (const int v : f.variables) {
      for (std::size_t k = 0; k < body.children.size(); ++k) {
        const Formula& c = body.children[k];
        if (definitional[k] == 0 && c.kind == Formula::Kind::Atom && !c.args.empty() &&
            c.args.back() == Term::variable(v) &&
            d_.predicates[static_cast<std::size_t>(c.predicate)].is_fluent) {
          std::string s = "(" + d_.predicates[static_cast<std::size_t>(c.predicate)].name;
          for (std::size_t i = 0; i + 1 < c.args.size(); ++i) s += " " + term(c.args[i]);
          names_[static_cast<std::size_t>(v)] = s + ")";
          definitional[k] = 1;
          break;
        }
      }
    }
    std::vector<std::string> rest;
    for (std::size_t k = 0; k < body.children.size(); ++k) {
      if (definitional[k] == 0) rest.push_back(print(body.children[k]));
    }
    for (const int v : f.variables) names_[static_cast<std::size_t>(v)].clear();
    if (rest.size() == 1) return rest[0];
    std::string s = "(and";
    for (const auto& r : rest) s += " " + r;
    return s + ")";
  }

  const Domain& d_;
  const Problem& p_;
  const std::vector<Variable>& variables_;
  const std::vector<int>& binding_;
  std::vector<std::string> names_;
};

}  // namespace

std::string toString(const Domain& domain, const Problem& problem, const Formula& formula,
                     const std::vector<Variable>& variables, const std::vector<int>& binding) {
  return FormulaPrinter(domain, problem, variables, binding).print(formula);
}

}  // namespace mobimo::assist
