#pragma once
// LatencyHistogram: fixed-size log-linear histogram of durations in
// nanoseconds (about 3% resolution from 64 ns to 1000 s). One thread
// records; any thread may read percentiles (counters are relaxed atomics, so
// a concurrent read is approximate but never torn).
#include <array>
#include <atomic>
#include <bit>
#include <cstdint>

namespace engram::rt {

struct Percentiles {
  double p50_us = 0, p99_us = 0, p999_us = 0, max_us = 0, mean_us = 0;
  std::uint64_t count = 0;
};

class LatencyHistogram {
 public:
  static constexpr int kSubBits = 5;
  static constexpr int kLinear = 1 << (kSubBits + 1);  // 64 exact buckets
  static constexpr int kMaxExp = 40;
  static constexpr int kBuckets = kLinear + (kMaxExp - kSubBits) * (1 << kSubBits);

  /// Writer only. Real-time safe (no allocation, no lock).
  void record(std::int64_t ns) noexcept {
    const std::uint64_t v = ns < 0 ? 0 : static_cast<std::uint64_t>(ns);
    bump(counts_[index(v)]);
    bump(count_);
    // The single writer owns these; relaxed load/store avoids a locked RMW.
    sum_.store(sum_.load(std::memory_order_relaxed) + v, std::memory_order_relaxed);
    if (v > max_.load(std::memory_order_relaxed)) max_.store(v, std::memory_order_relaxed);
  }

  /// Any thread. Not real-time safe (walks all buckets, ~1 µs).
  Percentiles percentiles() const noexcept {
    Percentiles p;
    p.count = count_.load(std::memory_order_relaxed);
    if (p.count == 0) return p;
    p.max_us = static_cast<double>(max_.load(std::memory_order_relaxed)) / 1e3;
    p.mean_us = static_cast<double>(sum_.load(std::memory_order_relaxed)) / static_cast<double>(p.count) / 1e3;
    p.p50_us = quantile(0.5);
    p.p99_us = quantile(0.99);
    p.p999_us = quantile(0.999);
    return p;
  }

  /// Value (µs) below which fraction q of the samples lie; the bucket's upper
  /// bound, capped at the maximum seen. Not real-time safe.
  double quantile(double q) const noexcept {
    std::uint64_t total = 0;
    for (const auto& c : counts_) total += c.load(std::memory_order_relaxed);
    if (total == 0) return 0;
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(total - 1)) + 1;
    std::uint64_t seen = 0;
    const double max_us = static_cast<double>(max_.load(std::memory_order_relaxed)) / 1e3;
    for (int i = 0; i < kBuckets; ++i) {
      seen += counts_[i].load(std::memory_order_relaxed);
      if (seen >= rank) {
        const double upper = static_cast<double>(upper_bound(i)) / 1e3;
        return upper < max_us ? upper : max_us;
      }
    }
    return max_us;
  }

  std::uint64_t count() const noexcept { return count_.load(std::memory_order_relaxed); }

  /// Not thread-safe against a concurrent record().
  void reset() noexcept {
    for (auto& c : counts_) c.store(0, std::memory_order_relaxed);
    count_.store(0, std::memory_order_relaxed);
    sum_.store(0, std::memory_order_relaxed);
    max_.store(0, std::memory_order_relaxed);
  }

  static int index(std::uint64_t v) noexcept {
    if (v < kLinear) return static_cast<int>(v);
    const int e = static_cast<int>(std::bit_width(v)) - 1;  // >= kSubBits + 1
    if (e >= kMaxExp) return kBuckets - 1;
    const int sub = static_cast<int>((v >> (e - kSubBits)) & ((1u << kSubBits) - 1));
    return kLinear + (e - kSubBits - 1) * (1 << kSubBits) + sub;
  }
  static std::uint64_t upper_bound(int i) noexcept {
    if (i < kLinear) return static_cast<std::uint64_t>(i);
    const int k = i - kLinear;
    const int e = k / (1 << kSubBits) + kSubBits + 1;
    const std::uint64_t sub = static_cast<std::uint64_t>(k % (1 << kSubBits));
    return ((std::uint64_t{1} << kSubBits) + sub + 1) << (e - kSubBits);
  }

 private:
  static void bump(std::atomic<std::uint64_t>& a) noexcept {
    a.store(a.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }
  std::array<std::atomic<std::uint64_t>, kBuckets> counts_{};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::uint64_t> sum_{0};
  std::atomic<std::uint64_t> max_{0};
};

}  // namespace engram::rt
