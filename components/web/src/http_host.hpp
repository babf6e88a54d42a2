#pragma once
// The HTTP side that engram-web's pages share (web_server.cpp and
// fleet_server.cpp): TLS or not, the thread pool, the limits, the token on
// every request, the bind and the listening thread. Include after the
// headers that pull in Eigen (httplib brings OpenSSL's macros).
// Not real-time code.
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include <httplib.h>

#include "engram/runtime/result.hpp"
#include "engram/web/web_server.hpp"

namespace engram::web {

struct HttpHost {
  std::unique_ptr<httplib::Server> svr;
  std::thread thread;
  int bound_port = 0;

  /// Not real-time safe. Makes the server (HTTPS with cfg.tls_*), refuses
  /// requests without cfg.token (401), adds `routes`, binds and listens on
  /// a thread of its own.
  Status start(const WebConfig& cfg, const std::function<void(httplib::Server&)>& routes);
  /// Not real-time safe. Idempotent.
  void stop();
  /// The address with the token.
  std::string url(const WebConfig& cfg) const;
};

/// Not real-time safe. An error body {"error": message} with `status`.
void send_error(httplib::Response& res, int status, const std::string& message);

}  // namespace engram::web
