#pragma once
// Shared by the executor tests: the lab world (domain, problem, layout) in a scratch knowledge
// base, a simulated household on it, scripted users and a skill wrapper that records calls.
#include <gtest/gtest.h>

#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "kb_test_support.hpp"
#include "mobimo/assist/executor.hpp"
#include "mobimo/assist/experiment.hpp"
#include "mobimo/assist/simulated_household.hpp"

namespace mobimo::assist::executor_test {

inline const std::filesystem::path kScenes =
    std::filesystem::path(MOBIMO_SOURCE_DIR) / "scenes/assist";

/// Every fact of the knowledge base.
inline std::set<KbFact> kbFacts(const KnowledgeBase& kb) {
  std::set<KbFact> facts;
  for (const KbObject& o : kb.query({})) facts.insert(o.facts.begin(), o.facts.end());
  return facts;
}

/// Every fact of the simulated world.
inline std::set<KbFact> worldFacts(const WorldObserver& world) {
  const auto facts = world.observedFacts();
  return {facts.begin(), facts.end()};
}

/// Household options without faults or jitter.
inline HouseholdOptions exactHousehold() {
  HouseholdOptions o;
  for (auto& [name, model] : o.actions) {
    model.failure_rate = 0.0;
    model.jitter = 0.0;
  }
  return o;
}

/// A knowledge base on `problem_file` (scenes/assist), the household on its state, in `dir`.
struct Lab {
  Lab(const std::filesystem::path& dir, const std::string& problem_file = "lab.pddl",
      const std::string& layout_file = "lab.layout.json",
      HouseholdOptions options = exactHousehold()) {
    Domain domain = loadDomain(kScenes / "domestic.pddl");
    problem = loadProblem(kScenes / problem_file, domain);
    KnowledgeBaseOptions kb_options;
    kb_options.synchronous_full = false;
    kb = std::make_unique<KnowledgeBase>(std::move(domain), dir / "kb.sqlite", kb_options);
    kb->importProblem(problem);
    household = std::make_unique<SimulatedHousehold>(kb->domain(), kb->toProblem("world"),
                                                     loadHouseholdLayout(kScenes / layout_file),
                                                     std::move(options));
  }
  Problem problem;
  std::unique_ptr<KnowledgeBase> kb;
  std::unique_ptr<SimulatedHousehold> household;
};

/// Records every skill call and what the executor asked the user; the audit of "no action
/// without its confirmation".
class RecordingSkills final : public ActionSkills {
 public:
  explicit RecordingSkills(ActionSkills& inner) : inner_(inner) {}
  world::SkillResult execute(const PlanAction& a, const world::SkillHooks& hooks) override {
    calls.push_back(a);
    if (fail_next > 0) {
      --fail_next;
      world::SkillResult r;
      r.status = world::SkillStatus::kFailed;
      r.reason = "scripted failure";
      return r;
    }
    return inner_.execute(a, hooks);
  }
  std::vector<KbFact> robotFacts() const override { return inner_.robotFacts(); }
  double now() const override { return inner_.now(); }
  std::vector<PlanAction> calls;
  int fail_next = 0;  ///< the next this many calls fail without touching the world

 private:
  ActionSkills& inner_;
};

/// A user who answers from a script: accepts unless `refuse_at` (0-based question) is reached.
class ScriptedUser final : public ExecutorUser {
 public:
  explicit ScriptedUser(int refuse_at = -1) : refuse_at_(refuse_at) {}
  bool confirm(const PlanAction& a, const std::string&) override {
    asked.push_back(a);
    return static_cast<int>(asked.size()) - 1 != refuse_at_;
  }
  void tell(const std::string& message) override { told.push_back(message); }
  std::vector<PlanAction> asked;
  std::vector<std::string> told;

 private:
  int refuse_at_;
};

}  // namespace mobimo::assist::executor_test
