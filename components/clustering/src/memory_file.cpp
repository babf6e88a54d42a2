#include "engram/clustering/memory_file.hpp"

#include <fmt/core.h>

namespace engram::clustering {

void MemoryFile::start(const MemoryService& s, std::string file) {
  file_ = std::move(file);
  if (file_.empty()) return;
  auto snap = make_clusterer(s.config().clusterer, s.features().dims(), s.features().tag());
  saver_ = std::make_unique<rt::SnapshotSaver<std::unique_ptr<Clusterer>>>(
      std::move(snap).value(), [f = file_, saved = saved_](const std::unique_ptr<Clusterer>& c) {
        Status st = save_clusterer(f, *c);
        if (st) saved->store(c->version(), std::memory_order_relaxed);
        return st;
      });
}

void MemoryFile::report() {
  if (saver_ && saver_->failures() > failures_) {
    failures_ = saver_->failures();
    fmt::print(stderr, "engram-clustering: saving the memory failed: {}\n", saver_->last_error());
  }
}

void MemoryFile::stop_and_save(const MemoryService& s) {
  if (!saver_) return;
  saver_->stop();
  if (auto st = save_clusterer(file_, s.memory()); !st) {
    fmt::print(stderr, "engram-clustering: could not save the memory: {}\n", st.error().message);
  } else {
    saved_->store(s.memory().version(), std::memory_order_relaxed);
    fmt::print("engram-clustering: saved {} nodes to {}\n", s.memory().node_count(), file_);
  }
}

/// engram-clustering's configuration keys.
void add_clustering_schema(ConfigSchema& schema) {
  add_memory_schema(schema);
  MemoryService::add_schema(schema);
  schema.add_string("memory.file", "", "memory file to load at start and save to (empty = none)");
  schema.add_bool("memory.learn", true, "learn from frames (hri/mode can change it)");
  schema.add_double("memory.save_period_s", 30.0, 0.5, 86400.0, "how often the memory is saved");
  schema.add_double("memory.view_period_s", 2.0, 0.1, 3600.0, "how often memory/view is published");
}

}  // namespace engram::clustering
