#include "engram/planner/planner_files.hpp"

#include <fmt/core.h>

#include <cstdio>
#include <filesystem>

#include "engram/runtime/persist.hpp"

namespace engram::planner {

Status ChainFile::start(std::string file, DecisionCycle& dc, MemorySync& sync) {
  file_ = std::move(file);
  uses_map_ = dc.uses_map();
  if (file_.empty()) return {};
  if (std::filesystem::exists(file_)) {
    MemoryIdentity id;
    if (auto st = load(dc, id); !st)
      return make_error(fmt::format("{} ({}; move it away to start afresh)", st.error().message,
                                    uses_map_ ? fmt::format("map.kind={} reads a map file", map::to_string(dc.experience_map().config().kind)) : std::string("map.kind=none reads a chain file")), 1);
    sync.resume(id);
    // Wherever the robot is now, it was not told: it finds out before it takes a goal.
    if (dc.chain().transitions() > 0) dc.begin_localising();
    fmt::print("engram-planner: loaded a {} of {} transitions{} from {}{}\n", uses_map_ ? "map" : "chain", dc.chain().transitions(),
               uses_map_ ? fmt::format(" over {} experiences", dc.experience_map().size()) : "", file_,
               id.known ? "" : " (saved by an older engram, without the memory version it follows: taken as the memory's)");
    std::fflush(stdout);
  }
  saver_ = std::make_unique<rt::SnapshotSaver<Snapshot>>(
      Snapshot{MarkovChain(dc.chain().config()), {}, dc.experience_map()},
      [f = file_, m = uses_map_](const Snapshot& s) { return save_planner_file(f, m ? &s.map : nullptr, s.chain, &s.followed); });
  return {};
}

void ChainFile::stop_and_save(const DecisionCycle& dc, const MemorySync& sync) {
  if (!saver_) return;
  saver_->stop();
  const MemoryIdentity id = sync.followed();
  const Status st = save_planner_file(file_, dc, &id);
  if (!st) fmt::print(stderr, "engram-planner: could not save the {}: {}\n", uses_map_ ? "map" : "chain", st.error().message);
  else if (uses_map_) fmt::print("engram-planner: saved {} experiences and {} transitions to {}\n", dc.experience_map().size(), dc.chain().transitions(), file_);
  else fmt::print("engram-planner: saved {} transitions to {}\n", dc.chain().transitions(), file_);
}

Status load_planner_file(const std::string& path, DecisionCycle& dc, MemoryIdentity* id) {
  if (!dc.uses_map()) return load_chain(path, dc.chain(), id);
  // Both parts are checked before either is used: a map whose chain is
  // damaged changes nothing.
  map::ExperienceMap m(dc.experience_map().config());
  std::vector<char> extra;
  if (auto st = map::load_map(path, m, &extra); !st) return st;
  MarkovChain c(dc.chain().config());
  if (auto st = c.deserialize(extra, path, id); !st) return st;
  dc.experience_map() = m;
  dc.chain() = c;
  return {};
}

Status save_planner_file(const std::string& path, const map::ExperienceMap* map, const MarkovChain& chain,
                         const MemoryIdentity* id) {
  return map ? map::save_map(path, *map, chain.serialize(id)) : save_chain(path, chain, id);
}

Status save_planner_file(const std::string& path, const DecisionCycle& dc, const MemoryIdentity* id) {
  return save_planner_file(path, dc.uses_map() ? &dc.experience_map() : nullptr, dc.chain(), id);
}

Status ChainFile::load(DecisionCycle& dc, MemoryIdentity& id) { return load_planner_file(file_, dc, &id); }

bool ModeFile::load(const std::string& chain_file, Mode& m, bool& learning) {
  if (chain_file.empty()) return false;
  path_ = chain_file + ".mode";
  if (!std::filesystem::exists(path_)) return false;
  auto blob = persist::load_blob(path_, "planner-mode");
  std::uint8_t mode = 0, learn = 1;
  if (blob) {
    persist::BlobReader rd(blob.value().data(), blob.value().size(), path_);
    if (rd.get(mode) && rd.get(learn) && rd.at_end() && mode <= static_cast<std::uint8_t>(Mode::Teleop)) {
      m = static_cast<Mode>(mode);
      learning = learn != 0;
      saved_ = static_cast<int>(mode) * 2 + (learning ? 1 : 0);
      return true;
    }
  }
  fmt::print(stderr, "engram-planner: warning: {} is not a saved mode ({}); starting in planner.mode\n", path_,
             blob ? "impossible values" : blob.error().message);
  return false;
}

void ModeFile::save_if_changed(Mode m, bool learning) {
  const int now = static_cast<int>(m) * 2 + (learning ? 1 : 0);
  if (path_.empty() || now == saved_) return;
  persist::BlobWriter w;
  w.put(static_cast<std::uint8_t>(m));
  w.put(static_cast<std::uint8_t>(learning ? 1 : 0));
  if (auto st = persist::save_atomic(path_, "planner-mode", w.bytes()); !st) {
    if (!warned_) fmt::print(stderr, "engram-planner: could not save the mode: {}\n", st.error().message);
    warned_ = true;
    return;
  }
  saved_ = now;
}

}  // namespace engram::planner
