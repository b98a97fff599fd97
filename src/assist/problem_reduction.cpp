// Object-importance problem reduction (see problem_reduction.hpp).
#include "mobimo/assist/problem_reduction.hpp"

#include <algorithm>

namespace mobimo::assist {

namespace {

void collectObjects(const Formula& f, std::vector<char>& out) {
  for (const Term& t : f.args) {
    if (!t.isVariable()) out[static_cast<std::size_t>(t.index)] = 1;
  }
  for (const Formula& c : f.children) collectObjects(c, out);
}

void remapFormula(Formula& f, const std::vector<int>& map) {
  for (Term& t : f.args) {
    if (!t.isVariable()) t.index = map[static_cast<std::size_t>(t.index)];
  }
  for (Formula& c : f.children) remapFormula(c, map);
}

}  // namespace

std::vector<char> importantObjects(const Domain& domain, const Problem& problem, int fanout,
                                   int depth) {
  const std::size_t n = problem.objects.size();
  std::vector<std::vector<int>> adjacent(n);
  for (const GroundAtom& a : problem.init) {
    for (const int x : a.args) {
      for (const int y : a.args) {
        if (x != y) adjacent[static_cast<std::size_t>(x)].push_back(y);
      }
    }
  }
  std::vector<char> keep(n, 0);
  std::vector<char> is_source(n, 0);
  collectObjects(problem.goal, is_source);
  for (std::size_t c = 0; c < domain.constants.size(); ++c) is_source[c] = 1;
  std::vector<int> frontier;
  for (std::size_t o = 0; o < n; ++o) {
    if (is_source[o] != 0) {
      keep[o] = 1;
      frontier.push_back(static_cast<int>(o));
    }
  }
  for (int d = 0; d < depth && !frontier.empty(); ++d) {
    std::vector<int> next;
    for (const int u : frontier) {
      int taken = 0;
      for (const int v : adjacent[static_cast<std::size_t>(u)]) {
        if (taken >= fanout) break;
        if (keep[static_cast<std::size_t>(v)] != 0) continue;
        keep[static_cast<std::size_t>(v)] = 1;
        next.push_back(v);
        ++taken;
      }
    }
    frontier = std::move(next);
  }
  return keep;
}

Problem restrictProblem(const Domain& domain, const Problem& problem,
                        const std::vector<char>& keep) {
  std::vector<char> kept = keep;
  kept.resize(problem.objects.size(), 0);
  for (std::size_t c = 0; c < domain.constants.size(); ++c) kept[c] = 1;
  collectObjects(problem.goal, kept);
  Problem out;
  out.name = problem.name;
  out.file = problem.file;
  out.domain_name = problem.domain_name;
  out.goal_variables = problem.goal_variables;
  out.minimize_total_cost = problem.minimize_total_cost;
  std::vector<int> map(problem.objects.size(), -1);
  for (std::size_t o = 0; o < problem.objects.size(); ++o) {
    if (kept[o] == 0) continue;
    map[o] = static_cast<int>(out.objects.size());
    out.objects.push_back(problem.objects[o]);
  }
  auto remapArgs = [&](const std::vector<int>& args, std::vector<int>& into) {
    into.clear();
    for (const int a : args) {
      if (map[static_cast<std::size_t>(a)] < 0) return false;
      into.push_back(map[static_cast<std::size_t>(a)]);
    }
    return true;
  };
  for (const GroundAtom& a : problem.init) {
    GroundAtom b{a.predicate, {}};
    if (remapArgs(a.args, b.args)) out.init.push_back(std::move(b));
  }
  for (const NumericValue& v : problem.numeric_init) {
    NumericValue w{v.function, {}, v.value};
    if (remapArgs(v.args, w.args)) out.numeric_init.push_back(std::move(w));
  }
  out.goal = problem.goal;
  remapFormula(out.goal, map);
  return out;
}

}  // namespace mobimo::assist
