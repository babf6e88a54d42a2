#pragma once
// engram-web's server: an operator console in the browser, on the laptop.
// A DDS participant like engram-console. It reads the camera, the memory's
// thumbnails, the percept, the plan, help requests, commands and health,
// and writes goals, modes, overrides and locate answers. It serves:
//   GET  /                  the page (and /app.js, /style.css), built into the binary
//   GET  /api/events        Server-Sent Events: the robot's state, ~10 per second
//   GET  /api/frame.jpg     the newest camera frame (X-Frame-Seq, X-Frame-Stamp-Ns)
//   GET  /api/mosaic.png    every node's thumbnail in a grid
//   POST /api/goal          {"node": N} | {"here": true} | {"clear": true}
//   POST /api/goal/image    a photo (the body, or multipart field "image")
//   POST /api/mode          {"mode": "idle|explore|seek|teleop", "learning": true}
//   POST /api/override      {"action": "forward|spin_left|spin_right|back|stop"}
//   POST /api/locate        {"node": N}
// Every request needs the token: ?token= (then a cookie), or
// "Authorization: Bearer TOKEN". Errors: 401 token, 404 path, 400 bad JSON
// or field (named), 400 not an image (the decoder's reason), 413 too large.
// Not real-time code: it runs on the laptop, in its own threads.
#include <cstdint>
#include <memory>
#include <string>

#include "engram/runtime/dds.hpp"
#include "engram/runtime/result.hpp"

namespace engram::web {

struct WebConfig {
  std::string bind = "127.0.0.1";
  int port = 8080;  // 0: any free port (port() tells which)
  std::string token;  // empty: one is generated
  std::size_t max_upload_bytes = 8u << 20;
  std::string tls_cert, tls_key;  // both set: HTTPS
  int threads = 64;  // the fixed pool: event streams hold one each
};

class WebServer {
 public:
  WebServer(rt::Participant& p, WebConfig cfg);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  /// Opens the topics, binds and starts serving in background threads.
  Status start();
  /// Stops serving and joins the threads. Idempotent.
  void stop();
  int port() const;
  const std::string& token() const;
  /// The page's address with the token, for the operator to open.
  std::string url() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A random token of 32 hex digits (from /dev/urandom).
std::string make_token();

}  // namespace engram::web
