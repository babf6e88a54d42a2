// engram-ros2-bridge: engram on a ROS 2 robot, by wire compatibility alone
// (ROS 2 is not needed: its topics are DDS topics rt/<name> with types
// <pkg>::msg::dds_::<Name>_).
//  - planner/command (and actuator/state's watchdog stops) out as
//    geometry_msgs/msg/Twist on rt/<ros2.cmd_vel_topic>, at ros2.rate_hz: each
//    action's velocity for its duration (ros2.* table), zero otherwise, zero
//    when commands stop for ros2.watchdog_s, zero on shutdown.
//  - sensor_msgs/msg/Image from rt/<ros2.image_topic> (when set) in as
//    camera/frame: rgb8, bgr8, mono8, yuv422 (UYVY), yuv422_yuy2/yuyv; other
//    encodings and sizes that disagree are dropped, counted and warned about
//    at most every 5 s.
// The ROS side is a second participant on ros2.domain (ROS_DOMAIN_ID when
// set), UDP only (config/dds/ros2.xml), so any DDS implementation matches.
#include <fmt/core.h>

#include <atomic>
#include <cstdlib>

#include "engram/runtime/paths.hpp"
#include "engram/components/messages.hpp"
#include "engram/ros2/bridge.hpp"
#include "engram/ros2/msg/ros2.h"
#include "engram/ros2/msg/ros2PubSubTypes.h"
#include "engram/runtime/component.hpp"
#include "engram/version.hpp"
#include "engram/runtime/topics.hpp"

namespace engram::rt {
template <>
struct TopicTraits<geometry_msgs::msg::Twist> {
  using PubSubType = SafePubSubType<geometry_msgs::msg::TwistPubSubType>;
};
template <>
struct TopicTraits<sensor_msgs::msg::Image> {
  using PubSubType = SafePubSubType<sensor_msgs::msg::ImagePubSubType>;
};
}  // namespace engram::rt

using namespace engram;
using engram::rt::CycleResult;

namespace {

class Bridge final : public rt::Component {
 public:
  Bridge() : Component("ros2_bridge") {}

  Status on_configure(const Config& cfg) override {
    ros2::VelocityTable t;
    t.forward_mps = cfg.get_double("ros2.forward_mps");
    t.forward_s = cfg.get_double("ros2.forward_s");
    t.back_mps = cfg.get_double("ros2.back_mps");
    t.back_s = cfg.get_double("ros2.back_s");
    t.spin_radps = cfg.get_double("ros2.spin_radps");
    t.spin_s = cfg.get_double("ros2.spin_s");
    mapper_ = std::make_unique<ros2::TwistMapper>(t, static_cast<std::int64_t>(cfg.get_double("ros2.watchdog_s") * 1e9));
    twist_period_ns_ = static_cast<std::int64_t>(1e9 / cfg.get_double("ros2.rate_hz"));
    long domain = cfg.get_int("ros2.domain");
    if (domain < 0) domain = cfg.get_int("dds.domain");
    auto p = rt::Participant::create(cfg.get_string("ros2.profile_file"), "engram_ros2", "engram-ros2-bridge", static_cast<int>(domain));
    if (!p) return p.error();
    ros_ = std::move(p).value();
    cmd_topic_ = "rt/" + cfg.get_string("ros2.cmd_vel_topic");
    Status st;
    if (!((st = twist_.open(ros_, cmd_topic_, rt::QosPreset::Commands, 4)) &&
          (st = commands_.open(participant(), rt::topics::kCommand, rt::Delivery::Queue, 64,
                               components::command_ok)) &&
          (st = states_.open(participant(), rt::topics::kActuatorState.name, rt::QosPreset::Status, rt::Delivery::Queue, 64))))
      return st;
    commands_.release_loop(loop());
    const std::string image = cfg.get_string("ros2.image_topic");
    if (!image.empty()) {
      image_topic_ = "rt/" + image;
      auto reserve = [](sensor_msgs::msg::Image& m) { m.data().reserve(msg::MAX_FRAME_BYTES); };
      if (!((st = images_.open(ros_, image_topic_, rt::QosPreset::Frames, rt::Delivery::Latest, 1, {}, reserve)) &&
            (st = frames_.open(participant(), rt::topics::kFrame, 2,
                               [](msg::Frame& f) { f.data().reserve(msg::MAX_FRAME_BYTES); }))))
        return st;
      images_.release_loop(loop());
    }
    topics_ = fmt::format("{} out{}", cmd_topic_, image_topic_.empty() ? "" : ", " + image_topic_ + " in");  // before any thread reads it
    return {};
  }

  CycleResult on_cycle(const rt::CycleInfo&) override {
    const std::int64_t now = rt::monotonic_ns();
    while (msg::ActionCommand* c = commands_.front()) {
      if (c->decision_seq() > last_seq_ || commands_.front_origin() != last_origin_) {
        last_seq_ = c->decision_seq();
        last_origin_ = commands_.front_origin();
        planner::Action a = planner::Action::Stop;
        components::from_msg(c->action(), a);
        mapper_->command(a, now);
        ++commands_taken_;
      }
      commands_.pop();
    }
    while (msg::ActuatorState* s = states_.front()) {
      if (s->watchdog_stop()) mapper_->stop();  // the actuator stopped the robot: so does the base
      states_.pop();
    }
    const ros2::Twist t = mapper_->at(now);
    // At the rate, and at once when the velocity changes (a stop is not late).
    if (now - last_twist_ns_ >= twist_period_ns_ || !(t == last_twist_)) send(t, now);
    if (!image_topic_.empty() && images_.read_latest() == rt::ReadStatus::NewData) bridge_image(images_.latest());
    return CycleResult::Continue;
  }

  void on_deactivate() override {
    // Shutdown: the base gets a zero velocity, written directly (the
    // outbox's sender stops with the writer).
    geometry_msgs::msg::Twist zero;
    for (int i = 0; i < 3; ++i) twist_.write(zero);
  }

  void on_cleanup() override {
    fmt::print("engram-ros2-bridge: {} twists, {} commands, {} images in, {} refused\n", twists_.load(), commands_taken_.load(),
               images_in_.load(), refused_.load());
    twist_.close();
    images_.close();
    commands_.close();
    states_.close();
    frames_.close();
  }

  void fill_health(msg::Health& h) override {
    const std::uint64_t refused = refused_.load(std::memory_order_relaxed);
    h.rejected(commands_.rejected() + refused);
    h.status(fmt::format("{}: {} twists, {} commands, {} images, {} refused", topics_, twists_.load(), commands_taken_.load(),
                         images_in_.load(), refused));
    // The warning for refused images, from this (normal-priority) thread.
    const std::int64_t now = rt::monotonic_ns();
    if (refused > warned_refused_ && now - warned_ns_ > 5'000'000'000) {
      const auto r = static_cast<ros2::ImageRefusal>(last_refusal_.load(std::memory_order_relaxed));
      fmt::print(stderr, "engram-ros2-bridge: dropped {} images from {} (last: {})\n", refused - warned_refused_, image_topic_,
                 ros2::to_string(r));
      warned_refused_ = refused;
      warned_ns_ = now;
    }
  }

 private:
  void send(const ros2::Twist& t, std::int64_t now) noexcept {
    geometry_msgs::msg::Twist* m = twist_.begin_publish();
    if (!m) return;  // counted as a drop
    m->linear().x(t.linear_x);
    m->linear().y(t.linear_y);
    m->linear().z(t.linear_z);
    m->angular().x(t.angular_x);
    m->angular().y(t.angular_y);
    m->angular().z(t.angular_z);
    twist_.commit_publish();
    last_twist_ = t;
    last_twist_ns_ = now;
    twists_.fetch_add(1, std::memory_order_relaxed);
  }

  void bridge_image(const sensor_msgs::msg::Image& img) noexcept {
    images_in_.fetch_add(1, std::memory_order_relaxed);
    msg::Frame* f = frames_.begin_publish();
    if (!f) return;
    const auto r = ros2::convert_image(img.width(), img.height(), img.encoding(), img.step(), img.data().data(),
                                       img.data().size(), *f);
    if (r != ros2::ImageRefusal::None) {
      refused_.fetch_add(1, std::memory_order_relaxed);
      last_refusal_.store(static_cast<std::uint8_t>(r), std::memory_order_relaxed);
      return;  // the slot stays free
    }
    const std::int64_t stamp = static_cast<std::int64_t>(img.header().stamp().sec()) * 1'000'000'000 + img.header().stamp().nanosec();
    f->seq(++frame_seq_);
    f->stamp_ns(stamp > 0 ? stamp : rt::realtime_ns());  // the capture time, when the camera gave one
    f->has_pose(false);
    frames_.commit_publish();
  }

  rt::Participant ros_;
  std::unique_ptr<ros2::TwistMapper> mapper_;
  rt::Writer<geometry_msgs::msg::Twist> twist_;
  rt::Reader<sensor_msgs::msg::Image> images_;
  rt::Reader<msg::ActionCommand> commands_;
  rt::Reader<msg::ActuatorState> states_;
  rt::Writer<msg::Frame> frames_;
  std::string cmd_topic_, image_topic_, topics_;
  std::int64_t twist_period_ns_ = 50'000'000, last_twist_ns_ = 0;
  ros2::Twist last_twist_{};
  std::uint64_t last_seq_ = 0, frame_seq_ = 0;
  rt::Origin last_origin_{};
  std::atomic<std::uint64_t> twists_{0}, commands_taken_{0}, images_in_{0}, refused_{0};
  std::atomic<std::uint8_t> last_refusal_{0};
  std::uint64_t warned_refused_ = 0;
  std::int64_t warned_ns_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  auto schema = rt::Component::base_schema(10'000);
  const char* ros_domain = std::getenv("ROS_DOMAIN_ID");
  schema.add_int("ros2.domain", ros_domain ? std::atoi(ros_domain) : -1, -1, 232,
                 "DDS domain of the ROS 2 side (env ROS_DOMAIN_ID; -1 = dds.domain)");
  schema.add_string("ros2.profile_file", rt::data_file("config/dds/ros2.xml"),
                    "Fast DDS profile of the ROS 2 side (profile engram_ros2: UDP only)");
  schema.add_string("ros2.cmd_vel_topic", "cmd_vel", "ROS 2 topic of the velocity commands (published as rt/NAME)");
  schema.add_string("ros2.image_topic", "", "ROS 2 image topic to bring in as camera/frame (rt/NAME; empty = none)");
  schema.add_double("ros2.rate_hz", 20.0, 1.0, 1000.0, "how often cmd_vel is sent");
  schema.add_double("ros2.watchdog_s", 0.5, 0.01, 60.0, "zero velocity when no planner/command came for this long");
  schema.add_double("ros2.forward_mps", 0.25, 0.0, 10.0, "forward: linear.x in m/s");
  schema.add_double("ros2.forward_s", 2.0, 0.0, 60.0, "forward: how long");
  schema.add_double("ros2.back_mps", 0.25, 0.0, 10.0, "back: -linear.x in m/s");
  schema.add_double("ros2.back_s", 2.0, 0.0, 60.0, "back: how long");
  schema.add_double("ros2.spin_radps", 0.785, 0.0, 20.0, "spin: angular.z in rad/s (+ left)");
  schema.add_double("ros2.spin_s", 1.0, 0.0, 60.0, "spin: how long");
  Bridge c;
  return rt::run_component(c, schema, argc, argv, "ros2_bridge: engram's commands as cmd_vel, ROS 2 images as camera/frame");
}
