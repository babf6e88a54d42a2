#pragma once
#include <cstdint>
#include <map>
#include <vector>

#include "engram/clustering/clusterer.hpp"

namespace engram::sim {

// Ground truth for the loss figures and the trace: which true states each
// node stood for while it learned, following the merges (so the ids stay
// the memory's). The evaluator's own bookkeeping, not a real-time path: it
// allocates in on_merge.
struct NodeTally final : clustering::MergeListener {
  std::vector<std::map<int, std::uint32_t>> seen;  // per node: state -> views learned
  void on_merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept override {
    if (kept >= seen.size() || removed >= seen.size()) return;
    for (const auto& [st, c] : seen[removed]) seen[kept][st] += c;
    seen[removed].clear();
    if (moved < seen.size() && moved != removed) {
      seen[removed].swap(seen[moved]);
      seen[moved].clear();
    }
  }
  void learned(std::uint32_t node, int state) {
    if (node < seen.size()) ++seen[node][state];
  }
  /// How many views of `state` the nodes learned (merges followed), and how
  /// many nodes stand mostly for it: for a goal image taken for another
  /// place, whether its place was never seen or has no node of its own.
  /// Not real-time safe (reads every node's map).
  struct StateCount {
    std::uint32_t views = 0, nodes = 0;
  };
  StateCount count_of(int state) const {
    StateCount c;
    for (std::size_t n = 0; n < seen.size(); ++n) {
      const auto it = seen[n].find(state);
      if (it == seen[n].end()) continue;
      c.views += it->second;
      c.nodes += state_of(static_cast<std::uint32_t>(n)) == state;
    }
    return c;
  }
  /// The state the node stood for most; -1 for one that never learned.
  int state_of(std::uint32_t node) const {
    int best = -1;
    std::uint32_t n = 0;
    if (node < seen.size())
      for (const auto& [st, c] : seen[node])
        if (c > n) n = c, best = st;
    return best;
  }
};

}  // namespace engram::sim
