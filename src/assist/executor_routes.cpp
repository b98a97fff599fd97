// The executor hosted by the knowledge base server: routes, the user's confirmations over HTTP,
// the event stream with sequence numbers, and the pose publisher.
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "mobimo/assist/executor_service.hpp"

namespace mobimo::assist {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

KbError badRequest(const std::string& message) {
  return KbError(KbError::Kind::BadRequest, message);
}

// The body must be an object with only `allowed` members.
void checkMembers(const json& body, std::initializer_list<const char*> allowed,
                  const std::string& expected) {
  if (!body.is_object()) throw badRequest("expected a JSON object " + expected);
  for (const auto& [key, value] : body.items()) {
    bool known = false;
    for (const char* a : allowed) known = known || key == a;
    if (!known) throw badRequest("unknown member '" + key + "' (expected " + expected + ")");
  }
}

// Confirmations come over HTTP: confirm() waits until POST /confirm answers (or the task is
// cancelled).
class HttpUser final : public ExecutorUser {
 public:
  explicit HttpUser(bool auto_confirm) : auto_confirm_(auto_confirm) {}

  bool confirm(const PlanAction& action, const std::string&) override {
    if (auto_confirm_) return true;
    std::unique_lock lock(mutex_);
    waiting_ = action;
    answer_.reset();
    changed_.wait(lock, [&] { return answer_.has_value() || aborted_; });
    const bool accepted = answer_.value_or(false) && !aborted_;
    waiting_.reset();
    answer_.reset();
    return accepted;
  }
  void tell(const std::string& message) override {
    std::lock_guard lock(mutex_);
    told_ = message;
  }

  /// 200 when an action was waiting (and `action`, if given, is that one), else 409.
  std::pair<int, json> answer(bool accept, const std::optional<std::string>& action) {
    std::lock_guard lock(mutex_);
    if (!waiting_ || answer_) {
      return {409, {{"error", "no action is waiting for confirmation"}, {"status", 409}}};
    }
    if (action && *action != waiting_->text()) {
      return {409,
              {{"error",
                "the action waiting for confirmation is " + waiting_->text() + ", not " + *action},
               {"status", 409}}};
    }
    answer_ = accept;
    const std::string text = waiting_->text();
    changed_.notify_all();
    return {200, {{"action", text}, {"accepted", accept}}};
  }
  std::optional<std::string> waiting() const {
    std::lock_guard lock(mutex_);
    if (!waiting_ || answer_) return std::nullopt;
    return waiting_->text();
  }
  void abort() {
    std::lock_guard lock(mutex_);
    aborted_ = true;
    changed_.notify_all();
  }
  void reset() {
    std::lock_guard lock(mutex_);
    aborted_ = false;
    told_.clear();
  }

 private:
  const bool auto_confirm_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<PlanAction> waiting_;
  std::optional<bool> answer_;
  bool aborted_ = false;
  std::string told_;
};

}  // namespace

struct ExecutorService::Impl {
  KnowledgeBase& kb;
  ExecutorServiceOptions options;
  std::unique_ptr<SimulatedHousehold> household;  // one of the two
  std::unique_ptr<RobotSkills> robot;
  HttpUser user;
  std::unique_ptr<Executor> executor;

  // the event stream: sequence numbers and the broadcast in one order
  mutable std::mutex events_mutex;
  std::uint64_t seq = 0;
  std::function<void(const std::string&)> broadcast;
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();
  double pose_time_s = 0.0;

  // the task
  mutable std::mutex task_mutex;
  mutable std::condition_variable task_changed;
  std::thread task;
  std::thread::id task_thread;
  bool running = false;
  std::string goal;
  std::optional<ExecutionReport> last_report;
  std::string last_error;

  // the pose publisher
  std::thread publisher;
  bool stopping = false;  // under task_mutex

  Impl(KnowledgeBase& knowledge_base, HouseholdLayout layout, ExecutorServiceOptions o)
      : kb(knowledge_base), options(std::move(o)), user(options.auto_confirm) {
    household = std::make_unique<SimulatedHousehold>(kb.domain(), kb.toProblem("world"),
                                                     std::move(layout), options.household);
    pose = household->basePose();
    start(*household, *household);
  }

  Impl(KnowledgeBase& knowledge_base, std::unique_ptr<RobotSkills> skills, ExecutorServiceOptions o)
      : kb(knowledge_base),
        options(std::move(o)),
        robot(std::move(skills)),
        user(options.auto_confirm) {
    if (!robot) throw std::invalid_argument("ExecutorService: no robot skills");
    pose = robot->state().base_pose;
    start(*robot, *robot);
  }

  void start(ActionSkills& skills, const WorldObserver& observer) {
    executor = std::make_unique<Executor>(kb, skills, user, options.executor);
    executor->setObserver(&observer);
    executor->setEventSink([this](const ExecutorEvent& e) { onEvent(e); });
    if (options.pose_rate_hz > 0.0) publisher = std::thread([this] { publishPoses(); });
  }

  ~Impl() {
    {
      std::lock_guard lock(task_mutex);
      stopping = true;
    }
    task_changed.notify_all();
    if (publisher.joinable()) publisher.join();
    executor->cancel();
    user.abort();
    if (task.joinable()) task.join();
  }

  // Caller holds events_mutex.
  void send(json j) {
    j["seq"] = ++seq;
    if (broadcast) broadcast(j.dump());
  }

  void onEvent(const ExecutorEvent& e) {
    std::lock_guard lock(events_mutex);
    if (e.kind == ExecutorEvent::Kind::kPose) {
      pose = e.pose;
      pose_time_s = e.sim_time_s;
      return;  // published at the pose rate
    }
    send(toJson(e));
  }

  void publishPoses() {
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(1.0 / options.pose_rate_hz));
    auto next = Clock::now() + period;
    std::unique_lock lock(task_mutex);
    while (!stopping) {
      task_changed.wait_until(lock, next, [&] { return stopping; });
      if (stopping) break;
      next += period;
      const bool moving = running;
      lock.unlock();
      {
        std::lock_guard events(events_mutex);
        send({{"type", "pose"},
              {"pose", {pose.x(), pose.y(), pose.z()}},
              {"t_sim", pose_time_s},
              {"task", moving}});
      }
      lock.lock();
    }
  }

  void onChange(const KbChange& c) {
    {
      std::lock_guard lock(task_mutex);
      if (running && std::this_thread::get_id() == task_thread) return;  // the executor's own
    }
    // someone else: what perception reported happens in the simulated world too
    if (household) household->applyFacts(c.added, c.removed);
    if (robot) robot->applyFacts(c.added, c.removed);
    executor->notifyChange(c);
  }
};

ExecutorService::ExecutorService(KnowledgeBase& kb, HouseholdLayout layout,
                                 ExecutorServiceOptions options)
    : impl_(std::make_unique<Impl>(kb, std::move(layout), std::move(options))) {}

ExecutorService::ExecutorService(KnowledgeBase& kb, std::unique_ptr<RobotSkills> robot,
                                 ExecutorServiceOptions options)
    : impl_(std::make_unique<Impl>(kb, std::move(robot), std::move(options))) {}

ExecutorService::~ExecutorService() = default;

const SimulatedHousehold& ExecutorService::household() const {
  if (!impl_->household) throw std::logic_error("the executor service runs the robot skills");
  return *impl_->household;
}

std::pair<int, json> ExecutorService::postGoal(const json& body) {
  checkMembers(body, {"goal"}, "{\"goal\": \"PDDL goal formula\"}");
  if (!body.contains("goal") || !body["goal"].is_string()) {
    throw badRequest(
        "expected {\"goal\": \"PDDL goal formula\"}, e.g. "
        "{\"goal\": \"(= (position c1) lab-table)\"}");
  }
  const std::string goal = body["goal"].get<std::string>();
  try {
    impl_->kb.toProblem("goal-check", goal);
  } catch (const PddlError& e) {
    throw badRequest("bad goal: " + e.message());
  }
  Impl& s = *impl_;
  std::unique_lock lock(s.task_mutex);
  if (s.running) {
    return {
        409,
        {{"error", "a task is running (goal " + s.goal + "); cancel it first"}, {"status", 409}}};
  }
  if (s.task.joinable()) {
    lock.unlock();
    s.task.join();
    lock.lock();
  }
  s.running = true;
  s.goal = goal;
  s.last_error.clear();
  s.user.reset();
  s.task = std::thread([&s, goal] {
    {
      std::lock_guard l(s.task_mutex);
      s.task_thread = std::this_thread::get_id();
    }
    std::optional<ExecutionReport> report;
    std::string error;
    try {
      report = s.executor->run(goal);
    } catch (const std::exception& e) {
      error = e.what();
      std::lock_guard events(s.events_mutex);
      s.send({{"type", "finished"}, {"status", "error"}, {"reason", error}});
    }
    std::lock_guard l(s.task_mutex);
    s.running = false;
    if (report) s.last_report = std::move(report);
    s.last_error = error;
    s.task_changed.notify_all();
  });
  std::uint64_t seq = 0;
  {
    std::lock_guard events(s.events_mutex);
    seq = s.seq;
  }
  return {202, {{"accepted", true}, {"goal", goal}, {"seq", seq}}};
}

std::pair<int, json> ExecutorService::postConfirm(const json& body) {
  checkMembers(body, {"accept", "action"}, "{\"accept\": true|false, \"action\": \"(...)\"}");
  bool accept = true;
  if (body.contains("accept")) {
    if (!body["accept"].is_boolean()) throw badRequest("'accept' must be true or false");
    accept = body["accept"].get<bool>();
  }
  std::optional<std::string> action;
  if (body.contains("action")) {
    if (!body["action"].is_string()) throw badRequest("'action' must be a string");
    action = parsePlanAction(body["action"].get<std::string>()).text();
  }
  return impl_->user.answer(accept, action);
}

std::pair<int, json> ExecutorService::postControl(const std::string& verb, const json& body) {
  checkMembers(body, {}, "{}");
  Impl& s = *impl_;
  {
    std::lock_guard lock(s.task_mutex);
    if (!s.running) return {409, {{"error", "no task is running"}, {"status", 409}}};
  }
  if (verb == "interrupt") {
    s.executor->interrupt();
  } else if (verb == "pause") {
    s.executor->pause();
  } else if (verb == "resume") {
    s.executor->resume();
  } else if (verb == "cancel") {
    s.executor->cancel();
    s.user.abort();
  } else {
    throw badRequest("unknown control '" + verb + "'");
  }
  return {200, {{verb, true}}};
}

json ExecutorService::status() const {
  const Impl& s = *impl_;
  json j;
  {
    std::lock_guard lock(s.task_mutex);
    j["running"] = s.running;
    j["goal"] = s.goal;
    j["last_report"] = s.last_report ? toJson(*s.last_report) : json(nullptr);
    if (!s.last_error.empty()) j["last_error"] = s.last_error;
  }
  const auto waiting = s.user.waiting();
  j["waiting_for_confirmation"] = waiting ? json(*waiting) : json(nullptr);
  j["paused"] = s.executor->paused();
  std::lock_guard events(s.events_mutex);
  j["seq"] = s.seq;
  j["pose"] = {s.pose.x(), s.pose.y(), s.pose.z()};
  j["t_sim"] = s.pose_time_s;
  return j;
}

bool ExecutorService::waitIdle(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(impl_->task_mutex);
  return impl_->task_changed.wait_for(lock, timeout, [&] { return !impl_->running; });
}

std::optional<ExecutionReport> ExecutorService::lastReport() const {
  std::lock_guard lock(impl_->task_mutex);
  return impl_->last_report;
}

KbServerExtension ExecutorService::extension() {
  KbServerExtension e;
  Impl* s = impl_.get();
  e.routes.push_back({"POST", "/goal", [this](const json& b) { return postGoal(b); }});
  e.routes.push_back({"POST", "/confirm", [this](const json& b) { return postConfirm(b); }});
  for (const char* verb : {"interrupt", "pause", "resume", "cancel"}) {
    e.routes.push_back({"POST", std::string("/") + verb,
                        [this, verb](const json& b) { return postControl(verb, b); }});
  }
  e.routes.push_back({"GET", "/executor", [this](const json&) {
                        return std::pair<int, json>{200, status()};
                      }});
  e.ws_path = "/events";
  e.on_ws_open = [s](const std::function<void(const std::string&)>& send,
                     const std::function<void()>& subscribe) {
    std::lock_guard lock(s->events_mutex);
    send(json{{"op", "hello"}, {"seq", s->seq}, {"pose_rate_hz", s->options.pose_rate_hz}}.dump());
    subscribe();
  };
  e.attach_broadcast = [s](std::function<void(const std::string&)> broadcast) {
    std::lock_guard lock(s->events_mutex);
    s->broadcast = std::move(broadcast);
  };
  e.on_change = [s](const KbChange& c) { s->onChange(c); };
  return e;
}

}  // namespace mobimo::assist
