#pragma once
// SnapshotSaver<T>: saves a component's learned state from a non-real-time
// thread while the loop keeps running. The loop copies its state into the
// saver's preallocated snapshot (try_fill, real-time safe if T's copy
// assignment does not allocate, e.g. equal-sized vectors), and a saver
// thread writes it out (fsync and all) with the given save function. A fill
// is refused while the previous snapshot is still being written.
#include <atomic>
#include <functional>
#include <thread>

#include "engram/runtime/wakeup.hpp"
#include "engram/runtime/result.hpp"
#include "engram/runtime/rt_setup.hpp"

namespace engram::rt {

template <typename T>
class SnapshotSaver {
 public:
  using SaveFn = std::function<Status(const T&)>;
  /// Not real-time safe. `snapshot` is the preallocated copy target.
  SnapshotSaver(T snapshot, SaveFn save) : snap_(std::move(snapshot)), save_(std::move(save)) {
    thread_ = std::thread([this] {
      use_normal_scheduler();  // file writes never compete with a FIFO loop
      run();
    });
  }
  ~SnapshotSaver() { stop(); }
  SnapshotSaver(const SnapshotSaver&) = delete;
  SnapshotSaver& operator=(const SnapshotSaver&) = delete;

  /// Real-time safe (if fill is). Calls fill(snapshot) and hands it to the
  /// saver thread; false when the previous one is still being saved.
  template <typename Fill>
  bool try_fill(Fill&& fill) noexcept {
    // acquire: the saver thread finished reading the snapshot before it set kFree.
    if (state_.load(std::memory_order_acquire) != kFree) return false;
    fill(snap_);
    // release: our writes to the snapshot are visible to the saver thread.
    state_.store(kFull, std::memory_order_release);
    wake_.post();
    return true;
  }

  std::uint64_t saves() const noexcept { return saves_.load(std::memory_order_relaxed); }
  std::uint64_t failures() const noexcept { return failures_.load(std::memory_order_relaxed); }
  /// The last failure's message (saver thread writes, others read after failures() grew).
  std::string last_error() const {
    std::lock_guard<std::mutex> lock(err_mutex_);
    return last_error_;
  }

  /// Not real-time safe. Saves any pending snapshot, then ends the thread.
  void stop() {
    if (!thread_.joinable()) return;
    running_.store(false);
    wake_.post();
    thread_.join();
  }

 private:
  static constexpr int kFree = 0, kFull = 1;
  void run() {
    for (;;) {
      wake_.wait_for(200'000'000);
      if (state_.load(std::memory_order_acquire) == kFull) {
        Status st = save_(snap_);
        if (st) saves_.fetch_add(1, std::memory_order_relaxed);
        else {
          std::lock_guard<std::mutex> lock(err_mutex_);
          last_error_ = st.error().message;
          failures_.fetch_add(1, std::memory_order_relaxed);
        }
        state_.store(kFree, std::memory_order_release);
      }
      if (!running_.load()) break;
    }
  }

  T snap_;
  SaveFn save_;
  std::atomic<int> state_{kFree};
  std::atomic<bool> running_{true};
  std::atomic<std::uint64_t> saves_{0}, failures_{0};
  mutable std::mutex err_mutex_;
  std::string last_error_;
  Wakeup wake_;
  std::thread thread_;
};

}  // namespace engram::rt
