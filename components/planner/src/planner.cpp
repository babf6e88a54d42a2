#include "engram/planner/planner.hpp"

#include <algorithm>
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

const Plan& Planner::plan(const MarkovChain& chain, std::uint32_t from, std::span<const std::uint32_t> goals,
                          EdgeCost cost, float hop_penalty) noexcept {
  plan_ = Plan{};
  plan_.nodes = path_nodes_.data();
  plan_.actions = path_actions_.data();
  const std::uint32_t n = cfg_.nodes;
  if (from >= n || goals.empty() || chain.nodes() != n) return plan_;
  bool any_valid = false, at_goal = false;
  for (const std::uint32_t g : goals) {
    any_valid |= g < n;
    at_goal |= g == from;
  }
  if (!any_valid) return plan_;
  auto is_goal = [&goals](std::uint32_t u) {
    for (const std::uint32_t g : goals)
      if (g == u) return true;
    return false;
  };
  std::uint32_t goal = clustering::kNoNode;
  if (at_goal) {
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
    if (is_goal(u)) {
      goal = u;
      break;
    }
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
  if (goal == clustering::kNoNode) return plan_;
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

ValuePlanner::ValuePlanner(const ChainConfig& cfg)
    : cfg_(cfg), values_(cfg.nodes, static_cast<float>(cfg.nodes)), path_nodes_(cfg.nodes + 1), path_actions_(cfg.nodes + 1) {}

void ValuePlanner::set_goals(std::span<const std::uint32_t> goals) noexcept {
  goal_count_ = 0;
  for (const std::uint32_t g : goals)
    if (g < cfg_.nodes && goal_count_ < goals_.size() && !is_goal(g)) goals_[goal_count_++] = g;
  std::fill(values_.begin(), values_.end(), cap());
  for (std::uint32_t k = 0; k < goal_count_; ++k) values_[goals_[k]] = 0.0f;
  converged_ = goal_count_ == 0;
}

float ValuePlanner::q(const MarkovChain& chain, std::uint32_t i, std::uint32_t a) const noexcept {
  const std::uint64_t total = chain.total(i, a);
  if (total == 0 || i >= values_.size()) return cap();
  const std::uint32_t K = chain.config().max_successors;
  const Successor* row = chain.node_slots(i) + static_cast<std::size_t>(a) * K;
  const std::uint32_t used = chain.node_used(i)[a];
  const float* v = values_.data();
  const auto n = static_cast<std::uint32_t>(values_.size());
  // Counts, not probabilities, in the sums: one division per row.
  float self = 0, rest = 0;
  for (std::uint32_t k = 0; k < used; ++k) {
    const Successor& s = row[k];
    const auto c = static_cast<float>(s.count);
    if (s.node == i) self += c;
    else rest += c * (s.node < n ? v[s.node] : cap());
  }
  const auto t = static_cast<float>(total);
  if (self >= t) return cap();  // the action never leaves this node
  // (1 + sum_j P_j V_j) / (1 - P_self), with P = count / total.
  return std::min(cap(), (t + rest) / (t - self));
}

bool ValuePlanner::update(const MarkovChain& chain, std::uint32_t max_sweeps) noexcept {
  if (goal_count_ == 0 || chain.nodes() != cfg_.nodes) return converged_ = true;
  // Settled, and nothing learned since: the values stand, no sweep needed.
  if (converged_ && chain.transitions() == settled_at_) return true;
  const std::uint32_t n = cfg_.nodes, actions = std::min(chain.actions(), cfg_.actions);
  for (std::uint32_t sweep = 0; sweep < max_sweeps; ++sweep) {
    float change = 0;
    for (std::uint32_t k = 0; k < n; ++k) {
      const std::uint32_t i = forward_ ? k : n - 1 - k;
      if (is_goal(i)) continue;
      float best = cap();
      for (std::uint32_t a = 0; a < actions; ++a) best = std::min(best, q(chain, i, a));
      change = std::max(change, std::abs(best - values_[i]));
      values_[i] = best;
    }
    forward_ = !forward_;
    ++sweeps_;
    if (change < 0.01f) {
      settled_at_ = chain.transitions();
      return converged_ = true;
    }
  }
  return converged_ = false;
}

void ValuePlanner::merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept {
  const std::uint32_t n = cfg_.nodes;
  goal_count_ = follow_merge(goals_.data(), goal_count_, kept, removed, moved);
  if (kept < n && removed < n) values_[kept] = std::min(values_[kept], values_[removed]);
  if (removed < n) values_[removed] = moved < n && moved != removed ? values_[moved] : cap();
  if (moved < n && moved != removed) values_[moved] = cap();
  for (std::uint32_t k = 0; k < goal_count_; ++k) values_[goals_[k]] = 0.0f;
  converged_ = false;  // the next sweeps settle the rest
}

const Plan& ValuePlanner::plan(const MarkovChain& chain, std::uint32_t from) noexcept {
  plan_ = Plan{};
  plan_.nodes = path_nodes_.data();
  plan_.actions = path_actions_.data();
  const std::uint32_t n = cfg_.nodes;
  if (from >= n || goal_count_ == 0 || chain.nodes() != n) return plan_;
  path_nodes_[0] = from;
  if (is_goal(from)) {
    plan_.found = true;
    plan_.probability = 1.0;
    return plan_;
  }
  if (!(values_[from] < cap())) return plan_;
  const std::uint32_t actions = std::min(chain.actions(), cfg_.actions);
  // Follow each best action's likeliest outcome that leaves the node, up to
  // the goal, a node with no way on, or `nodes` steps (a loop of likeliest
  // outcomes, which expected costs allow).
  std::uint32_t len = 0, at = from;
  double prob = 1.0;
  while (len < n && !is_goal(at)) {
    std::uint32_t best_a = 0;
    float best_q = cap();
    for (std::uint32_t a = 0; a < actions; ++a)
      if (const float v = q(chain, at, a); v < best_q) {
        best_q = v;
        best_a = a;
      }
    if (!(best_q < cap())) break;
    const std::uint64_t total = chain.total(at, best_a);
    std::uint32_t next = clustering::kNoNode, best_c = 0;
    for (const Successor& s : chain.successors(at, best_a))
      if (s.node != at && s.count > best_c) {
        best_c = s.count;
        next = s.node;
      }
    if (next == clustering::kNoNode || total == 0) break;
    path_actions_[len] = action_of(static_cast<int>(best_a));
    prob *= static_cast<double>(best_c) / static_cast<double>(total);
    path_nodes_[++len] = next;
    at = next;
  }
  if (len == 0) return plan_;
  plan_.found = true;
  plan_.length = len;
  plan_.probability = prob;
  plan_.cost = values_[from];
  return plan_;
}

}  // namespace engram::planner
