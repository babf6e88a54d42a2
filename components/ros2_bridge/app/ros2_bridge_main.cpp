// engram-ros2-bridge: engram on a ROS 2 robot, by wire compatibility alone
// (ROS 2 is not needed: its topics are DDS topics rt/<name> with types
// <pkg>::msg::dds_::<Name>_; in the robot's namespace, rt/<robot.name>/<name>,
// unless ros2.namespaced is false).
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

#include "engram/planner/wire.hpp"
#include "engram/runtime/component.hpp"
#include "engram/runtime/topics.hpp"
#include "ros2_msgs.hpp"

using namespace engram;
using engram::rt::CycleResult;

namespace {

class Bridge final : public rt::Component {
 public:
  Bridge() : Component("ros2_bridge") {}

  Status on_configure(const Config& cfg) override {
    mapper_ = std::make_unique<ros2::TwistMapper>(ros2::velocity_table_from(cfg), static_cast<std::int64_t>(cfg.get_double("ros2.watchdog_s") * 1e9));
    twist_.period_ns = static_cast<std::int64_t>(1e9 / cfg.get_double("ros2.rate_hz"));
    auto p = ros2::ros2_participant(cfg, "engram-ros2-bridge");
    if (!p) return p.error();
    ros_ = std::move(p).value();
    timed_ = cfg.get_bool("ros2.timed_cmd_vel");
    const std::string cmd_topic = ros2::ros2_topic(cfg, cfg.get_string("ros2.cmd_vel_topic"));
    Status st;
    if (timed_) {
      if (!((st = twist_.writer.open(ros_, cmd_topic, rt::QosPreset::Commands, 4)) &&
            (st = commands_.open(participant(), rt::topics::kCommand, rt::Delivery::Queue, 64, components::command_ok)) &&
            (st = states_.open(participant(), rt::topics::kActuatorState.name, rt::QosPreset::Status, rt::Delivery::Queue, 64))))
        return st;
      commands_.release_loop(loop());
    }
    if (const std::string image = cfg.get_string("ros2.image_topic"); !image.empty()) {
      images_.topic = ros2::ros2_topic(cfg, image);
      auto reserve = [](sensor_msgs::msg::Image& m) { m.data().reserve(msg::MAX_FRAME_BYTES); };
      if (!((st = images_.reader.open(ros_, images_.topic, rt::QosPreset::Frames, rt::Delivery::Latest, 1, {}, reserve)) &&
            (st = images_.frames.open(participant(), rt::topics::kFrame, 2, [](msg::Frame& f) { components::reserve(f); }))))
        return st;
      images_.reader.release_loop(loop());
    }
    topics_ = fmt::format("{}{}", timed_ ? cmd_topic + " out" : "no cmd_vel", images_.topic.empty() ? "" : ", " + images_.topic + " in");
    if (!timed_ && images_.topic.empty()) return make_error("ros2.timed_cmd_vel is false and ros2.image_topic is empty: the bridge has nothing to do", 2);  // before any thread reads it
    return {};
  }

  CycleResult on_cycle(const rt::CycleInfo&) override {
    const std::int64_t now = rt::monotonic_ns();
    while (msg::ActionCommand* c = timed_ ? commands_.front() : nullptr) {
      if (c->decision_seq() > last_seq_ || commands_.front_origin() != last_origin_) {
        last_seq_ = c->decision_seq();
        last_origin_ = commands_.front_origin();
        planner::Action a = planner::Action::Stop;
        components::from_msg(c->action(), a);
        mapper_->command(a, now);
        commands_taken_.fetch_add(1, std::memory_order_relaxed);
      }
      commands_.pop();
    }
    while (msg::ActuatorState* s = timed_ ? states_.front() : nullptr) {
      if (s->watchdog_stop()) mapper_->stop();  // the actuator stopped the robot: so does the base
      states_.pop();
    }
    if (timed_) twist_.update(mapper_->at(now), now);
    images_.step();
    return CycleResult::Continue;
  }

  void on_deactivate() override {
    if (timed_) twist_.zero();
  }

  void on_cleanup() override {
    fmt::print("engram-ros2-bridge: {} twists, {} commands, {} images in, {} refused\n", twist_.sent(), commands_taken_.load(),
               images_.in(), images_.refused());
    twist_.writer.close(), images_.close(), commands_.close(), states_.close();
  }

  void fill_health(msg::Health& h) override {
    h.rejected(commands_.rejected() + images_.refused());
    h.status(fmt::format("{}: {} twists, {} commands, {} images, {} refused", topics_, twist_.sent(), commands_taken_.load(),
                         images_.in(), images_.refused()));
    images_.warn(rt::monotonic_ns());  // from this (normal-priority) thread
  }

 private:
  rt::Participant ros_;
  std::unique_ptr<ros2::TwistMapper> mapper_;
  ros2::TwistOut twist_;
  ros2::ImageIn images_;
  rt::Reader<msg::ActionCommand> commands_;
  rt::Reader<msg::ActuatorState> states_;
  std::string topics_;
  bool timed_ = true;
  std::uint64_t last_seq_ = 0;
  rt::Origin last_origin_{};
  std::atomic<std::uint64_t> commands_taken_{0};
};

}  // namespace

int main(int argc, char** argv) {
  auto schema = rt::Component::base_schema(10'000);
  ros2::add_bridge_schema(schema);
  Bridge c;
  return rt::run_component(c, schema, argc, argv, "ros2_bridge: engram's commands as cmd_vel, ROS 2 images as camera/frame");
}
