// engram-web's fleet page: one WebServer per robot the directory sees, and
// a page of tiles over them (web_server.hpp).
#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "engram/web/assets.hpp"
#include "engram/web/web_server.hpp"

#include "http_host.hpp"

namespace engram::web {

struct FleetServer::Impl {
  const rt::RobotDirectory& dir;
  ParticipantFor participant_for;
  WebConfig cfg;
  HttpHost http;
  std::thread watcher;
  std::atomic<bool> running{false};

  struct Robot {
    rt::Participant part;
    std::unique_ptr<WebServer> server;
  };
  std::mutex m;  // robots
  std::map<std::string, Robot> robots;
  std::set<std::string> failed;  // robots whose page could not start (said once)

  Impl(const rt::RobotDirectory& d, ParticipantFor p, WebConfig c) : dir(d), participant_for(std::move(p)), cfg(std::move(c)) {}

  // A robot's page: its own participant and WebServer, on the next port.
  void add(const std::string& name) {
    if (robots.count(name) || failed.count(name)) return;
    auto p = participant_for(name);
    if (!p) {
      fmt::print(stderr, "engram-web: robot {}: {}\n", name, p.error().message);
      failed.insert(name);
      return;
    }
    WebConfig rc = cfg;
    rc.port = cfg.port == 0 ? 0 : cfg.port + 1 + static_cast<int>(robots.size() + failed.size());
    // The server keeps a reference to the participant: made in place (map
    // nodes do not move).
    Robot& r = robots[name];
    r.part = std::move(p).value();
    r.server = std::make_unique<WebServer>(r.part, rc);
    if (auto st = r.server->start(); !st) {
      fmt::print(stderr, "engram-web: robot {}: {}\n", name, st.error().message);
      robots.erase(name);
      failed.insert(name);
      return;
    }
    fmt::print("engram-web: robot {} at {}\n", name, r.server->url());
    std::fflush(stdout);
  }

  void watch() {
    while (running.load()) {
      for (const auto& r : dir.robots()) {
        std::lock_guard<std::mutex> lock(m);
        add(r.name);
      }
      for (int i = 0; i < 10 && running.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  void routes(httplib::Server& s) {
    s.Get("/", [](const httplib::Request&, httplib::Response& res) {
      res.set_content(reinterpret_cast<const char*>(kFleetHtml.data), kFleetHtml.size, kFleetHtml.type);
      res.set_header("Cache-Control", "no-store");
    });
    s.Get("/api/fleet", [this](const httplib::Request&, httplib::Response& res) {
      nlohmann::json out = nlohmann::json::array();
      std::lock_guard<std::mutex> lock(m);
      for (auto& [name, r] : robots) {
        nlohmann::json state = nlohmann::json::parse(r.server->state(), nullptr, false);
        out.push_back({{"name", name}, {"port", r.server->port()}, {"state", state}});
      }
      res.set_content(out.dump(), "application/json");
      res.set_header("Cache-Control", "no-store");
    });
    s.Get(R"(/api/fleet/([A-Za-z][A-Za-z0-9_]*)/frame\.jpg)", [this](const httplib::Request& req, httplib::Response& res) {
      std::vector<std::uint8_t> jpeg;
      std::uint64_t seq = 0;
      {
        std::lock_guard<std::mutex> lock(m);
        auto it = robots.find(req.matches[1].str());
        if (it == robots.end()) return send_error(res, 404, "no robot '" + req.matches[1].str() + "' (see /api/fleet)");
        seq = it->second.server->frame(jpeg);
      }
      if (jpeg.empty()) return send_error(res, 404, "no camera frame yet");
      res.set_content(reinterpret_cast<const char*>(jpeg.data()), jpeg.size(), "image/jpeg");
      res.set_header("X-Frame-Seq", std::to_string(seq));
      res.set_header("Cache-Control", "no-store");
    });
  }
};

FleetServer::FleetServer(const rt::RobotDirectory& dir, ParticipantFor participant_for, WebConfig cfg)
    : impl_(std::make_unique<Impl>(dir, std::move(participant_for), std::move(cfg))) {
  if (impl_->cfg.token.empty()) impl_->cfg.token = make_token();
}

FleetServer::~FleetServer() { stop(); }

Status FleetServer::start() {
  Impl& i = *impl_;
  if (auto st = i.http.start(i.cfg, [&i](httplib::Server& s) { i.routes(s); }); !st) return st;
  i.running.store(true);
  i.watcher = std::thread([&i] { i.watch(); });
  return {};
}

void FleetServer::stop() {
  if (!impl_) return;
  Impl& i = *impl_;
  i.running.store(false);
  if (i.watcher.joinable()) i.watcher.join();
  i.http.stop();
  std::lock_guard<std::mutex> lock(i.m);
  for (auto& [n, r] : i.robots) r.server->stop();
  for (auto& [n, r] : i.robots) r.server.reset();  // each server before its participant
  i.robots.clear();
}

std::string FleetServer::url() const { return impl_->http.url(impl_->cfg); }

}  // namespace engram::web
