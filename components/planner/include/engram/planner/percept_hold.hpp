#pragma once
// A percept held back while it is ahead of the merges applied. A percept
// classified after a merge names nodes by their new ids, and the merge
// comes on another topic, sometimes after it (a tenth of the percepts of a
// full memory in the demo). Used before those merges, it would teach the
// chain a wrong transition. It is held at most kHoldNs: a lost merge is
// MemorySync's to find. engram-planner's PerceptIn wires it to memory/percept.
#include <atomic>
#include <cstdint>

#include "engram/planner/policy.hpp"

namespace engram::planner {

class PerceptHold {
 public:
  static constexpr std::int64_t kHoldNs = 200'000'000;
  /// Real-time safe. A new percept arrived (the newest replaces one held).
  void arrived(std::int64_t now_ns) noexcept {
    if (held_) return;  // the hold counts from the first percept waiting
    held_ = true;
    since_ = now_ns;
  }
  /// Real-time safe. Whether the held percept may be used now: when the
  /// merges it follows are applied (`caught_up`), or when it has waited
  /// kHoldNs. Releasing it ends the hold.
  bool release(bool caught_up, std::int64_t now_ns) noexcept {
    if (!held_) return false;
    if (caught_up || now_ns - since_ >= kHoldNs) {
      if (!caught_up) timed_out_.fetch_add(1, std::memory_order_relaxed);
      held_ = false;
      return true;
    }
    if (now_ns == since_) waited_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  bool held() const noexcept { return held_; }
  /// Percepts that waited for merges, and those that waited in vain (any thread).
  std::uint64_t waited() const noexcept { return waited_.load(std::memory_order_relaxed); }
  std::uint64_t timed_out() const noexcept { return timed_out_.load(std::memory_order_relaxed); }

 private:
  bool held_ = false;
  std::int64_t since_ = 0;
  std::atomic<std::uint64_t> waited_{0}, timed_out_{0};
};

/// Which decisions go out on planner/command. A stop that repeats the last
/// command says nothing new: it goes out only as the actuator's keepalive,
/// at most every kKeepaliveNs (well inside its watchdog). Sent on every
/// wake-up, each would bring back an actuator state, which wakes the
/// planner again: a ping-pong at the speed of the DDS hops. An operator's
/// stop, a help request or a goal reached always goes out.
class CommandThrottle {
 public:
  static constexpr std::int64_t kKeepaliveNs = 100'000'000;
  /// Real-time safe. Whether to publish this decision (and then it is the last sent).
  bool send(const Decision& d, std::int64_t now_ns) noexcept {
    const bool stop = d.action == Action::Stop;
    if (stop && last_was_stop_ && d.source != Source::Operator && d.help == HelpReason::None && !d.goal_reached &&
        now_ns - last_ns_ < kKeepaliveNs)
      return false;
    last_was_stop_ = stop;
    last_ns_ = now_ns;
    return true;
  }

 private:
  bool last_was_stop_ = false;
  std::int64_t last_ns_ = 0;
};

}  // namespace engram::planner
