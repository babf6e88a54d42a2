#pragma once
// SpscQueue<T>: a bounded lock-free single-producer / single-consumer ring.
//
// One thread pushes, one other thread pops. Capacity is fixed at construction,
// which is the only place that allocates. head_ (consumer) and tail_
// (producer) live on their own cache lines, and each side keeps a cached copy
// of the other's index so that the common case touches no shared line.
// One slot is kept empty to tell full from empty.
#include <atomic>
#include <cassert>
#include <cstddef>
#include <memory>
#include <new>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace engram::rt {

inline constexpr std::size_t kCacheLine = 64;

template <typename T>
class SpscQueue {
 public:
  /// Not real-time safe (allocates). Throws std::invalid_argument if capacity < 1.
  explicit SpscQueue(std::size_t capacity) : slots_(capacity + 1) {
    if (capacity < 1) throw std::invalid_argument("SpscQueue capacity must be >= 1");
    storage_ = std::allocator<Slot>{}.allocate(slots_);
  }
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;
  /// Not real-time safe.
  ~SpscQueue() {
    while (front()) pop();
    std::allocator<Slot>{}.deallocate(storage_, slots_);
  }

  /// Producer only. Real-time safe if T's constructor is. False when full.
  template <typename... Args>
  [[nodiscard]] bool try_emplace(Args&&... args) noexcept(std::is_nothrow_constructible_v<T, Args...>) {
    // relaxed: only this thread writes tail_.
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t next = tail + 1 == slots_ ? 0 : tail + 1;
    if (next == head_cache_) {
      // acquire: pairs with the consumer's release store of head_, so the slot
      // it freed is no longer being read before we construct into it.
      head_cache_ = head_.load(std::memory_order_acquire);
      if (next == head_cache_) return false;
    }
    new (&storage_[tail]) T(std::forward<Args>(args)...);
    // release: the constructed element is visible before the consumer sees
    // the new tail.
    tail_.store(next, std::memory_order_release);
    return true;
  }

  /// Producer only. Real-time safe if T's copy constructor is.
  [[nodiscard]] bool try_push(const T& v) noexcept(std::is_nothrow_copy_constructible_v<T>) {
    return try_emplace(v);
  }
  [[nodiscard]] bool try_push(T&& v) noexcept(std::is_nothrow_move_constructible_v<T>) {
    return try_emplace(std::move(v));
  }

  /// Consumer only. Real-time safe. The oldest element, or nullptr when empty.
  T* front() noexcept {
    // relaxed: only this thread writes head_.
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_cache_) {
      // acquire: pairs with the producer's release store of tail_, so the
      // element's construction happens-before our read of it.
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head == tail_cache_) return nullptr;
    }
    return std::launder(reinterpret_cast<T*>(&storage_[head]));
  }

  /// Consumer only, after front() returned non-null. Real-time safe if ~T is.
  void pop() noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    // Keep tail_cache_ >= head even when pop() is called without front().
    if (head == tail_cache_) tail_cache_ = tail_.load(std::memory_order_acquire);
    assert(head != tail_cache_ && "pop() on empty queue");
    std::launder(reinterpret_cast<T*>(&storage_[head]))->~T();
    const std::size_t next = head + 1 == slots_ ? 0 : head + 1;
    // release: our reads and the destruction finish before the producer may
    // reuse the slot.
    head_.store(next, std::memory_order_release);
  }

  /// Either side; an estimate while the other side runs. Real-time safe.
  std::size_t size() const noexcept {
    const std::size_t t = tail_.load(std::memory_order_acquire);
    const std::size_t h = head_.load(std::memory_order_acquire);
    return t >= h ? t - h : slots_ - h + t;
  }
  bool empty() const noexcept { return size() == 0; }
  std::size_t capacity() const noexcept { return slots_ - 1; }

 private:
  struct Slot {
    alignas(T) unsigned char bytes[sizeof(T)];
  };
  const std::size_t slots_;
  Slot* storage_ = nullptr;

  alignas(kCacheLine) std::atomic<std::size_t> head_{0};  // written by consumer
  alignas(kCacheLine) std::size_t head_cache_ = 0;        // producer's copy of head_
  alignas(kCacheLine) std::atomic<std::size_t> tail_{0};  // written by producer
  alignas(kCacheLine) std::size_t tail_cache_ = 0;        // consumer's copy of tail_
  char pad_[kCacheLine - sizeof(std::size_t)];
};

}  // namespace engram::rt
