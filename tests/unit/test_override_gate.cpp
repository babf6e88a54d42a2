// OverrideGate: an override is dropped when it came more than max_delay
// later than the quickest from the same writer; clocks of different hosts
// need not agree; the table of writers is bounded.
#include "engram/planner/override_gate.hpp"

#include <gtest/gtest.h>

using engram::planner::OverrideGate;
using engram::planner::WriterId;

namespace {
WriterId writer(std::uint8_t k) {
  WriterId w{};
  w[0] = k;
  w[15] = static_cast<std::uint8_t>(k * 7);
  return w;
}
constexpr std::int64_t ms = 1'000'000;
}  // namespace

TEST(OverrideGate, ALateOverrideIsDroppedAndEachWriterHasItsOwnClock) {
  OverrideGate g(500 * ms);
  const WriterId a = writer(1), b = writer(2);
  EXPECT_TRUE(g.on_time(a, 1000 * ms, 1002 * ms));   // 2 ms on the way: the quickest so far
  EXPECT_TRUE(g.on_time(a, 2000 * ms, 2400 * ms));   // 400 ms slower: still obeyed
  EXPECT_FALSE(g.on_time(a, 3000 * ms, 3600 * ms));  // 598 ms slower: held back, dropped
  EXPECT_TRUE(g.on_time(a, 4000 * ms, 4001 * ms));   // quicker than ever: the new reference
  EXPECT_FALSE(g.on_time(a, 5000 * ms, 5502 * ms));  // 501 ms slower than that
  // b's clock runs 10 s behind ours: only its own lateness counts.
  EXPECT_TRUE(g.on_time(b, 1000 * ms, 11'000 * ms));
  EXPECT_TRUE(g.on_time(b, 2000 * ms, 12'300 * ms));
  EXPECT_FALSE(g.on_time(b, 3000 * ms, 13'700 * ms));
}

TEST(OverrideGate, TheWriterTableIsBoundedLeastRecentlyUsedFirst) {
  OverrideGate g(500 * ms);
  EXPECT_TRUE(g.on_time(writer(1), 0, 1 * ms));
  for (std::uint8_t k = 2; k <= 9; ++k) EXPECT_TRUE(g.on_time(writer(k), 0, 100 * ms));  // 8 more: writer 1 evicted
  // Writer 1 starts afresh: its old quickest (1 ms) is gone, so 700 ms is its new reference.
  EXPECT_TRUE(g.on_time(writer(1), 1000 * ms, 1700 * ms));
  EXPECT_FALSE(g.on_time(writer(1), 2000 * ms, 3300 * ms));
}
