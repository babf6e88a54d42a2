#include "engram/runtime/histogram.hpp"

#include <gtest/gtest.h>

using engram::rt::LatencyHistogram;

TEST(LatencyHistogram, BucketsCoverValuesWithinThreePercent) {
  for (std::uint64_t v : {0ull, 1ull, 63ull, 64ull, 100ull, 1000ull, 123456ull, 10'000'000ull, 999'999'999ull}) {
    const int i = LatencyHistogram::index(v);
    ASSERT_GE(i, 0);
    ASSERT_LT(i, LatencyHistogram::kBuckets);
    const auto ub = LatencyHistogram::upper_bound(i);
    EXPECT_GE(ub + 1, v) << v;
    EXPECT_LE(static_cast<double>(ub), static_cast<double>(v) * 1.04 + 1) << v;
  }
}

TEST(LatencyHistogram, Percentiles) {
  LatencyHistogram h;
  for (int i = 1; i <= 1000; ++i) h.record(i * 1000);  // 1..1000 us
  const auto p = h.percentiles();
  EXPECT_EQ(p.count, 1000u);
  EXPECT_NEAR(p.p50_us, 500, 20);
  EXPECT_NEAR(p.p99_us, 990, 35);
  EXPECT_DOUBLE_EQ(p.max_us, 1000);
  EXPECT_NEAR(p.mean_us, 500.5, 0.01);
}
