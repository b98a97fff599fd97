// `mobimo kb ...`: the knowledge base server (serve) and an offline export of its database.
#ifdef MOBIMO_HAS_ASSIST

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <vector>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "cli.hpp"

#ifdef MOBIMO_HAS_WORLD
#include <mobimo/world/world_pddl.hpp>
#endif
#include "mobimo/assist/executor_service.hpp"
#include "mobimo/assist/kb_benchmark.hpp"
#include "mobimo/assist/kb_server.hpp"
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
  std::string world;  // world file whose symbols seed the database (docs/world.md)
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
#ifdef MOBIMO_WEB_DIR
  std::string web = MOBIMO_WEB_DIR;  // the build's bundle of web/
#else
  std::string web;
#endif
  std::string models = "models";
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
  // where the world puts each object, written as its `pose` property on the first import (the
  // browser's 3-D view draws objects there): [x, y, z] of its foot, the robot's [x, y, yaw]
  std::vector<std::pair<std::string, nlohmann::json>> poses;
#ifdef MOBIMO_HAS_WORLD
  if (!args.world.empty()) {  // the world's objects and their places, typed by the domain
    if (problem) throw InputError("give either --problem or --world");
    const world::WorldState state(
        std::make_shared<const world::WorldDescription>(world::loadWorld(args.world)));
    const world::WorldDescription& w = state.description();
    for (const world::Furniture& f : w.furniture)
      poses.push_back({f.name, {f.pose.x(), f.pose.y(), 0.0}});
    for (const world::Person& p : w.persons)
      poses.push_back({p.name, {p.pose.x(), p.pose.y(), 0.0}});
    for (const world::Object& o : w.objects)
      poses.push_back({o.name, {o.position.x(), o.position.y(), o.position.z() - o.height / 2}});
    poses.push_back({w.robot.name, {w.robot.pose.x(), w.robot.pose.y(), w.robot.pose.z()}});
    const auto known = [&](const std::string& type) { return domain.findType(type).has_value(); };
    problem = assist::parseProblem(
        world::pddlProblem(state, state.description().name, domain.name, "", known), domain,
        args.world);
  }
#endif

  // block the stop signals before any thread exists so that every server thread inherits it
  const BlockedStopSignals stop_signals;
  assist::KnowledgeBase kb(std::move(domain), args.db, kbOptions(args));
  if (problem && kb.revision() == 0) {
    kb.importProblem(*problem);
    for (const auto& [name, pose] : poses) {
      if (!kb.get(name)) continue;  // e.g. a constant the domain does not list
      assist::KbPatch patch;
      patch.properties = {{"pose", pose}};
      kb.patch(name, patch);
    }
  }

  assist::KbServerOptions options;
  options.bind_address = args.bind;
  options.port = args.port;
  options.ws_port = args.ws_port == -2 ? (args.port == 0 ? 0 : args.port + 1) : args.ws_port;
  options.token = token;
  options.domain_text = domain_text;
  options.menu = args.menu;
  if (!args.web.empty()) {
    if (std::filesystem::is_regular_file(std::filesystem::path(args.web) / "index.html"))
      options.web_root = args.web;
    else
      std::cerr << "mobimo kb: no browser front end in '" << args.web
                << "' (build it with ./mobimo.sh build); serving the API only" << std::endl;
  }
  if (!args.models.empty() && std::filesystem::is_directory(args.models))
    options.models_root = args.models;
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
  if (!options.web_root.empty())
    std::cerr << "mobimo kb: the assistant screen is http://" << args.bind << ":" << server.port()
              << "/#token=TOKEN (arrows, Enter, Backspace, Space)" << std::endl;

  const int received = stop_signals.wait();
  std::cerr << "mobimo kb: " << (received == SIGINT ? "SIGINT" : "SIGTERM")
            << ", stopping at revision " << kb.revision() << std::endl;
  server.stop();
  context.exit_code = 0;
}

// Write latency, subscriber delay and the goal menu (assist::benchmarkKnowledgeBase).
void runBench(const KbArgs& args, int writes) {
  if (writes < 1) throw InputError("--writes must be at least 1");
  const assist::Domain domain = assist::loadDomain(args.domain);
  assist::KbBenchmarkOptions options;
  options.writes = writes;
  options.menu_objects = args.menu_objects;
  const assist::KbBenchmark result = assist::benchmarkKnowledgeBase(domain, options);
  nlohmann::json executor_stream;
  if (args.executor_clients > 0) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("mobimo-kb-executor-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    executor_stream = assist::benchmarkExecutorStream(assist::loadDomain(args.domain), dir,
                                                      args.executor_clients, args.real_time_factor);
    std::filesystem::remove_all(dir);
  }
  if (args.json) {
    nlohmann::json j = assist::toJson(result);
    if (!executor_stream.is_null()) j["executor_stream"] = executor_stream;
    printJson(j);
    return;
  }
  if (!executor_stream.is_null()) std::cout << executor_stream.dump() << "\n";
  for (const assist::KbWriteRun& r : result.runs)
    std::cout << "synchronous=" << (r.synchronous_full ? "full" : "normal") << ": "
              << r.writes_per_s << " writes/s, write median " << r.write.median_ms
              << " ms, to subscriber median " << r.write_to_subscriber.median_ms << " ms\n";
  for (const assist::KbMenuRun& r : result.menu)
    std::cout << "menu at " << r.objects << " objects: built in " << r.build_ms
              << " ms; a move with the menu " << r.write_with_menu.median_ms
              << " ms median (without " << r.write_without_menu.median_ms << " ms), menu update "
              << r.menu_update.median_ms << " ms median\n";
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
#ifdef MOBIMO_HAS_WORLD
  serve->add_option("--world", args->world,
                    "world file (worlds/*.yaml) whose objects and places seed an empty database");
#endif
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
  serve
      ->add_option("--web", args->web,
                   "folder of the bundled browser front end, served at / (the assistant screen)")
      ->capture_default_str();
  serve->add_option("--models", args->models, "robot models served under /models/ for the 3-D view")
      ->capture_default_str();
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
                  "print one JSON object {port, ws_port, revision, objects, menu} once serving");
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
