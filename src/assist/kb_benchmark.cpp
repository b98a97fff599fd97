#include <mobimo/assist/kb_benchmark.hpp>

#include <sys/resource.h>
#include <time.h>
#include <unistd.h>
#include <mobimo/assist/domestic_generator.hpp>
#include <mobimo/assist/executor_service.hpp>
#include <mobimo/assist/kb_serve.hpp>
#include <mobimo/assist/kb_server.hpp>
#include <mobimo/assist/kb_websocket.hpp>
#include <mobimo/assist/knowledge_base.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <limits>
#include <random>
#include <stdexcept>
#include <thread>

namespace mobimo::assist {
namespace {

using Clock = std::chrono::steady_clock;

double ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

// Median and 95th percentile of `values` (sorted in place).
LatencySummary summarize(std::vector<double>& values) {
  std::sort(values.begin(), values.end());
  const auto at = [&](double q) {
    return values[std::min(values.size() - 1, static_cast<std::size_t>(q * values.size()))];
  };
  return {at(0.5), at(0.95), values.back()};
}

nlohmann::json toJson(const LatencySummary& s) {
  return {{"median_ms", s.median_ms}, {"p95_ms", s.p95_ms}, {"max_ms", s.max_ms}};
}

// Acknowledged write latency and the delay to a WebSocket subscriber, one synchronous setting.
KbWriteRun writeRun(const Domain& domain, const std::filesystem::path& dir, bool full, int writes) {
  const std::filesystem::path db = dir / (full ? "full.sqlite" : "normal.sqlite");
  std::filesystem::remove(db);
  KnowledgeBaseOptions o;
  o.synchronous_full = full;
  KnowledgeBase kb(domain, db, o);
  kb.add({"bench-table",
          "table",
          {{"in-room", {"bench-table", "kitchen"}}},
          nlohmann::json::object()});
  KbServerOptions so;
  so.token = "bench";
  so.port = 0;
  so.ws_port = 0;
  KbServer server(kb, so);
  server.start();
  WebSocketClient subscriber("127.0.0.1", server.wsPort(), "/changes");
  subscriber.receiveText(std::chrono::seconds(5));  // hello
  std::vector<double> write_ms;
  std::vector<double> notify_ms;
  const auto begin = Clock::now();
  for (int i = 0; i < writes; ++i) {
    KbPatch patch;
    patch.properties = {{"i", i}};
    const auto start = Clock::now();
    kb.patch("bench-table", patch);
    write_ms.push_back(ms(Clock::now() - start));
    if (!subscriber.receiveText(std::chrono::seconds(5)))
      throw std::runtime_error("kb bench: the subscriber missed change " + std::to_string(i));
    notify_ms.push_back(ms(Clock::now() - start));
  }
  const double total_s = ms(Clock::now() - begin) / 1000.0;
  KbWriteRun run;
  run.synchronous_full = full;
  run.writes = writes;
  run.writes_per_s = writes / total_s;
  run.write = summarize(write_ms);
  run.write_to_subscriber = summarize(notify_ms);
  subscriber.close();
  server.stop();
  return run;
}

// A vessel moving between two pieces of furniture on a generated problem of `objects` objects
// (synchronous=normal, so the commit's fsync does not hide the menu), with and without the goal
// menu applying each change inside the write.
KbMenuRun menuRun(const Domain& domain, const std::filesystem::path& dir, int objects, int writes) {
  DomesticGeneratorOptions g;
  g.objects = objects;
  const Problem problem = parseProblem(generateDomesticProblem(g), domain, "generated");
  KbMenuRun run;
  run.objects = objects;
  run.writes = writes;
  for (const bool menu : {false, true}) {
    const std::filesystem::path db = dir / ("menu-" + std::to_string(objects) + ".sqlite");
    std::filesystem::remove(db);
    KnowledgeBaseOptions o;
    o.synchronous_full = false;
    KnowledgeBase kb(domain, db, o);
    kb.importProblem(problem);
    std::vector<std::string> furniture;
    for (const KbObject& f : kb.query({"furniture", "", "", ""}))
      if (f.type != "flowerbed") furniture.push_back(f.name);
    std::string vessel;
    for (const KbObject& v : kb.query({"vessel", "position", "", ""})) {
      for (const KbFact& fact : v.facts)
        if (fact.predicate == "position" &&
            std::find(furniture.begin(), furniture.end(), fact.args.back()) != furniture.end())
          vessel = v.name;
      if (!vessel.empty()) break;
    }
    if (vessel.empty() || furniture.size() < 2)
      throw std::runtime_error("kb bench: no vessel on furniture in the generated problem");
    KbServerOptions so;
    so.token = "bench";
    so.ws_port = -1;
    so.menu = menu;
    const auto build_start = Clock::now();
    KbServer server(kb, so);
    const double build_ms = ms(Clock::now() - build_start);
    if (menu && server.menu() == nullptr)
      throw std::runtime_error("kb bench: no menu: " + server.menuError());
    std::vector<double> write_ms;
    std::vector<double> update_ms;
    for (int i = 0; i < writes; ++i) {
      KbPatch patch;
      patch.attributes.emplace_back("position", furniture[static_cast<std::size_t>(i % 2)]);
      const auto start = Clock::now();
      kb.patch(vessel, patch);
      write_ms.push_back(ms(Clock::now() - start));
      if (menu) update_ms.push_back(server.menu()->lastChangeMs());
    }
    if (menu) {
      run.build_ms = build_ms;
      run.write_with_menu = summarize(write_ms);
      run.menu_update = summarize(update_ms);
    } else {
      run.write_without_menu = summarize(write_ms);
    }
  }
  return run;
}

}  // namespace

KbBenchmark benchmarkKnowledgeBase(const Domain& domain, const KbBenchmarkOptions& options) {
  if (options.writes < 1) throw std::invalid_argument("--writes must be at least 1");
  const std::filesystem::path dir = options.scratch.empty()
                                        ? std::filesystem::temp_directory_path() /
                                              ("mobimo-kb-bench-" + std::to_string(::getpid()))
                                        : options.scratch;
  std::filesystem::create_directories(dir);
  KbBenchmark out;
  out.domain = domain.name;
  for (const bool full : {true, false})
    out.runs.push_back(writeRun(domain, dir, full, options.writes));
  for (const int objects : options.menu_objects)
    out.menu.push_back(menuRun(domain, dir, objects, options.writes));
  if (options.scratch.empty()) std::filesystem::remove_all(dir);
  return out;
}

nlohmann::json toJson(const KbBenchmark& b) {
  nlohmann::json runs = nlohmann::json::array();
  for (const KbWriteRun& r : b.runs)
    runs.push_back({{"synchronous", r.synchronous_full ? "full" : "normal"},
                    {"writes", r.writes},
                    {"writes_per_s", r.writes_per_s},
                    {"write", toJson(r.write)},
                    {"write_to_subscriber", toJson(r.write_to_subscriber)}});
  nlohmann::json out = {{"domain", b.domain}, {"runs", runs}};
  if (!b.menu.empty()) {
    nlohmann::json menu = nlohmann::json::array();
    for (const KbMenuRun& r : b.menu)
      menu.push_back({{"objects", r.objects},
                      {"writes", r.writes},
                      {"build_ms", r.build_ms},
                      {"write_with_menu", toJson(r.write_with_menu)},
                      {"write_without_menu", toJson(r.write_without_menu)},
                      {"menu_update", toJson(r.menu_update)}});
    out["menu"] = menu;
  }
  return out;
}

// Thread CPU time [s] of the calling thread.
static double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

static double processCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// `clients` WebSocket clients watch one hosted fetch-and-carry task on the lab (poses at 20 Hz,
// every action confirmed automatically; the cup is moved by someone else on the way, so the
// executor replans): events lost or out of order per client, the CPU the server side used
// (process CPU minus the clients' threads) as a share of one core, and the wall time from the
// change to the start of the replan.
namespace {
nlohmann::json benchmarkExecutorStreamIn(Domain domain, const std::filesystem::path& dir,
                                         int clients, double speed,
                                         const HostedExecutorOptions* skills);
}  // namespace

nlohmann::json benchmarkExecutorStream(Domain domain, const std::filesystem::path& dir, int clients,
                                       double speed, const HostedExecutorOptions* skills) {
  if (!dir.empty())
    return benchmarkExecutorStreamIn(std::move(domain), dir, clients, speed, skills);
  // a folder of its own under the system's temporary folder, removed afterwards
  const auto own = std::filesystem::temp_directory_path() /
                   ("mobimo-kb-executor-" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(own);
  struct Remove {
    std::filesystem::path path;
    ~Remove() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  } remove{own};
  return benchmarkExecutorStreamIn(std::move(domain), own, clients, speed, skills);
}

namespace {
nlohmann::json benchmarkExecutorStreamIn(Domain domain, const std::filesystem::path& dir,
                                         int clients, double speed,
                                         const HostedExecutorOptions* skills) {
  HostedExecutorOptions hosted = skills ? *skills : HostedExecutorOptions{};
  const bool robot = hosted.skills == "robot";
  if (!robot) hosted.file = "scenes/assist/lab.layout.json";
  if (robot && hosted.file.empty()) hosted.file = "worlds/lab.yaml";
  hosted.auto_confirm = true;
  hosted.real_time_factor = speed;
  const KbSeed seed = robot ? seedFromWorld(domain, hosted.file)
                            : KbSeed{loadProblem("scenes/assist/lab.pddl", domain), {}};
  const std::filesystem::path db = dir / "executor.sqlite";
  std::filesystem::remove(db);
  KnowledgeBaseOptions o;
  o.synchronous_full = true;
  KnowledgeBase kb(std::move(domain), db, o);
  importSeed(kb, seed);
  const ExecutorServiceOptions eo;
  const std::unique_ptr<ExecutorService> hosted_service = makeHostedExecutor(kb, hosted);
  ExecutorService& service = *hosted_service;
  KbServerOptions so;
  so.token = "bench";
  so.extensions.push_back(service.extension());
  KbServer server(kb, so);
  server.start();
  struct Watch {
    std::uint64_t last = 0;
    std::uint64_t received = 0;
    std::uint64_t gaps = 0;
    std::uint64_t poses = 0;
    double cpu_s = 0.0;
  };
  std::vector<Watch> watches(static_cast<std::size_t>(clients));
  std::vector<std::unique_ptr<WebSocketClient>> sockets;
  for (int c = 0; c < clients; ++c) {
    sockets.push_back(std::make_unique<WebSocketClient>("127.0.0.1", server.wsPort(), "/events"));
    const auto hello = nlohmann::json::parse(*sockets.back()->receiveText(std::chrono::seconds(5)));
    watches[static_cast<std::size_t>(c)].last = hello["seq"].get<std::uint64_t>();
  }
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> final_seq{0};
  std::vector<std::thread> readers;
  for (int c = 0; c < clients; ++c) {
    readers.emplace_back([&, c] {
      Watch& w = watches[static_cast<std::size_t>(c)];
      const double cpu0 = threadCpuSeconds();
      for (;;) {
        if (done && w.last >= final_seq) break;
        const auto text =
            sockets[static_cast<std::size_t>(c)]->receiveText(std::chrono::milliseconds(200));
        if (!text) {
          if (done) break;
          continue;
        }
        const auto e = nlohmann::json::parse(*text);
        const auto seq = e["seq"].get<std::uint64_t>();
        if (seq != w.last + 1) ++w.gaps;
        w.last = seq;
        ++w.received;
        if (e["type"] == "pose") ++w.poses;
      }
      w.cpu_s = threadCpuSeconds() - cpu0;
    });
  }
  const double cpu0 = processCpuSeconds();
  const auto start = std::chrono::steady_clock::now();
  service.postGoal({{"goal", robot ? "(= (position c1) table)" : "(= (position c1) lab-table)"}});
  // while the robot drives to the cup, someone puts it on the other shelf (an external write)
  std::this_thread::sleep_for(std::chrono::duration<double>(8.0 / speed));
  KbPatch moved;
  moved.attributes.emplace_back("position", "shelf-right");
  kb.patch("c1", moved);
  service.waitIdle(std::chrono::minutes(10));
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  final_seq = service.status()["seq"].get<std::uint64_t>();
  done = true;
  for (auto& t : readers) t.join();
  const double cpu_s = processCpuSeconds() - cpu0;
  double client_cpu_s = 0.0;
  std::uint64_t gaps = 0;
  std::uint64_t lost = 0;
  std::uint64_t min_poses = std::numeric_limits<std::uint64_t>::max();
  for (const Watch& w : watches) {
    client_cpu_s += w.cpu_s;
    gaps += w.gaps;
    lost += final_seq > w.last ? final_seq - w.last : 0;
    min_poses = std::min(min_poses, w.poses);
  }
  const auto report = service.lastReport();
  server.stop();
  return {{"clients", clients},
          {"skills", robot ? "robot" : "simulated"},
          {"real_time_factor", speed},
          {"pose_rate_hz", eo.pose_rate_hz},
          {"task", report ? toString(report->status) : "none"},
          {"wall_s", wall_s},
          {"events", final_seq.load()},
          {"events_lost", lost},
          {"out_of_order", gaps},
          {"pose_rate_hz_min_client", static_cast<double>(min_poses) / wall_s},
          {"server_cpu_percent_of_one_core", 100.0 * (cpu_s - client_cpu_s) / wall_s},
          {"replans", report ? report->replans : 0},
          {"replan_latency_ms",
           report ? nlohmann::json(report->replan_latency_ms) : nlohmann::json::array()},
          {"clients_cpu_percent_of_one_core", 100.0 * client_cpu_s / wall_s}};
}
}  // namespace

}  // namespace mobimo::assist
