#pragma once
// ActuationController: the actuator's logic, stepped with its inputs and a
// clock, so tests drive it in-process with a fake clock and no sleeps.
//  - Commands are filtered by sequence number per writer: a duplicate or an
//    out-of-order command is rejected and counted; one writer's huge seq (a
//    planner restarted, or anyone else on the network) does not lock out
//    another. The newest valid command of a cycle is applied.
//  - The driver reports when the action is done (or faulted); the
//    controller then emits a "done" state for the planner.
//  - The watchdog stops the body when no valid command arrived within
//    `watchdog_ns`, and emits a state saying so, once per silence. An
//    action the driver is still carrying out (a real base driving its 0.5 m)
//    may run up to `max_action_ns` while the planner waits for its outcome;
//    the watchdog then counts from when it ended. One that runs longer is
//    stopped, as a fault. Meanwhile a state with done false goes out every
//    `progress_ns`: the planner then knows the body is still at it.
//  - A moving command decided longer than `max_age_ns` ago (queued while
//    the actuator was stopped or its link was down) is never applied: it is
//    refused, counted, and answered with a done state marked as a fault, so
//    that the planner decides again and learns nothing from it.
//  - Frame-to-wheel latency, total and per hop, from the command's stamps.
// All but the constructor is real-time safe: fixed arrays, no allocation.
#include <array>
#include <atomic>
#include <cstdint>

#include "engram/actuator/actuator_driver.hpp"
#include "engram/runtime/histogram.hpp"

namespace engram::actuator {

constexpr std::size_t kHops = 5;  // capture→clustering, clustering, →planner, planner, →actuator

/// Which writer a command came from (a DDS publication handle, or any id).
using WriterId = std::array<std::uint8_t, 16>;

struct Command {
  WriterId writer{};
  std::uint64_t seq = 0;
  planner::Action action = planner::Action::Stop;
  std::uint8_t source = 0;  // as on the wire (planner/command's source)
  std::uint64_t frame_seq = 0;
  // Stamps along the frame's chain (0: not stamped): captured, taken by the
  // clustering, percept published, percept taken by the planner, decided.
  std::int64_t frame_stamp_ns = 0, frame_taken_ns = 0, percept_published_ns = 0, percept_taken_ns = 0, decided_ns = 0;
};

/// actuator/state to publish.
struct StateOut {
  std::uint64_t command_seq = 0;
  planner::Action action = planner::Action::Stop;
  std::uint8_t source = 0;
  bool done = false;
  bool watchdog_stop = false;
  bool fault = false;
  std::uint64_t frame_seq = 0;
  std::int64_t frame_stamp_ns = 0;
  std::int64_t applied_ns = 0;  // wall clock, when the command was applied
  std::int64_t stamp_ns = 0;    // wall clock, when this state arose
  std::uint64_t rejected = 0;
  bool has_odometry = false;  // a done state: the motion the driver measured
  MeasuredMotion odometry{};
};

struct StepOut {
  std::array<StateOut, 2> states{};  // a "done" and a watchdog stop can fall in one cycle
  std::uint32_t state_count = 0;
  bool applied = false;
  std::int64_t poll_again_ns = 0;  // monotonic: while an action runs, look again by then (0: no need)
};

struct ActuationConfig {
  std::int64_t watchdog_ns = 500'000'000;
  /// While an action runs, how often the driver is polled for "done"
  /// between periods (the loop's data release).
  std::int64_t poll_ns = 1'000'000;
  /// How long one action may run (the driver reporting Moving) before the
  /// watchdog may stop it; 0: the watchdog alone (an action must end
  /// within watchdog_ns of its command).
  std::int64_t max_action_ns = 0;
  /// While an action runs, a state saying so (done false) this often, so
  /// that the planner waiting for its outcome knows the body is at it; 0: none.
  std::int64_t progress_ns = 0;
  /// A moving command older than this (its decided_ns against the wall
  /// clock; the planner is on the robot's host) is refused; 0: any age.
  std::int64_t max_age_ns = 500'000'000;
};

class ActuationController {
 public:
  /// Not real-time safe.
  ActuationController(const ActuationConfig& cfg, ActuatorDriver& driver) : cfg_(cfg), driver_(driver) {}

  /// Real-time safe. The watchdog counts from here.
  void start(std::int64_t now_ns) noexcept { last_valid_ns_ = now_ns; }
  /// Real-time safe. One command taken from the topic, in arrival order;
  /// returns false if it was rejected (not newer than its writer's last).
  bool offer(const Command& c) noexcept;
  /// Real-time safe. One cycle: applies the newest valid command offered
  /// since the last step, asks the driver how the action stands, runs the
  /// watchdog. `now_ns` monotonic, `wall_ns` the wall clock for stamps.
  const StepOut& step(std::int64_t now_ns, std::int64_t wall_ns) noexcept;
  /// Real-time safe. Stop the body (the component is deactivated).
  void stop() noexcept { driver_.stop(); }

  // Figures, readable from any thread.
  std::uint64_t applied() const noexcept { return applied_.load(std::memory_order_relaxed); }
  std::uint64_t rejected() const noexcept { return rejected_.load(std::memory_order_relaxed); }
  std::uint64_t watchdog_stops() const noexcept { return watchdog_stops_.load(std::memory_order_relaxed); }
  std::uint64_t faults() const noexcept { return faults_.load(std::memory_order_relaxed); }
  /// Actions stopped because they ran longer than max_action_ns (counted in faults() too).
  std::uint64_t overruns() const noexcept { return overruns_.load(std::memory_order_relaxed); }
  /// Moving commands refused because they were older than max_age_ns.
  std::uint64_t stale() const noexcept { return stale_.load(std::memory_order_relaxed); }
  bool stopped_by_watchdog() const noexcept { return tripped_.load(std::memory_order_relaxed); }
  const rt::LatencyHistogram& e2e() const noexcept { return e2e_; }
  const std::array<rt::LatencyHistogram, kHops>& hops() const noexcept { return hops_; }

 private:
  std::uint64_t& last_seq_of(const WriterId& w) noexcept;
  void emit(const Command& c, bool done, bool watchdog, bool fault, std::int64_t wall_ns, bool applied = true) noexcept;

  ActuationConfig cfg_;
  ActuatorDriver& driver_;
  StepOut out_;
  Command newest_{};
  bool have_newest_ = false;
  Command running_{};
  bool pending_ = false;
  std::int64_t applied_wall_ns_ = 0, last_valid_ns_ = 0, running_since_ns_ = 0, last_progress_ns_ = 0;
  std::uint64_t last_seq_ = 0;  // of the last applied command, whoever wrote it
  std::uint64_t last_e2e_frame_ = 0;
  // The last seq of each writer seen recently; the least recently used
  // entry makes room for a new writer. Fixed size: no allocation.
  struct WriterSeq {
    WriterId writer{};
    std::uint64_t seq = 0;
    std::uint64_t used = 0;
  };
  std::array<WriterSeq, 8> writers_{};
  std::uint64_t writer_clock_ = 0;
  rt::LatencyHistogram e2e_;
  std::array<rt::LatencyHistogram, kHops> hops_;
  std::atomic<bool> tripped_{false};  // written by the cycle, read by the health thread
  std::atomic<std::uint64_t> applied_{0}, rejected_{0}, watchdog_stops_{0}, faults_{0}, overruns_{0}, stale_{0};
};

}  // namespace engram::actuator
