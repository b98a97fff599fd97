// The work behind `mobimo kb serve|bench|export` (the CLI parses and prints).
#include "mobimo/assist/kb_serve.hpp"

#include <pthread.h>

#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "mobimo/manip/skills.hpp"
#include "mobimo/world/world.hpp"
#include "mobimo/world/world_pddl.hpp"

namespace mobimo::assist {

std::string readTextFile(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path))
    throw std::invalid_argument("cannot open file '" + path.string() + "'");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string loadBearerToken(const std::string& token, const std::filesystem::path& token_file) {
  if (!token.empty()) return token;
  if (token_file.empty())
    throw std::invalid_argument("writes need a token: give --token TOKEN or --token-file FILE");
  std::string text = readTextFile(token_file);
  text = text.substr(0, text.find_first_of("\r\n"));
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.pop_back();
  if (text.empty())
    throw std::invalid_argument(token_file.string() + ":1: the token file is empty");
  return text;
}

KbSeed seedFromProblem(const Domain& domain, const std::filesystem::path& problem_file) {
  KbSeed seed;
  seed.problem = loadProblem(problem_file, domain);
  return seed;
}

KbSeed seedFromWorld(const Domain& domain, const std::filesystem::path& world_file) {
  const world::WorldState state(
      std::make_shared<const world::WorldDescription>(world::loadWorld(world_file.string())));
  const world::WorldDescription& w = state.description();
  KbSeed seed;
  for (const world::Furniture& f : w.furniture)
    seed.poses.push_back({f.name, {f.pose.x(), f.pose.y(), 0.0}});
  for (const world::Person& p : w.persons)
    seed.poses.push_back({p.name, {p.pose.x(), p.pose.y(), 0.0}});
  for (const world::Object& o : w.objects)
    seed.poses.push_back({o.name, {o.position.x(), o.position.y(), o.position.z() - o.height / 2}});
  seed.poses.push_back({w.robot.name, {w.robot.pose.x(), w.robot.pose.y(), w.robot.pose.z()}});
  const auto known = [&](const std::string& type) { return domain.findType(type).has_value(); };
  seed.problem = parseProblem(world::pddlProblem(state, w.name, domain.name, "", known), domain,
                              world_file.string());
  return seed;
}

void importSeed(KnowledgeBase& kb, const KbSeed& seed) {
  if (!seed.problem || kb.revision() != 0) return;
  kb.importProblem(*seed.problem);
  for (const auto& [name, pose] : seed.poses) {
    if (!kb.get(name)) continue;  // e.g. a constant the domain does not list
    KbPatch patch;
    patch.properties = {{"pose", pose}};
    kb.patch(name, patch);
  }
}

std::unique_ptr<ExecutorService> makeHostedExecutor(KnowledgeBase& kb,
                                                    const HostedExecutorOptions& options) {
  if (!(options.real_time_factor > 0.0))
    throw std::invalid_argument("--real-time-factor must be positive, got " +
                                std::to_string(options.real_time_factor));
  ExecutorServiceOptions eo;
  eo.auto_confirm = options.auto_confirm;
  eo.household.real_time_factor = options.real_time_factor;
  if (options.skills == "simulated")
    return std::make_unique<ExecutorService>(kb, loadHouseholdLayout(options.file), eo);
  if (options.skills != "robot")
    throw std::invalid_argument("--skills must be simulated or robot, got '" + options.skills +
                                "'");
  auto description =
      std::make_shared<const world::WorldDescription>(world::loadWorld(options.file.string()));
  auto setup = std::make_shared<manip::ManipSetup>(description, options.map_dir.string());
  setup->map("upright");  // built (or read) before the server answers
  RobotSkillsOptions ro;
  ro.real_time_factor = options.real_time_factor;
  return std::make_unique<ExecutorService>(
      kb, std::make_unique<RobotSkills>(kb.domain(), setup, world::WorldState(description), ro),
      eo);
}

KbServerOptions kbServerOptions(const std::string& bind, int port, int ws_port,
                                const std::string& token, const std::string& domain_text, bool menu,
                                const std::string& web, const std::string& models) {
  KbServerOptions options;
  options.bind_address = bind;
  options.port = port;
  options.ws_port = ws_port == -2 ? (port == 0 ? 0 : port + 1) : ws_port;
  options.token = token;
  options.domain_text = domain_text;
  options.menu = menu;
  if (!web.empty()) {
    if (std::filesystem::is_regular_file(std::filesystem::path(web) / "index.html"))
      options.web_root = web;
    else
      std::cerr << "mobimo kb: no browser front end in '" << web
                << "' (build it with ./mobimo.sh build); serving the API only" << std::endl;
  }
  if (!models.empty() && std::filesystem::is_directory(models)) options.models_root = models;
  return options;
}

nlohmann::json kbServeReady(const KnowledgeBase& kb, KbServer& server, const std::string& db,
                            const std::string& bind, bool executor) {
  return {{"db", db},
          {"domain", kb.domain().name},
          {"bind", bind},
          {"port", server.port()},
          {"ws_port", server.wsPort()},
          {"revision", kb.revision()},
          {"objects", kb.objectCount()},
          {"menu", server.menu() != nullptr},
          {"executor", executor}};
}

std::string kbServeBanner(const KnowledgeBase& kb, const KbServer& server, const std::string& db,
                          const std::string& bind, bool executor, bool web) {
  std::ostringstream o;
  o << "mobimo kb: serving " << db << " (domain " << kb.domain().name << ", revision "
    << kb.revision() << ", " << kb.objectCount() << " objects) on http://" << bind << ":"
    << server.port();
  if (server.wsPort() >= 0) o << " and ws://" << bind << ":" << server.wsPort() << "/changes";
  if (executor) {
    o << "; executor: POST /goal, /confirm, /interrupt, /resume, /pause, /cancel, GET "
         "/executor, ws /events";
  }
  o << "; SIGINT or SIGTERM stops\n";
  if (web) {
    o << "mobimo kb: the assistant screen is http://" << bind << ":" << server.port()
      << "/#token=TOKEN (arrows, Enter, Backspace, Space)\n";
  }
  return o.str();
}

std::string kbBenchmarkText(const KbBenchmark& result) {
  std::ostringstream o;
  for (const KbWriteRun& r : result.runs)
    o << "synchronous=" << (r.synchronous_full ? "full" : "normal") << ": " << r.writes_per_s
      << " writes/s, write median " << r.write.median_ms << " ms, to subscriber median "
      << r.write_to_subscriber.median_ms << " ms\n";
  for (const KbMenuRun& r : result.menu)
    o << "menu at " << r.objects << " objects: built in " << r.build_ms
      << " ms; a move with the menu " << r.write_with_menu.median_ms << " ms median (without "
      << r.write_without_menu.median_ms << " ms), menu update " << r.menu_update.median_ms
      << " ms median\n";
  return o.str();
}

std::string exportKnowledgeBase(const std::filesystem::path& domain_file,
                                const std::filesystem::path& db, const std::string& goal,
                                const KnowledgeBaseOptions& options) {
  if (!std::filesystem::is_regular_file(db))
    throw std::invalid_argument("cannot open file '" + db.string() + "'");
  KnowledgeBase kb(loadDomain(domain_file), db, options);
  const std::string text = kb.toPddl("kb-state", goal);
  parseProblem(text, kb.domain(), "--goal");  // reject a bad goal here
  return text;
}

StopSignals::StopSignals() {
  sigemptyset(&signals_);
  sigaddset(&signals_, SIGINT);
  sigaddset(&signals_, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals_, &previous_);
}

StopSignals::~StopSignals() {
  pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
}

int StopSignals::wait() const {
  int received = 0;
  sigwait(&signals_, &received);
  return received;
}

}  // namespace mobimo::assist
