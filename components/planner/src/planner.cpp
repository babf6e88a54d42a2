#include "engram/planner/planner.hpp"

#include <cmath>
#include <limits>

namespace engram::planner {
namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr std::size_t kArity = 4;  // a 4-ary heap: shallower, and children share a cache line
}

Planner::Planner(const ChainConfig& cfg)
    : cfg_(cfg),
      dist_(cfg.nodes, kInf),
      prev_(cfg.nodes, 0),
      prev_action_(cfg.nodes, Action::Stop),
      done_(cfg.nodes, 0),
      heap_(static_cast<std::size_t>(cfg.nodes) * cfg.actions * cfg.max_successors + 1),
      path_nodes_(cfg.nodes + 1),
      path_actions_(cfg.nodes + 1) {}

void Planner::push(float key, std::uint32_t node) noexcept {
  std::size_t i = heap_size_++;
  while (i > 0) {
    const std::size_t parent = (i - 1) / kArity;
    if (heap_[parent].key <= key) break;
    heap_[i] = heap_[parent];
    i = parent;
  }
  heap_[i] = Item{key, node};
}

Planner::Item Planner::pop() noexcept {
  const Item top = heap_[0];
  const Item last = heap_[--heap_size_];
  std::size_t i = 0;
  for (;;) {
    const std::size_t first = kArity * i + 1;
    if (first >= heap_size_) break;
    std::size_t c = first;
    const std::size_t end = std::min(first + kArity, heap_size_);
    for (std::size_t k = first + 1; k < end; ++k)
      if (heap_[k].key < heap_[c].key) c = k;
    if (last.key <= heap_[c].key) break;
    heap_[i] = heap_[c];
    i = c;
  }
  if (heap_size_ > 0) heap_[i] = last;
  return top;
}

const Plan& Planner::plan(const MarkovChain& chain, std::uint32_t from, std::uint32_t goal, EdgeCost cost,
                          float hop_penalty) noexcept {
  plan_ = Plan{};
  plan_.nodes = path_nodes_.data();
  plan_.actions = path_actions_.data();
  const std::uint32_t n = cfg_.nodes;
  if (from >= n || goal >= n || chain.nodes() != n) return plan_;
  if (from == goal) {
    plan_.found = true;
    plan_.probability = 1.0;
    path_nodes_[0] = from;
    return plan_;
  }
  std::fill(dist_.begin(), dist_.end(), kInf);
  std::fill(done_.begin(), done_.end(), 0);
  heap_size_ = 0;
  dist_[from] = 0;
  push(0, from);
  const std::uint32_t actions = std::min(chain.actions(), cfg_.actions);
  const std::uint32_t K = chain.config().max_successors;
  const bool hops = cost == EdgeCost::Hops;
  while (heap_size_ > 0) {
    const Item it = pop();
    const std::uint32_t u = it.node;
    if (done_[u] || it.key > dist_[u]) continue;  // a stale heap entry
    done_[u] = 1;
    if (u == goal) break;
    const Successor* slots = chain.node_slots(u);
    const std::uint8_t* used = chain.node_used(u);
    for (std::uint32_t a = 0; a < actions; ++a) {
      const Successor* row = slots + a * K;
      for (std::uint32_t k = 0; k < used[a]; ++k) {
        const Successor& s = row[k];
        const float nd = it.key + (hops ? 1.0f : s.cost + hop_penalty);
        // A settled node (u itself included) has dist <= it.key <= nd, so
        // this one comparison also skips self-loops and finished nodes.
        if (nd < dist_[s.node]) {
          dist_[s.node] = nd;
          prev_[s.node] = u;
          prev_action_[s.node] = action_of(static_cast<int>(a));
          if (heap_size_ < heap_.size()) push(nd, s.node);
        }
      }
    }
  }
  if (!done_[goal]) return plan_;
  // Walk back from the goal, then reverse in place.
  std::uint32_t len = 0;
  for (std::uint32_t v = goal; v != from; v = prev_[v]) {
    path_nodes_[len] = v;
    path_actions_[len] = prev_action_[v];
    ++len;
  }
  path_nodes_[len] = from;
  std::reverse(path_nodes_.begin(), path_nodes_.begin() + len + 1);
  std::reverse(path_actions_.begin(), path_actions_.begin() + len);
  double p = 1.0;
  for (std::uint32_t k = 0; k < len; ++k) {
    p *= chain.probability(path_nodes_[k], static_cast<std::uint32_t>(index_of(path_actions_[k])), path_nodes_[k + 1]);
  }
  plan_.found = true;
  plan_.length = len;
  plan_.probability = p;
  plan_.cost = dist_[goal];
  return plan_;
}

}  // namespace engram::planner
