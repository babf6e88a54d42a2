#pragma once
// The ROS 2 side's glue (engram-ros2-bridge and the actuator's ros2 driver): the ROS 2 types as topics, the configuration,
// the velocity sent to the base and the images brought in. Real-time safe
// unless marked: samples are reserved ahead.
#include <fmt/core.h>

#include <atomic>
#include <cstdlib>
#include <string>

#include "engram/ros2/bridge.hpp"
#include "engram/ros2/odometry_drive.hpp"
#include "engram/ros2/msg/ros2.h"
#include "engram/ros2/msg/ros2PubSubTypes.h"
#include "engram/runtime/cli.hpp"
#include "engram/runtime/dds.hpp"
#include "engram/runtime/paths.hpp"

namespace engram::rt {
template <>
struct TopicTraits<geometry_msgs::msg::Twist> {
  using PubSubType = SafePubSubType<geometry_msgs::msg::TwistPubSubType>;
};
template <>
struct TopicTraits<nav_msgs::msg::Odometry> {
  using PubSubType = SafePubSubType<nav_msgs::msg::OdometryPubSubType>;
};
template <>
struct TopicTraits<sensor_msgs::msg::Image> {
  using PubSubType = SafePubSubType<sensor_msgs::msg::ImagePubSubType>;
};
}  // namespace engram::rt

namespace engram::ros2 {

/// Not real-time safe. The ros2.* keys of the link to a ROS 2 base, shared
/// by engram-ros2-bridge and the actuator's ros2 driver.
inline void add_link_schema(ConfigSchema& schema) {
  // ROS_DOMAIN_ID when it is a domain id; otherwise -1 (dds.domain).
  const char* env = std::getenv("ROS_DOMAIN_ID");
  const long ros_domain = env ? parse_integer(env, 0, 232).value_or(-1) : -1;
  schema.add_int("ros2.domain", ros_domain, -1, 232, "DDS domain of the ROS 2 side (env ROS_DOMAIN_ID; -1 = dds.domain)");
  schema.add_string("ros2.profile_file", rt::data_file("config/dds/ros2.xml"),
                    "Fast DDS profile of the ROS 2 side (profile engram_ros2: UDP only)");
  schema.add_bool("ros2.namespaced", true,
                  "the ROS 2 topics are in the robot's namespace, /ROBOT/NAME (rt/ROBOT/NAME on the wire; ROBOT is "
                  "robot.name), as several robots on one ROS 2 domain need; false: /NAME (a base that is not namespaced)");
  schema.add_string("ros2.cmd_vel_topic", "cmd_vel", "ROS 2 topic of the velocity commands (published as rt/NAME)");
  schema.add_double("ros2.rate_hz", 20.0, 1.0, 1000.0, "how often cmd_vel is sent");
  schema.add_double("ros2.forward_mps", 0.25, 0.0, 10.0, "forward: linear.x in m/s");
  schema.add_double("ros2.back_mps", 0.25, 0.0, 10.0, "back: -linear.x in m/s");
  schema.add_double("ros2.spin_radps", 0.785, 0.0, 20.0, "spin: angular.z in rad/s (+ left)");
}

/// Not real-time safe. The DDS name of ROS 2 topic `name`: rt/ROBOT/NAME
/// (ros2.namespaced), else rt/NAME.
inline std::string ros2_topic(const Config& cfg, const std::string& name) {
  return cfg.get_bool("ros2.namespaced") ? "rt/" + cfg.get_string("robot.name") + "/" + name : "rt/" + name;
}

/// Not real-time safe. The ros2.* keys of engram-ros2-bridge (timed actions, images).
inline void add_bridge_schema(ConfigSchema& schema) {
  add_link_schema(schema);
  schema.add_string("ros2.image_topic", "", "ROS 2 image topic to bring in as camera/frame (rt/NAME; empty = none)");
  schema.add_bool("ros2.timed_cmd_vel", true,
                  "send planner/command as cmd_vel, each action a velocity for a time (false: images only, "
                  "when engram-actuator's ros2 driver drives the base on odometry)");
  schema.add_double("ros2.watchdog_s", 0.5, 0.01, 60.0, "zero velocity when no planner/command came for this long");
  schema.add_double("ros2.forward_s", 2.0, 0.0, 60.0, "forward: how long (open loop: use actuator.driver=ros2 to drive on odometry)");
  schema.add_double("ros2.back_s", 2.0, 0.0, 60.0, "back: how long");
  schema.add_double("ros2.spin_s", 1.0, 0.0, 60.0, "spin: how long");
}

/// Not real-time safe. The ros2.* keys of the actuator's ros2 driver (actions closed on odometry).
inline void add_drive_schema(ConfigSchema& schema) {
  add_link_schema(schema);
  schema.add_string("ros2.odom_topic", "odom", "ROS 2 topic of the base's nav_msgs/Odometry (rt/NAME)");
  schema.add_double("ros2.forward_m", 0.5, 0.01, 10.0, "one forward (or back) action: this many metres, as the odometry measures");
  schema.add_double("ros2.spin_deg", 45.0, 1.0, 180.0, "one spin: this many degrees, as the odometry measures");
  schema.add_double("ros2.slow_s", 0.5, 0.0, 10.0, "slow down over the last this-many seconds of an action's motion");
  schema.add_double("ros2.min_speed_share", 0.2, 0.01, 1.0, "... to no less than this share of the speed");
  schema.add_double("ros2.stall_s", 1.5, 0.1, 60.0, "no progress for this long: the action is done, stalled (a wall)");
  schema.add_double("ros2.odom_timeout_s", 0.5, 0.05, 10.0, "no odometry for this long while moving: stop, a fault");
}

inline DriveConfig drive_config_from(const Config& cfg) {
  DriveConfig d;
  d.forward_m = cfg.get_double("ros2.forward_m");
  d.spin_rad = cfg.get_double("ros2.spin_deg") * 3.14159265358979323846 / 180.0;
  d.forward_mps = cfg.get_double("ros2.forward_mps");
  d.back_mps = cfg.get_double("ros2.back_mps");
  d.spin_radps = cfg.get_double("ros2.spin_radps");
  d.slow_s = cfg.get_double("ros2.slow_s");
  d.min_speed_share = cfg.get_double("ros2.min_speed_share");
  d.stall_s = cfg.get_double("ros2.stall_s");
  d.odom_timeout_s = cfg.get_double("ros2.odom_timeout_s");
  return d;
}

/// Not real-time safe. The ROS 2 side's participant on ros2.domain (dds.domain when -1).
inline Result<rt::Participant> ros2_participant(const Config& cfg, const char* name) {
  long domain = cfg.get_int("ros2.domain");
  if (domain < 0) domain = cfg.get_int("dds.domain");
  return rt::Participant::create(cfg.get_string("ros2.profile_file"), "engram_ros2", name, static_cast<int>(domain));
}

inline VelocityTable velocity_table_from(const Config& cfg) {
  VelocityTable t;
  t.forward_mps = cfg.get_double("ros2.forward_mps");
  t.forward_s = cfg.get_double("ros2.forward_s");
  t.back_mps = cfg.get_double("ros2.back_mps");
  t.back_s = cfg.get_double("ros2.back_s");
  t.spin_radps = cfg.get_double("ros2.spin_radps");
  t.spin_s = cfg.get_double("ros2.spin_s");
  return t;
}

/// rt/<cmd_vel>: the velocity, at the rate and at once when it changes (a stop is not late).
class TwistOut {
 public:
  rt::Writer<geometry_msgs::msg::Twist> writer;
  std::int64_t period_ns = 50'000'000;
  void update(const Twist& t, std::int64_t now) noexcept {
    if (now - last_ns_ < period_ns && t == last_) return;
    geometry_msgs::msg::Twist* m = writer.begin_publish();
    if (!m) return;  // counted as a drop
    m->linear().x(t.linear_x), m->linear().y(t.linear_y), m->linear().z(t.linear_z);
    m->angular().x(t.angular_x), m->angular().y(t.angular_y), m->angular().z(t.angular_z);
    writer.commit_publish();
    last_ = t;
    last_ns_ = now;
    sent_.fetch_add(1, std::memory_order_relaxed);
  }
  /// Not real-time safe. Shutdown: zero, written directly (the outbox's sender stops with the writer).
  void zero() {
    geometry_msgs::msg::Twist z;
    for (int i = 0; i < 3; ++i) writer.write(z);
  }
  std::uint64_t sent() const noexcept { return sent_.load(std::memory_order_relaxed); }

 private:
  Twist last_{};
  std::int64_t last_ns_ = 0;
  std::atomic<std::uint64_t> sent_{0};
};

/// rt/<image> in as camera/frame; refused images counted, warned about at most every 5 s.
class ImageIn {
 public:
  rt::Reader<sensor_msgs::msg::Image> reader;
  rt::Writer<msg::Frame> frames;
  std::string topic;  // empty: no image topic
  void step() noexcept {
    if (topic.empty() || reader.read_latest() != rt::ReadStatus::NewData) return;
    const sensor_msgs::msg::Image& img = reader.latest();
    in_.fetch_add(1, std::memory_order_relaxed);
    msg::Frame* f = frames.begin_publish();
    if (!f) return;
    const auto r = convert_image(img.width(), img.height(), img.encoding(), img.step(), img.data().data(), img.data().size(), *f);
    if (r != ImageRefusal::None) {
      refused_.fetch_add(1, std::memory_order_relaxed);
      last_refusal_.store(static_cast<std::uint8_t>(r), std::memory_order_relaxed);
      return;  // the slot stays free
    }
    const std::int64_t stamp = static_cast<std::int64_t>(img.header().stamp().sec()) * 1'000'000'000 + img.header().stamp().nanosec();
    f->seq(++seq_);
    f->stamp_ns(stamp > 0 ? stamp : rt::realtime_ns());  // the capture time, when the camera gave one
    f->has_pose(false);
    frames.commit_publish();
  }
  std::uint64_t in() const noexcept { return in_.load(std::memory_order_relaxed); }
  std::uint64_t refused() const noexcept { return refused_.load(std::memory_order_relaxed); }
  /// Not real-time safe (health thread).
  void warn(std::int64_t now) {
    const std::uint64_t n = refused();
    if (n <= warned_ || now - warned_ns_ <= 5'000'000'000) return;
    const auto r = static_cast<ImageRefusal>(last_refusal_.load(std::memory_order_relaxed));
    fmt::print(stderr, "engram-ros2-bridge: dropped {} images from {} (last: {})\n", n - warned_, topic, to_string(r));
    warned_ = n;
    warned_ns_ = now;
  }
  void close() { reader.close(), frames.close(); }

 private:
  std::uint64_t seq_ = 0, warned_ = 0;
  std::int64_t warned_ns_ = 0;
  std::atomic<std::uint64_t> in_{0}, refused_{0};
  std::atomic<std::uint8_t> last_refusal_{0};
};

}  // namespace engram::ros2
