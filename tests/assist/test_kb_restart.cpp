// `mobimo kb serve` as a child process: writes acknowledged before a SIGKILL (some while other
// writes are still in flight) are all there after a restart on the same database; SIGTERM shuts
// down cleanly; a server without a token refuses to start.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kSource = MOBIMO_SOURCE_DIR;
constexpr const char* kToken = "restart-token";

// A running `mobimo kb serve`; killed (SIGKILL) if still running at destruction.
class ServerProcess {
 public:
  ServerProcess(const fs::path& db, const fs::path& log, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {MOBIMO_CLI_PATH,
                                     "kb",
                                     "serve",
                                     "--db",
                                     db.string(),
                                     "--port",
                                     "0",
                                     "--ws-port",
                                     "-1",
                                     "--domain",
                                     (kSource / "scenes/assist/domestic.pddl").string(),
                                     "--problem",
                                     (kSource / "scenes/assist/domestic-s5.pddl").string(),
                                     "--json"};
    args.insert(args.end(), extra.begin(), extra.end());
    int out[2];
    if (::pipe(out) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      const int err = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      ::dup2(err, STDERR_FILENO);
      ::close(out[0]);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(out[1]);
    // the server prints one JSON object once it serves
    std::string text;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{out[0], POLLIN, 0};
      if (::poll(&p, 1, 200) <= 0) continue;
      char buf[1024];
      const ssize_t n = ::read(out[0], buf, sizeof buf);
      if (n <= 0) break;
      text.append(buf, static_cast<std::size_t>(n));
      if (json::accept(text)) break;
    }
    ::close(out[0]);
    if (!json::accept(text)) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      pid_ = -1;
      throw std::runtime_error("mobimo kb serve did not start; stdout: '" + text + "'");
    }
    ready_ = json::parse(text);
  }
  ~ServerProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  int port() const { return ready_["port"].get<int>(); }
  const json& ready() const { return ready_; }
  /// Sends `signal` and returns the wait status.
  int signalAndWait(int signal) {
    ::kill(pid_, signal);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return status;
  }

 private:
  pid_t pid_ = -1;
  json ready_;
};

class KbRestartTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("mobimo-kbr-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string log() const {
    std::ifstream in(dir_ / "server.log");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  fs::path dir_;
};

TEST_F(KbRestartTest, KillNineKeepsEveryAcknowledgedWrite) {
  const fs::path db = dir_ / "kb.sqlite";
  std::set<std::string> acknowledged;  // "name=value"
  std::int64_t imported = 0;
  {
    ServerProcess server(db, dir_ / "server.log", {"--token", kToken});
    imported = server.ready()["revision"].get<std::int64_t>();
    ASSERT_GT(imported, 0);
    // N sequential acknowledged writes, then writers in parallel until the kill
    httplib::Client c("127.0.0.1", server.port());
    const httplib::Headers auth = {{"Authorization", std::string("Bearer ") + kToken}};
    constexpr int kSequential = 50;
    for (int i = 0; i < kSequential; ++i) {
      const json body = {{"name", "seq" + std::to_string(i)},
                         {"type", "cup"},
                         {"attributes", {{"position", "dining-table"}}},
                         {"properties", {{"i", i}}}};
      const auto res = c.Post("/objects", auth, body.dump(), "application/json");
      ASSERT_TRUE(res);
      ASSERT_EQ(res->status, 201) << res->body;
      acknowledged.insert("seq" + std::to_string(i) + "=" + std::to_string(i));
    }
    std::mutex mutex;
    std::atomic<bool> stop{false};
    std::atomic<int> in_flight_acks{0};
    std::vector<std::thread> writers;
    for (int w = 0; w < 4; ++w) {
      writers.emplace_back([&, w] {
        httplib::Client wc("127.0.0.1", server.port());
        wc.set_read_timeout(5, 0);
        for (int i = 0; !stop; ++i) {
          const std::string name = "w" + std::to_string(w) + "-" + std::to_string(i);
          const json body = {{"name", name},
                             {"type", "cup"},
                             {"attributes", {{"position", "couch-table"}}},
                             {"properties", {{"i", i}}}};
          const auto res = wc.Post("/objects", auth, body.dump(), "application/json");
          if (!res) return;  // the server is gone
          if (res->status == 201) {
            std::lock_guard lock(mutex);
            acknowledged.insert(name + "=" + std::to_string(i));
            ++in_flight_acks;
          }
        }
      });
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (in_flight_acks < 100 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const int status = server.signalAndWait(SIGKILL);  // writes still in flight
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    stop = true;
    for (auto& t : writers) t.join();
    EXPECT_GE(in_flight_acks.load(), 100);
  }
  ServerProcess again(db, dir_ / "server.log", {"--token", kToken});
  // the problem is not imported twice: the database was not empty
  EXPECT_GE(again.ready()["revision"].get<std::int64_t>(),
            imported + static_cast<std::int64_t>(acknowledged.size()));
  httplib::Client c("127.0.0.1", again.port());
  const auto res = c.Get("/objects?type=cup");
  ASSERT_TRUE(res);
  std::set<std::string> stored;
  const json listing = json::parse(res->body);
  for (const json& o : listing["objects"]) {
    if (o["properties"].contains("i")) {
      stored.insert(o["name"].get<std::string>() + "=" +
                    std::to_string(o["properties"]["i"].get<int>()));
    }
  }
  for (const std::string& a : acknowledged) EXPECT_TRUE(stored.count(a)) << "lost " << a;
  // at most one write per writer was executed but not acknowledged
  EXPECT_LE(stored.size(), acknowledged.size() + 4);
  std::cout << "[ info ] " << acknowledged.size() << " acknowledged writes before SIGKILL, "
            << stored.size() << " stored\n";
}

TEST_F(KbRestartTest, SigtermStopsCleanly) {
  ServerProcess server(dir_ / "kb.sqlite", dir_ / "server.log", {"--token", kToken});
  const int status = server.signalAndWait(SIGTERM);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_NE(log().find("SIGTERM, stopping"), std::string::npos) << log();
}

TEST_F(KbRestartTest, RefusesToStartWithoutToken) {
  EXPECT_THROW(ServerProcess(dir_ / "kb.sqlite", dir_ / "server.log"), std::runtime_error);
  EXPECT_NE(log().find("writes need a token"), std::string::npos) << log();
}

}  // namespace
