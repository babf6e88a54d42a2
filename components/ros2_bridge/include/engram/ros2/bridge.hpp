#pragma once
// The logic of engram-ros2-bridge, apart from DDS so that tests drive it
// with a clock of their own.
//  - TwistMapper: engram's discrete actions (one cell forward, one heading
//    step of spin) as the velocity a ROS 2 base expects on cmd_vel: the
//    action's velocity for the action's duration, then zero; zero at once on
//    a stop, and zero when no command came for the watchdog's time.
//  - convert_image: a sensor_msgs/Image (rgb8, bgr8, mono8, yuv422 = UYVY,
//    yuv422_yuy2 / yuyv) into an engram camera/frame, or the reason it is
//    refused (sizes that disagree, an unknown encoding, too large).
#include <cstdint>
#include <string>

#include "engram/msg/engram.h"
#include "engram/planner/action.hpp"

namespace engram::ros2 {

struct Twist {
  double linear_x = 0, linear_y = 0, linear_z = 0;
  double angular_x = 0, angular_y = 0, angular_z = 0;
  bool operator==(const Twist&) const = default;
  bool zero() const noexcept { return *this == Twist{}; }
};

struct VelocityTable {
  double forward_mps = 0.25;  // forward: one cell of 0.5 m in 2 s
  double forward_s = 2.0;
  double back_mps = 0.25;     // back: as forward, reversed
  double back_s = 2.0;
  double spin_radps = 0.785;  // spin: one of 8 headings (45 degrees) in 1 s
  double spin_s = 1.0;
};

class TwistMapper {
 public:
  /// Not real-time safe.
  TwistMapper(const VelocityTable& t, std::int64_t watchdog_ns) : table_(t), watchdog_ns_(watchdog_ns) {}
  /// Real-time safe. A new command (already checked: seq, action) at `now`.
  void command(planner::Action a, std::int64_t now_ns) noexcept;
  /// Real-time safe. Stop now (the actuator's watchdog, shutdown).
  void stop() noexcept { until_ns_ = 0; }
  /// Real-time safe. The velocity to send at `now`.
  Twist at(std::int64_t now_ns) const noexcept;
  /// Real-time safe. The velocity an action has while it runs.
  Twist velocity(planner::Action a) const noexcept;

 private:
  VelocityTable table_;
  std::int64_t watchdog_ns_;
  Twist current_{};
  std::int64_t until_ns_ = 0, last_command_ns_ = 0;
};

enum class ImageRefusal : std::uint8_t { None, Size, Step, Encoding, TooLarge };
const char* to_string(ImageRefusal r) noexcept;

/// Real-time safe when `out`'s data has capacity for MAX_FRAME_BYTES. Fills
/// out's width, height, encoding and data (not seq or stamp).
ImageRefusal convert_image(std::uint32_t width, std::uint32_t height, const std::string& encoding, std::uint32_t step,
                           const std::uint8_t* data, std::size_t bytes, msg::Frame& out) noexcept;

}  // namespace engram::ros2
