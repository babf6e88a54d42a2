// engram-web: the operator's console in a browser. One process on the
// laptop, a DDS participant like engram-console, serving the page and its
// API over HTTP (HTTPS with web.tls_cert and web.tls_key). Prints the URL,
// with its token, and serves until Ctrl-C.
#include <fmt/core.h>

#include <csignal>
#include <thread>

#include "engram/runtime/paths.hpp"
#include "engram/runtime/cli.hpp"
#include "engram/runtime/component.hpp"
#include "engram/runtime/config.hpp"
#include "engram/runtime/dds_env.hpp"
#include "engram/runtime/robots.hpp"
#include "engram/version.hpp"
#include "engram/web/web_server.hpp"

using namespace engram;

int main(int argc, char** argv) {
  ConfigSchema schema;
  schema.add_string("web.bind", "127.0.0.1", "address to listen on (0.0.0.0: every interface)");
  schema.add_int("web.port", 8080, 0, 65535, "TCP port (0: any free one)");
  schema.add_string("web.token", "", "access token (empty: a new one at every start, printed in the URL)");
  schema.add_int("web.max_upload_bytes", 8 << 20, 1024, 1 << 30, "largest goal photo accepted (larger: 413)");
  schema.add_string("web.tls_cert", "", "HTTPS: certificate (PEM)");
  schema.add_string("web.tls_key", "", "HTTPS: private key (PEM)");
  schema.add_int("web.threads", 64, 4, 1024, "HTTP worker threads (each live page's event stream holds one)");
  schema.add_string("web.url_file", "", "also write the URL (with the token) to this file");
  schema.add_bool("web.fleet", false,
                  "the fleet page: a tile per robot on the domain (robot.name is not used); each robot's own page on "
                  "the next ports (web.port + 1, + 2, ...)");
  rt::add_dds_keys(schema, rt::dds_env_or_exit("engram-web"), "console", "DDS Security identity (an operator's: console)",
                   rt::RobotRole::Tool);
  Config cfg = load_config_or_exit(schema, argc, argv, "engram-web", "the operator's console in a browser");
  const auto& stop = rt::install_stop_signals();
  web::WebConfig wc;
  wc.bind = cfg.get_string("web.bind");
  wc.port = static_cast<int>(cfg.get_int("web.port"));
  wc.token = cfg.get_string("web.token");
  wc.max_upload_bytes = static_cast<std::size_t>(cfg.get_int("web.max_upload_bytes"));
  wc.tls_cert = cfg.get_string("web.tls_cert");
  wc.tls_key = cfg.get_string("web.tls_key");
  wc.threads = static_cast<int>(cfg.get_int("web.threads"));
  const std::string profile = cfg.get_string("dds.profile_file");
  const int domain = static_cast<int>(cfg.get_int("dds.domain"));
  const rt::SecurityConfig sec{cfg.get_string("dds.security_dir"), cfg.get_string("dds.identity")};
  // Prints the address (and writes web.url_file), then serves until a signal.
  auto serve = [&](const std::string& url) {
    fmt::print("engram-web: open {}\n", url);
    std::fflush(stdout);
    if (!cfg.get_string("web.url_file").empty()) {
      if (std::FILE* f = std::fopen(cfg.get_string("web.url_file").c_str(), "w")) {
        fmt::print(f, "{}\n", url);
        std::fclose(f);
      }
    }
    while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  };
  if (cfg.get_bool("web.fleet")) {
    rt::RobotDirectory dir;  // outlives the participant that reports to it
    auto p = rt::Participant::create(profile, "engram_local", "engram-web", domain, sec, {}, &dir);
    if (!p) {
      fmt::print(stderr, "engram-web: {}\n", p.error().message);
      return 1;
    }
    web::FleetServer fleet(dir, [&](const std::string& robot) {
      return rt::Participant::create(profile, "engram_local", "engram-web", domain, sec, robot);
    }, wc);
    if (auto st = fleet.start(); !st) {
      fmt::print(stderr, "engram-web: {}\n", st.error().message);
      return st.error().code;
    }
    serve(fleet.url());
    fleet.stop();
    p->raw()->set_listener(nullptr);
    return 0;
  }
  {
    auto p = rt::tool_participant(profile, "engram_local", "engram-web", domain, sec, cfg.get_string("robot.name"));
    if (!p) {
      fmt::print(stderr, "engram-web: {}\n", p.error().message);
      return 1;
    }
    web::WebServer server(*p, wc);
    if (auto st = server.start(); !st) {
      fmt::print(stderr, "engram-web: {}\n", st.error().message);
      return st.error().code;
    }
    serve(server.url());
    server.stop();
  }
  return 0;
}
