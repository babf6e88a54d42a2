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
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engram/runtime/dds.hpp"
#include "engram/runtime/robots.hpp"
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
  /// Not real-time safe. The robot's state as GET /api/state gives it. Any thread.
  std::string state() const;
  /// Not real-time safe. The newest camera frame as JPEG into `jpeg` (empty:
  /// none yet); returns its frame seq. Any thread.
  std::uint64_t frame(std::vector<std::uint8_t>& jpeg) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// engram-web --set web.fleet=true: a page of tiles, one per robot on the
/// domain (found as they come), each with its camera, mode, goal and
/// health, live. Each robot has today's page, a WebServer on a port of its
/// own (the fleet's port + 1, + 2, ... in the order found; any free port
/// when the fleet's is 0), with the same token; a tile opens it.
//   GET /                         the fleet page
//   GET /api/fleet                [{"name", "port", "state": {as /api/state}}]
//   GET /api/fleet/NAME/frame.jpg that robot's newest frame (X-Frame-Seq)
class FleetServer {
 public:
  /// A participant in a robot's partition.
  using ParticipantFor = std::function<Result<rt::Participant>(const std::string& robot)>;
  FleetServer(const rt::RobotDirectory& dir, ParticipantFor participant_for, WebConfig cfg);
  ~FleetServer();
  FleetServer(const FleetServer&) = delete;
  FleetServer& operator=(const FleetServer&) = delete;
  /// Not real-time safe. Binds, serves, and starts adding robots as the directory sees them.
  Status start();
  /// Not real-time safe. Idempotent.
  void stop();
  std::string url() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A random token of 32 hex digits (from /dev/urandom).
std::string make_token();

}  // namespace engram::web
