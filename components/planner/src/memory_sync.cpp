#include "engram/planner/memory_sync.hpp"

#include <fmt/core.h>

namespace engram::planner {

void MemorySync::resume(const MemoryIdentity& id) noexcept {
  if (!id.known) return;
  instance_ = id.instance;
  expected_ = id.merge_seq ? id.merge_seq + 1 : 0;
  version_ = id.version;
  merged_ = id.merge_seq > 0;
  resumed_ = true;
}

MemorySync::Verdict MemorySync::switch_to(std::uint64_t instance, std::uint64_t loaded_version, bool full) noexcept {
  // A first process (the planner just started afresh) is taken as it is; a
  // later one must have started from the memory the planner followed: the
  // same version, or a newer one of a memory that is not full (it only grew).
  const bool other = loaded_version < version_ || (loaded_version > version_ && (full || merged_));
  const bool restarted = instance_ != 0 && version_ != 0 && other;
  instance_ = instance;
  expected_ = 0;
  if (!restarted) return Verdict::Apply;
  // Restarted from an older file: the chain goes back to that version when
  // the caller can (ChainRollback), else it is forgotten (rollback_failed).
  rollback_to_ = loaded_version;
  rollback_from_ = version_;
  ++rollbacks_;
  version_ = loaded_version;
  merged_ = false;  // a memory of its own now: the next merge or info says whether it is full
  return Verdict::Rollback;
}

bool MemorySync::info(std::uint64_t instance, std::uint32_t capacity, std::uint64_t loaded_version,
                      std::uint64_t memory_version, std::uint64_t merge_seq, std::uint32_t node_count, bool merges_queued,
                      Verdict& verdict) noexcept {
  verdict = Verdict::Apply;
  info_capacity_ = capacity;
  if (capacity != capacity_) {
    reason_ = Reason::CapacityDiffers;
    return false;
  }
  seen_instance_ = instance;
  seen_loaded_ = loaded_version;
  seen_full_ = node_count >= capacity;
  if (resumed_ && instance == instance_) {
    // The clustering ran on while the planner was away: did it merge? A
    // queued merge answers through the seq check; with none queued, the
    // merge count says it. (Saved before any merge was seen: a memory that
    // is not full cannot have merged, and one whose process never merged
    // (merge_seq 0) did not; a full one that merged may have done so before
    // the planner first followed it, which the file cannot tell.)
    resumed_ = false;
    const std::uint64_t applied = expected_ ? expected_ - 1 : 0;
    const bool missed = expected_ ? merge_seq > applied : seen_full_ && merge_seq > 0;
    if (!merges_queued && missed) {
      gap_expected_ = applied + 1;
      got_ = merge_seq;
      if (expected_ != 0) {
        // The journal replays them: wait for it (tick() forgets if it does not come).
        replay_wait_ = true;
        replay_since_ = -1;
        replay_upto_ = merge_seq;
        return true;
      }
      reason_ = Reason::MissedWhileAway;
      ++forgotten_;
      expected_ = 0;
      version_ = memory_version;
      merged_ = true;
      verdict = Verdict::Forget;
      return true;
    }
  }
  // New nodes change the version without a merge: the process we follow
  // tells us where it stands.
  if (instance == instance_ && memory_version > version_) version_ = memory_version;
  // A new process with no merge queued: check it now, since its memory may
  // differ already (merges come after; queued ones of the old process first).
  if (instance != instance_ && !merges_queued) {
    resumed_ = false;
    verdict = switch_to(instance, loaded_version, seen_full_);
  }
  return true;
}

MemorySync::Verdict MemorySync::merge(std::uint64_t instance, std::uint64_t seq, std::uint64_t version,
                                      std::int64_t now_ns) noexcept {
  Verdict v = Verdict::Apply;
  if (instance != instance_) {
    if (instance == seen_instance_) {
      v = switch_to(instance, seen_loaded_, seen_full_);
    } else {
      if (waiting_since_ < 0) waiting_since_ = now_ns;
      if (now_ns - waiting_since_ < wait_ns_) return Verdict::Wait;
      v = switch_to(instance, version_, false);  // no memory/info ever came: take the merges as they are
    }
  }
  waiting_since_ = -1;
  resumed_ = false;  // the seq check below tells whether merges were missed
  if (v == Verdict::Apply && expected_ != 0 && seq < expected_) return Verdict::Skip;  // the journal's replay of one applied already
  if (replay_wait_ && (seq >= replay_upto_ || seq != expected_)) replay_wait_ = false;  // caught up (or a gap, below)
  if (replay_wait_) replay_since_ = now_ns;  // the replay is coming: wait on
  if (expected_ != 0 && seq != expected_ && v == Verdict::Apply) {
    reason_ = Reason::Gap;
    gap_expected_ = expected_;
    got_ = seq;
    ++forgotten_;
    v = Verdict::Forget;
  }
  expected_ = seq + 1;
  version_ = version;
  merged_ = true;  // a memory that merged was full
  return v;
}

MemorySync::Verdict MemorySync::tick(std::int64_t now_ns) noexcept {
  if (!replay_wait_) return Verdict::Apply;
  if (replay_since_ < 0) replay_since_ = now_ns;
  if (now_ns - replay_since_ < wait_ns_) return Verdict::Apply;
  // Away longer than the journal holds: the merges it missed are gone.
  replay_wait_ = false;
  reason_ = Reason::MissedWhileAway;
  ++forgotten_;
  expected_ = 0;
  merged_ = true;
  return Verdict::Forget;
}

std::string MemorySync::explain(Reason reason, std::uint64_t expected, std::uint64_t got) {
  switch (reason) {
    case Reason::Gap: return fmt::format("merge {} expected, merge {} came", expected, got);
    case Reason::MissedWhileAway: return fmt::format("merges {} to {} were made while the planner was not running", expected, got);
    case Reason::CapacityDiffers: return "the memory's capacity differs from memory.nodes";
    case Reason::Restarted: return "the clustering restarted from another memory";
    case Reason::None: break;
  }
  return "no resync";
}

}  // namespace engram::planner
