#include "engram/planner/chain_rollback.hpp"

namespace engram::planner {

ChainRollback::ChainRollback(const ChainConfig& cfg, std::size_t log_capacity) : log_(log_capacity ? log_capacity : 1) {
  bases_.reserve(kBases);
  for (std::size_t i = 0; i < kBases; ++i) bases_.emplace_back(cfg);
}

void ChainRollback::saved(std::uint64_t saved_version, const MarkovChain& chain) noexcept {
  if (saved_version == 0 || saved_version == last_saved_) return;
  last_saved_ = saved_version;
  Base& b = bases_[next_];
  b.chain = chain;  // same configuration: copies in place
  b.valid = true;
  b.version = seen_version_;
  b.log_pos = logged_;
  b.taken = ++taken_;
  next_ = (next_ + 1) % bases_.size();
}

void ChainRollback::merged(std::uint64_t version, std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept {
  log_[logged_ % log_.size()] = Entry{version, kept, removed, moved};
  ++logged_;
  seen(version);
}

bool ChainRollback::restore(std::uint64_t v, std::uint64_t followed, MarkovChain& into, std::uint32_t* node) noexcept {
  if (v > followed) return false;  // a memory newer than the one followed: merges the planner never saw
  const Base* best = nullptr;
  for (const Base& b : bases_)
    if (b.valid && b.version <= v && covered(b) && (!best || b.taken > best->taken)) best = &b;
  if (!best) return false;
  into = best->chain;
  base_transitions_ = best->chain.transitions();
  std::uint64_t i = best->log_pos;
  for (; i < logged_; ++i) {
    const Entry& e = log_[i % log_.size()];
    if (e.version > v) break;
    into.merge(e.kept, e.removed, e.moved);
  }
  replayed_ = i - best->log_pos;
  dropped_ = logged_ - i;
  // A node id back through the merges undone, newest first: after merge
  // (kept, removed, moved) the id `removed` holds what was `moved` before,
  // and `moved` was empty (a node there now came later).
  for (std::uint64_t j = logged_; node && *node != clustering::kNoNode && j > i; --j) {
    const Entry& e = log_[(j - 1) % log_.size()];
    if (e.moved != e.removed && *node == e.moved) *node = clustering::kNoNode;
    else if (*node == e.removed) *node = e.moved;
  }
  // What comes after v never happened in the restarted memory.
  logged_ = i;
  seen_version_ = v;
  for (Base& b : bases_)
    if (b.log_pos > logged_ || b.version > v) b.valid = false;
  last_saved_ = 0;
  return true;
}

void ChainRollback::clear() noexcept {
  for (Base& b : bases_) b.valid = false;
  logged_ = 0;
  seen_version_ = 0;
  last_saved_ = 0;
}

std::size_t ChainRollback::bases() const noexcept {
  std::size_t n = 0;
  for (const Base& b : bases_) n += b.valid && covered(b);
  return n;
}

}  // namespace engram::planner
