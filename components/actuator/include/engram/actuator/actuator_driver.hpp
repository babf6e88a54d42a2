#pragma once
// ActuatorDriver: the hardware side of the actuator, kept apart from the
// logic (as ros2_control keeps hardware interfaces apart from controllers).
// A driver starts actions, reports when the body has finished one or has a
// fault, and stops. The ActuationController decides what to send and when;
// the driver only talks to the body.
//
// Drivers are chosen by name (`actuator.driver`) from a registry: a driver
// is one file with a factory, plus one line in the registry's list
// (components/actuator/app/drivers.cpp).
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "engram/planner/action.hpp"
#include "engram/runtime/config.hpp"
#include "engram/runtime/result.hpp"

namespace engram::actuator {

/// Where the last action stands, as the body reports it.
enum class DriveState : std::uint8_t { Idle, Moving, Done, Fault };

/// Where the body is, for drivers that know it (the simulated body; a real
/// robot's odometry would fit the same shape): a grid cell and heading
/// step, and the continuous offset from the cell's centre.
struct BodyPose {
  std::int32_t x = 0, y = 0, heading = 0;
  float off_x = 0, off_y = 0, off_heading_deg = 0;
  std::uint64_t actions = 0;  // actions the body has carried out
};

/// Receives the body's pose from a driver (the actuator main publishes it
/// on sim/pose). Called from the control loop: must be real-time safe.
class BodySink {
 public:
  virtual ~BodySink() = default;
  virtual void pose(const BodyPose& p) noexcept = 0;
};

/// The motion the body measured for its last finished action (wheel
/// odometry): metres forward, radians turned counter-clockwise, turn first.
struct MeasuredMotion {
  float forward_m = 0, turn_rad = 0;
};

class ActuatorDriver {
 public:
  virtual ~ActuatorDriver() = default;
  /// Not real-time safe. Connects to the body; a status saying why not.
  virtual Status open() { return {}; }
  /// Real-time safe. Starts `a` (Action::Stop: stop now). False: the body
  /// refused it; fault() says why.
  virtual bool write(planner::Action a, std::int64_t now_ns) noexcept = 0;
  /// Real-time safe. Called every cycle: where the last action stands.
  virtual DriveState read(std::int64_t now_ns) noexcept = 0;
  /// Real-time safe. Stop moving now.
  virtual void stop() noexcept = 0;
  /// Real-time safe. What the body measured for the action read() last
  /// reported Done; false for a driver that measures nothing (the default).
  virtual bool odometry(MeasuredMotion& out) const noexcept {
    (void)out;
    return false;
  }
  /// Real-time safe. The last fault, for the health report (static text or
  /// a buffer the driver owns).
  virtual const char* fault() const noexcept { return ""; }
  /// Not real-time safe. Prints what the driver queued for printing; the
  /// component calls it off the control loop (its health thread).
  virtual void flush_log() noexcept {}
  /// Not real-time safe.
  virtual void close() noexcept {}
};

/// Real-time safe. An action that lasts a fixed time, for drivers whose
/// body reports nothing but time passing (the log and sim drivers). A stop
/// is done at once.
class TimedAction {
 public:
  explicit TimedAction(std::int64_t duration_ns) noexcept : duration_ns_(duration_ns) {}
  void start(planner::Action a, std::int64_t now_ns) noexcept {
    done_at_ = a == planner::Action::Stop ? now_ns : now_ns + duration_ns_;
    moving_ = true;
  }
  /// Idle, Moving, or Done once (then Idle).
  DriveState state(std::int64_t now_ns) noexcept {
    if (!moving_) return DriveState::Idle;
    if (now_ns < done_at_) return DriveState::Moving;
    moving_ = false;
    return DriveState::Done;
  }
  bool moving() const noexcept { return moving_; }
  void stop() noexcept { moving_ = false; }

 private:
  std::int64_t duration_ns_;
  std::int64_t done_at_ = 0;
  bool moving_ = false;
};

/// What a factory gets: the component's configuration and where to report
/// the body's pose.
struct DriverContext {
  const Config& cfg;
  BodySink& body;
};

using DriverFactory = Result<std::unique_ptr<ActuatorDriver>> (*)(const DriverContext&);

struct DriverEntry {
  const char* name;
  const char* help;
  DriverFactory make;
  void (*add_keys)(ConfigSchema&) = nullptr;  // the keys only this driver reads (offered when it is chosen)
};

/// Not real-time safe. Declares actuator.driver (default `def`, one of
/// `drivers`) and each driver's own keys, for that driver.
void add_driver_keys(ConfigSchema& schema, std::span<const DriverEntry> drivers, const std::string& def);

/// Not real-time safe. The driver `name` from `drivers`, opened; an error
/// naming the choices when there is no such driver.
Result<std::unique_ptr<ActuatorDriver>> make_driver(std::span<const DriverEntry> drivers, const std::string& name,
                                                    const DriverContext& ctx);

/// Not real-time safe (the driver it makes is). The log driver prints each
/// action it is given (through a queue drained off the control loop, by
/// flush_log) and reports it done after `actuator.action_s` seconds.
Result<std::unique_ptr<ActuatorDriver>> make_log_driver(const DriverContext& ctx);

}  // namespace engram::actuator
