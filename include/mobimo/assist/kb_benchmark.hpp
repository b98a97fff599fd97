#pragma once
// The knowledge base benchmark (`mobimo kb bench`): acknowledged write latency (SQLite commit
// included) with synchronous=full and normal, the delay until a WebSocket subscriber of
// /changes has the change, and optionally a vessel moving between two pieces of furniture on
// generated domestic problems with and without the goal menu updating inside the write.
// Temporary databases only (removed at the end).
#include <mobimo/assist/pddl.hpp>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace mobimo::assist {

struct HostedExecutorOptions;  // kb_serve.hpp

struct KbBenchmarkOptions {
  int writes = 200;               ///< writes per setting, >= 1
  std::vector<int> menu_objects;  ///< generated problem sizes of the goal-menu runs (none: off)
  std::filesystem::path scratch;  ///< folder for the databases ("": a fresh one under /tmp)
};

/// Median, 95th percentile and maximum of a set of latencies [ms].
struct LatencySummary {
  double median_ms = 0.0, p95_ms = 0.0, max_ms = 0.0;
};

/// Writes to a server with a WebSocket subscriber, one synchronous setting.
struct KbWriteRun {
  bool synchronous_full = true;
  int writes = 0;
  double writes_per_s = 0.0;
  LatencySummary write;                ///< kb.patch() until it returns (commit included)
  LatencySummary write_to_subscriber;  ///< until the subscriber has the change
};

/// A vessel moving between two pieces of furniture (synchronous=normal).
struct KbMenuRun {
  int objects = 0;
  int writes = 0;
  double build_ms = 0.0;  ///< building the server with the goal menu
  LatencySummary write_with_menu, write_without_menu;
  LatencySummary menu_update;  ///< the menu's own share of a write
};

struct KbBenchmark {
  std::string domain;  ///< the PDDL domain's name
  std::vector<KbWriteRun> runs;
  std::vector<KbMenuRun> menu;
};

/// Runs the benchmark on `domain`; throws std::invalid_argument when writes < 1 and
/// std::runtime_error when a run cannot be set up or the subscriber misses a change.
KbBenchmark benchmarkKnowledgeBase(const Domain& domain, const KbBenchmarkOptions& options = {});

/// {domain, runs:[{synchronous, writes, writes_per_s, write:{median_ms, p95_ms, max_ms},
/// write_to_subscriber}], menu:[{objects, writes, build_ms, write_with_menu,
/// write_without_menu, menu_update}]} (menu only when there are menu runs).
nlohmann::json toJson(const KbBenchmark& benchmark);

/// `clients` WebSocket clients watch one hosted fetch-and-carry task on the lab world
/// (scenes/assist/lab.pddl and lab.layout.json, read relative to the working directory; poses at
/// 20 Hz, every action confirmed automatically, the cup moved by someone else on the way so that
/// the executor replans) at `speed` simulated seconds per second: {clients, events,
/// events_lost, out_of_order, pose_rate_hz_min_client, server_cpu_percent_of_one_core, replans,
/// replan_latency_ms, ...}. Databases go to `dir` (empty: a temporary folder of its own).
/// With `skills` of skills "robot" the task runs on the robot skills in its file (default
/// worlds/lab.yaml; road-map in its map_dir), the knowledge base seeded from that world.
nlohmann::json benchmarkExecutorStream(Domain domain, const std::filesystem::path& dir, int clients,
                                       double speed, const HostedExecutorOptions* skills = nullptr);

}  // namespace mobimo::assist
