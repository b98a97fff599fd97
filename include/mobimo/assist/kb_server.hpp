#pragma once
// The knowledge base server: the HTTP/JSON API over a KnowledgeBase (cpp-httplib) and the
// WebSocket change feed (kb_websocket.hpp). The API is documented in docs/knowledge_base.md.
//
// Reads need no credentials; writes (POST, PUT, PATCH, DELETE) need `Authorization: Bearer
// TOKEN`, and so do goal-menu commands (they change the menu's state). A write is answered only
// after its transaction committed, and its change reaches the WebSocket subscribers in revision
// order.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "mobimo/assist/knowledge_base.hpp"
#include "mobimo/assist/menu_service.hpp"

namespace mobimo::assist {

/// A JSON route of a service hosted beside the knowledge base (the plan executor,
/// executor_service.hpp). POST routes need the bearer token like every write (401 before the
/// handler runs); the body is parsed first (malformed JSON: 400; an empty body is `{}`). The
/// handler returns the status and the reply and may throw KbError (400/404/409).
struct KbServerRoute {
  std::string method;  ///< "GET" or "POST"
  std::string path;    ///< e.g. "/goal"
  std::function<std::pair<int, nlohmann::json>(const nlohmann::json& body)> handler;
};

/// A hosted service: its routes, its own WebSocket path, and the changes it watches.
struct KbServerExtension {
  std::vector<KbServerRoute> routes;
  /// WebSocket path of the service's messages (e.g. "/events"; empty: none).
  std::string ws_path;
  /// A client connected to ws_path: `send` reaches it alone, `subscribe` adds it to the
  /// service's broadcasts; call both under the lock that orders the broadcasts, so that nothing
  /// is lost or doubled between the greeting and the stream.
  std::function<void(const std::function<void(const std::string&)>& send,
                     const std::function<void()>& subscribe)>
      on_ws_open;
  /// Receives the function that sends one message to every subscriber of ws_path, and an empty
  /// function when the server is destroyed (stop broadcasting then).
  std::function<void(std::function<void(const std::string&)>)> attach_broadcast;
  /// Every acknowledged change, inside its write (after the change feed and the menu had it).
  std::function<void(const KbChange&)> on_change;
};

struct KbServerOptions {
  std::string bind_address = "127.0.0.1";
  int port = 0;             ///< HTTP port; 0: any free port (see KbServer::port())
  int ws_port = 0;          ///< WebSocket port; 0: any free port; -1: no WebSocket endpoint
  std::string token;        ///< bearer token for writes; must not be empty
  std::string domain_text;  ///< served as GET /domain.pddl (empty: 404)
  int threads = 32;         ///< HTTP worker threads (long polls hold one each)
  std::chrono::seconds max_wait{30};  ///< cap of GET /changes?wait=
  /// Serve the goal menu (GET /menu, POST /menu/command) kept in sync with every write. When the
  /// knowledge base's state does not fit the goal assistant the server still serves, and the
  /// menu endpoints answer 404 with the reason.
  bool menu = false;
  MenuServiceOptions menu_options;
  /// The browser front end (web/, bundled by the build): GET / with `Accept: text/html` serves
  /// its index.html, /web/... its assets. Empty: no front end (GET / answers JSON only).
  std::string web_root;
  /// Robot descriptions served read-only under /models/ for the 3-D view. Empty: none.
  std::string models_root;
  /// Services hosted beside the knowledge base (their routes, WebSocket paths, change hooks).
  std::vector<KbServerExtension> extensions;
};

class KbServer {
 public:
  /// Binds both ports (throws std::runtime_error naming the address when it cannot) and
  /// registers as the knowledge base's change listener. Serving starts with start().
  KbServer(KnowledgeBase& kb, KbServerOptions options);
  ~KbServer();  ///< stop()
  KbServer(const KbServer&) = delete;
  KbServer& operator=(const KbServer&) = delete;

  /// Serves on background threads.
  void start();
  /// Stops accepting, finishes the requests in progress, closes WebSocket subscribers with
  /// 1001. Idempotent.
  void stop();
  int port() const;
  int wsPort() const;  ///< -1 when disabled
  /// The goal menu; nullptr when disabled or when it could not be built (see menuError()).
  MenuService* menu();
  /// Why the menu is not served (empty when it is, or when it was not asked for).
  std::string menuError() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mobimo::assist
