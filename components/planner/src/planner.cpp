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
      dist_f_(cfg.nodes, kInf),
      dist_b_(cfg.nodes, kInf),
      prev_(cfg.nodes, 0),
      next_(cfg.nodes, 0),
      prev_action_(cfg.nodes, Action::Stop),
      next_action_(cfg.nodes, Action::Stop),
      in_start_(cfg.nodes + 1, 0),
      in_count_(cfg.nodes, 0),
      // Twice the edges the chain can hold: room for learned edges to land
      // in their node's list without a rebuild.
      in_(2 * static_cast<std::size_t>(cfg.nodes) * cfg.actions * cfg.max_successors),
      path_nodes_(cfg.nodes + 1),
      path_actions_(cfg.nodes + 1) {
  // Every relaxation pushes at most once: E entries, plus the goals.
  const std::size_t entries = static_cast<std::size_t>(cfg.nodes) * cfg.actions * cfg.max_successors + cfg.nodes + 1;
  fwd_.items.resize(entries);
  bwd_.items.resize(entries);
}

void Planner::Heap::push(float key, std::uint32_t node) noexcept {
  if (size >= items.size()) return;  // cannot happen: sized for every relaxation
  std::size_t i = size++;
  while (i > 0) {
    const std::size_t parent = (i - 1) / kArity;
    if (items[parent].key <= key) break;
    items[i] = items[parent];
    i = parent;
  }
  items[i] = Item{key, node};
}

Planner::Item Planner::Heap::pop() noexcept {
  const Item top_item = items[0];
  const Item last = items[--size];
  std::size_t i = 0;
  for (;;) {
    const std::size_t first = kArity * i + 1;
    if (first >= size) break;
    std::size_t c = first;
    const std::size_t end = std::min(first + kArity, size);
    for (std::size_t k = first + 1; k < end; ++k)
      if (items[k].key < items[c].key) c = k;
    if (last.key <= items[c].key) break;
    items[i] = items[c];
    i = c;
  }
  if (size > 0) items[i] = last;
  return top_item;
}

bool Planner::fits(const MarkovChain& chain) const noexcept {
  return chain.nodes() == cfg_.nodes && chain.actions() <= cfg_.actions &&
         chain.config().max_successors <= cfg_.max_successors;
}

void Planner::index(const MarkovChain& chain) noexcept {
  if (indexed_ == chain.structure()) return;
  bool ok = true;
  const bool covered = chain.changes_since(indexed_, [&](const MarkovChain::EdgeChange& c) {
    ok = ok && patch(chain, c);
  });
  if (covered && ok && indexed_ != 0) {
    indexed_ = chain.structure();
    ++index_patches_;
    return;
  }
  rebuild(chain);
}

bool Planner::patch(const MarkovChain& chain, const MarkovChain::EdgeChange& c) noexcept {
  const std::uint32_t n = cfg_.nodes, K = chain.config().max_successors, actions = chain.actions();
  if (c.new_node >= n) return false;
  if (c.old_node != clustering::kNoNode) {
    if (c.old_node >= n) return false;
    InEdge* list = &in_[in_start_[c.old_node]];
    std::uint32_t& count = in_count_[c.old_node];
    std::uint32_t k = 0;
    while (k < count && list[k].slot != c.slot) ++k;
    if (k == count) return false;  // not where the index has it: rebuild
    list[k] = list[--count];
  }
  if (in_start_[c.new_node] + in_count_[c.new_node] >= in_start_[c.new_node + 1]) return false;  // no room
  const std::uint32_t row = c.slot / K;
  in_[in_start_[c.new_node] + in_count_[c.new_node]++] = InEdge{row / actions, c.slot, row % actions};
  return true;
}

void Planner::rebuild(const MarkovChain& chain) noexcept {
  const std::uint32_t n = cfg_.nodes, actions = chain.actions(), K = chain.config().max_successors;
  const Successor* slots = chain.slots();
  // Counting sort of every edge by its target: count, lay out with room to
  // spare shared evenly, place.
  std::fill(in_count_.begin(), in_count_.end(), 0u);
  std::size_t edges = 0;
  for (std::uint32_t u = 0; u < n; ++u) {
    const std::uint8_t* used = chain.node_used(u);
    for (std::uint32_t a = 0; a < actions; ++a) {
      const Successor* row = slots + (static_cast<std::size_t>(u) * actions + a) * K;
      for (std::uint32_t k = 0; k < used[a]; ++k) ++in_count_[row[k].node];
      edges += used[a];
    }
  }
  const auto room = static_cast<std::uint32_t>((in_.size() - edges) / n);
  in_start_[0] = 0;
  for (std::uint32_t v = 0; v < n; ++v) {
    in_start_[v + 1] = in_start_[v] + in_count_[v] + room;
    in_count_[v] = 0;
  }
  for (std::uint32_t u = 0; u < n; ++u) {
    const std::uint8_t* used = chain.node_used(u);
    for (std::uint32_t a = 0; a < actions; ++a) {
      const std::size_t base = (static_cast<std::size_t>(u) * actions + a) * K;
      for (std::uint32_t k = 0; k < used[a]; ++k) {
        const std::uint32_t v = slots[base + k].node;
        in_[in_start_[v] + in_count_[v]++] = InEdge{u, static_cast<std::uint32_t>(base + k), a};
      }
    }
  }
  indexed_ = chain.structure();
  ++index_builds_;
}

const Plan& Planner::plan(const MarkovChain& chain, std::uint32_t from, std::span<const std::uint32_t> goals,
                          EdgeCost cost, float hop_penalty) noexcept {
  plan_ = Plan{};
  plan_.nodes = path_nodes_.data();
  plan_.actions = path_actions_.data();
  const std::uint32_t n = cfg_.nodes;
  if (from >= n || goals.empty() || !fits(chain)) return plan_;
  bool any_valid = false, at_goal = false;
  for (const std::uint32_t g : goals) {
    any_valid |= g < n;
    at_goal |= g == from;
  }
  if (!any_valid) return plan_;
  if (at_goal) {
    plan_.found = true;
    plan_.probability = 1.0;
    path_nodes_[0] = from;
    return plan_;
  }
  index(chain);
  std::fill(dist_f_.begin(), dist_f_.end(), kInf);
  std::fill(dist_b_.begin(), dist_b_.end(), kInf);
  fwd_.size = bwd_.size = 0;
  dist_f_[from] = 0;
  fwd_.push(0, from);
  for (const std::uint32_t g : goals) {
    if (g >= n || dist_b_[g] == 0) continue;
    dist_b_[g] = 0;
    next_[g] = clustering::kNoNode;  // where the backward walk ends
    bwd_.push(0, g);
  }
  const std::uint32_t actions = chain.actions();
  const std::uint32_t K = chain.config().max_successors;
  const Successor* slots = chain.slots();
  const bool hops = cost == EdgeCost::Hops;
  auto weight = [&](const Successor& s) noexcept { return hops ? 1.0f : s.cost + hop_penalty; };
  float best = kInf;  // the cheapest start-to-goal path seen so far ...
  std::uint32_t meet = clustering::kNoNode;  // ... passes through this node
  // Each side's settled ball grows until no path through an unsettled node
  // can beat the best one seen: top_f + top_b >= best. Stale (lazily
  // deleted) tops are lower than the live ones, so the test stays safe.
  while (fwd_.size > 0 && bwd_.size > 0 && fwd_.top() + bwd_.top() < best) {
    if (fwd_.size <= bwd_.size) {
      const Item it = fwd_.pop();
      const std::uint32_t u = it.node;
      if (it.key > dist_f_[u]) continue;  // stale
      const Successor* row_base = slots + static_cast<std::size_t>(u) * actions * K;
      const std::uint8_t* used = chain.node_used(u);
      for (std::uint32_t a = 0; a < actions; ++a) {
        const Successor* row = row_base + a * K;
        for (std::uint32_t k = 0; k < used[a]; ++k) {
          const Successor& s = row[k];
          const float nd = it.key + weight(s);
          // A settled node (u itself included) has dist <= it.key <= nd, so
          // this one comparison also skips self-loops and finished nodes.
          if (nd < dist_f_[s.node]) {
            dist_f_[s.node] = nd;
            prev_[s.node] = u;
            prev_action_[s.node] = action_of(static_cast<int>(a));
            fwd_.push(nd, s.node);
            if (nd + dist_b_[s.node] < best) {
              best = nd + dist_b_[s.node];
              meet = s.node;
            }
          }
        }
      }
    } else {
      const Item it = bwd_.pop();
      const std::uint32_t v = it.node;
      if (it.key > dist_b_[v]) continue;  // stale
      for (std::uint32_t e = in_start_[v], end = e + in_count_[v]; e < end; ++e) {
        const InEdge& in = in_[e];
        const float nd = it.key + weight(slots[in.slot]);
        if (nd < dist_b_[in.from]) {
          dist_b_[in.from] = nd;
          next_[in.from] = v;
          next_action_[in.from] = action_of(static_cast<int>(in.action));
          bwd_.push(nd, in.from);
          if (nd + dist_f_[in.from] < best) {
            best = nd + dist_f_[in.from];
            meet = in.from;
          }
        }
      }
    }
  }
  if (meet == clustering::kNoNode) return plan_;
  // Start .. meet by the forward tree (walked back, then reversed in
  // place), then meet .. goal by the backward tree. Both walks are bounded
  // by the node count: with zero-cost edges ties could otherwise chain.
  std::uint32_t len = 0;
  for (std::uint32_t v = meet; v != from; v = prev_[v]) {
    if (len >= n) return plan_;
    path_nodes_[len] = v;
    path_actions_[len] = prev_action_[v];
    ++len;
  }
  path_nodes_[len] = from;
  std::reverse(path_nodes_.begin(), path_nodes_.begin() + len + 1);
  std::reverse(path_actions_.begin(), path_actions_.begin() + len);
  for (std::uint32_t v = meet; next_[v] != clustering::kNoNode; v = next_[v]) {
    if (len >= n) return plan_;
    path_actions_[len] = next_action_[v];
    path_nodes_[++len] = next_[v];
  }
  double p = 1.0;
  for (std::uint32_t k = 0; k < len; ++k) {
    p *= chain.probability(path_nodes_[k], static_cast<std::uint32_t>(index_of(path_actions_[k])), path_nodes_[k + 1]);
  }
  plan_.found = true;
  plan_.length = len;
  plan_.probability = p;
  plan_.cost = best;
  return plan_;
}

ValuePlanner::ValuePlanner(const ChainConfig& cfg)
    : cfg_(cfg), values_(cfg.nodes, static_cast<float>(cfg.nodes)), path_nodes_(cfg.nodes + 1), path_actions_(cfg.nodes + 1),
      on_path_(cfg.nodes, 0) {}

void ValuePlanner::set_goals(std::span<const std::uint32_t> goals) noexcept {
  goal_count_ = 0;
  for (const std::uint32_t g : goals)
    if (g < cfg_.nodes && goal_count_ < goals_.size() && !is_goal(g)) goals_[goal_count_++] = g;
  std::fill(values_.begin(), values_.end(), cap());
  for (std::uint32_t k = 0; k < goal_count_; ++k) values_[goals_[k]] = 0.0f;
  converged_ = goal_count_ == 0;
  cursor_ = 0;
}

// Inlined into the sweeps, so that the divisions of a node's actions overlap
// (a call per action left each waiting for the last: a third of a seeking
// step's time).
inline __attribute__((always_inline)) float ValuePlanner::q_inline(const MarkovChain& chain, std::uint32_t i, std::uint32_t a) const noexcept {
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
  const float extra = tries_ ? per_try_ * static_cast<float>(tries_[static_cast<std::size_t>(i) * tries_stride_ + a]) : 0.0f;
  return std::min(cap(), (t + rest) / (t - self) + extra);
}

float ValuePlanner::q(const MarkovChain& chain, std::uint32_t i, std::uint32_t a) const noexcept { return q_inline(chain, i, a); }

float ValuePlanner::min_q_each(const MarkovChain& chain, std::uint32_t i, std::uint32_t actions) const noexcept {
  float best = cap();
  for (std::uint32_t a = 0; a < actions; ++a) best = std::min(best, q_inline(chain, i, a));
  return best;
}

// min_a Q(i, a) over the first `actions` actions, the rows summed side by
// side: each row's sums take the same terms in the same order as
// q_inline(), so the same floats, but the rows' additions overlap instead
// of each waiting for the last (the sweeps are a quarter of a seeking step).
inline __attribute__((always_inline)) float ValuePlanner::min_q(const MarkovChain& chain, std::uint32_t i, std::uint32_t actions) const noexcept {
  if (actions != 3) return min_q_each(chain, i, actions);
  // Three rows (forward and the two spins), their sums in registers.
  const std::uint32_t K = chain.config().max_successors;
  const Successor* r0 = chain.node_slots(i);
  const Successor* r1 = r0 + K;
  const Successor* r2 = r1 + K;
  const std::uint8_t* used = chain.node_used(i);
  const std::uint32_t u0 = used[0], u1 = used[1], u2 = used[2];
  const float* v = values_.data();
  const auto n = static_cast<std::uint32_t>(values_.size());
  const float c_ = cap();
  float s0 = 0, s1 = 0, s2 = 0, q0 = 0, q1 = 0, q2 = 0;
  auto term = [&](const Successor& s, float& self, float& rest) {
    const auto c = static_cast<float>(s.count);
    if (s.node == i) self += c;
    else rest += c * (s.node < n ? v[s.node] : c_);
  };
  const std::uint32_t longest = std::max(u0, std::max(u1, u2));
  for (std::uint32_t k = 0; k < longest; ++k) {
    if (k < u0) term(r0[k], s0, q0);
    if (k < u1) term(r1[k], s1, q1);
    if (k < u2) term(r2[k], s2, q2);
  }
  auto finish = [&](std::uint32_t a, float self, float rest) {
    const std::uint64_t total = chain.total(i, a);
    if (total == 0) return c_;
    const auto t = static_cast<float>(total);
    if (self >= t) return c_;
    const float extra = tries_ ? per_try_ * static_cast<float>(tries_[static_cast<std::size_t>(i) * tries_stride_ + a]) : 0.0f;
    return std::min(c_, (t + rest) / (t - self) + extra);
  };
  float best = c_;
  best = std::min(best, finish(0, s0, q0));
  best = std::min(best, finish(1, s1, q1));
  best = std::min(best, finish(2, s2, q2));
  return best;
}

bool ValuePlanner::update(const MarkovChain& chain, std::uint32_t max_sweeps, std::uint64_t max_work) noexcept {
  if (goal_count_ == 0 || chain.nodes() != cfg_.nodes) return converged_ = true;
  // Settled, and nothing learned since: the values stand, no sweep needed.
  if (converged_ && chain.transitions() == settled_at_) return true;
  const std::uint32_t n = cfg_.nodes, actions = std::min(chain.actions(), cfg_.actions);
  std::uint64_t work = 0;
  for (std::uint32_t sweep = 0; sweep < max_sweeps; ++sweep) {
    if (cursor_ == 0) {
      sweep_change_ = 0;
      sweep_from_ = chain.transitions();
    }
    for (; cursor_ < n; ++cursor_) {
      if (max_work > 0 && work >= max_work) {
        work_ += work;
        return converged_ = false;  // the rest of this sweep at the next call
      }
      const std::uint32_t i = forward_ ? cursor_ : n - 1 - cursor_;
      if (is_goal(i)) continue;
      const std::uint8_t* used = chain.node_used(i);
      for (std::uint32_t a = 0; a < actions; ++a) work += 1u + used[a];
      const float best = min_q(chain, i, actions);
      sweep_change_ = std::max(sweep_change_, std::abs(best - values_[i]));
      values_[i] = best;
    }
    cursor_ = 0;
    forward_ = !forward_;
    ++sweeps_;
    if (sweep_change_ < 0.01f) {
      work_ += work;
      settled_at_ = sweep_from_;  // a transition learned during the sweep: settle again
      return converged_ = true;
    }
  }
  work_ += work;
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
  // the goal, a node with no way on, or a node already on the path (a loop
  // of likeliest outcomes, which expected costs allow: the path so far).
  if (++path_stamp_ == 0) {
    std::fill(on_path_.begin(), on_path_.end(), 0u);
    path_stamp_ = 1;
  }
  std::uint32_t len = 0, at = from;
  on_path_[from] = path_stamp_;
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
    if (next == clustering::kNoNode || total == 0 || next >= n || on_path_[next] == path_stamp_) break;
    on_path_[next] = path_stamp_;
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
