#pragma once
// Clocks. The periodic loop runs on CLOCK_MONOTONIC; message stamps use
// CLOCK_REALTIME so that two processes (or hosts with PTP/NTP) agree.
#include <cstdint>
#include <ctime>

namespace engram::rt {

/// Real-time safe (vDSO).
inline std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
/// Real-time safe (vDSO).
inline std::int64_t realtime_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
inline timespec to_timespec(std::int64_t ns) noexcept {
  return timespec{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

}  // namespace engram::rt
