#include <mobimo/assist/kb_benchmark.hpp>

#include <mobimo/assist/domestic_generator.hpp>
#include <mobimo/assist/kb_server.hpp>
#include <mobimo/assist/kb_websocket.hpp>
#include <mobimo/assist/knowledge_base.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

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

}  // namespace mobimo::assist
