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
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <ctime>
#include <string_view>

#include "engram/runtime/clock.hpp"
#include "engram/runtime/histogram.hpp"

namespace engram::rt {

enum class OverrunPolicy : std::uint8_t { Skip, CatchUp, Stop };
/// Parses "skip" / "catch-up" / "stop". Not real-time safe.
bool parse_overrun_policy(std::string_view s, OverrunPolicy& out) noexcept;
const char* to_string(OverrunPolicy p) noexcept;

enum class CycleResult : std::uint8_t { Continue, Stop };
enum class LoopExit : std::uint8_t { Stopped, BodyStopped, Overrun, MaxCycles };

/// What the body is told about its cycle.
struct CycleInfo {
  std::uint64_t cycle = 0;         // 0-based count of cycles run
  std::int64_t scheduled_ns = 0;   // CLOCK_MONOTONIC wake-up time asked for
  std::int64_t woke_ns = 0;        // when it actually woke
  std::int64_t period_ns = 0;
};

struct LoopConfig {
  std::int64_t period_ns = 100'000'000;
  OverrunPolicy overrun = OverrunPolicy::Skip;
  std::uint64_t max_cycles = 0;  // 0 = run until stopped
};

/// Counters a health publisher reads (relaxed atomics: figures, not sync).
struct LoopStats {
  std::atomic<std::uint64_t> cycles{0};
  std::atomic<std::uint64_t> deadline_misses{0};
  std::atomic<std::uint64_t> skipped_cycles{0};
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

  /// Any thread or a signal handler (async-signal-safe). The loop notices at
  /// its next wake-up, within one period.
  void request_stop() noexcept { stop_.store(true, std::memory_order_relaxed); }
  bool stop_requested() const noexcept { return stop_.load(std::memory_order_relaxed); }

  const LoopStats& stats() const noexcept { return stats_; }
  const LoopConfig& config() const noexcept { return cfg_; }

 private:
  LoopConfig cfg_;
  LoopStats stats_;
  std::atomic<bool> stop_{false};
};

}  // namespace engram::rt
