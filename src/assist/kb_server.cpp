// HTTP/JSON API of the knowledge base (cpp-httplib) and its WebSocket change feed.
#include "mobimo/assist/kb_server.hpp"

#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "mobimo/assist/kb_request.hpp"
#include "mobimo/assist/kb_websocket.hpp"

namespace mobimo::assist {
namespace {

using nlohmann::json;

// A knowledge-base request is one object or a patch: a few kilobytes. 1 MiB leaves room for
// large property blobs and refuses floods early.
constexpr std::size_t kMaxRequestBodyBytes = std::size_t{1} << 20;

void reply(httplib::Response& res, int status, const json& body) {
  res.status = status;
  // replace, not throw, should a message echo invalid UTF-8 from the request line
  res.set_content(body.dump(2, ' ', false, json::error_handler_t::replace) + "\n",
                  "application/json");
}

void replyError(httplib::Response& res, int status, const std::string& reason) {
  reply(res, status, {{"error", reason}, {"status", status}});
}

// Constant-time comparison of the whole of `given` (every byte, NULs included) with `expected`:
// the time depends on the lengths only, never on where the first difference is.
bool sameSecret(std::string_view given, std::string_view expected) {
  const std::size_t n = std::max(given.size(), expected.size());
  unsigned char diff = given.size() == expected.size() ? 0 : 1;
  for (std::size_t i = 0; i < n; ++i) {
    const auto a = static_cast<unsigned char>(i < given.size() ? given[i] : 0);
    const auto b = static_cast<unsigned char>(i < expected.size() ? expected[i] : 0);
    diff |= static_cast<unsigned char>(a ^ b);
  }
  return diff == 0;
}

std::optional<std::int64_t> parseInteger(std::string_view s) {
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return value;
}

// If-Match: "17", 17, W/"17" or * (any revision).
std::optional<std::int64_t> expectedRevision(const httplib::Request& req) {
  if (!req.has_header("If-Match")) return std::nullopt;
  std::string value = req.get_header_value("If-Match");
  if (value == "*") return std::nullopt;
  if (value.rfind("W/", 0) == 0) value.erase(0, 2);
  if (value.size() >= 2 && value.front() == '"' && value.back() == '"') {
    value = value.substr(1, value.size() - 2);
  }
  const auto revision = parseInteger(value);
  if (!revision) {
    throw KbError(KbError::Kind::BadRequest,
                  "If-Match must be an object revision such as \"17\", got '" +
                      req.get_header_value("If-Match") + "'");
  }
  return revision;
}

json parseBody(const httplib::Request& req) {
  return parseRequestJson(req.body);  // UTF-8, one value, no duplicate keys, bounded depth
}

std::int64_t queryInteger(const httplib::Request& req, const char* name, std::int64_t fallback) {
  if (!req.has_param(name)) return fallback;
  const auto value = parseInteger(req.get_param_value(name));
  if (!value || *value < 0) {
    throw KbError(KbError::Kind::BadRequest,
                  std::string("query parameter '") + name + "' must be a non-negative integer");
  }
  return *value;
}

// httplib's ThreadPool with a bounded queue. A connection waits in the queue only while fewer
// than `max_queued` wait; past that the accepting thread serves it itself, so accepting slows
// down instead of the queue growing without bound under a flood. stop() drains the queue, and
// each queued connection costs up to a read timeout: the bound keeps stop() within
// (workers + max_queued) / workers read timeouts however many clients connected.
class BoundedThreadPool final : public httplib::TaskQueue {
 public:
  BoundedThreadPool(std::size_t workers, std::size_t max_queued) : max_queued_(max_queued) {
    for (std::size_t i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
  }
  BoundedThreadPool(const BoundedThreadPool&) = delete;
  BoundedThreadPool& operator=(const BoundedThreadPool&) = delete;
  ~BoundedThreadPool() override = default;

  void enqueue(std::function<void()> fn) override {
    {
      std::unique_lock lock(mutex_);
      if (jobs_.size() < max_queued_) {
        jobs_.push_back(std::move(fn));
        ready_.notify_one();
        return;
      }
    }
    fn();  // back-pressure: the accepting thread serves this connection
  }

  void shutdown() override {
    {
      std::unique_lock lock(mutex_);
      shutdown_ = true;
    }
    ready_.notify_all();
    for (std::thread& t : threads_) t.join();
  }

 private:
  void work() {
    for (;;) {
      std::function<void()> fn;
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [&] { return !jobs_.empty() || shutdown_; });
        if (jobs_.empty()) return;  // shut down and drained
        fn = std::move(jobs_.front());
        jobs_.pop_front();
      }
      fn();
    }
  }

  const std::size_t max_queued_;
  std::vector<std::thread> threads_;
  std::deque<std::function<void()>> jobs_;
  std::mutex mutex_;
  std::condition_variable ready_;
  bool shutdown_ = false;
};

std::string etag(std::int64_t revision) {
  return "\"" + std::to_string(revision) + "\"";
}

}  // namespace

struct KbServer::Impl {
  KnowledgeBase& kb;
  KbServerOptions options;
  httplib::Server http;
  std::unique_ptr<WebSocketServer> ws;
  std::thread http_thread;
  int port = 0;
  std::unique_ptr<MenuService> menu;
  std::string menu_error;
  std::atomic<bool> stopping{false};
  bool started = false;
  bool stopped = false;
  // Events from clients (the BCI training screen's cues and actions): sequence-numbered, the
  // newest kEventCapacity kept for GET /events?since=.
  static constexpr std::size_t kEventCapacity = 10000;
  std::mutex events_mutex;
  std::deque<json> events;
  std::int64_t event_sequence = 0;

  Impl(KnowledgeBase& knowledge_base, KbServerOptions server_options)
      : kb(knowledge_base), options(std::move(server_options)) {}

  json changeJson(const KbChange& c) const { return toJson(kb.domain(), c); }

  // Runs `fn`, turning exceptions into error replies.
  template <typename Fn>
  void guarded(httplib::Response& res, Fn&& fn) {
    try {
      fn();
    } catch (const KbError& e) {
      replyError(res, e.status(), e.what());
    } catch (const PddlError& e) {
      replyError(res, 400, e.what());
    } catch (const json::exception& e) {
      replyError(res, 400, std::string("bad JSON value: ") + e.what());
    } catch (const std::exception& e) {
      replyError(res, 500, e.what());
    }
  }

  bool authorized(const httplib::Request& req, httplib::Response& res) const {
    // The raw header value: get_header_value() goes through a C string and would cut it at
    // a NUL byte, so "TOKEN\0anything" would pass. One Authorization header, compared whole.
    const auto [first, last] = req.headers.equal_range("Authorization");
    const std::string header = first == last ? std::string() : first->second;
    const bool single = first == last || std::next(first) == last;
    if (single && sameSecret(header, "Bearer " + options.token)) return true;
    res.set_header("WWW-Authenticate", "Bearer realm=\"mobimo-kb\"");
    replyError(
        res, 401,
        header.empty() ? "writes need 'Authorization: Bearer TOKEN'" : "invalid bearer token");
    return false;
  }

  void writeReply(httplib::Response& res, int status, const KbChange& change) {
    json body = {{"revision", change.revision}, {"change", changeJson(change)}};
    if (change.state) {
      body["object"] = toJson(kb.domain(), *change.state);
      res.set_header("ETag", etag(change.state->revision));
    }
    reply(res, status, body);
  }

  // Replays the changes after the menu's revision (the listener may apply the same ones: the
  // service ignores a change it has, and holds one that comes early).
  void catchUpMenu() {
    for (;;) {
      const auto changes = kb.changesSince(menu->revision(), 1000);
      if (changes.empty()) return;
      for (const KbChange& c : changes) menu->applyKbChange(c);
      if (menu->stale()) return;
    }
  }

  // A stale menu (a change it could not apply) is rebuilt from a snapshot on the next request.
  void freshMenu() {
    if (!menu->stale()) return;
    const KbSnapshot snapshot = snapshotOf(kb);
    menu->resync(snapshot.problem, snapshot.revision);
    try {
      catchUpMenu();
    } catch (const std::invalid_argument&) {
      // stale again; the view says why
    }
  }

  MenuService& requireMenu() {
    if (!menu) {
      throw KbError(KbError::Kind::NotFound,
                    menu_error.empty() ? "the server was started without the goal menu (--menu)"
                                       : "the goal menu is not available: " + menu_error);
    }
    return *menu;
  }

  void menuRoutes() {
    http.Get("/menu", [this](const httplib::Request&, httplib::Response& res) {
      guarded(res, [&] {
        MenuService& m = requireMenu();
        freshMenu();
        reply(res, 200, m.view());
      });
    });
    http.Get("/menu/candidates", [this](const httplib::Request&, httplib::Response& res) {
      guarded(res, [&] {
        MenuService& m = requireMenu();
        freshMenu();
        reply(res, 200, {{"kb_revision", m.revision()}, {"candidates", m.candidates()}});
      });
    });
    http.Post("/menu/command", [this](const httplib::Request& req, httplib::Response& res) {
      if (!authorized(req, res)) return;
      guarded(res, [&] {
        MenuService& m = requireMenu();
        const json body = parseBody(req);
        if (!body.is_object() || !body.contains("command") || !body["command"].is_string()) {
          throw KbError(KbError::Kind::BadRequest,
                        "expected {\"command\": \"up|down|select|back|rest\"}");
        }
        for (const auto& [key, value] : body.items()) {
          if (key != "command") {
            throw KbError(KbError::Kind::BadRequest, "unknown member '" + key + "'");
          }
        }
        freshMenu();
        try {
          const json view = m.command(body["command"].get<std::string>());
          // every screen follows the menu, whoever moved it (the BCI decoder, a keyboard)
          if (ws) ws->broadcast(json{{"op", "menu"}, {"view", view}}.dump());
          reply(res, 200, view);
        } catch (const std::invalid_argument& e) {
          throw KbError(KbError::Kind::BadRequest, e.what());
        }
      });
    });
  }

  // A static file of the front end; 404 when the build did not produce it.
  static void serveFile(httplib::Response& res, const std::filesystem::path& file,
                        const char* mime) {
    std::ifstream in(file, std::ios::binary);
    if (!in) {
      replyError(res, 404,
                 "the browser front end is not built (" + file.filename().string() +
                     " missing); build it with ./mobimo.sh build");
      return;
    }
    std::ostringstream text;
    text << in.rdbuf();
    res.status = 200;
    res.set_content(text.str(), mime);
  }

  void staticRoutes() {
    // set_mount_point serves files read-only and refuses paths that leave the folder
    if (!options.web_root.empty() &&
        !http.set_mount_point("/web", (std::filesystem::path(options.web_root) / "web").string()))
      throw std::runtime_error("web front end folder '" + options.web_root + "/web' is missing");
    if (!options.models_root.empty() && !http.set_mount_point("/models", options.models_root))
      throw std::runtime_error("models folder '" + options.models_root + "' is missing");
    if (!options.web_root.empty())
      http.Get("/training", [this](const httplib::Request&, httplib::Response& res) {
        serveFile(res, std::filesystem::path(options.web_root) / "training.html", "text/html");
      });
  }

  void eventRoutes() {
    http.Post("/events", [this](const httplib::Request& req, httplib::Response& res) {
      if (!authorized(req, res)) return;
      guarded(res, [&] {
        json event = parseBody(req);
        if (!event.is_object() || !event.contains("type") || !event["type"].is_string())
          throw KbError(KbError::Kind::BadRequest,
                        "an event is a JSON object with a string 'type'");
        const std::lock_guard lock(events_mutex);
        event["sequence"] = ++event_sequence;
        events.push_back(event);
        if (events.size() > kEventCapacity) events.pop_front();
        reply(res, 201, {{"sequence", event_sequence}});
      });
    });
    http.Get("/events", [this](const httplib::Request& req, httplib::Response& res) {
      guarded(res, [&] {
        std::int64_t since = 0;
        if (req.has_param("since")) {
          const std::string text = req.get_param_value("since");
          const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), since);
          if (ec != std::errc() || end != text.data() + text.size() || since < 0)
            throw KbError(KbError::Kind::BadRequest, "since must be a sequence number >= 0");
        }
        const std::lock_guard lock(events_mutex);
        json list = json::array();
        for (const json& e : events)
          if (e["sequence"].get<std::int64_t>() > since) list.push_back(e);
        reply(res, 200, {{"sequence", event_sequence}, {"events", list}});
      });
    });
  }

  // Routes of hosted services: token for POST, parsed body, errors as replies.
  void extensionRoutes() {
    for (const KbServerExtension& extension : options.extensions) {
      for (const KbServerRoute& route : extension.routes) {
        const auto handler = route.handler;
        const bool write = route.method == "POST";
        auto serve = [this, handler, write](const httplib::Request& req, httplib::Response& res) {
          if (write && !authorized(req, res)) return;
          guarded(res, [&] {
            const json body = req.body.empty() ? json::object() : parseBody(req);
            const auto [status, answer] = handler(body);
            reply(res, status, answer);
          });
        };
        if (write) {
          http.Post(route.path, serve);
        } else {
          http.Get(route.path, serve);
        }
      }
    }
  }

  void routes() {
    staticRoutes();
    eventRoutes();
    menuRoutes();
    extensionRoutes();
    http.Get("/", [this](const httplib::Request& req, httplib::Response& res) {
      // a browser asks for HTML: the assistant screen; every other client gets the JSON summary
      if (!options.web_root.empty() &&
          req.get_header_value("Accept").find("text/html") != std::string::npos) {
        serveFile(res, std::filesystem::path(options.web_root) / "index.html", "text/html");
        return;
      }
      guarded(res, [&] {
        reply(res, 200,
              {{"service", "mobimo knowledge base"},
               {"domain", kb.domain().name},
               {"revision", kb.revision()},
               {"objects", kb.objectCount()},
               {"websocket_port", ws ? ws->port() : -1},
               {"menu", menu != nullptr},
               {"subscribers", ws ? ws->subscriberCount() : 0}});
      });
    });
    http.Get("/objects", [this](const httplib::Request& req, httplib::Response& res) {
      guarded(res, [&] {
        KbQuery q;
        q.type = req.get_param_value("type");
        q.attribute = req.get_param_value("attribute");
        q.value = req.get_param_value("value");
        q.mentions = req.get_param_value("mentions");
        const std::int64_t revision = kb.revision();
        json objects = json::array();
        for (const KbObject& o : kb.query(q)) objects.push_back(toJson(kb.domain(), o));
        reply(res, 200, {{"revision", revision}, {"count", objects.size()}, {"objects", objects}});
      });
    });
    const std::string object_path = R"(/objects/([^/]+))";
    http.Get(object_path, [this](const httplib::Request& req, httplib::Response& res) {
      guarded(res, [&] {
        const auto o = kb.get(req.matches[1]);
        if (!o)
          throw KbError(KbError::Kind::NotFound,
                        "unknown object '" + std::string(req.matches[1]) + "'");
        res.set_header("ETag", etag(o->revision));
        reply(res, 200, toJson(kb.domain(), *o));
      });
    });
    http.Post("/objects", [this](const httplib::Request& req, httplib::Response& res) {
      if (!authorized(req, res)) return;
      guarded(res, [&] {
        const KbChange c = kb.add(parseObjectSpec(kb.domain(), parseBody(req)));
        res.set_header("Location", "/objects/" + c.object);
        writeReply(res, 201, c);
      });
    });
    http.Put(object_path, [this](const httplib::Request& req, httplib::Response& res) {
      if (!authorized(req, res)) return;
      guarded(res, [&] {
        const auto expected = expectedRevision(req);
        const KbChange c =
            kb.replace(parseObjectSpec(kb.domain(), parseBody(req), req.matches[1]), expected);
        writeReply(res, 200, c);
      });
    });
    http.Patch(object_path, [this](const httplib::Request& req, httplib::Response& res) {
      if (!authorized(req, res)) return;
      guarded(res, [&] {
        const auto expected = expectedRevision(req);
        const KbChange c =
            kb.patch(req.matches[1], parsePatch(kb.domain(), parseBody(req)), expected);
        writeReply(res, 200, c);
      });
    });
    http.Delete(object_path, [this](const httplib::Request& req, httplib::Response& res) {
      if (!authorized(req, res)) return;
      guarded(res, [&] {
        const auto expected = expectedRevision(req);
        writeReply(res, 200, kb.remove(req.matches[1], expected));
      });
    });
    http.Get("/changes", [this](const httplib::Request& req, httplib::Response& res) {
      guarded(res, [&] {
        const std::int64_t since = queryInteger(req, "since", 0);
        const std::int64_t wait =
            std::min<std::int64_t>(queryInteger(req, "wait", 0), options.max_wait.count());
        const std::int64_t limit =
            std::clamp<std::int64_t>(queryInteger(req, "limit", 1000), 1, 10000);
        std::int64_t revision = kb.revision();
        if (since > revision) {
          throw KbError(KbError::Kind::BadRequest, "since=" + std::to_string(since) +
                                                       " is ahead of the revision " +
                                                       std::to_string(revision));
        }
        // long poll in slices so that stop() is not held up
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(wait);
        while (revision <= since && !stopping && std::chrono::steady_clock::now() < deadline) {
          revision = kb.waitForRevision(since, std::chrono::milliseconds(200));
        }
        json changes = json::array();
        for (const KbChange& c : kb.changesSince(since, static_cast<std::size_t>(limit))) {
          changes.push_back(changeJson(c));
        }
        reply(res, 200, {{"revision", kb.revision()}, {"since", since}, {"changes", changes}});
      });
    });
    http.Get("/problem.pddl", [this](const httplib::Request& req, httplib::Response& res) {
      guarded(res, [&] {
        const std::string name = req.has_param("name") ? req.get_param_value("name") : "kb-state";
        const std::string goal = req.has_param("goal") ? req.get_param_value("goal") : "(and)";
        const std::string text = kb.toPddl(name, goal);
        parseProblem(text, kb.domain(), "problem.pddl");  // a bad goal is the client's error
        res.status = 200;
        res.set_content(text, "text/plain");
      });
    });
    http.Get("/domain.pddl", [this](const httplib::Request&, httplib::Response& res) {
      if (options.domain_text.empty()) {
        replyError(res, 404, "the server was started without the domain text");
        return;
      }
      res.status = 200;
      res.set_content(options.domain_text, "text/plain");
    });
    http.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
      if (!res.body.empty()) return;
      replyError(
          res, res.status,
          res.status == 404 ? "no endpoint " + req.method + " " + req.path : "request failed");
    });
  }
};

KbServer::KbServer(KnowledgeBase& kb, KbServerOptions options)
    : impl_(std::make_unique<Impl>(kb, std::move(options))) {
  Impl& s = *impl_;
  if (s.options.token.empty())
    throw std::invalid_argument("the knowledge base server needs a token");
  const int threads = std::max(2, s.options.threads);
  s.http.new_task_queue = [threads] {
    return new BoundedThreadPool(static_cast<std::size_t>(threads),
                                 2 * static_cast<std::size_t>(threads));
  };
  s.http.set_keep_alive_timeout(2);
  s.http.set_payload_max_length(kMaxRequestBodyBytes);  // larger bodies: 413
  s.http.set_read_timeout(2);  // a silent client holds a worker (and stop()) 2 s at most
  // An exception a route did not turn into a reply: 500 with a JSON body, and never its text in
  // a header (httplib's default puts what() into an EXCEPTION_WHAT header).
  s.http.set_exception_handler([](const httplib::Request&, httplib::Response& res,
                                  std::exception_ptr) { replyError(res, 500, "internal error"); });
  s.routes();
  const std::string where = s.options.bind_address + ":" + std::to_string(s.options.port);
  if (s.options.port == 0) {
    s.port = s.http.bind_to_any_port(s.options.bind_address);
    if (s.port <= 0) throw std::runtime_error("knowledge base: cannot listen on " + where);
  } else {
    if (!s.http.bind_to_port(s.options.bind_address, s.options.port)) {
      throw std::runtime_error("knowledge base: cannot listen on " + where +
                               " (port in use or address not local)");
    }
    s.port = s.options.port;
  }
  if (s.options.ws_port >= 0) {
    WebSocketServer::Options wo;
    wo.bind_address = s.options.bind_address;
    wo.port = s.options.ws_port;
    s.ws = std::make_unique<WebSocketServer>(wo);
    WebSocketServer* ws = s.ws.get();
    ws->onOpen([this, ws](std::uint64_t client, const std::string& target) {
      // "/changes?since=N" or "/" (live changes only)
      const std::size_t q = target.find('?');
      const std::string path = target.substr(0, q);
      const auto& extensions = impl_->options.extensions;
      for (std::size_t e = 0; e < extensions.size(); ++e) {
        if (extensions[e].ws_path.empty() || extensions[e].ws_path != path) continue;
        const int channel = static_cast<int>(e) + 1;
        if (extensions[e].on_ws_open) {
          extensions[e].on_ws_open(
              [ws, client](const std::string& text) { ws->send(client, text); },
              [ws, client, channel] { ws->subscribe(client, channel); });
        } else {
          ws->subscribe(client, channel);
        }
        return;
      }
      if (path != "/" && path != "/changes") {
        ws->close(client, 1008, "unknown path '" + path + "' (use /changes?since=REV)");
        return;
      }
      std::int64_t since = std::numeric_limits<std::int64_t>::max();
      if (q != std::string::npos) {
        const std::string query = target.substr(q + 1);
        if (query.rfind("since=", 0) == 0) {
          const auto value = parseInteger(query.substr(6));
          if (!value || *value < 0) {
            ws->close(client, 1008, "since must be a non-negative integer");
            return;
          }
          since = *value;
        }
      }
      const KnowledgeBase& knowledge_base = impl_->kb;
      knowledge_base.withChangesSince(
          since, [&](const std::vector<KbChange>& backlog, std::int64_t revision) {
            ws->send(client, json{{"op", "hello"},
                                  {"revision", revision},
                                  {"domain", knowledge_base.domain().name},
                                  {"backlog", backlog.size()}}
                                 .dump());
            for (const KbChange& c : backlog) ws->send(client, impl_->changeJson(c).dump());
            ws->subscribe(client);
          });
    });
  }
  if (s.options.menu) {
    try {
      const KbSnapshot snapshot = snapshotOf(kb);
      s.menu = std::make_unique<MenuService>(kb.domain(), snapshot.problem, snapshot.revision,
                                             s.options.menu_options);
    } catch (const std::exception& e) {
      s.menu_error = e.what();  // served without the menu
    }
  }
  for (std::size_t e = 0; e < s.options.extensions.size(); ++e) {
    if (s.options.extensions[e].attach_broadcast && s.ws) {
      WebSocketServer* ws = s.ws.get();
      const int channel = static_cast<int>(e) + 1;
      s.options.extensions[e].attach_broadcast(
          [ws, channel](const std::string& text) { ws->broadcast(text, channel); });
    }
  }
  // changes reach subscribers in revision order: the listener runs inside the write, and the menu
  // has the change before the write is acknowledged
  kb.setChangeListener([this](const KbChange& c) {
    if (impl_->ws) impl_->ws->broadcast(impl_->changeJson(c).dump());
    if (impl_->menu) {
      try {
        impl_->menu->applyKbChange(c);
      } catch (const std::exception&) {
        // the menu is stale now and rebuilt from a snapshot on its next request; the write stands
      }
    }
    for (const KbServerExtension& extension : impl_->options.extensions) {
      if (extension.on_change) extension.on_change(c);
    }
  });
  if (s.menu) {
    try {
      s.catchUpMenu();  // writes between the snapshot and the listener
    } catch (const std::invalid_argument&) {
    }
  }
}

KbServer::~KbServer() {
  stop();
  impl_->kb.setChangeListener(nullptr);
  for (const KbServerExtension& extension : impl_->options.extensions) {
    if (extension.attach_broadcast) extension.attach_broadcast({});  // the WebSocket is gone
  }
}

void KbServer::start() {
  Impl& s = *impl_;
  if (s.started) return;
  s.started = true;
  if (s.ws) s.ws->start();
  s.http_thread = std::thread([&s] { s.http.listen_after_bind(); });
}

void KbServer::stop() {
  Impl& s = *impl_;
  if (s.stopped) return;
  s.stopped = true;
  s.stopping = true;
  if (s.started) {
    // listen_after_bind may not have entered its loop yet; stop() until it returns
    for (int i = 0; i < 400 && !s.http.is_running(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    s.http.stop();
    if (s.http_thread.joinable()) s.http_thread.join();
  }
  if (s.ws) s.ws->stop();
}

int KbServer::port() const {
  return impl_->port;
}
int KbServer::wsPort() const {
  return impl_->ws ? impl_->ws->port() : -1;
}
MenuService* KbServer::menu() {
  return impl_->menu.get();
}
std::string KbServer::menuError() const {
  return impl_->menu_error;
}

}  // namespace mobimo::assist
