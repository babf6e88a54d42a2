#pragma once
// MarkovChain: the memory of actions. For each node i and action a it counts
// how often a took the robot from i to j: P(j | i, a) = n(i,a,j) / n(i,a).
//
// Memory is bounded by configuration: each (i, a) keeps at most
// max_successors successors. When a new one arrives at a full row, the
// least-counted successor is forgotten (its count leaves n(i,a) too), so
// the row stays a proper distribution. Each successor also caches its edge
// cost -log P, kept current on every update so planning never takes a log.
//
// record() and merge() are real-time safe (no allocation).
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engram/clustering/clusterer.hpp"
#include "engram/runtime/persist.hpp"
#include "engram/runtime/result.hpp"

namespace engram::planner {

struct ChainConfig {
  std::uint32_t nodes = 64;
  std::uint32_t actions = 3;
  std::uint32_t max_successors = 16;
};

struct Successor {
  std::uint32_t node;
  std::uint32_t count;
  float cost;  // -log P(node | i, a)
};

struct MemoryIdentity;

class MarkovChain final : public clustering::MergeListener {
 public:
  /// Not real-time safe.
  explicit MarkovChain(const ChainConfig& cfg);

  const ChainConfig& config() const noexcept { return cfg_; }
  std::uint32_t nodes() const noexcept { return cfg_.nodes; }
  std::uint32_t actions() const noexcept { return cfg_.actions; }

  /// Real-time safe. Forgets every transition (the memory's node ids no
  /// longer mean what they meant).
  void clear() noexcept;
  /// Real-time safe. Counts one transition; ignores out-of-range ids (returns false).
  bool record(std::uint32_t from, std::uint32_t action, std::uint32_t to) noexcept;

  /// Real-time safe. Row (from, action) becomes exactly `successors` (their
  /// nodes and counts; costs are recomputed), the first max_successors of
  /// them kept: pass them most counted first. Counts as one transition (so
  /// whatever waits for new transitions, the value planner, looks again).
  bool set_row(std::uint32_t from, std::uint32_t action, std::span<const Successor> successors) noexcept;

  /// Real-time safe.
  std::uint32_t count(std::uint32_t from, std::uint32_t action, std::uint32_t to) const noexcept;
  std::uint64_t total(std::uint32_t from, std::uint32_t action) const noexcept { return total_[row(from, action)]; }
  double probability(std::uint32_t from, std::uint32_t action, std::uint32_t to) const noexcept;
  std::span<const Successor> successors(std::uint32_t from, std::uint32_t action) const noexcept {
    const std::size_t r = row(from, action);
    return {&slots_[r * cfg_.max_successors], used_[r]};
  }
  std::uint64_t transitions() const noexcept { return transitions_; }
  /// Real-time safe. No action was ever counted from this node.
  bool silent(std::uint32_t node) const noexcept {
    const std::uint8_t* u = node_used(node);
    for (std::uint32_t a = 0; a < cfg_.actions; ++a)
      if (u[a]) return false;
    return true;
  }
  /// Real-time safe. A stamp of the chain's edge set: it changes whenever a
  /// row gains or loses a successor (a new outcome, a forgotten one, a
  /// merge, a load), not when only counts change. Stamps are unique across
  /// all chains of the process, so an index built for one stamp (the
  /// planner's in-edges) is valid for any chain that shows the same stamp.
  std::uint64_t structure() const noexcept { return structure_; }

  /// One learned edge change: the slot now holds `new_node` where it held
  /// `old_node` (kNoNode: the slot was appended to its row).
  struct EdgeChange {
    std::uint64_t before, after;  // structure() stamps around the change
    std::uint32_t slot, old_node, new_node;
  };
  static constexpr std::size_t kChangeLog = 64;
  /// Real-time safe. Visits, oldest first, the edge changes that took the
  /// chain from stamp `since` to its current one, and returns true; returns
  /// false (visiting nothing) when the last kChangeLog changes do not cover
  /// that span, or a merge or load came between (rebuild instead).
  template <class Visit>
  bool changes_since(std::uint64_t since, Visit&& visit) const noexcept {
    if (since == structure_) return true;
    const std::uint64_t kept = log_count_ < kChangeLog ? log_count_ : kChangeLog;
    std::uint64_t first = log_count_;
    for (std::uint64_t k = 1; k <= kept; ++k)
      if (log_[(log_count_ - k) % kChangeLog].before == since) {
        first = log_count_ - k;
        break;
      }
    if (first == log_count_) return false;
    std::uint64_t at = since;
    for (std::uint64_t k = first; k < log_count_; ++k) {
      if (log_[k % kChangeLog].before != at) return false;
      at = log_[k % kChangeLog].after;
    }
    if (at != structure_) return false;
    for (std::uint64_t k = first; k < log_count_; ++k) visit(log_[k % kChangeLog]);
    return true;
  }
  /// All slots, node after node (the slot of node i, action a, k-th
  /// successor is (i * actions + a) * max_successors + k).
  const Successor* slots() const noexcept { return slots_.data(); }
  /// All slots of a node, actions one after another (max_successors each);
  /// used(from, a) of each are valid. For the planner's inner loop.
  const Successor* node_slots(std::uint32_t from) const noexcept {
    return &slots_[static_cast<std::size_t>(from) * cfg_.actions * cfg_.max_successors];
  }
  const std::uint8_t* node_used(std::uint32_t from) const noexcept { return &used_[static_cast<std::size_t>(from) * cfg_.actions]; }

  /// Real-time safe. Node `removed` became part of `kept`: its row is summed
  /// into kept's and every transition into it now goes into kept. Then the
  /// node `moved` takes id `removed` (moved >= nodes(): a fresh, empty node).
  void merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept;
  void on_merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept override {
    merge(kept, removed, moved);
  }

  /// Not real-time safe.
  std::vector<char> serialize(const MemoryIdentity* followed = nullptr) const;
  /// Refuses a payload made for another node count, action count or row size.
  Status deserialize(const std::vector<char>& payload, const std::string& what, MemoryIdentity* followed = nullptr);

 private:
  std::size_t row(std::uint32_t from, std::uint32_t action) const noexcept {
    return static_cast<std::size_t>(from) * cfg_.actions + action;
  }
  /// `log`: a learned change, logged for incremental indexes (merges and
  /// loads restamp the whole chain instead).
  void add(std::size_t r, std::uint32_t to, std::uint32_t n, bool log) noexcept;
  void log_change(std::uint32_t slot, std::uint32_t old_node, std::uint32_t new_node) noexcept;
  void recost(std::size_t r) noexcept;
  void clear_row(std::size_t r) noexcept {
    used_[r] = 0;
    total_[r] = 0;
  }
  void restructure() noexcept;

  ChainConfig cfg_;
  std::vector<Successor> slots_;     // nodes * actions * max_successors
  std::vector<std::uint8_t> used_;   // per row
  std::vector<std::uint64_t> total_; // per row: n(i, a)
  std::uint64_t transitions_ = 0;
  std::uint64_t structure_ = 0;
  std::array<EdgeChange, kChangeLog> log_{};
  std::uint64_t log_count_ = 0;
};

/// Real-time safe. Where node `id` stands after merge(kept, removed, moved).
constexpr std::uint32_t merged_id(std::uint32_t id, std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept {
  if (id == removed) return kept;
  if (id == moved && moved != removed) return removed;
  return id;
}
/// Real-time safe. A set of node ids after the same merge: each follows its
/// node, and two that became one are one (the first kept, order kept).
/// Returns the new count.
std::uint32_t follow_merge(std::uint32_t* ids, std::uint32_t count, std::uint32_t kept, std::uint32_t removed,
                           std::uint32_t moved) noexcept;

/// The memory state a chain's node ids follow, saved with the chain: the
/// clustering process (memory/info's instance), the last of its merges
/// applied (0: none seen) and the memory version after it. A file of an
/// older engram has none (known = false).
struct MemoryIdentity {
  bool known = false;
  std::uint64_t instance = 0, merge_seq = 0, version = 0;
};

/// Not real-time safe. Atomically saves the chain (kind "markov-chain"),
/// with the memory identity it follows if given.
Status save_chain(const std::string& path, const MarkovChain& c, const MemoryIdentity* followed = nullptr);
/// Not real-time safe. Loads a chain; refuses a damaged or mismatched file
/// with a message, leaving `c` and the file unchanged. `followed` receives
/// the identity saved with it (known = false for a file without one).
Status load_chain(const std::string& path, MarkovChain& c, MemoryIdentity* followed = nullptr);

}  // namespace engram::planner
