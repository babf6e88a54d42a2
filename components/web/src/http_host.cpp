#include "http_host.hpp"

#include <fmt/core.h>

#include <fstream>

#include <nlohmann/json.hpp>

namespace engram::web {
namespace {

// ?token= (then a cookie for the host, so pages on its other ports pass
// too), "Authorization: Bearer TOKEN", or that cookie.
bool token_ok(const std::string& t, const httplib::Request& req, httplib::Response& res) {
  if (req.has_param("token") && req.get_param_value("token") == t) {
    res.set_header("Set-Cookie", "engram_token=" + t + "; HttpOnly; SameSite=Strict; Path=/");
    return true;
  }
  if (req.get_header_value("Authorization") == "Bearer " + t) return true;
  return req.get_header_value("Cookie").find("engram_token=" + t) != std::string::npos;
}

}  // namespace

void send_error(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(nlohmann::json{{"error", message}}.dump(), "application/json");
}

Status HttpHost::start(const WebConfig& cfg, const std::function<void(httplib::Server&)>& routes) {
  const bool tls = !cfg.tls_cert.empty() || !cfg.tls_key.empty();
  if (tls) {
    if (cfg.tls_cert.empty() || cfg.tls_key.empty()) return make_error("web.tls_cert and web.tls_key go together", 2);
    for (const auto& f : {cfg.tls_cert, cfg.tls_key})
      if (!std::ifstream(f)) return make_error(fmt::format("TLS file {} cannot be read", f));
    auto ssl = std::make_unique<httplib::SSLServer>(cfg.tls_cert.c_str(), cfg.tls_key.c_str());
    if (!ssl->is_valid()) return make_error(fmt::format("TLS certificate {} or key {} is not valid", cfg.tls_cert, cfg.tls_key));
    svr = std::move(ssl);
  } else {
    svr = std::make_unique<httplib::Server>();
  }
  const int threads = cfg.threads;
  svr->new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  svr->set_payload_max_length(cfg.max_upload_bytes);  // larger: 413
  svr->set_write_timeout(1, 0);
  svr->set_read_timeout(5, 0);
  const std::string token = cfg.token;
  svr->set_pre_routing_handler([token](const httplib::Request& req, httplib::Response& res) {
    if (!token_ok(token, req, res)) {
      send_error(res, 401, "a token is needed: open the URL engram-web printed (?token=...), or send Authorization: Bearer TOKEN");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  routes(*svr);
  if (cfg.port == 0) {
    bound_port = svr->bind_to_any_port(cfg.bind.c_str());
    if (bound_port <= 0) return make_error(fmt::format("cannot listen on {} (any port)", cfg.bind));
  } else {
    if (!svr->bind_to_port(cfg.bind.c_str(), cfg.port))
      return make_error(fmt::format("cannot listen on {}:{} (in use, or not an address of this host)", cfg.bind, cfg.port));
    bound_port = cfg.port;
  }
  thread = std::thread([this] { svr->listen_after_bind(); });
  return {};
}

void HttpHost::stop() {
  if (svr) svr->stop();
  if (thread.joinable()) thread.join();
}

std::string HttpHost::url(const WebConfig& cfg) const {
  const bool tls = !cfg.tls_cert.empty();
  return fmt::format("{}://{}:{}/?token={}", tls ? "https" : "http", cfg.bind == "0.0.0.0" ? "localhost" : cfg.bind, bound_port,
                     cfg.token);
}

}  // namespace engram::web
