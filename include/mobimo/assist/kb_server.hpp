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
#include <memory>
#include <string>

#include "mobimo/assist/knowledge_base.hpp"
#include "mobimo/assist/menu_service.hpp"

namespace mobimo::assist {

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
