#pragma once
// OdometryDrive: one engram action on a ROS 2 base, closed on the base's
// own odometry (nav_msgs/Odometry), apart from DDS so that tests drive it
// with a clock and poses of their own.
//
// An action is a distance or an angle, not a time: forward drives
// `forward_m` along the heading it started with, a spin turns `spin_rad`.
// The velocity is the table's until the remaining motion is within
// `slow_s` seconds of it, then falls in proportion (never below
// `min_speed_share` of it), so the base stops within a few millimetres or
// a fraction of a degree of the target at any odometry rate above ~20 Hz.
// The action is done when the odometry says the target is reached; it is
// also done, stalled, when the odometry shows no progress for `stall_s` (a
// wall), with the motion it did make. No odometry for `odom_timeout_s`
// while moving is a fault (the base is not reporting: stop).
//
// Everything is real-time safe: no allocation, no locks, no exceptions.
#include <cstdint>

#include "engram/planner/action.hpp"
#include "engram/ros2/bridge.hpp"

namespace engram::ros2 {

/// A base pose from odometry: metres, radians (yaw, counter-clockwise).
struct BasePose {
  double x = 0, y = 0, yaw = 0;
};

/// Real-time safe. The yaw of a unit quaternion (z-axis rotation; roll and pitch ignored).
double yaw_of(double qx, double qy, double qz, double qw) noexcept;

struct DriveConfig {
  double forward_m = 0.5;        // one forward (and back) action
  double spin_rad = 0.785398;    // one spin (45 degrees: 8 headings)
  double forward_mps = 0.25;
  double back_mps = 0.25;
  double spin_radps = 0.785;
  double slow_s = 0.5;           // slow down over the last this-many seconds of motion
  double min_speed_share = 0.2;  // ... to no less than this share of the speed
  double stall_s = 1.5;          // no progress for this long: done, stalled
  double odom_timeout_s = 0.5;   // no odometry for this long while moving: fault
};

enum class DrivePhase : std::uint8_t { Idle, Moving, Done, Fault };

class OdometryDrive {
 public:
  explicit OdometryDrive(const DriveConfig& cfg) noexcept : cfg_(cfg) {}

  /// Real-time safe. The newest odometry (call as samples arrive, with the
  /// monotonic time they arrived).
  void odometry(const BasePose& p, std::int64_t now_ns) noexcept;
  /// Real-time safe. Starts action `a` from the newest pose. False (and a
  /// fault) when no odometry has arrived yet. A stop is done at once.
  bool start(planner::Action a, std::int64_t now_ns) noexcept;
  /// Real-time safe. Where the action stands at `now`; Done and Fault are
  /// reported once, then Idle.
  DrivePhase step(std::int64_t now_ns) noexcept;
  /// Real-time safe. The velocity to send now (zero unless Moving).
  Twist twist() const noexcept { return twist_; }
  /// Real-time safe. Stop now: zero velocity, Idle.
  void stop() noexcept;
  /// Real-time safe. The motion measured for the last action that ended
  /// (done or stalled): metres along its start heading, radians turned.
  double measured_forward_m() const noexcept { return measured_forward_; }
  double measured_turn_rad() const noexcept { return measured_turn_; }
  bool stalled() const noexcept { return stalled_; }
  bool has_odometry() const noexcept { return have_pose_; }
  /// Real-time safe. Static text: why the last fault.
  const char* fault() const noexcept { return fault_; }

 private:
  double progress() const noexcept;  // along the action's own measure, >= 0 when going the right way
  void finish(bool stalled) noexcept;

  DriveConfig cfg_;
  BasePose pose_{}, start_{};
  bool have_pose_ = false;
  std::int64_t pose_ns_ = 0;
  double turned_ = 0;        // yaw turned since the start, unwrapped
  double last_yaw_ = 0;
  planner::Action action_ = planner::Action::Stop;
  DrivePhase phase_ = DrivePhase::Idle;
  DrivePhase report_ = DrivePhase::Idle;  // Done / Fault waiting to be reported once
  double target_ = 0, speed_ = 0, best_progress_ = 0;
  std::int64_t progress_ns_ = 0;
  Twist twist_{};
  double measured_forward_ = 0, measured_turn_ = 0;
  bool stalled_ = false;
  const char* fault_ = "";
};

}  // namespace engram::ros2
