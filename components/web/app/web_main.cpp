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
  rt::add_dds_keys(schema, rt::dds_env_or_exit("engram-web"), "console", "DDS Security identity (an operator's: console)",
                   rt::RobotRole::Tool);
  Config cfg = load_config_or_exit(schema, argc, argv, "engram-web", "the operator's console in a browser");
  const auto& stop = rt::install_stop_signals();
  int rc = 0;
  {
    auto p = rt::tool_participant(cfg.get_string("dds.profile_file"), "engram_local", "engram-web",
                                  static_cast<int>(cfg.get_int("dds.domain")),
                                  rt::SecurityConfig{cfg.get_string("dds.security_dir"), cfg.get_string("dds.identity")},
                                  cfg.get_string("robot.name"));
    if (!p) {
      fmt::print(stderr, "engram-web: {}\n", p.error().message);
      return 1;
    }
    web::WebConfig wc;
    wc.bind = cfg.get_string("web.bind");
    wc.port = static_cast<int>(cfg.get_int("web.port"));
    wc.token = cfg.get_string("web.token");
    wc.max_upload_bytes = static_cast<std::size_t>(cfg.get_int("web.max_upload_bytes"));
    wc.tls_cert = cfg.get_string("web.tls_cert");
    wc.tls_key = cfg.get_string("web.tls_key");
    wc.threads = static_cast<int>(cfg.get_int("web.threads"));
    web::WebServer server(*p, wc);
    if (auto st = server.start(); !st) {
      fmt::print(stderr, "engram-web: {}\n", st.error().message);
      return st.error().code;
    }
    fmt::print("engram-web: open {}\n", server.url());
    std::fflush(stdout);
    if (!cfg.get_string("web.url_file").empty()) {
      if (std::FILE* f = std::fopen(cfg.get_string("web.url_file").c_str(), "w")) {
        fmt::print(f, "{}\n", server.url());
        std::fclose(f);
      }
    }
    while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    server.stop();
  }
  return rc;
}
