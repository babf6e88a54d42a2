#pragma once
// MemorySync: whether the node ids the planner holds (in its chain, belief
// and goal) are still the memory's. The clustering numbers its merges from 1
// in each process (`instance`) and says on memory/info which memory version
// it started from. The planner applies merges in order; it must forget what
// it learned when
//  - a merge is missing (a gap in the sequence), or
//  - a clustering process started from another memory than the one the
//    planner followed (it was killed and reloaded an older file).
// Merges of a process whose memory/info has not arrived yet wait for it (it
// is latched and comes within a second), up to `wait_ns`.
// Only merges renumber nodes, and a memory merges only once it is full
// (BSOC; the maps never do): a memory that restarted from a newer version
// than the one followed, while not full, only grew, and its ids still hold.
// A planner restarted with a chain file resumes from the identity saved in
// it (followed() at save): against the same clustering process, the merges
// made while it was away come from memory/merge's journal (transient local,
// the last kMergeJournal merges), are applied in order and those it had
// applied already skipped; only when they do not come within `wait_ns` (it
// was away longer than the journal holds) is the chain forgotten. Against a
// restarted clustering, the rule above.
// Real-time safe throughout: plain fields, no allocation.
#include <cstdint>
#include <string>

#include "engram/planner/markov_chain.hpp"

namespace engram::planner {

class MemorySync {
 public:
  enum class Verdict : std::uint8_t {
    Apply,   // apply this merge
    Wait,    // keep it queued: its process's memory/info has not come yet
    Forget,  // the ids no longer match: forget the chain, then apply it
    Skip,    // applied already (memory/merge's journal replays the recent merges to a late joiner): drop it
    Rollback,  // the clustering restarted from its memory file: go back to the chain as it was at
               // rollback_to() (ChainRollback), or, when that cannot be done, rollback_failed() and forget; then apply it
  };
  enum class Reason : std::uint8_t { None, Gap, Restarted, CapacityDiffers, MissedWhileAway };

  explicit MemorySync(std::uint32_t capacity, std::int64_t wait_ns = 2'000'000'000)
      : capacity_(capacity), wait_ns_(wait_ns) {}

  /// memory/info arrived. False when the memory's capacity is not the
  /// planner's (a configuration error: the planner cannot use these ids).
  /// The memory's version counts changes of its node set (new nodes and
  /// merges); `memory_version` is the process's current one.
  bool info(std::uint64_t instance, std::uint32_t capacity, std::uint64_t loaded_version, std::uint64_t memory_version,
            bool merges_queued, Verdict& verdict) noexcept {
    return info(instance, capacity, loaded_version, memory_version, 0, 0, merges_queued, verdict);
  }
  /// The same, with memory/info's merge seq (merges the process made) and
  /// node count.
  bool info(std::uint64_t instance, std::uint32_t capacity, std::uint64_t loaded_version, std::uint64_t memory_version,
            std::uint64_t merge_seq, std::uint32_t node_count, bool merges_queued, Verdict& verdict) noexcept;
  /// The memory state the planner's ids follow now: save it with the chain.
  MemoryIdentity followed() const noexcept {
    return MemoryIdentity{true, instance_, expected_ ? expected_ - 1 : 0, version_};
  }
  /// Real-time safe. Whether a percept classified by process `instance`
  /// after its `merge_seq`-th merge names nodes as the planner does: false
  /// while merges it was classified after have not been applied here yet
  /// (they are on their way, on another topic). True when the process is
  /// not the one followed, or no merge of it was seen yet: nothing to wait for.
  bool caught_up(std::uint64_t instance, std::uint64_t merge_seq) const noexcept {
    if (instance == 0 || instance != instance_ || expected_ == 0) return true;
    return merge_seq < expected_;
  }
  /// At start, before any info or merge: the chain just loaded follows `id`.
  void resume(const MemoryIdentity& id) noexcept;
  /// The next queued merge, at monotonic time `now_ns`.
  Verdict merge(std::uint64_t instance, std::uint64_t seq, std::uint64_t version, std::int64_t now_ns) noexcept;
  /// Each cycle: a restarted planner waits up to `wait_ns` for memory/merge's
  /// journal to replay the merges made while it was away; Forget when they
  /// do not come (it was away longer than the journal holds).
  Verdict tick(std::int64_t now_ns) noexcept;
  /// Waiting for that replay.
  bool replaying() const noexcept { return replay_wait_; }

  /// After Rollback: the version the restarted memory loaded, and the one
  /// the planner's ids followed until then.
  std::uint64_t rollback_to() const noexcept { return rollback_to_; }
  std::uint64_t rollback_from() const noexcept { return rollback_from_; }
  /// Real-time safe. The chain could not go back to rollback_to(): it is forgotten (counted as such).
  void rollback_failed() noexcept {
    reason_ = Reason::Restarted;
    ++forgotten_;
  }
  /// Rollbacks verdicts given (a restart from an older file).
  std::uint64_t rollbacks() const noexcept { return rollbacks_; }

  Reason last_reason() const noexcept { return reason_; }
  /// Not real-time safe. Why the ids changed, in words, for a resync of
  /// `reason` with the merges `expected` and `got` (gap_expected(), gap_got()).
  static std::string explain(Reason reason, std::uint64_t expected, std::uint64_t got);
  std::uint64_t forgotten() const noexcept { return forgotten_; }
  /// The last gap: the seq expected and the one that came.
  std::uint64_t gap_expected() const noexcept { return gap_expected_; }
  std::uint64_t gap_got() const noexcept { return got_; }
  std::uint32_t info_capacity() const noexcept { return info_capacity_; }

 private:
  Verdict switch_to(std::uint64_t instance, std::uint64_t loaded_version, bool full) noexcept;
  bool resumed_ = false;  // the next info checks what came while the planner was away
  bool replay_wait_ = false;  // ... and merges were made meanwhile: waiting for the journal's replay
  std::int64_t replay_since_ = -1;
  std::uint64_t replay_upto_ = 0;
  bool seen_full_ = false;  // the newest memory/info's memory is full
  bool merged_ = false;     // the memory followed has merged (so it is full)
  std::uint32_t capacity_;
  std::int64_t wait_ns_;
  std::uint64_t instance_ = 0;       // the process whose merges are applied
  std::uint64_t expected_ = 0;       // its next merge seq (0: any, the first one sets it)
  std::uint64_t version_ = 0;        // the memory version after the last merge applied (0: none yet)
  std::uint64_t seen_instance_ = 0;  // the newest memory/info
  std::uint64_t seen_loaded_ = 0;
  std::int64_t waiting_since_ = -1;
  std::uint64_t forgotten_ = 0, got_ = 0, gap_expected_ = 0;
  std::uint64_t rollback_to_ = 0, rollback_from_ = 0, rollbacks_ = 0;
  std::uint32_t info_capacity_ = 0;
  Reason reason_ = Reason::None;
};

}  // namespace engram::planner
