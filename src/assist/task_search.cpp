// A* / GBFS over ground tasks and the planning pipeline (see task_search.hpp).
#include "mobimo/assist/task_search.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <functional>
#include <queue>

#include "mobimo/assist/plan_validator.hpp"
#include "mobimo/assist/problem_reduction.hpp"
#include "mobimo/assist/relaxation.hpp"

namespace mobimo::assist {

const char* toString(SearchStatus status) {
  switch (status) {
    case SearchStatus::Solved:
      return "solved";
    case SearchStatus::Unsolvable:
      return "unsolvable";
    case SearchStatus::Limit:
      return "limit";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;

// Flat pool of packed states with an open-addressing hash set over them.
class StatePool {
 public:
  explicit StatePool(std::size_t words) : words_(words) { slots_.assign(1024, -1); }

  std::size_t size() const { return count_; }
  const std::uint64_t* get(int id) const {
    return data_.data() + static_cast<std::size_t>(id) * words_;
  }

  // returns (id, inserted)
  std::pair<int, bool> insert(const std::uint64_t* s) {
    if ((count_ + 1) * 2 > slots_.size()) grow();
    std::size_t i = hash(s) & (slots_.size() - 1);
    while (slots_[i] >= 0) {
      if (std::memcmp(get(slots_[i]), s, words_ * sizeof(std::uint64_t)) == 0)
        return {slots_[i], false};
      i = (i + 1) & (slots_.size() - 1);
    }
    const int id = static_cast<int>(count_++);
    data_.insert(data_.end(), s, s + words_);
    slots_[i] = id;
    return {id, true};
  }

 private:
  std::size_t hash(const std::uint64_t* s) const {
    std::uint64_t h = 0x9E3779B97F4A7C15ULL;
    for (std::size_t k = 0; k < words_; ++k) {
      h ^= s[k] + 0x9E3779B97F4A7C15ULL + (h << 6U) + (h >> 2U);
      h *= 0xFF51AFD7ED558CCDULL;
    }
    return static_cast<std::size_t>(h ^ (h >> 33U));
  }

  void grow() {
    std::vector<int> old(slots_.size() * 2, -1);
    old.swap(slots_);
    for (std::size_t id = 0; id < count_; ++id) {
      std::size_t i = hash(get(static_cast<int>(id))) & (slots_.size() - 1);
      while (slots_[i] >= 0) i = (i + 1) & (slots_.size() - 1);
      slots_[i] = static_cast<int>(id);
    }
  }

  std::size_t words_;
  std::vector<std::uint64_t> data_;
  std::vector<int> slots_;
  std::size_t count_ = 0;
};

// Finds applicable actions: each action is filed under its rarest positive precondition.
class SuccessorGenerator {
 public:
  explicit SuccessorGenerator(const GroundTask& task) : task_(task) {
    const std::size_t na = static_cast<std::size_t>(task.numAtoms());
    std::vector<int> frequency(na, 0);
    for (const auto& a : task.actions) {
      for (const int p : a.pre_pos) ++frequency[static_cast<std::size_t>(p)];
    }
    std::vector<std::vector<int>> buckets(na);
    for (std::size_t ai = 0; ai < task.actions.size(); ++ai) {
      const auto& pre = task.actions[ai].pre_pos;
      if (pre.empty()) {
        always_.push_back(static_cast<int>(ai));
        continue;
      }
      const int key = *std::min_element(pre.begin(), pre.end(), [&](int x, int y) {
        return frequency[static_cast<std::size_t>(x)] < frequency[static_cast<std::size_t>(y)];
      });
      buckets[static_cast<std::size_t>(key)].push_back(static_cast<int>(ai));
    }
    begin_.push_back(0);
    for (const auto& b : buckets) {
      list_.insert(list_.end(), b.begin(), b.end());
      begin_.push_back(static_cast<int>(list_.size()));
    }
  }

  bool applicable(const std::uint64_t* s, int a) const {
    const GroundAction& ga = task_.actions[static_cast<std::size_t>(a)];
    for (const int p : ga.pre_pos) {
      if (!testBit(s, p)) return false;
    }
    for (const int p : ga.pre_neg) {
      if (testBit(s, p)) return false;
    }
    return true;
  }

  void generate(const std::uint64_t* s, std::size_t words, std::vector<int>& out) const {
    out.clear();
    for (const int a : always_) {
      if (applicable(s, a)) out.push_back(a);
    }
    for (std::size_t w = 0; w < words; ++w) {
      std::uint64_t bits = s[w];
      while (bits != 0) {
        const int bit = __builtin_ctzll(bits);
        bits &= bits - 1;
        const std::size_t p = w * 64 + static_cast<std::size_t>(bit);
        for (int k = begin_[p]; k < begin_[p + 1]; ++k) {
          const int a = list_[static_cast<std::size_t>(k)];
          if (applicable(s, a)) out.push_back(a);
        }
      }
    }
  }

 private:
  const GroundTask& task_;
  std::vector<int> always_;
  std::vector<int> begin_;
  std::vector<int> list_;
};

void applyAction(const GroundTask& task, int a, const std::uint64_t* s, std::uint64_t* out,
                 std::size_t words, std::vector<const GroundEffect*>& firing) {
  std::memcpy(out, s, words * sizeof(std::uint64_t));
  firing.clear();
  for (const GroundEffect& e : task.actions[static_cast<std::size_t>(a)].effects) {
    bool fires = true;
    for (const int p : e.condition_pos) fires = fires && testBit(s, p);
    for (const int p : e.condition_neg) fires = fires && !testBit(s, p);
    if (fires) firing.push_back(&e);
  }
  for (const GroundEffect* e : firing) {
    for (const int p : e->del)
      out[static_cast<unsigned>(p) >> 6U] &= ~(1ULL << (static_cast<unsigned>(p) & 63U));
  }
  for (const GroundEffect* e : firing) {
    for (const int p : e->add)
      out[static_cast<unsigned>(p) >> 6U] |= 1ULL << (static_cast<unsigned>(p) & 63U);
  }
}

bool isGoal(const GroundTask& task, const std::uint64_t* s) {
  for (const int p : task.goal_pos) {
    if (!testBit(s, p)) return false;
  }
  for (const int p : task.goal_neg) {
    if (testBit(s, p)) return false;
  }
  return true;
}

struct OpenEntry {
  double key1;  // f (A*) or h (GBFS)
  double key2;  // h (A*) or g (GBFS): tie-breaking
  std::int64_t order;
  int state;
  bool operator>(const OpenEntry& o) const {
    if (key1 != o.key1) return key1 > o.key1;
    if (key2 != o.key2) return key2 > o.key2;
    return order > o.order;
  }
};

using OpenList = std::priority_queue<OpenEntry, std::vector<OpenEntry>, std::greater<>>;

}  // namespace

SearchResult search(const GroundTask& task, const SearchOptions& options) {
  const auto t0 = Clock::now();
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(options.time_limit_s));
  SearchResult result;
  auto finish = [&](SearchStatus status) {
    result.status = status;
    result.search_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    return result;
  };
  if (task.goal_impossible) return finish(SearchStatus::Unsolvable);
  const std::size_t words = (static_cast<std::size_t>(task.numAtoms()) + 63) / 64 + 1;
  StatePool pool(words);
  std::vector<std::uint64_t> scratch(words, 0);
  for (const int p : task.init)
    scratch[static_cast<unsigned>(p) >> 6U] |= 1ULL << (static_cast<unsigned>(p) & 63U);
  const int root = pool.insert(scratch.data()).first;

  RelaxationHeuristic heuristic(task);
  const SuccessorGenerator successors(task);
  const bool astar = options.algorithm == SearchAlgorithm::AStar;
  std::vector<int> preferred;
  auto evaluate = [&](const std::uint64_t* s) {
    ++result.evaluated;
    if (!astar) return heuristic.hFf(s, nullptr);
    return options.admissible == AdmissibleHeuristic::LmCut ? heuristic.hLmCut(s)
                                                            : heuristic.hMax(s);
  };

  // per-state search data (grows with the pool)
  std::vector<double> g{0.0};
  std::vector<double> h{evaluate(pool.get(root))};
  std::vector<int> parent{-1};
  std::vector<int> via{-1};
  std::vector<char> closed{0};
  result.initial_h = h[0];
  if (h[0] == RelaxationHeuristic::kInfinity) return finish(SearchStatus::Unsolvable);

  OpenList open;
  OpenList open_preferred;  // GBFS: states reached by helpful actions
  std::int64_t order = 0;
  open.push({astar ? h[0] : h[0], astar ? h[0] : 0.0, order++, root});
  int preferred_priority = 0;  // GBFS: > 0 favours the preferred list (boosted on progress)
  double best_h = h[0];
  std::uint64_t turn = 0;

  std::vector<int> applicable;
  std::vector<char> is_preferred(task.actions.size(), 0);
  std::vector<const GroundEffect*> firing;
  std::vector<std::uint64_t> child(words, 0);
  int goal_state = -1;

  while (!open.empty() || !open_preferred.empty()) {
    // pick a list (GBFS alternates, with a boost towards the preferred list)
    OpenList* list = &open;
    if (!astar && !open_preferred.empty()) {
      if (open.empty() || preferred_priority > 0 || (turn++ & 1) == 0) list = &open_preferred;
    }
    const OpenEntry top = list->top();
    list->pop();
    if (list == &open_preferred && preferred_priority > 0) --preferred_priority;
    const auto su = static_cast<std::size_t>(top.state);
    if (closed[su] != 0) continue;
    if (astar && top.key1 > g[su] + h[su]) continue;  // stale entry
    closed[su] = 1;
    const std::uint64_t* s = pool.get(top.state);
    if (isGoal(task, s)) {
      goal_state = top.state;
      break;
    }
    ++result.expanded;
    if (result.expanded >= options.max_expansions) return finish(SearchStatus::Limit);
    if ((result.expanded & 255) == 0 && Clock::now() > deadline) return finish(SearchStatus::Limit);

    // helpful actions of this state (GBFS): recompute h_FF to get them
    if (!astar) {
      heuristic.hFf(s, &preferred);
      for (const int a : preferred) is_preferred[static_cast<std::size_t>(a)] = 1;
    }
    successors.generate(s, words, applicable);
    for (const int a : applicable) {
      applyAction(task, a, pool.get(top.state), child.data(), words, firing);
      ++result.generated;
      const double cost = task.actions[static_cast<std::size_t>(a)].cost;
      const double ng = g[su] + cost;
      const auto [id, inserted] = pool.insert(child.data());
      const auto iu = static_cast<std::size_t>(id);
      if (inserted) {
        g.push_back(ng);
        parent.push_back(top.state);
        via.push_back(a);
        closed.push_back(0);
        h.push_back(evaluate(pool.get(id)));
        if (h[iu] == RelaxationHeuristic::kInfinity) {
          closed[iu] = 1;  // relaxed dead end
          continue;
        }
        if (astar) {
          open.push({ng + h[iu], h[iu], order++, id});
        } else {
          if (h[iu] < best_h) {
            best_h = h[iu];
            preferred_priority += 1000;
          }
          open.push({h[iu], ng, order++, id});
          if (is_preferred[static_cast<std::size_t>(a)] != 0)
            open_preferred.push({h[iu], ng, order++, id});
        }
      } else if (astar && ng < g[iu] && h[iu] != RelaxationHeuristic::kInfinity) {
        // cheaper path: reopen
        g[iu] = ng;
        parent[iu] = top.state;
        via[iu] = a;
        closed[iu] = 0;
        open.push({ng + h[iu], h[iu], order++, id});
      }
    }
    if (!astar) {
      for (const int a : preferred) is_preferred[static_cast<std::size_t>(a)] = 0;
    }
  }
  if (goal_state < 0) return finish(SearchStatus::Unsolvable);
  for (int st = goal_state; parent[static_cast<std::size_t>(st)] >= 0;
       st = parent[static_cast<std::size_t>(st)]) {
    const int a = via[static_cast<std::size_t>(st)];
    result.cost += task.actions[static_cast<std::size_t>(a)].cost;
    if (task.actions[static_cast<std::size_t>(a)].schema >= 0) result.plan.push_back(a);
  }
  std::reverse(result.plan.begin(), result.plan.end());
  return finish(SearchStatus::Solved);
}

namespace {

// Ground and search one problem; for GBFS ground up to the goal layer first.
PlanResult planOnce(const Domain& domain, const Problem& problem, const PlannerOptions& options,
                    std::int64_t max_expansions) {
  PlanResult out;
  const bool astar = options.algorithm == SearchAlgorithm::AStar;
  GroundingOptions go;
  go.stop_at_goal_layer = !astar && options.incremental_grounding;
  SearchOptions so;
  so.algorithm = options.algorithm;
  so.admissible = options.admissible;
  so.max_expansions = max_expansions;
  so.time_limit_s = options.time_limit_s;
  while (true) {
    const GroundTask task = ground(domain, problem, go);
    ++out.groundings;
    out.ground_ms += task.stats.ms;
    out.atoms = task.numAtoms();
    out.actions = task.numRealActions();
    const SearchResult r = search(task, so);
    out.search_ms += r.search_ms;
    out.expanded += r.expanded;
    out.status = r.status;
    if (r.status == SearchStatus::Solved) {
      out.cost = r.cost;
      for (const int a : r.plan) out.plan.push_back(task.actions[static_cast<std::size_t>(a)].name);
      return out;
    }
    // a restricted task without a plan: the full task may still have one
    if (r.status == SearchStatus::Unsolvable && !task.stats.complete) {
      go.stop_at_goal_layer = false;
      continue;
    }
    return out;
  }
}

void accumulate(PlanResult& total, const PlanResult& part) {
  total.ground_ms += part.ground_ms;
  total.search_ms += part.search_ms;
  total.expanded += part.expanded;
  total.groundings += part.groundings;
}

}  // namespace

PlanResult planProblem(const Domain& domain, const Problem& problem,
                       const PlannerOptions& options) {
  PlanResult total;
  total.groundings = 0;
  const bool astar = options.algorithm == SearchAlgorithm::AStar;
  if (!astar && options.object_reduction) {
    // (fanout, depth) of the object neighbourhoods tried before the full problem
    static constexpr std::pair<int, int> kSteps[] = {{1, 2}, {2, 3}, {4, 3}, {8, 4}};
    std::size_t last = 0;
    for (const auto& [fanout, depth] : kSteps) {
      const std::vector<char> keep = importantObjects(domain, problem, fanout, depth);
      const auto kept = static_cast<std::size_t>(std::count(keep.begin(), keep.end(), 1));
      if (kept >= problem.objects.size()) break;
      if (kept == last) continue;
      last = kept;
      const Problem sub = restrictProblem(domain, problem, keep);
      const PlanResult r = planOnce(domain, sub, options, options.reduced_max_expansions);
      accumulate(total, r);
      ++total.reductions;
      if (r.status != SearchStatus::Solved) continue;
      std::string text;
      for (const auto& step : r.plan) text += step + "\n";
      if (!validatePlan(domain, problem, parsePlan(text)).valid) continue;
      total.status = r.status;
      total.plan = r.plan;
      total.cost = r.cost;
      total.atoms = r.atoms;
      total.actions = r.actions;
      total.objects = static_cast<int>(kept);
      return total;
    }
  }
  PlanResult r = planOnce(domain, problem, options, options.max_expansions);
  accumulate(total, r);
  total.status = r.status;
  total.plan = std::move(r.plan);
  total.cost = r.cost;
  total.atoms = r.atoms;
  total.actions = r.actions;
  total.objects = static_cast<int>(problem.objects.size());
  return total;
}

}  // namespace mobimo::assist
