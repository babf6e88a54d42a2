#pragma once
// OverrideGate: which of the operators' one-cycle overrides the planner
// obeys. Operators stamp each override with their wall clock (its seq).
// Clocks need not agree across hosts, so only each writer's own lateness
// counts: an override that took `max_delay_ns` longer than the quickest
// from the same writer so far was held back (by a cut link, say) and is
// dropped rather than obeyed late. Writers are kept in a fixed table, the
// least recently used replaced: no allocation. Real-time safe throughout.
#include <array>
#include <cstdint>

namespace engram::planner {

/// Which writer an override came from (a DDS publication handle, or any id).
using WriterId = std::array<std::uint8_t, 16>;

class OverrideGate {
 public:
  explicit OverrideGate(std::int64_t max_delay_ns = 500'000'000) noexcept : max_delay_ns_(max_delay_ns) {}
  /// An override stamped `stamp_ns` by `writer` (its wall clock), taken at
  /// `now_ns` (ours): true to obey it, false when it came too late.
  bool on_time(const WriterId& writer, std::int64_t stamp_ns, std::int64_t now_ns) noexcept;
  std::int64_t max_delay_ns() const noexcept { return max_delay_ns_; }

 private:
  struct Entry {
    WriterId writer{};
    std::int64_t quickest = 0;  // the smallest lateness seen
    std::uint64_t used = 0;     // 0: free
  };
  std::int64_t max_delay_ns_;
  std::array<Entry, 8> table_{};
  std::uint64_t clock_ = 0;
};

}  // namespace engram::planner
