#pragma once
// SlotQueue<T>: a bounded single-producer / single-consumer channel of
// preallocated T objects that are filled and read in place.
//
// SpscQueue<T> constructs and destroys elements, which for a type holding a
// std::vector (a camera frame) would allocate on push and free on pop. Here
// the T objects live for the queue's lifetime: the producer acquires a free
// slot, fills it (copy-assignment reuses the vector's capacity), commits it;
// the consumer reads it and releases it. Two SpscQueue<uint32_t> carry the
// slot indices: `ready_` producer→consumer, `free_` consumer→producer.
#include <cstdint>
#include <functional>
#include <vector>

#include "engram/runtime/spsc_queue.hpp"

namespace engram::rt {

template <typename T>
class SlotQueue {
 public:
  /// Not real-time safe. `prepare` runs on every slot (reserve capacity there:
  /// a copied std::vector does not keep its capacity).
  explicit SlotQueue(std::size_t capacity, const std::function<void(T&)>& prepare = {})
      : slots_(capacity), ready_(capacity), free_(capacity) {
    for (std::uint32_t i = 0; i < capacity; ++i) {
      if (prepare) prepare(slots_[i]);
      [[maybe_unused]] bool ok = free_.try_push(i);
    }
  }

  /// Producer only. Real-time safe. A free slot to fill, or nullptr when full.
  /// Call commit() once it is filled; acquire() again returns the same slot.
  T* acquire() noexcept {
    std::uint32_t* idx = free_.front();
    return idx ? &slots_[*idx] : nullptr;
  }
  /// Producer only. Real-time safe. Hands the slot acquire() gave to the consumer.
  void commit() noexcept {
    const std::uint32_t idx = *free_.front();
    free_.pop();
    [[maybe_unused]] bool ok = ready_.try_push(idx);  // cannot fail: capacity == slots
  }
  /// Producer only. Copies v into a slot; false when full. Real-time safe if
  /// T's copy assignment does not allocate (capacity already there).
  [[nodiscard]] bool try_push(const T& v) {
    T* slot = acquire();
    if (!slot) return false;
    *slot = v;
    commit();
    return true;
  }

  /// Consumer only. Real-time safe. The oldest committed slot, or nullptr.
  T* front() noexcept {
    std::uint32_t* idx = ready_.front();
    return idx ? &slots_[*idx] : nullptr;
  }
  /// Consumer only. Real-time safe. Returns front() to the producer.
  void pop() noexcept {
    const std::uint32_t idx = *ready_.front();
    ready_.pop();
    [[maybe_unused]] bool ok = free_.try_push(idx);
  }

  /// Real-time safe. The slot number of a pointer acquire() or front() gave
  /// (for side data kept per slot).
  std::size_t index_of(const T* slot) const noexcept { return static_cast<std::size_t>(slot - slots_.data()); }

  std::size_t size() const noexcept { return ready_.size(); }
  std::size_t capacity() const noexcept { return slots_.size(); }

 private:
  std::vector<T> slots_;
  SpscQueue<std::uint32_t> ready_;
  SpscQueue<std::uint32_t> free_;
};

}  // namespace engram::rt
