#pragma once
// Mailbox<T>: lock-free latest-value hand-off from one writer to one reader
// (a triple buffer). The writer fills a back buffer and swaps it with the
// middle one; the reader swaps its front buffer with the middle one only when
// something new is there. Neither side ever waits for the other, and the
// reader never sees a half-written value because it only reads a buffer that
// the writer no longer owns. Storage is allocated at construction only.
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <utility>

namespace engram::rt {

/// What a read found, as Orocos RTT ports tell it.
enum class ReadStatus : std::uint8_t { NoData, OldData, NewData };

template <typename T>
class Mailbox {
 public:
  /// Not real-time safe (constructs T three times).
  Mailbox() = default;
  /// `prepare` runs on each of the three buffers (reserve capacity there).
  explicit Mailbox(const std::function<void(T&)>& prepare) {
    if (prepare)
      for (auto& b : buf_) prepare(b);
  }
  Mailbox(const Mailbox&) = delete;
  Mailbox& operator=(const Mailbox&) = delete;

  // ---- writer side (one thread) ----

  /// Writer only. Real-time safe. The buffer to fill in place before publish().
  T& back() noexcept { return buf_[back_]; }

  /// Writer only. Real-time safe. Makes back() the latest value.
  void publish() noexcept {
    // acq_rel: release makes our writes to back() visible to the reader that
    // acquires this index; acquire makes the reader's finished reads of the
    // buffer we get back happen-before our next writes to it.
    const std::uint32_t old = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel);
    back_ = old & kIndex;
    writes_.fetch_add(1, std::memory_order_relaxed);  // a counter, no ordering needed
  }

  /// Writer only. Real-time safe if T's copy assignment is.
  void write(const T& v) {
    back() = v;
    publish();
  }

  // ---- reader side (one thread) ----

  /// Reader only. Real-time safe. Swaps in the latest value if there is one;
  /// value() then refers to it.
  ReadStatus read() noexcept {
    // relaxed is enough for the check: a stale "not fresh" only delays us one read.
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) {
      return has_value_ ? ReadStatus::OldData : ReadStatus::NoData;
    }
    // acq_rel: acquire pairs with the writer's release in publish(); release
    // hands our finished front buffer back to the writer.
    const std::uint32_t old = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = old & kIndex;
    has_value_ = true;
    return ReadStatus::NewData;
  }

  /// Reader only. Real-time safe. The value the last read() left; valid once a
  /// read() returned NewData.
  const T& value() const noexcept { return buf_[front_]; }

  /// Either side. Number of publish() calls so far.
  std::uint64_t writes() const noexcept { return writes_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::uint32_t kFresh = 4;
  static constexpr std::uint32_t kIndex = 3;
  std::array<T, 3> buf_{};
  alignas(64) std::uint32_t back_ = 0;   // writer's
  alignas(64) std::atomic<std::uint32_t> middle_{1};
  alignas(64) std::uint32_t front_ = 2;  // reader's
  bool has_value_ = false;
  alignas(64) std::atomic<std::uint64_t> writes_{0};
};

}  // namespace engram::rt
