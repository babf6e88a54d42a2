#include "engram/web/web_server.hpp"

#include <fmt/core.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <atomic>
#include <cmath>
#include <deque>
#include <fstream>
#include <mutex>
#include <thread>

#include "engram/components/goal_image.hpp"
#include "engram/planner/wire.hpp"
#include "engram/planner/action.hpp"
#include "engram/runtime/clock.hpp"
#include "engram/web/assets.hpp"
#include "engram/runtime/topics.hpp"

// Last: OpenSSL's headers, which httplib pulls in, define macros that clash
// with Eigen's (included above through the components' headers).
#include <httplib.h>

#include "http_host.hpp"

namespace engram::web {
namespace {

using json = nlohmann::json;
const char* const kComponents[] = {"camera", "clustering", "planner", "actuator"};

std::uint64_t unique_seq() { return static_cast<std::uint64_t>(rt::realtime_ns()); }

// A frame as an 8-bit BGR image for the JPEG encoder, or empty.
cv::Mat frame_bgr(const msg::Frame& f) {
  if (!components::frame_ok(f)) return {};
  auto* d = const_cast<std::uint8_t*>(f.data().data());
  const int w = static_cast<int>(f.width()), h = static_cast<int>(f.height());
  cv::Mat out;
  switch (f.encoding()) {
    case msg::RGB8: cv::cvtColor(cv::Mat(h, w, CV_8UC3, d), out, cv::COLOR_RGB2BGR); break;
    case msg::GRAY8: out = cv::Mat(h, w, CV_8UC1, d).clone(); break;
    case msg::YUYV: cv::cvtColor(cv::Mat(h, w, CV_8UC2, d), out, cv::COLOR_YUV2BGR_YUYV); break;
  }
  return out;
}

}  // namespace

std::string make_token() {
  std::ifstream r("/dev/urandom", std::ios::binary);
  std::uint8_t b[16] = {};
  r.read(reinterpret_cast<char*>(b), sizeof b);
  std::string s;
  for (std::uint8_t v : b) s += fmt::format("{:02x}", v);
  return s;
}

struct WebServer::Impl {
  rt::Participant& part;
  WebConfig cfg;
  HttpHost http;
  std::thread poll_thread;
  std::atomic<bool> running{false};

  rt::Reader<msg::Frame> frames;
  rt::Reader<msg::MemoryView> views;
  rt::Reader<msg::Percept> percepts;
  rt::Reader<msg::PlanView> plans;
  rt::Reader<msg::HelpRequest> helps;
  rt::Reader<msg::ActionCommand> commands;
  rt::Reader<msg::GoalNode> goal_nodes;
  std::vector<std::unique_ptr<rt::Reader<msg::Health>>> health;
  rt::Writer<msg::Goal> goal_w;
  rt::Writer<msg::ModeRequest> mode_w;
  rt::Writer<msg::Override> override_w;
  rt::Writer<msg::Locate> locate_w;

  std::mutex m;  // the snapshot below
  std::vector<std::uint8_t> jpeg;
  std::uint64_t frame_seq = 0;
  std::int64_t frame_stamp = 0;
  std::vector<std::uint8_t> mosaic_png;
  json mosaic = json::object(), robot = json::object(), help = nullptr, goal = nullptr;
  std::deque<json> log;
  std::map<std::string, json> health_now;
  std::map<std::string, std::deque<json>> health_history;
  std::uint64_t sent_overrides = 0;

  Impl(rt::Participant& p, WebConfig c) : part(p), cfg(std::move(c)) {}

  Status open_topics() {
    Status st;
    if (!((st = frames.open(part, rt::topics::kFrame, rt::Delivery::Latest, 1, components::frame_ok,
                            [](msg::Frame& f) { f.data().reserve(msg::MAX_FRAME_BYTES); })) &&
          (st = views.open(part, rt::topics::kMemoryView, rt::Delivery::Latest, 1, {},
                           [](msg::MemoryView& v) {
                             v.thumbs().reserve(msg::MAX_THUMB_BYTES);
                             v.exemplars().reserve(msg::MAX_EXEMPLAR_BYTES);
                           })) &&
          (st = percepts.open(part, rt::topics::kPercept, rt::Delivery::Latest)) &&
          (st = plans.open(part, rt::topics::kPlan, rt::Delivery::Latest)) &&
          (st = helps.open(part, rt::topics::kHelp, rt::Delivery::Queue, 64)) &&
          (st = commands.open(part, rt::topics::kCommand, rt::Delivery::Queue, 1024)) &&
          (st = goal_nodes.open(part, rt::topics::kGoalNode, rt::Delivery::Latest)) &&
          (st = goal_w.open(part, rt::topics::kGoal)) && (st = mode_w.open(part, rt::topics::kMode)) &&
          (st = override_w.open(part, rt::topics::kOverride)) &&
          (st = locate_w.open(part, rt::topics::kLocate))))
      return st;
    for (const char* c : kComponents) {
      health.push_back(std::make_unique<rt::Reader<msg::Health>>());
      if (!(st = health.back()->open(part, std::string("health/") + c, rt::QosPreset::Status, rt::Delivery::Latest))) return st;
    }
    return {};
  }

  // ---- DDS -> snapshot, on its own thread ----
  void poll() {
    std::int64_t last_jpeg_ns = 0;
    while (running.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      const std::int64_t now = rt::monotonic_ns();
      // At most 30 JPEGs a second: a browser does not show more, and the
      // encoder's time is the laptop's, not the robot's.
      if (now - last_jpeg_ns > 33'000'000 && frames.read_latest() == rt::ReadStatus::NewData) {
        last_jpeg_ns = now;
        encode_frame(frames.latest());
      }
      if (views.read_latest() == rt::ReadStatus::NewData) make_mosaic(views.latest());
      std::lock_guard<std::mutex> lock(m);
      read_robot();
      read_events();
      read_health();
    }
  }

  void encode_frame(const msg::Frame& f) {
    cv::Mat bgr = frame_bgr(f);
    std::vector<std::uint8_t> buf;
    if (!bgr.empty() && cv::imencode(".jpg", bgr, buf, {cv::IMWRITE_JPEG_QUALITY, 80})) {
      std::lock_guard<std::mutex> lock(m);
      jpeg.swap(buf);
      frame_seq = f.seq();
      frame_stamp = f.stamp_ns();
    }
  }

  // The newest percept, plan and goal node into the snapshot (m held).
  void read_robot() {
    if (percepts.read_latest() == rt::ReadStatus::NewData) {
      const msg::Percept& p = percepts.latest();
      robot["percept_node"] = p.node();
      robot["distance"] = p.distance();
      robot["node_count"] = p.node_count();
      json matches = json::array();
      for (std::size_t i = 0; i < p.match_nodes().size() && i < p.match_distances().size(); ++i)
        matches.push_back({{"node", p.match_nodes()[i]}, {"distance", p.match_distances()[i]}});
      robot["matches"] = matches;
    }
    if (plans.read_latest() == rt::ReadStatus::NewData) {
      const msg::PlanView& pv = plans.latest();
      robot["node"] = pv.current_node();
      robot["goal_node"] = pv.goal_node() == 0xFFFFFFFFu ? json(nullptr) : json(pv.goal_node());
      robot["has_path"] = pv.has_path();
      robot["probability"] = pv.probability();
      json path = json::array();
      for (auto n : pv.nodes()) path.push_back(n);
      robot["path"] = path;
    }
    if (goal_nodes.read_latest() == rt::ReadStatus::NewData) {
      const msg::GoalNode& g = goal_nodes.latest();
      goal = {{"seq", g.goal_seq()}, {"valid", g.valid()}, {"unknown_place", g.unknown_place()}, {"node", g.node()}};
    }
  }

  // Help requests and commands, every one (m held).
  void read_events() {
    while (msg::HelpRequest* h = helps.front()) {
      json nodes = json::array();
      for (std::size_t k = 0; k < h->nodes().size() && k < h->probabilities().size(); ++k) {
        json c = {{"node", h->nodes()[k]}, {"p", h->probabilities()[k]}};
        // ambiguous_goal: the views beside the candidate, turned left and right.
        if (k < h->left_nodes().size() && k < h->right_nodes().size()) {
          c["left"] = h->left_nodes()[k];
          c["right"] = h->right_nodes()[k];
        }
        nodes.push_back(c);
      }
      help = {{"seq", h->help_seq()}, {"reason", components::help_name(h->reason())}, {"node", h->current_node()},
              {"goal", h->goal_node()}, {"steps", h->steps_taken()}, {"estimate", h->estimate()}, {"candidates", nodes}};
      helps.pop();
    }
    while (msg::ActionCommand* c = commands.front()) {
      planner::Action a = planner::Action::Stop;
      components::from_msg(c->action(), a);
      robot["action"] = planner::to_string(a);
      robot["source"] = components::source_name(c->source());
      if (c->source() == msg::SOURCE_OPERATOR || c->goal_reached()) {
        log.push_front({{"seq", c->decision_seq()}, {"action", planner::to_string(a)}, {"source", components::source_name(c->source())},
                        {"node", c->node()}, {"goal_reached", c->goal_reached()}, {"goal_seq", c->goal_seq()},
                        {"t_ms", rt::realtime_ns() / 1'000'000}});
        if (log.size() > 40) log.pop_back();
      }
      commands.pop();
    }
  }

  // Each component's health, and its recent history (m held).
  void read_health() {
    for (std::size_t i = 0; i < health.size(); ++i) {
      if (health[i]->read_latest() != rt::ReadStatus::NewData) continue;
      const msg::Health& h = health[i]->latest();
      json j = {{"cycles", h.cycles()},           {"misses", h.deadline_misses()}, {"exec_p99_us", h.exec_p99_us()},
                {"wake_p99_us", h.wake_p99_us()}, {"e2e_p50_us", h.e2e_p50_us()},  {"e2e_p99_us", h.e2e_p99_us()},
                {"status", h.status().to_string()}};
      health_now[kComponents[i]] = j;
      auto& hist = health_history[kComponents[i]];
      hist.push_back({{"misses", h.deadline_misses()}, {"exec_p99_us", h.exec_p99_us()}, {"e2e_p99_us", h.e2e_p99_us()}});
      if (hist.size() > 120) hist.pop_front();
      if (std::string(kComponents[i]) == "planner") {
        const std::string s = h.status().to_string();
        if (s.rfind("mode ", 0) == 0) robot["mode"] = s.substr(5, s.find(',') - 5);
      }
    }
  }

  void make_mosaic(const msg::MemoryView& v) {
    const std::uint32_t n = v.node_count(), tw = v.thumb_width(), th = v.thumb_height();
    if (n == 0 || tw == 0 || th == 0 || static_cast<std::size_t>(n) * tw * th > v.thumbs().size()) return;
    const auto cols = static_cast<std::uint32_t>(std::ceil(std::sqrt(static_cast<double>(n))));
    const std::uint32_t rows = (n + cols - 1) / cols;
    // Each place as it looks: its colour exemplar where the memory sent
    // one, else its prototype's grey thumbnail.
    cv::Mat ex;
    const std::uint32_t ecols = v.exemplar_cols();
    if (ecols > 0 && !v.exemplars().empty() && v.has_exemplar().size() >= n)
      ex = cv::imdecode(cv::Mat(1, static_cast<int>(v.exemplars().size()), CV_8UC1, const_cast<std::uint8_t*>(v.exemplars().data())),
                        cv::IMREAD_COLOR);
    const bool have_ex = !ex.empty() && ex.cols >= static_cast<int>(ecols * tw) &&
                         ex.rows >= static_cast<int>(((n + ecols - 1) / std::max(ecols, 1u)) * th);
    std::uint32_t exemplars = 0;
    cv::Mat grid(static_cast<int>(rows * th), static_cast<int>(cols * tw), CV_8UC3, cv::Scalar(40, 40, 40));
    for (std::uint32_t i = 0; i < n; ++i) {
      cv::Mat dst = grid(cv::Rect(static_cast<int>((i % cols) * tw), static_cast<int>((i / cols) * th), static_cast<int>(tw), static_cast<int>(th)));
      if (have_ex && v.has_exemplar()[i]) {
        ex(cv::Rect(static_cast<int>((i % ecols) * tw), static_cast<int>((i / ecols) * th), static_cast<int>(tw), static_cast<int>(th))).copyTo(dst);
        ++exemplars;
        continue;
      }
      const cv::Mat t(static_cast<int>(th), static_cast<int>(tw), CV_8UC1,
                      const_cast<std::uint8_t*>(v.thumbs().data()) + static_cast<std::size_t>(i) * tw * th);
      cv::cvtColor(t, dst, cv::COLOR_GRAY2BGR);
    }
    std::vector<std::uint8_t> png;
    if (!cv::imencode(".png", grid, png)) return;
    std::lock_guard<std::mutex> lock(m);
    mosaic_png.swap(png);
    mosaic = {{"version", v.memory_version()}, {"nodes", n},       {"cols", cols},          {"rows", rows},
              {"thumb_w", tw},                 {"thumb_h", th},    {"exemplars", exemplars}};
  }

  std::string snapshot() {
    std::lock_guard<std::mutex> lock(m);
    json j;
    j["frame"] = {{"seq", frame_seq}, {"stamp_ns", frame_stamp}};
    j["mosaic"] = mosaic;
    j["robot"] = robot;
    j["help"] = help;
    j["goal"] = goal;
    j["log"] = json(log);
    j["health"] = health_now;
    json hist = json::object();
    for (const auto& [k, v] : health_history) hist[k] = json(v);
    j["history"] = hist;
    j["now_ms"] = rt::realtime_ns() / 1'000'000;
    j["robot_name"] = part.robot();
    return j.dump();
  }

  // ---- HTTP ----
  static Result<json> body_json(const httplib::Request& req) {
    try {
      json j = json::parse(req.body);
      if (!j.is_object()) return make_error("the body must be a JSON object");
      return j;
    } catch (const json::exception& e) {
      return make_error(std::string("malformed JSON: ") + e.what());
    }
  }

  template <typename T>
  bool send(rt::Writer<T>& w, const T& sample, httplib::Response& res, const char* who) {
    if (w.matched() == 0) {
      send_error(res, 503, fmt::format("no {} is listening (is the robot running?)", who));
      return false;
    }
    if (!w.write(sample)) {
      send_error(res, 500, "the DDS write failed");
      return false;
    }
    return true;
  }

  void routes(httplib::Server&) {
    auto& s = *http.svr;
    auto asset = [&s](const char* path, const Asset& a) {
      s.Get(path, [&a](const httplib::Request&, httplib::Response& res) {
        res.set_content(reinterpret_cast<const char*>(a.data), a.size, a.type);
        res.set_header("Cache-Control", "no-store");
      });
    };
    asset("/", kIndexHtml);
    asset("/app.js", kAppJs);
    asset("/style.css", kStyleCss);
    s.Get("/api/frame.jpg", [this](const httplib::Request&, httplib::Response& res) {
      std::lock_guard<std::mutex> lock(m);
      if (jpeg.empty()) return send_error(res, 404, "no camera frame yet");
      res.set_content(reinterpret_cast<const char*>(jpeg.data()), jpeg.size(), "image/jpeg");
      res.set_header("X-Frame-Seq", std::to_string(frame_seq));
      res.set_header("X-Frame-Stamp-Ns", std::to_string(frame_stamp));
      res.set_header("Cache-Control", "no-store");
    });
    s.Get("/api/mosaic.png", [this](const httplib::Request&, httplib::Response& res) {
      std::lock_guard<std::mutex> lock(m);
      if (mosaic_png.empty()) return send_error(res, 404, "no memory view yet");
      res.set_content(reinterpret_cast<const char*>(mosaic_png.data()), mosaic_png.size(), "image/png");
      res.set_header("Cache-Control", "no-store");
    });
    s.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) { res.set_content(snapshot(), "application/json"); });
    s.Get("/api/events", [this](const httplib::Request&, httplib::Response& res) { get_events(res); });
    s.Post("/api/goal", [this](const httplib::Request& req, httplib::Response& res) { post_goal(req, res); });
    s.Post("/api/goal/image", [this](const httplib::Request& req, httplib::Response& res) { post_goal_image(req, res); });
    s.Post("/api/mode", [this](const httplib::Request& req, httplib::Response& res) { post_mode(req, res); });
    s.Post("/api/override", [this](const httplib::Request& req, httplib::Response& res) { post_override(req, res); });
    s.Post("/api/locate", [this](const httplib::Request& req, httplib::Response& res) { post_locate(req, res); });
  }

  void post_goal(const httplib::Request& req, httplib::Response& res) {
    auto j = body_json(req);
    if (!j) return send_error(res, 400, j.error().message);
    msg::Goal g;
    g.goal_seq(unique_seq());
    const json& b = j.value();
    if (b.contains("node")) {
      if (!b["node"].is_number_unsigned()) return send_error(res, 400, "field 'node' must be a node number");
      g.kind(msg::GOAL_NODE);
      g.node(b["node"].get<std::uint32_t>());
    } else if (b.value("here", false)) {
      g.kind(msg::GOAL_CURRENT_VIEW);
    } else if (b.value("clear", false)) {
      g.kind(msg::GOAL_CLEAR);
    } else {
      return send_error(res, 400, "give one of 'node', 'here': true, 'clear': true");
    }
    if (send(goal_w, g, res, "engram-clustering")) res.set_content(json{{"goal_seq", g.goal_seq()}}.dump(), "application/json");
  }

  void post_goal_image(const httplib::Request& req, httplib::Response& res) {
    std::string bytes = req.body;
    if (req.is_multipart_form_data()) {
      if (!req.has_file("image")) return send_error(res, 400, "the form needs a file field 'image'");
      bytes = req.get_file_value("image").content;
    }
    if (bytes.empty()) return send_error(res, 400, "no image in the request");
    auto img = components::decode_goal_image(std::vector<std::uint8_t>(bytes.begin(), bytes.end()), "the upload");
    if (!img) return send_error(res, 400, img.error().message);
    const cv::Mat& rgb = img.value();
    msg::Goal g;
    g.goal_seq(unique_seq());
    g.kind(msg::GOAL_IMAGE);
    g.width(static_cast<std::uint32_t>(rgb.cols));
    g.height(static_cast<std::uint32_t>(rgb.rows));
    g.encoding(msg::RGB8);
    g.image().assign(rgb.data, rgb.data + rgb.total() * 3);
    if (send(goal_w, g, res, "engram-clustering"))
      res.set_content(json{{"goal_seq", g.goal_seq()}, {"width", rgb.cols}, {"height", rgb.rows}}.dump(), "application/json");
  }

  void post_mode(const httplib::Request& req, httplib::Response& res) {
    auto j = body_json(req);
    if (!j) return send_error(res, 400, j.error().message);
    const json& b = j.value();
    if (!b.contains("mode") || !b["mode"].is_string()) return send_error(res, 400, "field 'mode' must be idle, explore, seek or teleop");
    const std::string mode = b["mode"];
    msg::ModeRequest r;
    r.seq(unique_seq());
    if (mode == "idle") r.mode(msg::MODE_IDLE);
    else if (mode == "explore") r.mode(msg::MODE_EXPLORE);
    else if (mode == "seek") r.mode(msg::MODE_SEEK);
    else if (mode == "teleop") r.mode(msg::MODE_TELEOP);
    else return send_error(res, 400, "field 'mode': unknown mode '" + mode + "' (idle, explore, seek, teleop)");
    if (b.contains("learning") && !b["learning"].is_boolean()) return send_error(res, 400, "field 'learning' must be true or false");
    r.learning(b.value("learning", true));
    if (send(mode_w, r, res, "engram-planner")) res.set_content(json{{"mode", mode}}.dump(), "application/json");
  }

  void post_override(const httplib::Request& req, httplib::Response& res) {
    auto j = body_json(req);
    if (!j) return send_error(res, 400, j.error().message);
    const json& b = j.value();
    planner::Action a;
    if (!b.contains("action") || !b["action"].is_string() || !planner::parse_action(b["action"].get<std::string>(), a))
      return send_error(res, 400, "field 'action' must be forward, spin_left, spin_right, back or stop");
    msg::Override o;
    o.seq(unique_seq());
    o.action(components::to_msg(a));
    if (send(override_w, o, res, "engram-planner")) {
      std::lock_guard<std::mutex> lock(m);
      ++sent_overrides;
      res.set_content(json{{"seq", o.seq()}, {"action", planner::to_string(a)}, {"sent", sent_overrides}}.dump(), "application/json");
    }
  }

  void post_locate(const httplib::Request& req, httplib::Response& res) {
    auto j = body_json(req);
    if (!j) return send_error(res, 400, j.error().message);
    const json& b = j.value();
    if (!b.contains("node") || !b["node"].is_number_unsigned()) return send_error(res, 400, "field 'node' must be a node number");
    msg::Locate l;
    l.seq(unique_seq());
    l.node(b["node"].get<std::uint32_t>());
    if (send(locate_w, l, res, "engram-planner")) res.set_content(json{{"node", l.node()}}.dump(), "application/json");
  }

  // A live page's event stream: the state every 100 ms while the server runs.
  void get_events(httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider("text/event-stream", [this](std::size_t, httplib::DataSink& sink) {
      if (!running.load()) return false;
      const std::string ev = "data: " + snapshot() + "\n\n";
      // A client that does not read blocks this write until the server's
      // write timeout; then its connection is dropped, never queued.
      if (!sink.write(ev.data(), ev.size())) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      return running.load();
    });
  }
};

WebServer::WebServer(rt::Participant& p, WebConfig cfg) : impl_(std::make_unique<Impl>(p, std::move(cfg))) {
  if (impl_->cfg.token.empty()) impl_->cfg.token = make_token();
}

WebServer::~WebServer() { stop(); }

Status WebServer::start() {
  Impl& i = *impl_;
  if (auto st = i.open_topics(); !st) return st;
  if (auto st = i.http.start(i.cfg, [&i](httplib::Server& s) { i.routes(s); }); !st) return st;
  i.running.store(true);
  i.poll_thread = std::thread([&i] { i.poll(); });
  return {};
}

void WebServer::stop() {
  if (!impl_) return;
  Impl& i = *impl_;
  i.running.store(false);
  i.http.stop();
  if (i.poll_thread.joinable()) i.poll_thread.join();
}

int WebServer::port() const { return impl_->http.bound_port; }
const std::string& WebServer::token() const { return impl_->cfg.token; }
std::string WebServer::url() const { return impl_->http.url(impl_->cfg); }

std::string WebServer::state() const { return impl_->snapshot(); }

std::uint64_t WebServer::frame(std::vector<std::uint8_t>& jpeg) const {
  std::lock_guard<std::mutex> lock(impl_->m);
  jpeg = impl_->jpeg;
  return impl_->frame_seq;
}

}  // namespace engram::web
