#include "engram/runtime/periodic_loop.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <climits>
#include <thread>

using namespace engram::rt;

namespace {
void busy_for(std::int64_t ns) {
  const auto end = monotonic_ns() + ns;
  while (monotonic_ns() < end) {
  }
}
}  // namespace

TEST(PeriodicLoop, NoDriftOver1000Cycles) {
  LoopConfig cfg;
  // 5 ms: this shared VM sees wake-up spikes of up to about 3 ms (cyclictest),
  // and the bound below is one period. The exact grid check is the drift test.
  cfg.period_ns = 5'000'000;
  cfg.max_cycles = 1000;
  cfg.overrun = OverrunPolicy::CatchUp;  // a hiccup of this shared machine must not shift the grid
  PeriodicLoop loop(cfg);
  std::int64_t first_sched = 0, last_woke = 0, last_sched = 0;
  const auto exit = loop.run([&](const CycleInfo& c) {
    if (c.cycle == 0) first_sched = c.scheduled_ns;
    last_woke = c.woke_ns;
    last_sched = c.scheduled_ns;
    return CycleResult::Continue;
  });
  EXPECT_EQ(exit, LoopExit::MaxCycles);
  EXPECT_EQ(loop.stats().cycles.load(), 1000u);
  // The schedule is absolute: cycle 999 is scheduled exactly 999 periods after cycle 0.
  EXPECT_EQ(last_sched - first_sched, 999 * cfg.period_ns);
  // and the last wake-up is within one period of start + 1000 periods, start
  // being the loop's own (the first wake-up is one period after it).
  const std::int64_t start = first_sched - cfg.period_ns;
  EXPECT_GE(last_woke, start + 1000 * cfg.period_ns);
  EXPECT_LT(last_woke - (start + 1000 * cfg.period_ns), cfg.period_ns);
  EXPECT_EQ(loop.stats().wake_latency.count(), 1000u);
}

TEST(PeriodicLoop, SkipPolicyCountsMissAndStaysOnGrid) {
  LoopConfig cfg;
  cfg.period_ns = 2'000'000;
  cfg.overrun = OverrunPolicy::Skip;
  cfg.max_cycles = 6;
  PeriodicLoop loop(cfg);
  std::vector<std::int64_t> sched;
  loop.run([&](const CycleInfo& c) {
    sched.push_back(c.scheduled_ns);
    if (c.cycle == 2) busy_for(5'000'000);  // overruns by 1.5 periods
    return CycleResult::Continue;
  });
  EXPECT_GE(loop.stats().deadline_misses.load(), 1u);
  EXPECT_GE(loop.stats().skipped_cycles.load(), 2u);
  for (std::size_t i = 1; i < sched.size(); ++i) {
    EXPECT_EQ((sched[i] - sched[0]) % cfg.period_ns, 0);  // still on the period grid
    EXPECT_GT(sched[i], sched[i - 1]);
  }
  EXPECT_GE(sched[3] - sched[2], 3 * cfg.period_ns);  // missed slots were skipped
}

TEST(PeriodicLoop, CatchUpPolicyRunsMissedCycles) {
  LoopConfig cfg;
  cfg.period_ns = 2'000'000;
  cfg.overrun = OverrunPolicy::CatchUp;
  cfg.max_cycles = 8;
  PeriodicLoop loop(cfg);
  std::vector<std::int64_t> sched;
  loop.run([&](const CycleInfo& c) {
    sched.push_back(c.scheduled_ns);
    if (c.cycle == 1) busy_for(7'000'000);
    return CycleResult::Continue;
  });
  EXPECT_GE(loop.stats().deadline_misses.load(), 1u);
  EXPECT_EQ(loop.stats().skipped_cycles.load(), 0u);
  for (std::size_t i = 1; i < sched.size(); ++i) EXPECT_EQ(sched[i] - sched[i - 1], cfg.period_ns);
}

TEST(PeriodicLoop, StopPolicyLeavesOnOverrun) {
  LoopConfig cfg;
  // Wide: a late wake-up on a busy machine must not count as the overrun
  // (5 ms was not enough with both cores loaded by other tests).
  cfg.period_ns = 50'000'000;
  cfg.overrun = OverrunPolicy::Stop;
  PeriodicLoop loop(cfg);
  int cycles = 0;
  const auto exit = loop.run([&](const CycleInfo& c) {
    ++cycles;
    if (c.cycle == 3) busy_for(120'000'000);
    return CycleResult::Continue;
  });
  EXPECT_EQ(exit, LoopExit::Overrun);
  EXPECT_EQ(cycles, 4);
  EXPECT_EQ(loop.stats().deadline_misses.load(), 1u);
}

TEST(PeriodicLoop, RequestStopFromAnotherThread) {
  LoopConfig cfg;
  cfg.period_ns = 1'000'000;
  PeriodicLoop loop(cfg);
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    loop.request_stop();
  });
  const auto exit = loop.run([](const CycleInfo&) { return CycleResult::Continue; });
  stopper.join();
  EXPECT_EQ(exit, LoopExit::Stopped);
  EXPECT_GT(loop.stats().cycles.load(), 2u);
}

TEST(PeriodicLoop, ParsesPolicies) {
  OverrunPolicy p;
  EXPECT_TRUE(parse_overrun_policy("catch-up", p));
  EXPECT_EQ(p, OverrunPolicy::CatchUp);
  EXPECT_FALSE(parse_overrun_policy("never", p));
}

// Data release: an input releases a cycle at once (here within a period of
// 1 s, so a cycle that came from the timer instead would be obvious), and
// with no input the loop still runs every period.
TEST(PeriodicLoopData, AnInputReleasesACycleLongBeforeThePeriod) {
  LoopConfig cfg;
  cfg.period_ns = 1'000'000'000;
  cfg.release = Release::Data;
  cfg.max_cycles = 5;
  PeriodicLoop loop(cfg);
  std::thread feeder([&] {
    for (int i = 0; i < 5; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      loop.trigger();
    }
  });
  int triggered = 0;
  const std::int64_t t0 = monotonic_ns();
  const auto exit = loop.run([&](const CycleInfo& c) {
    triggered += c.triggered;
    EXPECT_GE(c.woke_ns, c.scheduled_ns);
    return CycleResult::Continue;
  });
  feeder.join();
  EXPECT_EQ(exit, LoopExit::MaxCycles);
  EXPECT_EQ(triggered, 5);
  EXPECT_EQ(loop.stats().triggered_cycles.load(), 5u);
  EXPECT_LT(monotonic_ns() - t0, cfg.period_ns);  // five cycles in far less than one period
}

TEST(PeriodicLoopData, WithoutInputTheLoopStillRunsEveryPeriod) {
  LoopConfig cfg;
  cfg.period_ns = 5'000'000;
  cfg.release = Release::Data;
  cfg.max_cycles = 20;
  PeriodicLoop loop(cfg);
  std::int64_t prev = 0;
  int triggered = 0;
  loop.run([&](const CycleInfo& c) {
    triggered += c.triggered;
    if (prev) {
      EXPECT_GE(c.woke_ns - prev, cfg.period_ns);  // released by the period: never sooner
    }
    prev = c.woke_ns;
    return CycleResult::Continue;
  });
  EXPECT_EQ(triggered, 0);
  EXPECT_EQ(loop.stats().cycles.load(), 20u);
}

// A burst of input cannot run the body faster than min_gap.
TEST(PeriodicLoopData, ABurstOfInputIsBoundedByTheMinimumGap) {
  LoopConfig cfg;
  cfg.period_ns = 100'000'000;
  cfg.min_gap_ns = 10'000'000;
  cfg.release = Release::Data;
  PeriodicLoop loop(cfg);
  std::atomic<bool> run{true};
  std::thread flood([&] {
    while (run.load()) loop.trigger();  // far faster than 1 per 10 ms
  });
  std::int64_t prev = 0, min_gap_seen = INT64_MAX;
  loop.run([&](const CycleInfo& c) {
    if (prev && c.triggered) {
      min_gap_seen = std::min(min_gap_seen, c.woke_ns - prev);
    }
    prev = c.woke_ns;
    if (c.cycle + 1 >= 20) {
      run.store(false);
      return CycleResult::Stop;
    }
    return CycleResult::Continue;
  });
  flood.join();
  EXPECT_GE(min_gap_seen, cfg.min_gap_ns);
}

TEST(PeriodicLoopData, StopWakesALoopWaitingForInput) {
  LoopConfig cfg;
  cfg.period_ns = 10'000'000'000;  // 10 s: only the stop can end the wait soon
  cfg.release = Release::Data;
  PeriodicLoop loop(cfg);
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    loop.request_stop();
  });
  const std::int64_t t0 = monotonic_ns();
  EXPECT_EQ(loop.run([](const CycleInfo&) { return CycleResult::Continue; }), LoopExit::Stopped);
  stopper.join();
  EXPECT_LT(monotonic_ns() - t0, 5'000'000'000);
}

// release_at: the body asks for its next cycle sooner than the period (an
// action that ends then); the loop honours it without any input.
TEST(PeriodicLoopData, ReleaseAtBringsTheNextCycleForward) {
  LoopConfig cfg;
  cfg.period_ns = 1'000'000'000;
  cfg.release = Release::Data;
  cfg.max_cycles = 3;
  PeriodicLoop loop(cfg);
  loop.trigger();  // the first cycle at once
  int triggered = 0;
  std::int64_t first = 0, last = 0;
  loop.run([&](const CycleInfo& c) {
    triggered += c.triggered;
    if (c.cycle == 0) first = c.woke_ns;
    last = c.woke_ns;
    loop.release_at(c.woke_ns + 20'000'000);
    return CycleResult::Continue;
  });
  EXPECT_EQ(triggered, 1);  // only the first
  EXPECT_GE(last - first, 40'000'000);
  EXPECT_LT(last - first, cfg.period_ns);  // two more cycles in far less than one period
}
