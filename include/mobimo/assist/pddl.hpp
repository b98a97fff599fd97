#pragma once
// PDDL domain and problem descriptions and their parser.
//
// Supported: STRIPS, typing (type hierarchies where a type may have several parents,
// `(either ...)`), constants, negative and disjunctive preconditions, `imply`, equality,
// existential and universal preconditions, conditional (`when`) and universal (`forall`) effects,
// derived predicates (`:derived`, stratified), action costs
// (`:action-costs`, `(increase (total-cost) N)` with N a number or a static numeric function), and
// PDDL 3.1 `:object-fluents` (functions whose values are objects).
//
// Object fluents are compiled while parsing: a function `(position ?t - transportable) - base`
// becomes a predicate `position(?t, ?value)` marked `is_fluent` (at most one value is true per
// argument tuple); `(= (position ?t) ?b)` becomes the atom `(position ?t ?b)`; a function term
// anywhere else becomes an existentially quantified variable (conditions) or a `forall` with a
// condition (effects); `(assign (position ?t) ?b)` becomes an Assign effect that deletes every
// other value. The rest of the module (grounding, search, validation) therefore sees predicates
// only.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace mobimo::assist {

/// Bad PDDL input. `what()` is "file:line:col: message" (e.g.
/// "domestic.pddl:12:5: unknown predicate 'on-top'").
class PddlError : public std::runtime_error {
 public:
  PddlError(std::string file, int line, int column, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  /// The message without the location prefix.
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  int line_;
  int column_;
  std::string message_;
};

/// A type; index 0 is the root type `object`.
struct Type {
  std::string name;
  std::vector<int> parents;  ///< indices into Domain::types (several parents allowed)
};

/// A named object (domain constant or problem object).
struct Object {
  std::string name;
  std::vector<int> types;  ///< declared types (several when declared with `either`)
};

/// A variable of an action or formula scope.
struct Variable {
  std::string name;        ///< with the leading '?'
  std::vector<int> types;  ///< admissible types (a disjunction, from `either`)
};

/// A term after compilation: a variable of the enclosing scope or an object.
struct Term {
  enum class Kind : std::uint8_t { Variable, Object };
  Kind kind = Kind::Object;
  int index = 0;  ///< variable index in the scope, or object index in Problem::objects

  static Term variable(int i) { return {Kind::Variable, i}; }
  static Term object(int i) { return {Kind::Object, i}; }
  bool isVariable() const { return kind == Kind::Variable; }
  bool operator==(const Term&) const = default;
};

/// A predicate; object fluents appear as predicates with the value as last parameter.
struct Predicate {
  std::string name;
  std::vector<Variable> parameters;
  bool is_fluent = false;   ///< compiled object fluent: last parameter is the value
  bool is_derived = false;  ///< defined by `:derived` rules (Domain::axioms), never by effects
  int stratum = 0;          ///< derived: evaluation stratum (1, 2, ...); basic predicates: 0
};

/// A numeric function (only used for action costs: `total-cost` and static cost tables).
struct NumericFunction {
  std::string name;
  std::vector<Variable> parameters;
};

/// A condition (precondition, effect condition, goal) in predicate form.
struct Formula {
  enum class Kind : std::uint8_t { True, False, Atom, Equals, Not, And, Or, Imply, Exists, Forall };
  Kind kind = Kind::True;
  int predicate = -1;             ///< Atom: index into Domain::predicates
  std::vector<Term> args;         ///< Atom: arguments; Equals: the two terms
  std::vector<Formula> children;  ///< Not (1), And/Or (n), Imply (2), Exists/Forall (1)
  std::vector<int> variables;     ///< Exists/Forall: indices of the bound variables
};

/// One effect literal, possibly universally quantified and conditional.
struct Effect {
  enum class Kind : std::uint8_t { Add, Delete, Assign, Unassign };
  Kind kind = Kind::Add;
  std::vector<int> forall_variables;  ///< variables bound by enclosing `forall`s
  Formula condition;                  ///< conjunction of enclosing `when` conditions (True if none)
  int predicate = -1;                 ///< predicate (or compiled fluent) changed
  std::vector<Term> args;             ///< Assign: fluent arguments followed by the new value;
                                      ///< Unassign: fluent arguments only
};

/// Cost of an action: a constant plus optionally a static numeric function application.
struct CostTerm {
  double constant = 0.0;
  int function = -1;  ///< index into Domain::numeric_functions, or -1
  std::vector<Term> args;
};

/// An action schema. Variables [0, num_parameters) are the parameters; the rest are bound by
/// quantifiers inside the precondition and effects.
struct Action {
  std::string name;
  int num_parameters = 0;
  std::vector<Variable> variables;
  Formula precondition;
  std::vector<Effect> effects;
  std::vector<CostTerm> costs;  ///< summed; empty means cost 1 (unit cost)
};

/// A derived-predicate rule (PDDL 2.2 `:derived`): `(predicate ?v0 ... )` holds in a state when
/// `body` does. Rules are evaluated as a stratified least fixpoint: strata in increasing order
/// (Predicate::stratum), each to its fixpoint, so a predicate used negatively is complete first.
/// Variables [0, num_parameters) are the head's arguments; quantifiers in the body add the rest.
struct Axiom {
  int predicate = -1;
  int num_parameters = 0;
  std::vector<Variable> variables;
  Formula body;
};

/// A parsed domain.
struct Domain {
  std::string name;
  std::string file;  ///< for messages
  std::vector<std::string> requirements;
  std::vector<Type> types;  ///< types[0] is `object`
  std::vector<Object> constants;
  std::vector<Predicate> predicates;
  std::vector<NumericFunction> numeric_functions;
  std::vector<Action> actions;
  std::vector<Axiom> axioms;       ///< derived-predicate rules
  bool uses_action_costs = false;  ///< some action increases total-cost

  std::optional<int> findType(std::string_view name) const;
  std::optional<int> findPredicate(std::string_view name) const;
  std::optional<int> findAction(std::string_view name) const;
  /// True when type `sub` equals `super` or descends from it.
  bool isSubtype(int sub, int super) const;
};

/// A ground atom: predicate index and object indices.
struct GroundAtom {
  int predicate = -1;
  std::vector<int> args;
  bool operator==(const GroundAtom&) const = default;
  auto operator<=>(const GroundAtom&) const = default;
};

/// A static numeric value from the problem's :init, e.g. `(= (road-length a b) 5)`.
struct NumericValue {
  int function = -1;
  std::vector<int> args;
  double value = 0.0;
};

/// A parsed problem; `objects` holds the domain constants first, then the problem objects.
struct Problem {
  std::string name;
  std::string file;
  std::string domain_name;
  std::vector<Object> objects;
  std::vector<GroundAtom> init;  ///< true atoms (fluent values as compiled atoms)
  std::vector<NumericValue> numeric_init;
  std::vector<Variable> goal_variables;  ///< variables of quantifiers inside the goal
  Formula goal;
  bool minimize_total_cost = false;

  std::optional<int> findObject(std::string_view name) const;
  /// True when object `o` is of type `type` (one of its declared types descends from it).
  bool isOfType(const Domain& domain, int o, int type) const;
  /// True when object `o` matches any of `types` (a variable's admissible types).
  bool matches(const Domain& domain, int o, const std::vector<int>& types) const;
  /// Objects of each type (including subtypes), indexed by type: dim domain.types.size().
  std::vector<std::vector<int>> objectsByType(const Domain& domain) const;
};

/// Parse a domain from text; `file` names the source in error messages. Throws PddlError.
Domain parseDomain(std::string_view text, const std::string& file = "<domain>");
/// Parse a problem of `domain` from text. Throws PddlError.
Problem parseProblem(std::string_view text, const Domain& domain,
                     const std::string& file = "<problem>");
/// Read and parse a domain file (messages name the file by the path as given). Throws PddlError.
Domain loadDomain(const std::filesystem::path& path);
/// Read and parse a problem file. Throws PddlError.
Problem loadProblem(const std::filesystem::path& path, const Domain& domain);

/// "(pred a b)" for a ground atom; fluents print as "(= (f a) b)".
std::string toString(const Domain& domain, const Problem& problem, const GroundAtom& atom);
/// PDDL text of a formula; `variables` is the scope the formula's variables index into and
/// `binding` (optional, -1 = unbound) substitutes objects for variables.
std::string toString(const Domain& domain, const Problem& problem, const Formula& formula,
                     const std::vector<Variable>& variables, const std::vector<int>& binding = {});

/// Cost of one action instance: 1 without :action-costs, else the sum of its cost terms
/// (constants plus initial values of cost functions). `value_of(term)` is the object index a
/// term of the action denotes under the instance's binding. Shared by grounding and validation.
template <typename ValueOf>
double actionCost(const Domain& domain, const Problem& problem, const Action& action,
                  const ValueOf& value_of) {
  if (!domain.uses_action_costs) return 1.0;
  double total = 0.0;
  std::vector<int> values;
  for (const CostTerm& c : action.costs) {
    total += c.constant;
    if (c.function < 0) continue;
    values.clear();
    for (const Term& t : c.args) values.push_back(value_of(t));
    for (const NumericValue& v : problem.numeric_init) {
      if (v.function == c.function && v.args == values) {
        total += v.value;
        break;
      }
    }
  }
  return total;
}

}  // namespace mobimo::assist
