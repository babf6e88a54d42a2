// engram-web's HTTP layer, in process, with cpp-httplib's client: the token,
// every bad input, and that what is posted over HTTP appears over DDS.
#include <gtest/gtest.h>

#include <chrono>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "engram/runtime/dds.hpp"
#include "engram/runtime/msgs.hpp"
#include "engram/version.hpp"
#include "engram/web/web_server.hpp"
#include "engram/runtime/topics.hpp"

#include <httplib.h>  // last: OpenSSL's macros (see web_server.cpp)

using namespace engram;

namespace {

constexpr int kDomain = 141;

class WebTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto p = rt::Participant::create(std::string(kSourceDir) + "/config/dds/local.xml", "engram_local", "test-web", kDomain);
    ASSERT_TRUE(p) << p.error().message;
    part_ = std::move(p).value();
    auto q = rt::Participant::create(std::string(kSourceDir) + "/config/dds/local.xml", "engram_local", "test-robot", kDomain);
    ASSERT_TRUE(q) << q.error().message;
    robot_ = std::move(q).value();
    ASSERT_TRUE(goals_.open(robot_, rt::topics::kGoal, rt::Delivery::Queue, 16,
                            {}, [](msg::Goal& g) { g.image().reserve(msg::MAX_FRAME_BYTES); }));
    ASSERT_TRUE(overrides_.open(robot_, rt::topics::kOverride.name, rt::QosPreset::Commands, rt::Delivery::Queue, 16));
    web::WebConfig wc;
    wc.port = 0;
    wc.token = "secret-token";
    wc.max_upload_bytes = 1 << 20;
    wc.threads = 8;
    server_ = std::make_unique<web::WebServer>(part_, wc);
    auto st = server_->start();
    ASSERT_TRUE(st) << st.error().message;
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
    client_->set_bearer_token_auth("secret-token");
    client_->set_read_timeout(5, 0);
  }
  void TearDown() override {
    client_.reset();
    if (server_) server_->stop();
    server_.reset();
    goals_.close();
    overrides_.close();
  }
  // POSTs until the server's writer has matched the test's reader (not 503).
  httplib::Result post_matched(const std::string& path, const std::string& body) {
    for (int i = 0;; ++i) {
      auto r = client_->Post(path.c_str(), body, "application/json");
      if (!r || r->status != 503 || i > 100) return r;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  // The server's writer may match this reader before this reader matches
  // it (discovery runs on both sides); a sample sent in between is lost.
  template <typename T>
  void wait_matched(const rt::Reader<T>& r) {
    for (int i = 0; i < 500 && r.matched() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  template <typename T>
  T* wait_front(rt::Reader<T>& r) {
    for (int i = 0; i < 100; ++i) {
      if (T* s = r.front()) return s;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return nullptr;
  }

  rt::Participant part_, robot_;
  rt::Reader<msg::Goal> goals_;
  rt::Reader<msg::Override> overrides_;
  std::unique_ptr<web::WebServer> server_;
  std::unique_ptr<httplib::Client> client_;
};

}  // namespace

TEST_F(WebTest, EveryRequestNeedsTheToken) {
  httplib::Client anon("127.0.0.1", server_->port());
  auto r = anon.Get("/");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
  EXPECT_NE(r->body.find("token"), std::string::npos);
  EXPECT_EQ(anon.Get("/api/events")->status, 401);  // the event stream too
  EXPECT_EQ(anon.Get("/?token=wrong")->status, 401);
  httplib::Client bad("127.0.0.1", server_->port());
  bad.set_bearer_token_auth("wrong");
  EXPECT_EQ(bad.Get("/api/state")->status, 401);
  auto ok = anon.Get("/?token=secret-token");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_NE(ok->body.find("<title>engram</title>"), std::string::npos);
  EXPECT_NE(ok->get_header_value("Set-Cookie").find("engram_token=secret-token"), std::string::npos);
  // Then the cookie alone is enough.
  EXPECT_EQ(anon.Get("/app.js", {{"Cookie", "engram_token=secret-token"}})->status, 200);
  EXPECT_EQ(client_->Get("/api/state")->status, 200);
  EXPECT_NE(server_->url().find("token=secret-token"), std::string::npos);
}

TEST_F(WebTest, UnknownPathsAre404) {
  EXPECT_EQ(client_->Get("/nope")->status, 404);
  EXPECT_EQ(client_->Get("/../etc/passwd")->status, 404);
  EXPECT_EQ(client_->Get("/api/../../etc/passwd")->status, 404);
}

TEST_F(WebTest, BadJsonAndBadFieldsAre400NamingTheField) {
  auto r = client_->Post("/api/goal", "{not json", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(r->body.find("malformed JSON"), std::string::npos);
  r = client_->Post("/api/goal", R"({"node": "seven"})", "application/json");
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(r->body.find("'node'"), std::string::npos);
  EXPECT_EQ(client_->Post("/api/goal", "{}", "application/json")->status, 400);
  EXPECT_EQ(client_->Post("/api/goal", "[1, 2]", "application/json")->status, 400);
  r = client_->Post("/api/override", R"({"action": "jump"})", "application/json");
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(r->body.find("'action'"), std::string::npos);
  r = client_->Post("/api/mode", R"({"mode": "fly"})", "application/json");
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(r->body.find("'mode'"), std::string::npos);
  r = client_->Post("/api/mode", R"({"mode": "seek", "learning": "yes"})", "application/json");
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(r->body.find("'learning'"), std::string::npos);
  EXPECT_EQ(client_->Post("/api/locate", R"({"node": -3})", "application/json")->status, 400);
}

TEST_F(WebTest, UploadsTooLargeAre413AndNonImages400WithTheReason) {
  const std::string big(2 << 20, 'x');
  auto r = client_->Post("/api/goal/image", big, "image/png");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  r = client_->Post("/api/goal/image", "this is not a picture", "image/png");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(r->body.find("the upload"), std::string::npos) << r->body;
  EXPECT_EQ(client_->Post("/api/goal/image", "", "image/png")->status, 400);
}

TEST_F(WebTest, AGoalPostedOverHttpAppearsOnDds) {
  wait_matched(goals_);
  auto r = post_matched("/api/goal", R"({"node": 7})");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  msg::Goal* g = wait_front(goals_);
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->kind(), msg::GOAL_NODE);
  EXPECT_EQ(g->node(), 7u);
  goals_.pop();

  cv::Mat img(30, 40, CV_8UC3, cv::Scalar(10, 200, 30));
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", img, png));
  r = client_->Post("/api/goal/image", std::string(png.begin(), png.end()), "image/png");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  g = wait_front(goals_);
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->kind(), msg::GOAL_IMAGE);
  EXPECT_EQ(g->width(), 40u);
  EXPECT_EQ(g->height(), 30u);
  EXPECT_EQ(g->image().size(), 40u * 30u * 3u);
}

TEST_F(WebTest, AnOverridePostedOverHttpAppearsOnceOnDds) {
  wait_matched(overrides_);
  auto r = post_matched("/api/override", R"({"action": "spin_left"})");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  msg::Override* o = wait_front(overrides_);
  ASSERT_NE(o, nullptr);
  EXPECT_EQ(o->action(), msg::ACTION_SPIN_LEFT);
  overrides_.pop();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(overrides_.front(), nullptr);  // exactly one
}

TEST_F(WebTest, NobodyListeningIs503) {
  // No engram-planner reads hri/locate in this test.
  auto r = client_->Post("/api/locate", R"({"node": 3})", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503);
  EXPECT_NE(r->body.find("engram-planner"), std::string::npos);
}
