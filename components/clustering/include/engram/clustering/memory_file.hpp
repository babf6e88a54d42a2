#pragma once
// engram-clustering's memory file, and its configuration keys. Not
// real-time safe unless marked.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "engram/clustering/memory_service.hpp"
#include "engram/runtime/config.hpp"
#include "engram/runtime/snapshot_saver.hpp"

namespace engram::clustering {

/// The memory file: saved from a saver thread on a period (from a copy the
/// cycle makes) and at shutdown.
class MemoryFile {
 public:
  /// Not real-time safe. No file name: nothing is saved.
  void start(const MemoryService& s, std::string file);
  /// Real-time safe: copies the memory; skipped while the last copy is being written.
  void offer(const MemoryService& s) noexcept {
    if (saver_) saver_->try_fill([&s](std::unique_ptr<Clusterer>& c) { c->copy_state_from(s.memory()); });
  }
  /// Real-time safe. The version of the newest memory file on disk written
  /// by this process, or loaded at its start (set_loaded); 0 for none. What a
  /// clustering restarted after a crash would load: the planner keeps its
  /// chain as it was then (ChainRollback).
  std::uint64_t saved_version() const noexcept { return saved_ ? saved_->load(std::memory_order_relaxed) : 0; }
  /// Not real-time safe. The file loaded at start held memory version `v`.
  void set_loaded(std::uint64_t v) noexcept {
    if (saved_) saved_->store(v, std::memory_order_relaxed);
  }
  /// Not real-time safe. Prints a failure of the saver thread, once each.
  void report();
  /// Not real-time safe. The last save, at shutdown.
  void stop_and_save(const MemoryService& s);

 private:
  std::string file_;
  std::unique_ptr<rt::SnapshotSaver<std::unique_ptr<Clusterer>>> saver_;
  std::uint64_t failures_ = 0;
  std::shared_ptr<std::atomic<std::uint64_t>> saved_ = std::make_shared<std::atomic<std::uint64_t>>(0);
};

/// Not real-time safe. engram-clustering's configuration keys: the
/// memory's, the service's, and memory.file, memory.learn, the periods.
void add_clustering_schema(ConfigSchema& schema);

}  // namespace engram::clustering
