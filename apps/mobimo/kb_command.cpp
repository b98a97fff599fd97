// `mobimo kb ...`: the knowledge base server (serve) and an offline export of its database.
#ifdef MOBIMO_HAS_ASSIST

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "cli_options.hpp"
#include "mobimo/assist/kb_serve.hpp"
#include "mobimo/assist/robot_skills.hpp"

namespace mobimo::cli {

namespace {

namespace assist = mobimo::assist;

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
  std::vector<int> menu_objects;           // bench: generated problem sizes for the goal-menu runs
  assist::HostedExecutorOptions executor;  // serve: host the executor (file set)
  int executor_clients = 0;                // bench: WebSocket clients watching a hosted task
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
  const std::string token = assist::loadBearerToken(args.token, args.token_file);
  const std::string domain_text = assist::readTextFile(args.domain);
  assist::Domain domain =
      assist::parseDomain(domain_text, std::filesystem::path(args.domain).filename());
  if (!args.problem.empty() && !args.world.empty())
    throw InputError("give either --problem or --world");
  if (args.executor.skills == "robot")  // pours at the table only, as the seed's lab
    domain = assist::restrictPourTo(std::move(domain), "table");
  // the robot skills' world seeds the database too (the robot starts where the KB says)
  const std::string world = args.world.empty() && args.executor.skills == "robot"
                                ? args.executor.file.string()
                                : args.world;
  const assist::KbSeed seed = !args.problem.empty() ? assist::seedFromProblem(domain, args.problem)
                              : !world.empty()      ? assist::seedFromWorld(domain, world)
                                                    : assist::KbSeed{};
  // block the stop signals before any thread exists so that every server thread inherits it
  const assist::StopSignals stop_signals;
  assist::KnowledgeBase kb(std::move(domain), args.db, kbOptions(args));
  assist::importSeed(kb, seed);

  assist::KbServerOptions options = assist::kbServerOptions(
      args.bind, args.port, args.ws_port, token, domain_text, args.menu, args.web, args.models);
  // the executor (issue 15) is built before the server, which calls into it until destroyed
  std::unique_ptr<assist::ExecutorService> executor;
  if (!args.executor.file.empty()) {
    executor = assist::makeHostedExecutor(kb, args.executor);
    options.extensions.push_back(executor->extension());
  }
  assist::KbServer server(kb, options);
  server.start();
  if (args.menu && server.menu() == nullptr) {
    std::cerr << "mobimo kb: serving without the goal menu: " << server.menuError() << std::endl;
  }
  if (args.json) {  // once ready, so a parent process can read the ports
    printJson(assist::kbServeReady(kb, server, args.db, args.bind, executor != nullptr));
  }
  std::cerr << assist::kbServeBanner(kb, server, args.db, args.bind, executor != nullptr,
                                     !options.web_root.empty())
            << std::flush;
  const int received = stop_signals.wait();
  std::cerr << "mobimo kb: " << (received == SIGINT ? "SIGINT" : "SIGTERM")
            << ", stopping at revision " << kb.revision() << std::endl;
  server.stop();
  context.exit_code = 0;
}

// Write latency, subscriber delay and the goal menu (assist::benchmarkKnowledgeBase).
void runBench(const KbArgs& args, int writes) {
  if (writes < 1) throw InputError("--writes must be at least 1");
  assist::KbBenchmarkOptions options;
  options.writes = writes;
  options.menu_objects = args.menu_objects;
  const assist::KbBenchmark result =
      assist::benchmarkKnowledgeBase(assist::loadDomain(args.domain), options);
  const nlohmann::json stream =
      args.executor_clients > 0
          ? assist::benchmarkExecutorStream(assist::loadDomain(args.domain), /*dir=*/{},
                                            args.executor_clients, args.executor.real_time_factor,
                                            &args.executor)
          : nlohmann::json();
  nlohmann::json j = assist::toJson(result);
  if (!stream.is_null()) j["executor_stream"] = stream;
  if (args.json) return printJson(j);
  std::cout << (stream.is_null() ? "" : stream.dump() + "\n") << assist::kbBenchmarkText(result);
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
  serve->add_option("--executor", args->executor.file,
                    "host the plan executor on the simulated household of this layout, e.g.\n"
                    "scenes/assist/lab.layout.json (docs/executor.md): POST /goal {\"goal\":"
                    " \"(= (position c1) lab-table)\"},\nPOST /confirm {\"accept\": true},"
                    " /interrupt, /resume, /pause, /cancel; events on ws://HOST:WS_PORT/events");
  serve
      ->add_option(
          "--skills", args->executor.skills,
          "with --executor: simulated (FILE is a layout) or robot (the nav and manip\n"
          "skills; FILE is a world such as worlds/lab.yaml, which also seeds the database)")
      ->capture_default_str();
  serve->add_option("--maps", args->executor.map_dir,
                    "with --skills robot: folder of the PTRM road-map (built there when missing)");
  serve->add_flag("--auto-confirm", args->executor.auto_confirm,
                  "with --executor: confirm every action without asking (demos only)");
  serve
      ->add_option("--real-time-factor", args->executor.real_time_factor,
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
  bench->add_option("--real-time-factor", args->executor.real_time_factor,
                    "with --executor-clients: simulated seconds per wall-clock second");
  bench->add_option("--skills", args->executor.skills,
                    "with --executor-clients: simulated (the lab layout) or robot (the nav and\n"
                    "manip skills in worlds/lab.yaml, its road-map built in memory)");
  bench->callback([args, writes] { runBench(*args, *writes); });

  CLI::App* exp = kb->add_subcommand(
      "export", "Print the state of a knowledge base database as a PDDL problem (offline).");
  exp->add_option("--db", args->db, "SQLite file written by `mobimo kb serve`")->required();
  exp->add_option("--domain", args->domain, "PDDL domain")->capture_default_str();
  exp->add_option("--goal", args->goal, "goal of the problem, e.g. '(= (in-room omnirob) garden)'")
      ->capture_default_str();
  exp->add_option("--out", args->out, "write to this file instead of stdout");
  exp->callback([args] {
    const std::string text =
        assist::exportKnowledgeBase(args->domain, args->db, args->goal, kbOptions(*args));
    if (args->out.empty()) {
      std::cout << text;
    } else {
      writeTextFile(args->out, text, "the PDDL problem");
    }
  });
}

}  // namespace mobimo::cli

#endif  // MOBIMO_HAS_ASSIST
