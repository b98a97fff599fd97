// JSON and text views of the planner's results (see pddl_report.hpp).
#include "mobimo/assist/pddl_report.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mobimo::assist {

nlohmann::json toJson(const PlanResult& r, SearchAlgorithm search) {
  return {{"solved", r.status == SearchStatus::Solved},
          {"status", toString(r.status)},
          {"plan", r.plan},
          {"cost", r.cost},
          {"length", r.plan.size()},
          {"optimal", r.optimal},
          {"first_plan_ms", r.first_plan_ms},
          {"plans", r.plans},
          {"phase", r.phase},
          {"expanded", r.expanded},
          {"search_ms", r.search_ms},
          {"ground_ms", r.ground_ms},
          {"atoms", r.atoms},
          {"actions", r.actions},
          {"landmarks", r.landmarks},
          {"objects", r.objects},
          {"reductions", r.reductions},
          {"search", toString(search)}};
}

std::string summaryLine(const PlanResult& r) {
  std::ostringstream out;
  out << (r.status == SearchStatus::Solved ? "solved" : toString(r.status)) << ": " << r.plan.size()
      << " steps, cost " << r.cost << (r.optimal ? " (optimal)" : "") << ", " << r.expanded
      << " expanded, ground " << r.ground_ms << " ms, search " << r.search_ms << " ms";
  return out.str();
}

std::string improvementLine(const PlanImprovement& p) {
  std::ostringstream out;
  out << "plan: cost " << p.cost << ", " << p.plan.size() << " steps at " << p.ms << " ms ("
      << p.phase << (p.optimal ? ", optimal" : "") << ")";
  return out.str();
}

nlohmann::json toJson(const ValidationResult& v, std::size_t steps) {
  nlohmann::json j = {{"valid", v.valid},
                      {"reason", v.reason},
                      {"cost", v.cost},
                      {"steps", steps},
                      {"steps_applied", v.steps_applied}};
  j["failed_step"] = v.failed_step ? nlohmann::json(*v.failed_step + 1) : nlohmann::json(nullptr);
  return j;
}

nlohmann::json groundSummary(const Domain& domain, const GroundTask& task) {
  nlohmann::json by_schema = nlohmann::json::object();
  for (const auto& action : task.actions) {
    if (action.schema < 0) continue;
    auto& slot = by_schema[domain.actions[static_cast<std::size_t>(action.schema)].name];
    slot = slot.is_null() ? 1 : slot.get<int>() + 1;
  }
  return {{"atoms", task.numAtoms()},
          {"actions_by_schema", by_schema},
          {"actions", task.numRealActions()},
          {"layers", task.stats.layers},
          {"goal_relaxed_reachable", task.stats.goal_relaxed_reachable},
          {"join_steps", task.stats.join_steps},
          {"axioms", task.axioms.size()},
          {"mutex_pairs", task.stats.mutex_pairs},
          {"mutex_pruned_actions", task.stats.mutex_pruned_actions},
          {"mutex_ms", task.stats.mutex_ms},
          {"ground_ms", task.stats.ms}};
}

nlohmann::json toJson(const BenchProblemResult& r) {
  nlohmann::json j = {{"domain", r.domain},
                      {"problem", r.problem},
                      {"parsed", r.parsed},
                      {"solved", r.solved},
                      {"valid", r.valid},
                      {"length", r.length},
                      {"cost", r.cost},
                      {"time_s", r.time_s},
                      {"optimal", r.optimal},
                      {"plans", r.plans},
                      {"first_length", r.first_length},
                      {"first_cost", r.first_cost},
                      {"first_time_s", r.first_time_s},
                      {"first_valid", r.first_valid},
                      {"parse_ms", r.parse_ms},
                      {"ground_ms", r.ground_ms},
                      {"atoms", r.atoms},
                      {"actions", r.actions}};
  if (!r.error.empty()) j["error"] = r.error;
  return j;
}

nlohmann::json toJson(const BenchResult& b, const BenchOptions& options) {
  nlohmann::json per = nlohmann::json::array();
  for (const auto& r : b.per_problem) per.push_back(toJson(r));
  return {{"problems", b.problems},
          {"parsed", b.parsed},
          {"solved", b.solved},
          {"valid", b.valid},
          {"time_s_median", b.time_s_median},
          {"first_time_s_median", b.first_time_s_median},
          {"time_limit_s", options.planner.time_limit_s},
          {"time_limit_clock", options.planner.cpu_time ? "cpu" : "wall"},
          {"search", toString(options.planner.algorithm)},
          {"per_problem", per}};
}

std::string progressLine(const BenchProblemResult& r) {
  std::ostringstream out;
  out << r.domain << "/" << r.problem << ": "
      << (!r.parsed  ? "not parsed: " + r.error
          : r.solved ? std::string(r.valid ? "valid" : "INVALID") + " plan, " +
                           std::to_string(r.length) + " steps, cost " + std::to_string(r.cost)
          : !r.error.empty() ? "error: " + r.error
                             : std::string("no plan"))
      << " (" << r.time_s << " s, first plan " << r.first_time_s << " s)";
  return out.str();
}

std::string summaryLine(const BenchResult& b) {
  std::ostringstream out;
  out << b.problems << " problems: " << b.parsed << " parsed, " << b.solved << " solved, "
      << b.valid << " valid; median " << b.time_s_median << " s (first plan "
      << b.first_time_s_median << " s)";
  return out.str();
}

void writePlanFile(const std::filesystem::path& file, const std::vector<std::string>& plan) {
  std::ofstream out(file, std::ios::binary);
  if (!out) throw std::invalid_argument("cannot write file '" + file.string() + "'");
  for (const auto& step : plan) out << step << "\n";
}

void writeBenchPlans(const std::filesystem::path& dir, const BenchProblemResult& r) {
  if (!r.solved) return;
  const std::filesystem::path base = dir / (r.domain + "__" + r.problem);
  writePlanFile(base.string() + ".plan", r.plan);
  writePlanFile(base.string() + ".first.plan", r.first_plan);
}

}  // namespace mobimo::assist
