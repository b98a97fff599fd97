// Lifted PDDL semantics and the plan validator (see plan_validator.hpp).
#include "mobimo/assist/plan_validator.hpp"

#include <algorithm>
#include <cctype>

namespace mobimo::assist {

LiftedModel::LiftedModel(const Domain& domain, const Problem& problem)
    : domain_(domain), problem_(problem), by_type_(problem.objectsByType(domain)) {}

LiftedModel::State LiftedModel::initialState() const {
  State s(problem_.init.begin(), problem_.init.end());
  derive(s);
  return s;
}

void LiftedModel::derive(State& state) const {
  if (domain_.axioms.empty()) return;
  // drop what was derived before: derived atoms depend on the basic atoms only
  for (auto it = state.begin(); it != state.end();) {
    if (domain_.predicates[static_cast<std::size_t>(it->predicate)].is_derived) {
      it = state.erase(it);
    } else {
      ++it;
    }
  }
  int top = 0;
  for (const Predicate& p : domain_.predicates) top = std::max(top, p.stratum);
  // naive fixpoint per stratum: every rule over every typed binding of its head until nothing
  // new holds (slow but plainly the definition; the planner's evaluator is the fast one)
  for (int stratum = 1; stratum <= top; ++stratum) {
    for (bool changed = true; changed;) {
      changed = false;
      for (const Axiom& ax : domain_.axioms) {
        if (domain_.predicates[static_cast<std::size_t>(ax.predicate)].stratum != stratum) continue;
        std::vector<int> binding(ax.variables.size(), -1);
        GroundAtom head{ax.predicate,
                        std::vector<int>(static_cast<std::size_t>(ax.num_parameters))};
        const auto enumerate = [&](const auto& self, std::size_t k) -> void {
          if (k == static_cast<std::size_t>(ax.num_parameters)) {
            for (std::size_t i = 0; i < k; ++i) head.args[i] = binding[i];
            if (state.count(head) == 0 && holds(state, ax.body, ax.variables, binding)) {
              state.insert(head);
              changed = true;
            }
            return;
          }
          for (const int o : candidates(ax.variables[k].types)) {
            binding[k] = o;
            self(self, k + 1);
          }
          binding[k] = -1;
        };
        enumerate(enumerate, 0);
      }
    }
  }
}

std::vector<int> LiftedModel::candidates(const std::vector<int>& types) const {
  if (types.size() == 1) return by_type_[static_cast<std::size_t>(types[0])];
  std::vector<int> all;
  for (const int t : types) {
    const auto& objs = by_type_[static_cast<std::size_t>(t)];
    all.insert(all.end(), objs.begin(), objs.end());
  }
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  return all;
}

namespace {

int value(const Term& t, const std::vector<int>& binding) {
  return t.isVariable() ? binding[static_cast<std::size_t>(t.index)] : t.index;
}

GroundAtom groundAtom(int predicate, const std::vector<Term>& args,
                      const std::vector<int>& binding) {
  GroundAtom a{predicate, {}};
  a.args.reserve(args.size());
  for (const Term& t : args) a.args.push_back(value(t, binding));
  return a;
}

}  // namespace

bool LiftedModel::holds(const State& state, const Formula& f,
                        const std::vector<Variable>& variables, std::vector<int>& binding) const {
  switch (f.kind) {
    case Formula::Kind::True:
      return true;
    case Formula::Kind::False:
      return false;
    case Formula::Kind::Atom:
      return state.count(groundAtom(f.predicate, f.args, binding)) != 0;
    case Formula::Kind::Equals:
      return value(f.args[0], binding) == value(f.args[1], binding);
    case Formula::Kind::Not:
      return !holds(state, f.children[0], variables, binding);
    case Formula::Kind::And:
      return std::all_of(f.children.begin(), f.children.end(),
                         [&](const Formula& c) { return holds(state, c, variables, binding); });
    case Formula::Kind::Or:
      return std::any_of(f.children.begin(), f.children.end(),
                         [&](const Formula& c) { return holds(state, c, variables, binding); });
    case Formula::Kind::Imply:
      return !holds(state, f.children[0], variables, binding) ||
             holds(state, f.children[1], variables, binding);
    case Formula::Kind::Exists:
    case Formula::Kind::Forall: {
      const bool exists = f.kind == Formula::Kind::Exists;
      // enumerate the quantified variables one after the other
      const auto recurse = [&](const auto& self, std::size_t k) -> bool {
        if (k == f.variables.size()) return holds(state, f.children[0], variables, binding);
        const auto v = static_cast<std::size_t>(f.variables[k]);
        for (const int o : candidates(variables[v].types)) {
          binding[v] = o;
          const bool r = self(self, k + 1);
          if (r == exists) {
            binding[v] = -1;
            return exists;
          }
        }
        binding[v] = -1;
        return !exists;
      };
      return recurse(recurse, 0);
    }
  }
  return false;
}

bool LiftedModel::isApplicable(const State& state, int action, const std::vector<int>& args) const {
  const Action& a = domain_.actions[static_cast<std::size_t>(action)];
  if (static_cast<int>(args.size()) != a.num_parameters) return false;
  std::vector<int> binding(a.variables.size(), -1);
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (!problem_.matches(domain_, args[i], a.variables[i].types)) return false;
    binding[i] = args[i];
  }
  return holds(state, a.precondition, a.variables, binding);
}

void LiftedModel::collectEffects(const State& state, const Action& action, const Effect& effect,
                                 std::size_t forall_index, std::vector<int>& binding,
                                 std::vector<GroundAtom>& adds, std::vector<GroundAtom>& deletes,
                                 std::vector<GroundAtom>& clears) const {
  if (forall_index < effect.forall_variables.size()) {
    const auto v = static_cast<std::size_t>(effect.forall_variables[forall_index]);
    for (const int o : candidates(action.variables[v].types)) {
      binding[v] = o;
      collectEffects(state, action, effect, forall_index + 1, binding, adds, deletes, clears);
    }
    binding[v] = -1;
    return;
  }
  if (!holds(state, effect.condition, action.variables, binding)) return;
  GroundAtom atom = groundAtom(effect.predicate, effect.args, binding);
  switch (effect.kind) {
    case Effect::Kind::Add:
      adds.push_back(std::move(atom));
      break;
    case Effect::Kind::Delete:
      deletes.push_back(std::move(atom));
      break;
    case Effect::Kind::Assign: {
      GroundAtom key{atom.predicate, {atom.args.begin(), atom.args.end() - 1}};
      clears.push_back(std::move(key));
      adds.push_back(std::move(atom));
      break;
    }
    case Effect::Kind::Unassign:
      clears.push_back(std::move(atom));
      break;
  }
}

LiftedModel::State LiftedModel::apply(const State& state, int action,
                                      const std::vector<int>& args) const {
  const Action& a = domain_.actions[static_cast<std::size_t>(action)];
  std::vector<int> binding(a.variables.size(), -1);
  std::copy(args.begin(), args.end(), binding.begin());
  std::vector<GroundAtom> adds;
  std::vector<GroundAtom> deletes;
  std::vector<GroundAtom> clears;  // fluent keys whose value is removed
  for (const Effect& e : a.effects) collectEffects(state, a, e, 0, binding, adds, deletes, clears);
  State next = state;
  for (const auto& d : deletes) next.erase(d);
  for (const auto& key : clears) {
    // all atoms (f key... value): they sort right after the key itself
    auto it = next.lower_bound(key);
    while (it != next.end() && it->predicate == key.predicate &&
           it->args.size() == key.args.size() + 1 &&
           std::equal(key.args.begin(), key.args.end(), it->args.begin())) {
      it = next.erase(it);
    }
  }
  for (auto& ad : adds) next.insert(std::move(ad));
  derive(next);
  return next;
}

double LiftedModel::cost(int action, const std::vector<int>& args) const {
  return actionCost(domain_, problem_, domain_.actions[static_cast<std::size_t>(action)],
                    [&](const Term& t) {
                      return t.isVariable() ? args[static_cast<std::size_t>(t.index)] : t.index;
                    });
}

bool LiftedModel::goalHolds(const State& state) const {
  std::vector<int> binding(problem_.goal_variables.size(), -1);
  return holds(state, problem_.goal, problem_.goal_variables, binding);
}

std::string LiftedModel::firstFalseConjunct(const State& state, const Formula& formula,
                                            const std::vector<Variable>& variables,
                                            std::vector<int>& binding) const {
  if (formula.kind == Formula::Kind::And) {
    for (const Formula& c : formula.children) {
      if (!holds(state, c, variables, binding)) {
        return firstFalseConjunct(state, c, variables, binding);
      }
    }
  }
  return toString(domain_, problem_, formula, variables, binding);
}

std::vector<PlanStep> parsePlan(std::string_view text, const std::string& file) {
  std::vector<PlanStep> steps;
  int line = 1;
  int column = 1;
  std::size_t i = 0;
  auto advance = [&] {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
    ++i;
  };
  while (i < text.size()) {
    const char c = text[i];
    if (c == ';') {
      while (i < text.size() && text[i] != '\n') advance();
    } else if (std::isspace(static_cast<unsigned char>(c)) != 0) {
      advance();
    } else if (c == '(') {
      PlanStep step;
      step.line = line;
      const int open_line = line;
      const int open_column = column;
      advance();
      std::vector<std::string> words;
      std::string word;
      bool closed = false;
      while (i < text.size()) {
        const char d = text[i];
        if (d == ')') {
          closed = true;
          advance();
          break;
        }
        if (d == '(') throw PddlError(file, line, column, "nested '(' in a plan step");
        if (std::isspace(static_cast<unsigned char>(d)) != 0) {
          if (!word.empty()) words.push_back(std::move(word));
          word.clear();
        } else {
          word.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(d))));
        }
        advance();
      }
      if (!word.empty()) words.push_back(std::move(word));
      if (!closed) throw PddlError(file, open_line, open_column, "unbalanced '(': missing ')'");
      if (words.empty()) throw PddlError(file, open_line, open_column, "empty plan step");
      step.action = words[0];
      step.args.assign(words.begin() + 1, words.end());
      steps.push_back(std::move(step));
    } else {
      throw PddlError(file, line, column,
                      std::string("unexpected '") + c + "', expected '(action args)'");
    }
  }
  return steps;
}

ValidationResult validatePlan(const Domain& domain, const Problem& problem,
                              const std::vector<PlanStep>& plan) {
  const LiftedModel model(domain, problem);
  ValidationResult result;
  LiftedModel::State state = model.initialState();
  for (std::size_t s = 0; s < plan.size(); ++s) {
    const PlanStep& step = plan[s];
    auto fail = [&](std::string reason) {
      result.failed_step = static_cast<int>(s);
      result.reason = "step " + std::to_string(s + 1) + " (line " + std::to_string(step.line) +
                      "): " + std::move(reason);
      return result;
    };
    const auto a = domain.findAction(step.action);
    if (!a) return fail("unknown action '" + step.action + "'");
    const Action& action = domain.actions[static_cast<std::size_t>(*a)];
    if (static_cast<int>(step.args.size()) != action.num_parameters) {
      return fail("'" + step.action + "' expects " + std::to_string(action.num_parameters) +
                  " arguments, given " + std::to_string(step.args.size()));
    }
    std::vector<int> args;
    for (std::size_t k = 0; k < step.args.size(); ++k) {
      const auto o = problem.findObject(step.args[k]);
      if (!o) return fail("unknown object '" + step.args[k] + "'");
      if (!problem.matches(domain, *o, action.variables[k].types)) {
        return fail("object '" + step.args[k] + "' has the wrong type for parameter " +
                    action.variables[k].name);
      }
      args.push_back(*o);
    }
    if (!model.isApplicable(state, *a, args)) {
      std::vector<int> binding(action.variables.size(), -1);
      std::copy(args.begin(), args.end(), binding.begin());
      return fail("precondition " +
                  model.firstFalseConjunct(state, action.precondition, action.variables, binding) +
                  " is false");
    }
    state = model.apply(state, *a, args);
    result.cost += model.cost(*a, args);
    ++result.steps_applied;
  }
  if (!model.goalHolds(state)) {
    std::vector<int> binding(problem.goal_variables.size(), -1);
    result.reason = "goal " +
                    model.firstFalseConjunct(state, problem.goal, problem.goal_variables, binding) +
                    " is not satisfied after the last step";
    return result;
  }
  result.valid = true;
  return result;
}

}  // namespace mobimo::assist
