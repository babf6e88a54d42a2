#pragma once
// ChainRollback: the chain as it was when the clustering last saved its
// memory file, so that a clustering restarted from that file (killed,
// crashed, restarted by its watchdog) costs the planner the transitions
// learned since that save, not the whole chain.
//
// A restarted clustering loads the memory as it was at version V (its
// file's; memory/info's loaded_version). Only merges renumber nodes, so that
// memory's ids are the ones after every merge whose version is <= V. The
// planner keeps kBases copies ("bases") of its chain, one taken each time
// memory/info names a newer file on disk (saved_version), and a log of the
// merges it applied since the oldest base. A base is as new as the newest
// memory version its ids may name: the last merge applied, or the newest
// percept the chain learned from (a node made after the file was saved is
// not in the restarted memory either). Going back to V: the newest base no
// newer than V, with the logged merges up to V applied to it. Merges newer than V never happened in the restarted memory: they leave
// the log, and so do the bases that hold them. A base taken when file k was
// announced holds no merge newer than file k+1, so with three bases one
// always covers the file a crash leaves, whatever memory.save_period_s is.
//
// Real-time safe after construction: fixed arrays, copies into chains of
// the same configuration. restore() costs one chain copy and one chain merge
// per logged merge it replays (at most the log's capacity; about 10 ms for a
// full 1024-node memory after a save period of 30 s), once per restart.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engram/planner/markov_chain.hpp"

namespace engram::planner {

class ChainRollback {
 public:
  static constexpr std::size_t kBases = 3;
  /// Not real-time safe (allocates the bases and the log).
  explicit ChainRollback(const ChainConfig& cfg, std::size_t log_capacity = 4096);

  /// Real-time safe. memory/info of the memory followed says the newest
  /// file on disk holds version `saved_version`: when it is a newer one,
  /// the chain as it is now becomes a base.
  void saved(std::uint64_t saved_version, const MarkovChain& chain) noexcept;
  /// Real-time safe. The chain took a percept classified at memory version `version`.
  void seen(std::uint64_t version) noexcept {
    if (version > seen_version_) seen_version_ = version;
  }
  /// Real-time safe. The chain applied a merge; `version` is the memory's
  /// version after it (memory/merge's).
  void merged(std::uint64_t version, std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept;
  /// Real-time safe (bounded, see above). `into` becomes the chain as it was
  /// at memory version `v`, when a base and the log cover it and `v` is not
  /// newer than `followed` (the version the planner's ids follow now).
  /// False otherwise, and `into` is left as it was. `node`, when given: a
  /// node id of the memory followed until now (the goal), changed to the id
  /// the same node had at version v (back through the merges undone), or
  /// clustering::kNoNode when that node did not exist then.
  bool restore(std::uint64_t v, std::uint64_t followed, MarkovChain& into, std::uint32_t* node = nullptr) noexcept;
  /// Real-time safe. The chain was forgotten: nothing to go back to.
  void clear() noexcept;

  /// Bases held now (valid ones).
  std::size_t bases() const noexcept;
  /// The last restore(): merges replayed onto its base, and merges dropped (newer than v).
  std::uint64_t replayed() const noexcept { return replayed_; }
  std::uint64_t dropped() const noexcept { return dropped_; }
  /// The last restore()'s base: the transitions it held.
  std::uint64_t base_transitions() const noexcept { return base_transitions_; }

 private:
  struct Entry {
    std::uint64_t version = 0;
    std::uint32_t kept = 0, removed = 0, moved = 0;
  };
  struct Base {
    explicit Base(const ChainConfig& cfg) : chain(cfg) {}
    MarkovChain chain;
    bool valid = false;
    std::uint64_t version = 0;  // the newest memory version its ids may name
    std::uint64_t log_pos = 0;  // merges logged when it was taken
    std::uint64_t taken = 0;    // bases taken before it
  };
  bool covered(const Base& b) const noexcept { return logged_ - b.log_pos <= log_.size(); }

  std::vector<Base> bases_;
  std::size_t next_ = 0;
  std::vector<Entry> log_;  // ring: merge i (from 0) at i % size
  std::uint64_t logged_ = 0;
  std::uint64_t seen_version_ = 0;  // the newest version of a merge applied or a percept taken
  std::uint64_t last_saved_ = 0;
  std::uint64_t taken_ = 0;
  std::uint64_t replayed_ = 0, dropped_ = 0, base_transitions_ = 0;
};

}  // namespace engram::planner
