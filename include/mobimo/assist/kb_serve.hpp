#pragma once
// What `mobimo kb serve|bench|export` do, as library functions (the CLI only parses options and
// prints): the bearer token, seeding a database from a problem or a world file, the hosted
// executor on the simulated household or the robot skills, the ready message, the benchmark's
// text, the offline export, and waiting for SIGINT / SIGTERM.
#include <signal.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "mobimo/assist/executor_service.hpp"
#include "mobimo/assist/kb_benchmark.hpp"
#include "mobimo/assist/kb_server.hpp"
#include "mobimo/assist/knowledge_base.hpp"
#include "mobimo/assist/pddl.hpp"

namespace mobimo::assist {

/// `token` when given, else the first line of `token_file` without trailing blanks. Throws
/// std::invalid_argument when neither is given, the file cannot be read or its line is empty.
std::string loadBearerToken(const std::string& token, const std::filesystem::path& token_file);

/// The text of a file; throws std::invalid_argument "cannot open file 'PATH'".
std::string readTextFile(const std::filesystem::path& path);

/// What seeds an empty database: a problem's objects and :init, and where a world puts each
/// object (its `pose` property: [x, y, z] of an object's foot, the robot's [x, y, yaw]).
struct KbSeed {
  std::optional<Problem> problem;
  std::vector<std::pair<std::string, nlohmann::json>> poses;
};
/// From a problem file.
KbSeed seedFromProblem(const Domain& domain, const std::filesystem::path& problem_file);
/// From a world file (docs/world.md): its objects typed by the domain (types the domain lacks
/// are left out) and their places.
KbSeed seedFromWorld(const Domain& domain, const std::filesystem::path& world_file);
/// Imports the seed when the knowledge base is empty (revision 0); otherwise nothing.
void importSeed(KnowledgeBase& kb, const KbSeed& seed);

/// The executor a server hosts (`kb serve --executor FILE --skills simulated|robot`).
struct HostedExecutorOptions {
  std::string skills = "simulated";  ///< simulated: FILE is a layout; robot: FILE is a world
  std::filesystem::path file;
  std::filesystem::path map_dir;  ///< robot: PTRM road-maps (empty: built in memory)
  bool auto_confirm = false;
  double real_time_factor = 1.0;
};
/// Throws std::invalid_argument for an unknown skills name, a bad file or factor.
std::unique_ptr<ExecutorService> makeHostedExecutor(KnowledgeBase& kb,
                                                    const HostedExecutorOptions& options);

/// The server's options: `ws_port` -2 means `port` + 1 (0 when `port` is 0); `web` is served
/// when it holds index.html (else a line on stderr says the API alone is served), `models` when
/// it is a folder.
KbServerOptions kbServerOptions(const std::string& bind, int port, int ws_port,
                                const std::string& token, const std::string& domain_text, bool menu,
                                const std::string& web, const std::string& models);

/// {db, domain, bind, port, ws_port, revision, objects, menu, executor}: printed once serving.
nlohmann::json kbServeReady(const KnowledgeBase& kb, KbServer& server, const std::string& db,
                            const std::string& bind, bool executor);
/// The lines on stderr once serving (where to connect, what the executor offers).
std::string kbServeBanner(const KnowledgeBase& kb, const KbServer& server, const std::string& db,
                          const std::string& bind, bool executor, bool web);

/// The benchmark as text lines (the CLI's output without --json).
std::string kbBenchmarkText(const KbBenchmark& result);

/// The state of the database `db` as a PDDL problem with `goal` (checked by parsing it).
std::string exportKnowledgeBase(const std::filesystem::path& domain_file,
                                const std::filesystem::path& db, const std::string& goal,
                                const KnowledgeBaseOptions& options = {});

/// Blocks SIGINT and SIGTERM for this thread and the threads it starts afterwards (construct it
/// before any server thread), so that wait() takes them; restores the mask when destroyed.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  /// Waits for one of them; returns its number (SIGINT or SIGTERM).
  int wait() const;

 private:
  sigset_t signals_;
  sigset_t previous_;
};

}  // namespace mobimo::assist
