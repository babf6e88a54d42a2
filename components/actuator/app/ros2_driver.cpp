// The ros2 actuator driver: a ROS 2 base driven action by action, each
// closed on the base's own odometry (ros2::OdometryDrive). It sends
// geometry_msgs/Twist on rt/<ros2.cmd_vel_topic> and reads nav_msgs/Odometry
// from rt/<ros2.odom_topic>, on a participant of its own on ros2.domain
// (UDP only, as engram-ros2-bridge's), so any DDS implementation matches.
// An action is done when the odometry says the base moved 0.5 m (or turned
// 45 degrees), not after a time; its done state carries that motion.
#include "ros2_driver.hpp"

#include "ros2_msgs.hpp"

namespace engram::actuator {

namespace {

class Ros2Driver final : public ActuatorDriver {
 public:
  explicit Ros2Driver(const Config& cfg)
      : cfg_(cfg),
        drive_(ros2::drive_config_from(cfg)),
        cmd_topic_(ros2::ros2_topic(cfg, cfg.get_string("ros2.cmd_vel_topic"))),
        odom_topic_(ros2::ros2_topic(cfg, cfg.get_string("ros2.odom_topic"))) {
    twist_.period_ns = static_cast<std::int64_t>(1e9 / cfg.get_double("ros2.rate_hz"));
  }

  Status open() override {
    auto p = ros2::ros2_participant(cfg_, "engram-actuator-ros2");
    if (!p) return p.error();
    ros_ = std::move(p).value();
    Status st;
    if (!((st = twist_.writer.open(ros_, cmd_topic_, rt::QosPreset::Commands, 4)) &&
          (st = odom_.open(ros_, odom_topic_, rt::QosPreset::Status, rt::Delivery::Latest, 1))))
      return st;
    return {};
  }

  bool write(planner::Action a, std::int64_t now_ns) noexcept override {
    take_odometry(now_ns);
    const bool ok = drive_.start(a, now_ns);
    twist_.update(drive_.twist(), now_ns);
    measured_ = false;
    return ok;
  }

  DriveState read(std::int64_t now_ns) noexcept override {
    take_odometry(now_ns);
    const ros2::DrivePhase p = drive_.step(now_ns);
    twist_.update(drive_.twist(), now_ns);
    switch (p) {
      case ros2::DrivePhase::Moving: return DriveState::Moving;
      case ros2::DrivePhase::Done:
        measured_ = drive_.has_odometry();
        return DriveState::Done;
      case ros2::DrivePhase::Fault: return DriveState::Fault;
      case ros2::DrivePhase::Idle: break;
    }
    return DriveState::Idle;
  }

  void stop() noexcept override {
    drive_.stop();
    twist_.update(drive_.twist(), rt::monotonic_ns());  // zero at once: a change is never held back
  }

  bool odometry(MeasuredMotion& out) const noexcept override {
    if (!measured_) return false;
    out.forward_m = static_cast<float>(drive_.measured_forward_m());
    out.turn_rad = static_cast<float>(drive_.measured_turn_rad());
    return true;
  }

  const char* fault() const noexcept override { return drive_.fault(); }

  void flush_log() noexcept override {
    // Off the loop (health thread): say once why nothing moves.
    if (!warned_ && odom_.matched() == 0 && rt::monotonic_ns() - opened_ns_ > 5'000'000'000) {
      fmt::print(stderr, "engram-actuator: ros2 driver: no publisher of {} on ROS 2 domain {} yet\n", odom_topic_,
                 cfg_.get_int("ros2.domain") < 0 ? cfg_.get_int("dds.domain") : cfg_.get_int("ros2.domain"));
      warned_ = true;
    }
  }

  void close() noexcept override {
    twist_.zero();  // a base left with a velocity would keep it
    twist_.writer.close();
    odom_.close();
    ros_ = rt::Participant{};
  }

 private:
  void take_odometry(std::int64_t now_ns) noexcept {
    if (odom_.read_latest() != rt::ReadStatus::NewData) return;
    const nav_msgs::msg::Odometry& o = odom_.latest();
    const auto& q = o.pose().pose_value().orientation();
    drive_.odometry(ros2::BasePose{o.pose().pose_value().position().x(), o.pose().pose_value().position().y(),
                                   ros2::yaw_of(q.x(), q.y(), q.z(), q.w())},
                    now_ns);
  }

  const Config& cfg_;
  ros2::OdometryDrive drive_;
  std::string cmd_topic_, odom_topic_;
  rt::Participant ros_;
  ros2::TwistOut twist_;
  rt::Reader<nav_msgs::msg::Odometry> odom_;
  bool measured_ = false;
  bool warned_ = false;
  std::int64_t opened_ns_ = rt::monotonic_ns();
};

}  // namespace

Result<std::unique_ptr<ActuatorDriver>> make_ros2_driver(const DriverContext& ctx) {
  return std::unique_ptr<ActuatorDriver>(std::make_unique<Ros2Driver>(ctx.cfg));
}

}  // namespace engram::actuator

namespace engram::actuator {
void add_ros2_driver_schema(ConfigSchema& schema) { ros2::add_drive_schema(schema); }
}  // namespace engram::actuator
