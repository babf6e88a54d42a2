#include "engram/planner/memory_sync.hpp"

namespace engram::planner {

MemorySync::Verdict MemorySync::switch_to(std::uint64_t instance, std::uint64_t loaded_version) noexcept {
  // A first process (the planner just started) is taken as it is; a later
  // one must have started from the memory the planner followed.
  const bool restarted = instance_ != 0 && version_ != 0 && loaded_version != version_;
  instance_ = instance;
  expected_ = 0;
  if (!restarted) return Verdict::Apply;
  reason_ = Reason::Restarted;
  ++forgotten_;
  version_ = loaded_version;
  return Verdict::Forget;
}

bool MemorySync::info(std::uint64_t instance, std::uint32_t capacity, std::uint64_t loaded_version,
                      std::uint64_t memory_version, bool merges_queued, Verdict& verdict) noexcept {
  verdict = Verdict::Apply;
  info_capacity_ = capacity;
  if (capacity != capacity_) {
    reason_ = Reason::CapacityDiffers;
    return false;
  }
  seen_instance_ = instance;
  seen_loaded_ = loaded_version;
  // New nodes change the version without a merge: the process we follow
  // tells us where it stands.
  if (instance == instance_ && memory_version > version_) version_ = memory_version;
  // A new process with no merge queued: check it now, since its memory may
  // differ already (merges come after; queued ones of the old process first).
  if (instance != instance_ && !merges_queued) verdict = switch_to(instance, loaded_version);
  return true;
}

MemorySync::Verdict MemorySync::merge(std::uint64_t instance, std::uint64_t seq, std::uint64_t version,
                                      std::int64_t now_ns) noexcept {
  Verdict v = Verdict::Apply;
  if (instance != instance_) {
    if (instance == seen_instance_) {
      v = switch_to(instance, seen_loaded_);
    } else {
      if (waiting_since_ < 0) waiting_since_ = now_ns;
      if (now_ns - waiting_since_ < wait_ns_) return Verdict::Wait;
      v = switch_to(instance, version_);  // no memory/info ever came: take the merges as they are
    }
  }
  waiting_since_ = -1;
  if (expected_ != 0 && seq != expected_ && v == Verdict::Apply) {
    reason_ = Reason::Gap;
    gap_expected_ = expected_;
    got_ = seq;
    ++forgotten_;
    v = Verdict::Forget;
  }
  expected_ = seq + 1;
  version_ = version;
  return v;
}

}  // namespace engram::planner
