// `mobimo kb ...`: the knowledge base server (serve) and an offline export of its database.
#ifdef MOBIMO_HAS_ASSIST

#include <pthread.h>
#include <signal.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <limits>
#include <thread>

#include <algorithm>
#include <chrono>
#include <vector>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "cli.hpp"
#include "mobimo/assist/domestic_generator.hpp"
#include "mobimo/assist/executor_service.hpp"
#include "mobimo/assist/kb_server.hpp"
#include "mobimo/assist/kb_websocket.hpp"
#include "mobimo/assist/knowledge_base.hpp"
#include "mobimo/assist/pddl.hpp"

namespace mobimo::cli {

namespace {

namespace assist = mobimo::assist;

std::string readText(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError("cannot open file '" + path + "'");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

struct KbArgs {
  std::string db;
  std::string domain = "scenes/assist/domestic.pddl";
  std::string problem;
  int port = 8710;
  int ws_port = -2;  // -2: port + 1
  std::string bind = "127.0.0.1";
  std::string token;
  std::string token_file;
  std::string synchronous = "full";
  std::string goal = "(and)";
  std::string out;
  bool json = false;
  bool menu = true;
  std::vector<int> menu_objects;  // bench: generated problem sizes for the goal-menu runs
  std::string executor_layout;    // serve: host the executor on this layout
  int executor_clients = 0;       // bench: WebSocket clients watching a hosted task
  bool auto_confirm = false;
  double real_time_factor = 1.0;
};

std::string loadToken(const KbArgs& args) {
  if (!args.token.empty()) return args.token;
  if (args.token_file.empty()) {
    throw InputError("writes need a token: give --token TOKEN or --token-file FILE");
  }
  std::string text = readText(args.token_file);
  const std::size_t end = text.find_first_of("\r\n");
  text = text.substr(0, end);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.pop_back();
  if (text.empty()) throw InputError(args.token_file + ":1: the token file is empty");
  return text;
}

// Blocks SIGINT/SIGTERM for this thread and the threads it starts (sigwait takes them);
// restores the previous mask when it goes out of scope.
class BlockedStopSignals {
 public:
  BlockedStopSignals() {
    sigemptyset(&signals_);
    sigaddset(&signals_, SIGINT);
    sigaddset(&signals_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals_, &previous_);
  }
  ~BlockedStopSignals() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }
  BlockedStopSignals(const BlockedStopSignals&) = delete;
  BlockedStopSignals& operator=(const BlockedStopSignals&) = delete;
  /// Waits for one of them; returns its number.
  int wait() const {
    int received = 0;
    sigwait(&signals_, &received);
    return received;
  }

 private:
  sigset_t signals_;
  sigset_t previous_;
};

assist::KnowledgeBaseOptions kbOptions(const KbArgs& args) {
  if (args.synchronous != "full" && args.synchronous != "normal") {
    throw InputError("--synchronous must be full or normal, got '" + args.synchronous + "'");
  }
  assist::KnowledgeBaseOptions o;
  o.synchronous_full = args.synchronous == "full";
  return o;
}

void runServe(const KbArgs& args, Context& context) {
  const std::string token = loadToken(args);
  const std::string domain_text = readText(args.domain);
  assist::Domain domain =
      assist::parseDomain(domain_text, std::filesystem::path(args.domain).filename());
  std::optional<assist::Problem> problem;
  if (!args.problem.empty()) problem = assist::loadProblem(args.problem, domain);

  // block the stop signals before any thread exists so that every server thread inherits it
  const BlockedStopSignals stop_signals;
  assist::KnowledgeBase kb(std::move(domain), args.db, kbOptions(args));
  if (problem && kb.revision() == 0) kb.importProblem(*problem);

  assist::KbServerOptions options;
  options.bind_address = args.bind;
  options.port = args.port;
  options.ws_port = args.ws_port == -2 ? (args.port == 0 ? 0 : args.port + 1) : args.ws_port;
  options.token = token;
  options.domain_text = domain_text;
  options.menu = args.menu;
  // the executor (issue 15) is built before the server, which calls into it until destroyed
  std::unique_ptr<assist::ExecutorService> executor;
  if (!args.executor_layout.empty()) {
    if (!(args.real_time_factor > 0.0))
      throw InputError("--real-time-factor must be positive, got " +
                       std::to_string(args.real_time_factor));
    assist::ExecutorServiceOptions eo;
    eo.auto_confirm = args.auto_confirm;
    eo.household.real_time_factor = args.real_time_factor;
    try {
      executor = std::make_unique<assist::ExecutorService>(
          kb, assist::loadHouseholdLayout(args.executor_layout), eo);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string(e.what()));
    }
    options.extensions.push_back(executor->extension());
  }
  assist::KbServer server(kb, options);
  server.start();
  if (args.menu && server.menu() == nullptr) {
    std::cerr << "mobimo kb: serving without the goal menu: " << server.menuError() << std::endl;
  }
  const nlohmann::json ready = {{"db", args.db},
                                {"domain", kb.domain().name},
                                {"bind", args.bind},
                                {"port", server.port()},
                                {"ws_port", server.wsPort()},
                                {"revision", kb.revision()},
                                {"objects", kb.objectCount()},
                                {"menu", server.menu() != nullptr},
                                {"executor", executor != nullptr}};
  if (args.json) {
    printJson(ready);  // once ready, so a parent process can read the ports
  }
  std::cerr << "mobimo kb: serving " << args.db << " (domain " << kb.domain().name << ", revision "
            << kb.revision() << ", " << kb.objectCount() << " objects) on http://" << args.bind
            << ":" << server.port();
  if (server.wsPort() >= 0)
    std::cerr << " and ws://" << args.bind << ":" << server.wsPort() << "/changes";
  if (executor) {
    std::cerr << "; executor: POST /goal, /confirm, /interrupt, /resume, /pause, /cancel, GET "
                 "/executor, ws /events";
  }
  std::cerr << "; SIGINT or SIGTERM stops" << std::endl;

  const int received = stop_signals.wait();
  std::cerr << "mobimo kb: " << (received == SIGINT ? "SIGINT" : "SIGTERM")
            << ", stopping at revision " << kb.revision() << std::endl;
  server.stop();
  context.exit_code = 0;
}

// Median and 95th percentile of `values` (sorted in place).
nlohmann::json summary(std::vector<double>& values) {
  std::sort(values.begin(), values.end());
  const auto at = [&](double q) {
    return values[std::min(values.size() - 1, static_cast<std::size_t>(q * values.size()))];
  };
  return {{"median_ms", at(0.5)}, {"p95_ms", at(0.95)}, {"max_ms", values.back()}};
}

// A vessel moving between two pieces of furniture on a generated problem of `objects` objects
// (synchronous=normal, so the commit's fsync does not hide the menu), with and without the goal
// menu applying each change inside the write.
nlohmann::json benchMenu(const assist::Domain& domain, const std::filesystem::path& dir,
                         int objects, int writes) {
  assist::DomesticGeneratorOptions g;
  g.objects = objects;
  const assist::Problem problem =
      assist::parseProblem(assist::generateDomesticProblem(g), domain, "generated");
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::duration d) {
    return std::chrono::duration<double, std::milli>(d).count();
  };
  nlohmann::json run = {{"objects", objects}, {"writes", writes}};
  for (const bool menu : {false, true}) {
    const std::filesystem::path db = dir / ("menu-" + std::to_string(objects) + ".sqlite");
    std::filesystem::remove(db);
    assist::KnowledgeBaseOptions o;
    o.synchronous_full = false;
    assist::KnowledgeBase kb(domain, db, o);
    kb.importProblem(problem);
    std::vector<std::string> furniture;
    for (const assist::KbObject& f : kb.query({"furniture", "", "", ""})) {
      if (f.type != "flowerbed") furniture.push_back(f.name);
    }
    std::string vessel;
    for (const assist::KbObject& v : kb.query({"vessel", "position", "", ""})) {
      for (const assist::KbFact& fact : v.facts) {
        if (fact.predicate == "position" &&
            std::find(furniture.begin(), furniture.end(), fact.args.back()) != furniture.end())
          vessel = v.name;
      }
      if (!vessel.empty()) break;
    }
    if (vessel.empty() || furniture.size() < 2)
      throw std::runtime_error("kb bench: no vessel on furniture in the generated problem");
    assist::KbServerOptions so;
    so.token = "bench";
    so.ws_port = -1;
    so.menu = menu;
    const auto build_start = Clock::now();
    assist::KbServer server(kb, so);
    const double build_ms = ms(Clock::now() - build_start);
    if (menu && server.menu() == nullptr)
      throw std::runtime_error("kb bench: no menu: " + server.menuError());
    std::vector<double> write_ms;
    std::vector<double> update_ms;
    for (int i = 0; i < writes; ++i) {
      assist::KbPatch patch;
      patch.attributes.emplace_back("position", furniture[static_cast<std::size_t>(i % 2)]);
      const auto start = Clock::now();
      kb.patch(vessel, patch);
      write_ms.push_back(ms(Clock::now() - start));
      if (menu) update_ms.push_back(server.menu()->lastChangeMs());
    }
    if (menu) {
      run["build_ms"] = build_ms;
      run["write_with_menu"] = summary(write_ms);
      run["menu_update"] = summary(update_ms);
    } else {
      run["write_without_menu"] = summary(write_ms);
    }
  }
  return run;
}

// Thread CPU time [s] of the calling thread.
double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double processCpuSeconds() {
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
nlohmann::json benchExecutorStream(const KbArgs& args, const std::filesystem::path& dir,
                                   int clients, double speed) {
  assist::Domain domain = assist::loadDomain(args.domain);
  const assist::Problem problem = assist::loadProblem("scenes/assist/lab.pddl", domain);
  const std::filesystem::path db = dir / "executor.sqlite";
  std::filesystem::remove(db);
  assist::KnowledgeBaseOptions o;
  o.synchronous_full = true;
  assist::KnowledgeBase kb(std::move(domain), db, o);
  kb.importProblem(problem);
  assist::ExecutorServiceOptions eo;
  eo.auto_confirm = true;
  eo.household.real_time_factor = speed;
  assist::ExecutorService service(kb, assist::loadHouseholdLayout("scenes/assist/lab.layout.json"),
                                  eo);
  assist::KbServerOptions so;
  so.token = "bench";
  so.extensions.push_back(service.extension());
  assist::KbServer server(kb, so);
  server.start();
  struct Watch {
    std::uint64_t last = 0;
    std::uint64_t received = 0;
    std::uint64_t gaps = 0;
    std::uint64_t poses = 0;
    double cpu_s = 0.0;
  };
  std::vector<Watch> watches(static_cast<std::size_t>(clients));
  std::vector<std::unique_ptr<assist::WebSocketClient>> sockets;
  for (int c = 0; c < clients; ++c) {
    sockets.push_back(
        std::make_unique<assist::WebSocketClient>("127.0.0.1", server.wsPort(), "/events"));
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
  service.postGoal({{"goal", "(= (position c1) lab-table)"}});
  // while the robot drives to the cup, someone puts it on the other shelf (an external write)
  std::this_thread::sleep_for(std::chrono::duration<double>(8.0 / speed));
  assist::KbPatch moved;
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
          {"real_time_factor", speed},
          {"pose_rate_hz", eo.pose_rate_hz},
          {"task", report ? assist::toString(report->status) : "none"},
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

// Acknowledged write latency of the knowledge base (commit included) for both synchronous
// settings, and the delay until a WebSocket subscriber has the change.
void runBench(const KbArgs& args, int writes) {
  if (writes < 1) throw InputError("--writes must be at least 1");
  const assist::Domain domain = assist::loadDomain(args.domain);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("mobimo-kb-bench-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  nlohmann::json runs = nlohmann::json::array();
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::duration d) {
    return std::chrono::duration<double, std::milli>(d).count();
  };
  for (const bool full : {true, false}) {
    const std::filesystem::path db = dir / (full ? "full.sqlite" : "normal.sqlite");
    std::filesystem::remove(db);
    assist::KnowledgeBaseOptions o;
    o.synchronous_full = full;
    assist::KnowledgeBase kb(domain, db, o);
    kb.add({"bench-table",
            "table",
            {{"in-room", {"bench-table", "kitchen"}}},
            nlohmann::json::object()});
    assist::KbServerOptions so;
    so.token = "bench";
    so.port = 0;
    so.ws_port = 0;
    assist::KbServer server(kb, so);
    server.start();
    assist::WebSocketClient subscriber("127.0.0.1", server.wsPort(), "/changes");
    subscriber.receiveText(std::chrono::seconds(5));  // hello
    std::vector<double> write_ms;
    std::vector<double> notify_ms;
    const auto begin = Clock::now();
    for (int i = 0; i < writes; ++i) {
      assist::KbPatch patch;
      patch.properties = {{"i", i}};
      const auto start = Clock::now();
      kb.patch("bench-table", patch);
      write_ms.push_back(ms(Clock::now() - start));
      if (!subscriber.receiveText(std::chrono::seconds(5))) {
        throw std::runtime_error("kb bench: the subscriber missed change " + std::to_string(i));
      }
      notify_ms.push_back(ms(Clock::now() - start));
    }
    const double total_s = ms(Clock::now() - begin) / 1000.0;
    runs.push_back({{"synchronous", full ? "full" : "normal"},
                    {"writes", writes},
                    {"writes_per_s", writes / total_s},
                    {"write", summary(write_ms)},
                    {"write_to_subscriber", summary(notify_ms)}});
    subscriber.close();
    server.stop();
  }
  nlohmann::json menu_runs = nlohmann::json::array();
  for (const int objects : args.menu_objects)
    menu_runs.push_back(benchMenu(domain, dir, objects, writes));
  nlohmann::json result = {{"domain", domain.name}, {"runs", runs}};
  if (!args.menu_objects.empty()) result["menu"] = menu_runs;
  if (args.executor_clients > 0) {
    result["executor_stream"] =
        benchExecutorStream(args, dir, args.executor_clients, args.real_time_factor);
    if (!args.json) std::cout << result["executor_stream"].dump() << "\n";
  }
  std::filesystem::remove_all(dir);
  if (args.json) {
    printJson(result);
  } else {
    for (const auto& r : runs) {
      std::cout << "synchronous=" << r["synchronous"].get<std::string>() << ": "
                << r["writes_per_s"].get<double>() << " writes/s, write median "
                << r["write"]["median_ms"].get<double>() << " ms, to subscriber median "
                << r["write_to_subscriber"]["median_ms"].get<double>() << " ms\n";
    }
    for (const auto& r : menu_runs) {
      std::cout << "menu at " << r["objects"].get<int>() << " objects: built in "
                << r["build_ms"].get<double>() << " ms; a move with the menu "
                << r["write_with_menu"]["median_ms"].get<double>() << " ms median (without "
                << r["write_without_menu"]["median_ms"].get<double>() << " ms), menu update "
                << r["menu_update"]["median_ms"].get<double>() << " ms median\n";
    }
  }
}

void runExport(const KbArgs& args) {
  if (!std::filesystem::is_regular_file(args.db))
    throw InputError("cannot open file '" + args.db + "'");
  assist::Domain domain = assist::loadDomain(args.domain);
  assist::KnowledgeBase kb(std::move(domain), args.db, kbOptions(args));
  const std::string text = kb.toPddl("kb-state", args.goal);
  assist::parseProblem(text, kb.domain(), "--goal");  // reject a bad goal here
  if (args.out.empty()) {
    std::cout << text;
  } else {
    std::ofstream out(args.out, std::ios::binary);
    if (!out) throw InputError("cannot write '" + args.out + "'");
    out << text;
  }
}

}  // namespace

void addKbCommand(CLI::App& app, Context& context) {
  CLI::App* kb = app.add_subcommand(
      "kb",
      "The knowledge base: objects of the world with PDDL types and facts, persisted in SQLite,\n"
      "served over HTTP/JSON with a WebSocket change feed (docs/knowledge_base.md).");
  kb->require_subcommand(1);
  auto args = std::make_shared<KbArgs>();

  CLI::App* serve = kb->add_subcommand(
      "serve",
      "Serve a knowledge base. Reads need nothing; writes need 'Authorization: Bearer TOKEN'.\n"
      "Every acknowledged write is committed (SQLite WAL, synchronous=FULL) before the reply,\n"
      "so a killed server restarts with all of them. Example:\n"
      "  mobimo kb serve --db kb.sqlite --port 8710 --token-file token.txt \\\n"
      "      --problem scenes/assist/domestic-s5.pddl\n"
      "  curl localhost:8710/objects?type=glass\n"
      "  curl -X PATCH -H 'Authorization: Bearer ...' -d '{\"attributes\":{\"position\":"
      "\"couch-table\"}}' localhost:8710/objects/g2\n"
      "  curl -G --data-urlencode 'goal=(= (in-room omnirob) garden)' "
      "localhost:8710/problem.pddl\n"
      "  curl localhost:8710/menu\n"
      "  curl -X POST -H 'Authorization: Bearer ...' -d '{\"command\":\"down\"}' "
      "localhost:8710/menu/command");
  serve->add_option("--db", args->db, "SQLite file (created when missing)")->required();
  serve->add_option("--port", args->port, "HTTP port (0: any free port; see --json)")
      ->capture_default_str();
  serve->add_option("--bind", args->bind, "address to listen on (IPv4)")->capture_default_str();
  serve->add_option("--ws-port", args->ws_port,
                    "WebSocket port (default: HTTP port + 1; -1: none)");
  serve->add_option("--domain", args->domain, "PDDL domain the objects are typed by")
      ->capture_default_str();
  serve->add_option("--problem", args->problem,
                    "PDDL problem whose objects and :init seed an empty database");
  auto* token = serve->add_option("--token", args->token, "bearer token for writes");
  serve->add_option("--token-file", args->token_file, "file whose first line is the token")
      ->excludes(token);
  serve
      ->add_option("--synchronous", args->synchronous,
                   "full: a commit survives power loss; normal: survives a killed process")
      ->capture_default_str();
  serve->add_flag("--menu,!--no-menu", args->menu,
                  "serve the goal menu (GET /menu, POST /menu/command {\"command\":\"select\"});\n"
                  "each write updates it before the reply; on by default");
  serve->add_option("--executor", args->executor_layout,
                    "host the plan executor on the simulated household of this layout, e.g.\n"
                    "scenes/assist/lab.layout.json (docs/executor.md): POST /goal {\"goal\":"
                    " \"(= (position c1) lab-table)\"},\nPOST /confirm {\"accept\": true},"
                    " /interrupt, /resume, /pause, /cancel; events on ws://HOST:WS_PORT/events");
  serve->add_flag("--auto-confirm", args->auto_confirm,
                  "with --executor: confirm every action without asking (demos only)");
  serve
      ->add_option("--real-time-factor", args->real_time_factor,
                   "with --executor: simulated seconds per wall-clock second")
      ->capture_default_str();
  serve->add_flag("--json", args->json,
                  "print one JSON object {port, ws_port, revision, objects, menu, executor} once"
                  " serving");
  serve->callback([args, &context] { runServe(*args, context); });

  CLI::App* bench = kb->add_subcommand(
      "bench",
      "Measure acknowledged write latency (SQLite commit included) with synchronous=full and\n"
      "normal, and the delay until a WebSocket subscriber has the change. Temporary files only.");
  auto writes = std::make_shared<int>(200);
  bench->add_option("--writes", *writes, "writes per setting")->capture_default_str();
  bench->add_option("--domain", args->domain, "PDDL domain")->capture_default_str();
  bench
      ->add_option("--menu-objects", args->menu_objects,
                   "also time a vessel moving between two tables on generated domestic problems\n"
                   "of these sizes, with and without the goal menu (e.g. 51,200,1000)")
      ->delimiter(',');
  bench->add_flag(
      "--json", args->json,
      "one JSON object {domain, runs:[{synchronous, writes, writes_per_s, write:{median_ms,"
      " p95_ms, max_ms}, write_to_subscriber:{...}}], menu:[{objects, writes, build_ms,\n"
      " write_with_menu, write_without_menu, menu_update:{median_ms, ...}}]} (menu with\n"
      " --menu-objects)");
  bench->add_option("--executor-clients", args->executor_clients,
                    "also host the executor and let this many WebSocket clients watch a\n"
                    "fetch-and-carry task on the lab (poses at 20 Hz): events lost or out of\n"
                    "order, server CPU (docs/executor.md)");
  bench
      ->add_option("--real-time-factor", args->real_time_factor,
                   "with --executor-clients: simulated seconds per wall-clock second")
      ->capture_default_str();
  bench->callback([args, writes] { runBench(*args, *writes); });

  CLI::App* exp = kb->add_subcommand(
      "export", "Print the state of a knowledge base database as a PDDL problem (offline).");
  exp->add_option("--db", args->db, "SQLite file written by `mobimo kb serve`")->required();
  exp->add_option("--domain", args->domain, "PDDL domain")->capture_default_str();
  exp->add_option("--goal", args->goal, "goal of the problem, e.g. '(= (in-room omnirob) garden)'")
      ->capture_default_str();
  exp->add_option("--out", args->out, "write to this file instead of stdout");
  exp->callback([args] { runExport(*args); });
}

}  // namespace mobimo::cli

#endif  // MOBIMO_HAS_ASSIST
