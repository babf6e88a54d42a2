#pragma once
// PeriodicLoop: the one real-time thread of a component.
//
// Wakes at absolute times on CLOCK_MONOTONIC (next += period, as
// ros2_control's control loop does), so the schedule never drifts. A cycle
// whose body ends after the next wake-up time is a deadline miss, counted and
// handled by the overrun policy:
//   Skip    - drop the cycles that were missed and resume on the period grid;
//   CatchUp - run the missed cycles back to back until on time again;
//   Stop    - leave run() with LoopExit::Overrun.
// Wake-up latency (actual minus scheduled wake time, as cyclictest measures
// it) and execution time go into histograms that any thread may read.
//
// Release (loop.release):
//   Period - on the period grid only (the camera: the source of the chain);
//   Data   - as soon as an input arrives (trigger().post(), from a DDS
//            reader's listener), and on the period when none does: a cycle
//            at least every period, so watchdogs and timeouts still run when
//            input stops. Releases are at least min_gap apart, so a burst of
//            input cannot run the body faster than that. Each release's
//            deadline is one period after it; its wake-up latency is counted
//            from the post (or from the end of the gap). A frame then flows
//            camera -> clustering -> planner -> actuator in one pass instead
//            of waiting up to a period at every stage.
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <ctime>
#include <algorithm>
#include <string_view>

#include "engram/runtime/clock.hpp"
#include "engram/runtime/histogram.hpp"
#include "engram/runtime/wakeup.hpp"

namespace engram::rt {

enum class OverrunPolicy : std::uint8_t { Skip, CatchUp, Stop };
/// Parses "skip" / "catch-up" / "stop". Not real-time safe.
bool parse_overrun_policy(std::string_view s, OverrunPolicy& out) noexcept;
const char* to_string(OverrunPolicy p) noexcept;

enum class CycleResult : std::uint8_t { Continue, Stop };
enum class Release : std::uint8_t { Period, Data };
/// Parses "period" / "data". Not real-time safe.
bool parse_release(std::string_view s, Release& out) noexcept;
enum class LoopExit : std::uint8_t { Stopped, BodyStopped, Overrun, MaxCycles };

/// What the body is told about its cycle.
struct CycleInfo {
  std::uint64_t cycle = 0;         // 0-based count of cycles run
  std::int64_t scheduled_ns = 0;   // CLOCK_MONOTONIC wake-up time asked for
  std::int64_t woke_ns = 0;        // when it actually woke
  std::int64_t period_ns = 0;
  bool triggered = false;          // Data release: an input arrived (else the period ran out)
};

struct LoopConfig {
  std::int64_t period_ns = 100'000'000;
  OverrunPolicy overrun = OverrunPolicy::Skip;
  std::uint64_t max_cycles = 0;  // 0 = run until stopped
  Release release = Release::Period;
  std::int64_t min_gap_ns = 0;   // Data release: least time between two releases
};

/// Counters a health publisher reads (relaxed atomics: figures, not sync).
struct LoopStats {
  std::atomic<std::uint64_t> cycles{0};
  std::atomic<std::uint64_t> deadline_misses{0};
  std::atomic<std::uint64_t> skipped_cycles{0};
  std::atomic<std::uint64_t> triggered_cycles{0};  // Data release: cycles an input released
  LatencyHistogram wake_latency;
  LatencyHistogram exec_time;
};

class PeriodicLoop {
 public:
  /// Not real-time safe.
  explicit PeriodicLoop(LoopConfig cfg) : cfg_(cfg) {}

  /// Runs body(const CycleInfo&) -> CycleResult every period until
  /// request_stop(), the body returns Stop, max_cycles, or an overrun under
  /// the Stop policy. The loop itself is real-time safe; the body must be too.
  template <typename Body>
  LoopExit run(Body&& body) {
    return cfg_.release == Release::Data ? run_data(body) : run_period(body);
  }

  /// Data release, from the body: the next cycle runs no later than the
  /// CLOCK_MONOTONIC time `at` (an action that ends then, a timeout), even
  /// if no input comes and the period has not run out. Real-time safe; a
  /// no-op under Period release.
  void release_at(std::int64_t at) noexcept { release_at_ = at; }

  /// Data release: an input arrived. Real-time safe and async-signal-safe;
  /// a no-op under Period release.
  void trigger() noexcept {
    if (cfg_.release != Release::Data) return;
    posted_ns_.store(monotonic_ns(), std::memory_order_relaxed);
    trigger_.post();
  }

  /// Any thread or a signal handler (async-signal-safe). The loop notices at
  /// its next wake-up, within one period.
  void request_stop() noexcept {
    stop_.store(true, std::memory_order_relaxed);
    trigger_.post();
  }
  bool stop_requested() const noexcept { return stop_.load(std::memory_order_relaxed); }

  const LoopStats& stats() const noexcept { return stats_; }
  const LoopConfig& config() const noexcept { return cfg_; }

 private:
  template <typename Body>
  LoopExit run_period(Body& body) {
    std::int64_t next = monotonic_ns() + cfg_.period_ns;
    for (;;) {
      if (stop_.load(std::memory_order_relaxed)) return LoopExit::Stopped;
      const timespec ts = to_timespec(next);
      int rc;
      do {
        rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
        if (stop_.load(std::memory_order_relaxed)) return LoopExit::Stopped;
      } while (rc == EINTR);
      CycleInfo info;
      info.woke_ns = monotonic_ns();
      info.scheduled_ns = next;
      info.period_ns = cfg_.period_ns;
      info.cycle = stats_.cycles.load(std::memory_order_relaxed);
      stats_.wake_latency.record(info.woke_ns - next);
      const CycleResult r = body(static_cast<const CycleInfo&>(info));
      const std::int64_t end = monotonic_ns();
      stats_.exec_time.record(end - info.woke_ns);
      stats_.cycles.store(info.cycle + 1, std::memory_order_relaxed);
      if (r == CycleResult::Stop) return LoopExit::BodyStopped;
      if (cfg_.max_cycles && info.cycle + 1 >= cfg_.max_cycles) return LoopExit::MaxCycles;
      next += cfg_.period_ns;
      if (end > next) {  // the body ran past the next wake-up: a deadline miss
        stats_.deadline_misses.fetch_add(1, std::memory_order_relaxed);
        switch (cfg_.overrun) {
          case OverrunPolicy::Stop:
            return LoopExit::Overrun;
          case OverrunPolicy::CatchUp:
            break;  // next stays in the past: the next cycle starts at once
          case OverrunPolicy::Skip: {
            const std::int64_t behind = (end - next) / cfg_.period_ns + 1;
            next += behind * cfg_.period_ns;
            stats_.skipped_cycles.fetch_add(static_cast<std::uint64_t>(behind), std::memory_order_relaxed);
            break;
          }
        }
      }
    }
  }

  template <typename Body>
  LoopExit run_data(Body& body) {
    std::int64_t last = monotonic_ns();
    std::int64_t next = last + cfg_.period_ns;  // the period's release, if no input comes first
    bool last_triggered = false;
    for (;;) {
      if (stop_.load(std::memory_order_relaxed)) return LoopExit::Stopped;
      // Not before the gap has passed since the last input-released cycle
      // (an input that arrives meanwhile stays posted and releases right
      // after it). A period release right before an input does not delay it.
      const std::int64_t earliest = last_triggered ? last + cfg_.min_gap_ns : last;
      if (cfg_.min_gap_ns > 0 && monotonic_ns() < earliest) {
        const timespec ts = to_timespec(earliest);
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
        }
      }
      const bool triggered = trigger_.wait_until(next);
      if (stop_.load(std::memory_order_relaxed)) return LoopExit::Stopped;
      CycleInfo info;
      info.woke_ns = monotonic_ns();
      info.triggered = triggered;
      // Scheduled: when the input was posted (or the gap ended, if later),
      // else the period's release time.
      info.scheduled_ns = triggered ? std::max(posted_ns_.load(std::memory_order_relaxed), earliest) : next;
      if (info.scheduled_ns > info.woke_ns) info.scheduled_ns = info.woke_ns;
      info.period_ns = cfg_.period_ns;
      info.cycle = stats_.cycles.load(std::memory_order_relaxed);
      stats_.wake_latency.record(info.woke_ns - info.scheduled_ns);
      if (triggered) stats_.triggered_cycles.fetch_add(1, std::memory_order_relaxed);
      const CycleResult r = body(static_cast<const CycleInfo&>(info));
      const std::int64_t end = monotonic_ns();
      stats_.exec_time.record(end - info.woke_ns);
      stats_.cycles.store(info.cycle + 1, std::memory_order_relaxed);
      if (r == CycleResult::Stop) return LoopExit::BodyStopped;
      if (cfg_.max_cycles && info.cycle + 1 >= cfg_.max_cycles) return LoopExit::MaxCycles;
      last = info.woke_ns;
      last_triggered = triggered;
      next = last + cfg_.period_ns;
      if (release_at_ > 0) {
        next = std::min(next, std::max(release_at_, last));
        release_at_ = 0;
      }
      if (end > info.scheduled_ns + cfg_.period_ns) {  // one period after its release, the body still ran
        stats_.deadline_misses.fetch_add(1, std::memory_order_relaxed);
        if (cfg_.overrun == OverrunPolicy::Stop) return LoopExit::Overrun;
        // Skip and CatchUp alike: the next release is a period after this
        // one's start, or sooner if input is waiting.
      }
    }
  }

  LoopConfig cfg_;
  LoopStats stats_;
  std::atomic<bool> stop_{false};
  Wakeup trigger_;
  std::atomic<std::int64_t> posted_ns_{0};
  std::int64_t release_at_ = 0;  // the loop's own thread only
};

}  // namespace engram::rt
