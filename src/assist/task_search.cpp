// A* / GBFS over ground tasks and the planning pipeline (see task_search.hpp).
#include "mobimo/assist/task_search.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <functional>
#include <queue>
#include <stdexcept>

#include <time.h>

#include "mobimo/assist/landmarks.hpp"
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

const char* toString(SearchAlgorithm algorithm) {
  switch (algorithm) {
    case SearchAlgorithm::AStar:
      return "astar";
    case SearchAlgorithm::Gbfs:
      return "gbfs";
    case SearchAlgorithm::LazyGbfs:
      return "lazy-gbfs";
    case SearchAlgorithm::Anytime:
      return "anytime";
    case SearchAlgorithm::Portfolio:
      return "portfolio";
  }
  return "?";
}

SearchAlgorithm parseSearchAlgorithm(const std::string& name) {
  for (const SearchAlgorithm a :
       {SearchAlgorithm::Portfolio, SearchAlgorithm::Anytime, SearchAlgorithm::LazyGbfs,
        SearchAlgorithm::Gbfs, SearchAlgorithm::AStar}) {
    if (name == toString(a)) return a;
  }
  throw std::invalid_argument("unknown search '" + name +
                              "' (expected portfolio, anytime, lazy-gbfs, gbfs or astar)");
}

const char* searchAlgorithmHelp() {
  return "portfolio: lazy GBFS's first plan, then A* + LM-cut bounded by its cost (optimal when "
         "it finishes); anytime: lazy GBFS (h_FF + landmarks, preferred operators), then "
         "weighted A* restarts w=5,3,2,1, then A* + LM-cut to prove the best plan optimal, within "
         "--time-limit; lazy-gbfs: its first plan only; gbfs: eager GBFS with h_FF; astar: A* "
         "(optimal)";
}

namespace {

using Clock = std::chrono::steady_clock;

// Seconds on the budget's clock: wall-clock, or the process's CPU time (as Fast Downward limits
// its planner) when `cpu`.
double budgetNow(bool cpu) {
  if (!cpu) return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// Flat pool of packed states with an open-addressing hash set over them. A slot holds the id
// and 32 bits of the hash, so a probe reads the state only when the tags agree (the lazy search
// inserts every popped successor: most probes are duplicates or collisions, and each reading of
// a stored state is a cache miss).
class StatePool {
 public:
  explicit StatePool(std::size_t words) : words_(words) { slots_.assign(1024, kEmpty); }

  std::size_t size() const { return count_; }
  const std::uint64_t* get(int id) const {
    return data_.data() + static_cast<std::size_t>(id) * words_;
  }

  // returns (id, inserted)
  std::pair<int, bool> insert(const std::uint64_t* s) {
    if ((count_ + 1) * 2 > slots_.size()) grow();
    const std::uint64_t h = hash(s);
    const std::uint64_t tag = h >> 32U;
    std::size_t i = static_cast<std::size_t>(h) & (slots_.size() - 1);
    while (slots_[i] != kEmpty) {
      const auto id = static_cast<int>(slots_[i] & 0xFFFFFFFFULL);
      if ((slots_[i] >> 32U) == tag && equal(get(id), s)) return {id, false};
      i = (i + 1) & (slots_.size() - 1);
    }
    const int id = static_cast<int>(count_++);
    data_.insert(data_.end(), s, s + words_);
    slots_[i] = (tag << 32U) | static_cast<std::uint64_t>(id);
    return {id, true};
  }

 private:
  static constexpr std::uint64_t kEmpty = ~0ULL;

  bool equal(const std::uint64_t* a, const std::uint64_t* b) const {
    for (std::size_t k = 0; k < words_; ++k) {
      if (a[k] != b[k]) return false;
    }
    return true;
  }

  std::uint64_t hash(const std::uint64_t* s) const {
    std::uint64_t h = 0x9E3779B97F4A7C15ULL;
    for (std::size_t k = 0; k < words_; ++k) {
      h ^= s[k] + 0x9E3779B97F4A7C15ULL + (h << 6U) + (h >> 2U);
      h *= 0xFF51AFD7ED558CCDULL;
    }
    h ^= h >> 33U;
    h *= 0xC4CEB9FE1A85EC53ULL;
    return h ^ (h >> 29U);
  }

  void grow() {
    std::vector<std::uint64_t> old(slots_.size() * 2, kEmpty);
    old.swap(slots_);
    for (const std::uint64_t slot : old) {
      if (slot == kEmpty) continue;
      const std::uint64_t h = hash(get(static_cast<int>(slot & 0xFFFFFFFFULL)));
      std::size_t i = static_cast<std::size_t>(h) & (slots_.size() - 1);
      while (slots_[i] != kEmpty) i = (i + 1) & (slots_.size() - 1);
      slots_[i] = slot;
    }
  }

  std::size_t words_;
  std::vector<std::uint64_t> data_;
  std::vector<std::uint64_t> slots_;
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

// Costs are sums of decimal numbers: "cheaper than the bound" allows for rounding.
constexpr double kCostEpsilon = 1e-9;

}  // namespace

SearchResult search(const GroundTask& task, const SearchOptions& options) {
  const auto t0 = Clock::now();
  const double deadline = budgetNow(options.cpu_time) + options.time_limit_s;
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
  AxiomEvaluator axioms(task);
  axioms.evaluate(scratch.data());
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
  if (astar && h[0] >= options.bound - kCostEpsilon) return finish(SearchStatus::Unsolvable);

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
    if ((result.expanded & 15) == 0 && budgetNow(options.cpu_time) > deadline) {
      return finish(SearchStatus::Limit);
    }
    if (options.stop != nullptr && options.stop->load(std::memory_order_relaxed)) {
      return finish(SearchStatus::Limit);
    }

    // helpful actions of this state (GBFS): recompute h_FF to get them
    if (!astar) {
      heuristic.hFf(s, &preferred);
      for (const int a : preferred) is_preferred[static_cast<std::size_t>(a)] = 1;
    }
    successors.generate(s, words, applicable);
    for (const int a : applicable) {
      applyAction(task, a, pool.get(top.state), child.data(), words, firing);
      axioms.evaluate(child.data());
      ++result.generated;
      const double cost = task.actions[static_cast<std::size_t>(a)].cost;
      const double ng = g[su] + cost;
      if (astar && ng >= options.bound - kCostEpsilon) continue;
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
          if (ng + h[iu] >= options.bound - kCostEpsilon) continue;  // cannot beat the bound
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

// ---------------------------------------------------------------- anytime (LAMA) search

// One lazy best-first phase: greedy (weight < 0, key h) or weighted A* (key g + w h).
struct LazyPhase {
  double weight = -1.0;
  bool unit = true;  // g and heuristics count actions (LAMA's cost type "one")
  std::string name;
};

// What the phases share: heuristics, landmarks, successor generator, axioms, cost vectors.
class AnytimeSearch {
 public:
  AnytimeSearch(const GroundTask& task, const AnytimeOptions& options)
      : task_(task),
        options_(options),
        words_(std::max<std::size_t>(1, (static_cast<std::size_t>(task.numAtoms()) + 63) / 64)),
        ff_(task),
        landmarks_(findLandmarks(task, {options.reasonable_orders})),
        lm_(task, landmarks_, options.landmark_progression),
        successors_(task),
        axioms_(task),
        t0_(Clock::now()),
        deadline_(budgetNow(options.cpu_time) + options.time_limit_s) {
    const std::size_t units = task.actions.size() + task.axioms.size();
    unit_costs_.assign(units, 0.0);
    plusone_costs_.assign(units, 0.0);
    for (std::size_t a = 0; a < task.actions.size(); ++a) {
      const bool goal_action = task.actions[a].schema < 0;
      unit_costs_[a] = goal_action ? 0.0 : 1.0;
      plusone_costs_[a] = goal_action ? 0.0 : task.actions[a].cost + 1.0;
    }
    best_cost_ = options.bound;
    integral_costs_ =
        std::all_of(task.actions.begin(), task.actions.end(), [](const GroundAction& a) {
          return a.cost >= 0 && a.cost == std::floor(a.cost) && a.cost < 1e6;
        });
  }

  AnytimeResult run() {
    result_.landmarks = landmarks_.size();
    if (task_.goal_impossible || landmarks_.goal_unreachable) return finish();
    const bool unit_task = task_.unit_cost;
    bool exhausted = lazy({-1.0, true, "lazy-gbfs"});
    // an exhausted greedy phase without a bound proves the task unsolvable; with a bound it
    // proves nothing (states are not reopened when reached again more cheaply): A* decides
    if (result_.plans == 0 && exhausted && std::isinf(options_.bound)) return finish();
    if (!options_.first_plan_only) {
      for (const double w : options_.weights) {
        if (outOfTime()) break;
        exhausted = lazy({w, unit_task, "wastar-" + formatWeight(w)});
        // w = 1 with an admissible h would be a proof; ours is not admissible, so go on
      }
      if (options_.prove_optimal && !outOfTime()) proveOptimal();
    }
    return finish();
  }

 private:
  static std::string formatWeight(double w) {
    std::string s = std::to_string(w);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  }

  double ms() const {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0_).count();
  }

  bool outOfTime() const {
    if (options_.stop != nullptr && options_.stop->load(std::memory_order_relaxed)) return true;
    return budgetNow(options_.cpu_time) > deadline_;
  }

  AnytimeResult finish() {
    result_.search_ms = ms();
    result_.status = result_.plans > 0 ? SearchStatus::Solved
                     : outOfTime()     ? SearchStatus::Limit
                                       : SearchStatus::Unsolvable;
    return result_;
  }

  void report(std::vector<int> plan, double cost, const std::string& phase, bool optimal) {
    result_.plan = std::move(plan);
    result_.cost = cost;
    result_.phase = phase;
    result_.optimal = optimal;
    ++result_.plans;
    if (result_.first_plan_ms < 0) result_.first_plan_ms = ms();
    best_cost_ = cost;
    if (options_.on_plan) options_.on_plan({result_.plan, cost, ms(), phase, optimal});
  }

  // A* with LM-cut bounded by the best cost: finishing proves the best plan optimal.
  void proveOptimal() {
    SearchOptions so;
    so.algorithm = SearchAlgorithm::AStar;
    so.admissible = AdmissibleHeuristic::LmCut;
    so.max_expansions = options_.max_expansions;
    so.time_limit_s = deadline_ - budgetNow(options_.cpu_time);
    so.cpu_time = options_.cpu_time;
    so.bound = best_cost_;
    so.stop = options_.stop;
    if (so.time_limit_s <= 0) return;
    const SearchResult r = search(task_, so);
    result_.expanded += r.expanded;
    result_.evaluated += r.evaluated;
    if (r.status == SearchStatus::Solved) {
      report(r.plan, r.cost, "astar-lmcut", true);
    } else if (r.status == SearchStatus::Unsolvable && result_.plans > 0) {
      result_.optimal = true;  // nothing cheaper than the best plan exists
      if (options_.on_plan)
        options_.on_plan({result_.plan, result_.cost, ms(), result_.phase, true});
    }
  }

  struct Entry {
    double key;
    std::int64_t order;
    int parent;
    int action;
    bool operator>(const Entry& o) const {
      if (key != o.key) return key > o.key;
      return order > o.order;
    }
  };
  // Open list: FIFO buckets when every key is a small non-negative integer (unit costs, integer
  // costs with integer weights: the usual case, O(1) per operation), a binary heap otherwise.
  // A bucket holds only (parent, action), 8 bytes: the lazy search pushes every successor into
  // up to four lists, and on floortile that is tens of millions of entries.
  class Queue {
   public:
    explicit Queue(bool integral) : integral_(integral) {}
    bool empty() const { return size_ == 0; }
    void push(const Entry& e) {
      ++size_;
      if (!integral_ || e.key >= kMaxBucket) {
        heap_.push(e);
        return;
      }
      const auto k = static_cast<std::size_t>(e.key);
      if (k >= buckets_.size()) buckets_.resize(k + 1);
      buckets_[k].push_back({e.parent, e.action});
      min_ = std::min(min_, k);
    }
    // lowest key, first in; heap entries only hold keys >= kMaxBucket (or all, non-integral)
    Entry pop() {
      --size_;
      while (min_ < buckets_.size()) {
        Bucket& b = buckets_[min_];
        if (!b.empty()) {
          const Item item = b.front();
          b.pop_front();
          return {static_cast<double>(min_), 0, item.parent, item.action};
        }
        ++min_;
      }
      min_ = std::numeric_limits<std::size_t>::max();
      const Entry e = heap_.top();
      heap_.pop();
      return e;
    }

   private:
    static constexpr double kMaxBucket = 1 << 20;
    struct Item {
      int parent;
      int action;
    };
    // a deque: popped entries free their blocks as the search goes, and growing never moves
    // the entries already queued (a vector's reallocation copied hundreds of MB on floortile)
    using Bucket = std::deque<Item>;
    bool integral_;
    std::vector<Bucket> buckets_;
    std::size_t min_ = std::numeric_limits<std::size_t>::max();
    std::size_t size_ = 0;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap_;
  };

  // Lazy search (deferred evaluation): successors enter the open lists with their parent's
  // heuristic values and are generated and evaluated only when popped. Four lists, alternated
  // (lowest priority counter first): h_FF, landmarks, and both restricted to preferred
  // operators (the union of h_FF's helpful actions and the landmark achievers); the preferred
  // lists gain 1000 turns whenever a heuristic reaches a new best value. Returns true when the
  // phase exhausted its space (no plan cheaper than the bound remains).
  bool lazy(const LazyPhase& phase) {
    const double* costs =
        phase.unit ? unit_costs_.data() : (task_.unit_cost ? nullptr : plusone_costs_.data());
    const std::size_t lm_words = lm_.statusWords();
    StatePool pool(words_);
    std::vector<double> g_real;
    std::vector<double> g_search;
    std::vector<int> parent;
    std::vector<int> via;
    std::vector<std::uint64_t> accepted;
    std::vector<std::uint64_t> child(words_, 0);
    std::vector<const GroundEffect*> firing;
    // keys are integers when the step costs, the heuristics' costs and the weight are
    const bool integral = phase.weight < 0
                              ? (phase.unit || integral_costs_)
                              : (integral_costs_ && phase.weight == std::floor(phase.weight));
    std::array<Queue, 4> open{Queue(integral), Queue(integral), Queue(integral),
                              Queue(integral)};  // ff, lm, ff preferred, lm preferred
    std::array<int, 4> priority{0, 0, 0, 0};
    std::int64_t order = 0;
    std::vector<int> applicable;
    std::vector<int> pref_ff;
    std::vector<int> pref_lm;
    std::vector<char> is_preferred(task_.actions.size(), 0);
    double best_ff = RelaxationHeuristic::kInfinity;
    double best_lm = RelaxationHeuristic::kInfinity;

    std::fill(child.begin(), child.end(), 0ULL);
    for (const int p : task_.init)
      child[static_cast<unsigned>(p) >> 6U] |= 1ULL << (static_cast<unsigned>(p) & 63U);
    axioms_.evaluate(child.data());
    int current = pool.insert(child.data()).first;
    g_real.push_back(0.0);
    g_search.push_back(0.0);
    parent.push_back(-1);
    via.push_back(-1);
    accepted.assign(lm_words, 0ULL);
    lm_.initial(child.data(), accepted.data());

    std::int64_t expansions = 0;
    std::uint64_t pops = 0;
    std::uint64_t evaluations = 0;
    while (true) {
      // the current state was just generated: evaluate it
      const std::uint64_t* s = pool.get(current);
      const auto cu = static_cast<std::size_t>(current);
      ++result_.evaluated;
      const double h_ff = ff_.hFf(s, &pref_ff, costs);
      const double h_lm =
          lm_.value(s, accepted.data() + cu * lm_words, phase.unit || task_.unit_cost);
      // a relaxed dead end, or a dead end by a required landmark no action can achieve again
      if (h_ff != RelaxationHeuristic::kInfinity && h_lm != RelaxationHeuristic::kInfinity) {
        if (isGoal(task_, s)) {
          std::vector<int> plan;
          for (int st = current; parent[static_cast<std::size_t>(st)] >= 0;
               st = parent[static_cast<std::size_t>(st)]) {
            const int a = via[static_cast<std::size_t>(st)];
            if (task_.actions[static_cast<std::size_t>(a)].schema >= 0) plan.push_back(a);
          }
          std::reverse(plan.begin(), plan.end());
          report(std::move(plan), g_real[cu], phase.name, false);
          return false;
        }
        if (h_ff < best_ff || h_lm < best_lm) {
          if (expansions > 0) {
            priority[2] -= 1000;
            priority[3] -= 1000;
          }
          best_ff = std::min(best_ff, h_ff);
          best_lm = std::min(best_lm, h_lm);
        }
        ++expansions;
        ++result_.expanded;
        successors_.generate(s, words_, applicable);
        if (options_.landmark_preferred_operators)
          lm_.preferred(s, accepted.data() + cu * lm_words, applicable, pref_lm);
        for (const int a : pref_ff) is_preferred[static_cast<std::size_t>(a)] = 1;
        for (const int a : pref_lm) is_preferred[static_cast<std::size_t>(a)] = 1;
        for (const int a : applicable) {
          const GroundAction& ga = task_.actions[static_cast<std::size_t>(a)];
          if (g_real[cu] + ga.cost >= best_cost_ - kCostEpsilon) continue;  // cannot improve
          const double step = phase.unit ? unit_costs_[static_cast<std::size_t>(a)] : ga.cost;
          const double g = g_search[cu] + step;
          const double k_ff = phase.weight < 0 ? h_ff : g + phase.weight * h_ff;
          const double k_lm = phase.weight < 0 ? h_lm : g + phase.weight * h_lm;
          open[0].push({k_ff, order, current, a});
          open[1].push({k_lm, order, current, a});
          if (is_preferred[static_cast<std::size_t>(a)] != 0) {
            open[2].push({k_ff, order, current, a});
            open[3].push({k_lm, order, current, a});
          }
          ++order;
        }
        for (const int a : pref_ff) is_preferred[static_cast<std::size_t>(a)] = 0;
        for (const int a : pref_lm) is_preferred[static_cast<std::size_t>(a)] = 0;
      }
      // fetch the next new state
      int next = -1;
      while (next < 0) {
        // the clock is a system call (CPU time): look at it every 256 pops; the stop flag at each
        if (options_.stop != nullptr && options_.stop->load(std::memory_order_relaxed))
          return false;
        if ((++pops & 255U) == 0 && outOfTime()) return false;
        if (expansions >= options_.max_expansions) return false;
        int list = -1;
        for (int i = 0; i < 4; ++i) {
          if (!open[static_cast<std::size_t>(i)].empty() &&
              (list < 0 ||
               priority[static_cast<std::size_t>(i)] < priority[static_cast<std::size_t>(list)]))
            list = i;
        }
        if (list < 0) return true;  // exhausted
        const Entry e = open[static_cast<std::size_t>(list)].pop();
        ++priority[static_cast<std::size_t>(list)];
        const auto pu = static_cast<std::size_t>(e.parent);
        const GroundAction& ga = task_.actions[static_cast<std::size_t>(e.action)];
        if (g_real[pu] + ga.cost >= best_cost_ - kCostEpsilon) continue;  // bound tightened
        applyAction(task_, e.action, pool.get(e.parent), child.data(), words_, firing);
        axioms_.evaluate(child.data());
        const auto [id, inserted] = pool.insert(child.data());
        if (!inserted) continue;  // seen before (no reopening, as in LAMA)
        g_real.push_back(g_real[pu] + ga.cost);
        g_search.push_back(g_search[pu] + (phase.unit
                                               ? unit_costs_[static_cast<std::size_t>(e.action)]
                                               : ga.cost));
        parent.push_back(e.parent);
        via.push_back(e.action);
        accepted.resize(accepted.size() + lm_words);
        lm_.progress(accepted.data() + pu * lm_words, pool.get(e.parent), child.data(),
                     accepted.data() + static_cast<std::size_t>(id) * lm_words);
        next = id;
      }
      current = next;
      // by evaluations, not expansions: dead ends are evaluated without being expanded, and a
      // run of them would otherwise read the clock (a system call for CPU time) at each one
      if ((++evaluations & 255U) == 0 && outOfTime()) return false;
    }
  }

  const GroundTask& task_;
  const AnytimeOptions& options_;
  std::size_t words_;
  RelaxationHeuristic ff_;
  LandmarkGraph landmarks_;
  LandmarkCountHeuristic lm_;
  SuccessorGenerator successors_;
  AxiomEvaluator axioms_;
  Clock::time_point t0_;
  double deadline_;  // on the budget's clock (budgetNow)
  std::vector<double> unit_costs_;
  std::vector<double> plusone_costs_;
  double best_cost_ = std::numeric_limits<double>::infinity();
  bool integral_costs_ = true;
  AnytimeResult result_;
};

}  // namespace

AnytimeResult searchAnytime(const GroundTask& task, const AnytimeOptions& options) {
  return AnytimeSearch(task, options).run();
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
  so.cpu_time = options.cpu_time;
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

double secondsLeft(double deadline, bool cpu) {
  return std::max(0.0, deadline - budgetNow(cpu));
}

// Ground and search one problem with the anytime search. `accept` (optional) must agree to a
// plan before it counts (plans of reduced problems are validated on the full one); `reduced`
// marks a reduced problem (no optimality claim).
struct AnytimeCall {
  bool first_only = false;
  bool reduced = false;
  bool portfolio = false;  // no weighted A* restarts; the bounded A* also on reduced problems
  std::int64_t max_expansions = 0;
  double bound = std::numeric_limits<double>::infinity();
  Clock::time_point start;
  double deadline = 0.0;  // on the budget's clock
  bool cpu = false;
  std::function<bool(const std::vector<std::string>&)> accept;
};

PlanResult planAnytime(const Domain& domain, const Problem& problem, const PlannerOptions& options,
                       const AnytimeCall& call) {
  PlanResult out;
  GroundingOptions go;
  // only a first plan is wanted: the goal-layer restriction is enough (its plans are plans)
  go.stop_at_goal_layer = call.first_only && options.incremental_grounding;
  while (true) {
    const GroundTask task = ground(domain, problem, go);
    ++out.groundings;
    out.ground_ms += task.stats.ms;
    out.atoms = task.numAtoms();
    out.actions = task.numRealActions();
    AnytimeOptions ao;
    ao.time_limit_s = secondsLeft(call.deadline, call.cpu);
    ao.cpu_time = call.cpu;
    ao.weights = call.portfolio ? std::vector<double>{} : options.weights;
    ao.first_plan_only = call.first_only;
    ao.prove_optimal =
        options.prove_optimal && task.stats.complete && (!call.reduced || call.portfolio);
    ao.max_expansions = call.max_expansions;
    ao.bound = call.bound;
    ao.stop = options.stop;
    ao.landmark_progression = options.landmark_progression;
    ao.reasonable_orders = options.reasonable_orders;
    ao.landmark_preferred_operators = options.landmark_preferred_operators;
    ao.on_plan = [&](const AnytimePlan& p) {
      std::vector<std::string> names;
      for (const int a : p.plan) names.push_back(task.actions[static_cast<std::size_t>(a)].name);
      if (call.accept && !call.accept(names)) return;
      const bool optimal = p.optimal && !call.reduced && task.stats.complete;
      const bool improved = out.plans == 0 || p.cost < out.cost - kCostEpsilon;
      out.plan = names;
      out.cost = p.cost;
      out.phase = p.phase;
      out.optimal = optimal;
      out.status = SearchStatus::Solved;
      if (improved) ++out.plans;
      const double ms =
          std::chrono::duration<double, std::milli>(Clock::now() - call.start).count();
      if (out.first_plan_ms < 0) out.first_plan_ms = ms;
      if (options.on_plan) options.on_plan({names, p.cost, ms, p.phase, optimal});
    };
    const AnytimeResult r = searchAnytime(task, ao);
    out.search_ms += r.search_ms;
    out.expanded += r.expanded;
    out.landmarks = r.landmarks;
    if (out.plans > 0) return out;
    out.status = r.status == SearchStatus::Solved ? SearchStatus::Limit : r.status;
    // a restricted task without a plan: the full task may still have one
    if (r.status == SearchStatus::Unsolvable && !task.stats.complete) {
      go.stop_at_goal_layer = false;
      continue;
    }
    return out;
  }
}

void adopt(PlanResult& total, const PlanResult& r) {
  total.status = r.status;
  total.plan = r.plan;
  total.cost = r.cost;
  total.atoms = r.atoms;
  total.actions = r.actions;
  total.optimal = r.optimal;
  total.phase = r.phase;
  total.landmarks = r.landmarks;
  if (total.first_plan_ms < 0) total.first_plan_ms = r.first_plan_ms;
  total.plans += r.plans;
}

// Calls `attempt(sub, kept)` on the problems restricted to growing object neighbourhoods
// ((fanout, depth) below), smallest first, skipping repeats, until it returns true (then true)
// or a neighbourhood holds every object (then false: the caller plans the full problem).
bool forEachReducedProblem(const Domain& domain, const Problem& problem,
                           const std::function<bool(const Problem&, std::size_t)>& attempt) {
  static constexpr std::pair<int, int> kSteps[] = {{1, 2}, {2, 3}, {4, 3}, {8, 4}};
  std::size_t last = 0;
  for (const auto& [fanout, depth] : kSteps) {
    const std::vector<char> keep = importantObjects(domain, problem, fanout, depth);
    const auto kept = static_cast<std::size_t>(std::count(keep.begin(), keep.end(), 1));
    if (kept >= problem.objects.size()) return false;
    if (kept == last) continue;
    last = kept;
    if (attempt(restrictProblem(domain, problem, keep), kept)) return true;
  }
  return false;
}

// True when `plan` (steps as the planner prints them) solves the full `problem`.
bool solvesFullProblem(const Domain& domain, const Problem& problem,
                       const std::vector<std::string>& plan) {
  std::string text;
  for (const auto& step : plan) text += step + "\n";
  return validatePlan(domain, problem, parsePlan(text)).valid;
}

PlanResult planProblemAnytime(const Domain& domain, const Problem& problem,
                              const PlannerOptions& options) {
  PlanResult total;
  AnytimeCall call;
  call.start = Clock::now();
  call.cpu = options.cpu_time;
  call.deadline = budgetNow(call.cpu) + options.time_limit_s;
  call.first_only = options.algorithm == SearchAlgorithm::LazyGbfs;
  call.portfolio = options.algorithm == SearchAlgorithm::Portfolio;
  if (options.object_reduction &&
      static_cast<int>(problem.objects.size()) >= options.reduction_min_objects) {
    const bool solved =
        forEachReducedProblem(domain, problem, [&](const Problem& sub, std::size_t kept) {
          AnytimeCall reduced = call;
          reduced.first_only = true;
          reduced.reduced = true;
          reduced.max_expansions = options.reduced_max_expansions;
          reduced.accept = [&](const std::vector<std::string>& plan) {
            return solvesFullProblem(domain, problem, plan);
          };
          PlanResult r = planAnytime(domain, sub, options, reduced);
          accumulate(total, r);
          ++total.reductions;
          if (r.status != SearchStatus::Solved) return false;
          adopt(total, r);
          total.objects = static_cast<int>(kept);
          if (!call.first_only && secondsLeft(call.deadline, call.cpu) > 0) {
            // improve on the same reduced problem (the full one may be far too large to ground)
            reduced.first_only = false;
            reduced.max_expansions = options.max_expansions;
            reduced.bound = r.cost;
            const PlanResult better = planAnytime(domain, sub, options, reduced);
            accumulate(total, better);
            if (better.status == SearchStatus::Solved) adopt(total, better);
          }
          return true;
        });
    if (solved) return total;
  }
  call.max_expansions = options.max_expansions;
  const PlanResult r = planAnytime(domain, problem, options, call);
  accumulate(total, r);
  adopt(total, r);
  total.objects = static_cast<int>(problem.objects.size());
  return total;
}

}  // namespace

PlanResult planProblem(const Domain& domain, const Problem& problem,
                       const PlannerOptions& options) {
  if (options.algorithm == SearchAlgorithm::LazyGbfs ||
      options.algorithm == SearchAlgorithm::Anytime ||
      options.algorithm == SearchAlgorithm::Portfolio) {
    return planProblemAnytime(domain, problem, options);
  }
  PlanResult total;
  total.groundings = 0;
  const bool astar = options.algorithm == SearchAlgorithm::AStar;
  if (!astar && options.object_reduction &&
      static_cast<int>(problem.objects.size()) >= options.reduction_min_objects) {
    const bool solved =
        forEachReducedProblem(domain, problem, [&](const Problem& sub, std::size_t kept) {
          const PlanResult r = planOnce(domain, sub, options, options.reduced_max_expansions);
          accumulate(total, r);
          ++total.reductions;
          if (r.status != SearchStatus::Solved || !solvesFullProblem(domain, problem, r.plan)) {
            return false;
          }
          total.status = r.status;
          total.plan = r.plan;
          total.cost = r.cost;
          total.atoms = r.atoms;
          total.actions = r.actions;
          total.objects = static_cast<int>(kept);
          total.plans = 1;
          total.phase = "eager-gbfs";
          total.first_plan_ms = total.ground_ms + total.search_ms;
          return true;
        });
    if (solved) return total;
  }
  PlanResult r = planOnce(domain, problem, options, options.max_expansions);
  accumulate(total, r);
  total.status = r.status;
  total.plan = std::move(r.plan);
  total.cost = r.cost;
  total.atoms = r.atoms;
  total.actions = r.actions;
  total.objects = static_cast<int>(problem.objects.size());
  total.optimal = astar && total.status == SearchStatus::Solved;
  total.plans = total.status == SearchStatus::Solved ? 1 : 0;
  total.phase = astar ? "astar" : "eager-gbfs";
  if (total.plans > 0) total.first_plan_ms = total.ground_ms + total.search_ms;
  return total;
}

}  // namespace mobimo::assist
