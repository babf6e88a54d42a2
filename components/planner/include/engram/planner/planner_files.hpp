#pragma once
// engram-planner's files: the chain file (with map.kind=experience, a map
// file) and the operator's mode kept beside it. Not real-time safe unless
// marked.
#include <memory>
#include <string>

#include "engram/planner/decision_cycle.hpp"
#include "engram/planner/memory_sync.hpp"
#include "engram/runtime/result.hpp"
#include "engram/runtime/snapshot_saver.hpp"

namespace engram::planner {

/// Not real-time safe. The planner's file at `path` into `dc`: a chain file,
/// or with map.kind=experience a map file (the map, then the chain over its
/// experiences). Both parts are checked before either is used; `id` gets
/// the memory identity the chain follows.
Status load_planner_file(const std::string& path, DecisionCycle& dc, MemoryIdentity* id);
/// Not real-time safe. A chain (with `map`, when given: a map file) to
/// `path`, atomically; the second form saves `dc`'s.
Status save_planner_file(const std::string& path, const map::ExperienceMap* map, const MarkovChain& chain,
                         const MemoryIdentity* id);
Status save_planner_file(const std::string& path, const DecisionCycle& dc, const MemoryIdentity* id);

/// The chain file: loaded at start with the memory identity it follows,
/// saved on a period (saver thread, from a copy the cycle makes) and at
/// shutdown. With map.kind=experience it is a map file: the experience map,
/// with the chain over its experiences (and the memory identity) after it.
/// A file of the other kind is refused, naming what it holds: never misread.
class ChainFile {
 public:
  struct Snapshot {
    MarkovChain chain;
    MemoryIdentity followed;
    map::ExperienceMap map;  // capacity 1 when map.kind=none
  };
  /// Not real-time safe. Loads `file` into `dc` when it exists (and tells
  /// `sync` which memory it follows); an unreadable file is refused, code 1
  /// (the caller exits), and left as it is.
  Status start(std::string file, DecisionCycle& dc, MemorySync& sync);
  /// Real-time safe: copies the chain (and the map); skipped while the last copy is being written.
  void offer(const DecisionCycle& dc, const MemorySync& sync) noexcept {
    if (saver_)
      saver_->try_fill([&](Snapshot& s) {
        s.chain = dc.chain(), s.followed = sync.followed();
        if (uses_map_) s.map = dc.experience_map();
      });
  }
  /// Not real-time safe. The last save, at shutdown.
  void stop_and_save(const DecisionCycle& dc, const MemorySync& sync);

 private:
  Status load(DecisionCycle& dc, MemoryIdentity& id);

  std::string file_;
  bool uses_map_ = false;
  std::unique_ptr<rt::SnapshotSaver<Snapshot>> saver_;
};

/// The operator's last mode, kept beside the chain file (<chain_file>.mode):
/// a restarted planner comes back in it. hri/mode is latched, but its sample
/// goes with the writer, and `engram-console mode explore` exits at once.
class ModeFile {
 public:
  /// Not real-time safe. The saved mode, when there is one. A damaged file
  /// is reported and left alone (the planner starts in planner.mode).
  bool load(const std::string& chain_file, Mode& m, bool& learning);
  /// Not real-time safe (health thread). Saves the mode when it changed.
  void save_if_changed(Mode m, bool learning);
  void set_path(const std::string& chain_file) {
    if (!chain_file.empty()) path_ = chain_file + ".mode";
  }

 private:
  std::string path_;
  int saved_ = -1;
  bool warned_ = false;
};

}  // namespace engram::planner
