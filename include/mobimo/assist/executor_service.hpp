#pragma once
// The plan executor hosted by the knowledge base server (`mobimo kb serve --executor LAYOUT`):
// one task at a time on its own thread, the simulated household as the robot, the user's
// confirmations over HTTP, and every executor event on the server's WebSocket.
//
//   POST /goal      {"goal": "(= (position c1) lab-table)"}   202, 409 while a task runs
//   POST /confirm   {"accept": true, "action": "(grasp ...)"}  200, 409 when nothing waits
//   POST /interrupt {}  brake now, hold          POST /resume {}  replan and go on
//   POST /pause     {}  hold before the next     POST /cancel {}  brake and end the task
//   GET  /executor  the state: task, waiting action, last report, pose, seq
//   ws://HOST:WS_PORT/events  {"op": "hello", "seq": N, ...}, then every event with "seq"
//                             N+1, N+2, ... (no gaps) and the robot pose at `pose_rate_hz`
//
// POST routes need the bearer token (the server checks it before anything changes); a body that
// is not a JSON object of the documented members gets 400 with the reason. A change to the
// knowledge base by anyone but the executor is what perception reported: the simulated world
// follows it, and the executor checks its plan against it (and replans when it broke).
#include <cstdint>
#include <memory>

#include <nlohmann/json.hpp>

#include "mobimo/assist/executor.hpp"
#include "mobimo/assist/kb_server.hpp"
#include "mobimo/assist/robot_skills.hpp"
#include "mobimo/assist/simulated_household.hpp"

namespace mobimo::assist {

struct ExecutorServiceOptions {
  ExecutorOptions executor;
  /// The simulated household; real_time_factor 1 by default so that a browser sees the robot
  /// move at its speed.
  HouseholdOptions household = [] {
    HouseholdOptions o;
    o.real_time_factor = 1.0;
    return o;
  }();
  double pose_rate_hz = 20.0;  ///< pose events per wall-clock second, also while idle
  bool auto_confirm = false;   ///< confirm every action without asking (demos)
};

class ExecutorService {
 public:
  /// The simulated world starts as the knowledge base's current state. `kb` must outlive the
  /// service; throws std::invalid_argument when the layout does not fit the state.
  ExecutorService(KnowledgeBase& kb, HouseholdLayout layout, ExecutorServiceOptions options = {});
  /// The robot's real skills instead (`kb serve --skills robot`): `robot` must start where the
  /// knowledge base says (both seeded from the same world file); its real_time_factor paces it.
  ExecutorService(KnowledgeBase& kb, std::unique_ptr<RobotSkills> robot,
                  ExecutorServiceOptions options = {});
  /// Cancels a running task and joins its thread.
  ~ExecutorService();
  ExecutorService(const ExecutorService&) = delete;
  ExecutorService& operator=(const ExecutorService&) = delete;

  /// What the server needs to host the service (KbServerOptions::extensions).
  KbServerExtension extension();

  /// The handlers behind the routes (also for in-process use); each returns {status, reply} and
  /// throws KbError 400 for a malformed body.
  std::pair<int, nlohmann::json> postGoal(const nlohmann::json& body);
  std::pair<int, nlohmann::json> postConfirm(const nlohmann::json& body);
  std::pair<int, nlohmann::json> postControl(const std::string& verb, const nlohmann::json& body);
  nlohmann::json status() const;

  /// Blocks until no task runs or `timeout` passed; true when idle.
  bool waitIdle(std::chrono::milliseconds timeout) const;
  /// The last finished task's report (none before the first).
  std::optional<ExecutionReport> lastReport() const;
  /// The simulated world (its facts are safe to read from any thread); throws std::logic_error
  /// when the service runs the robot skills.
  const SimulatedHousehold& household() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mobimo::assist
