#pragma once
// Planner: Dijkstra from the current node to the goal over the chain, with
// edges weighted -log P(j | i, a) (the most probable path) or 1 (fewest
// hops). A small hop penalty is added to every edge: in a deterministic
// stretch of the world every edge has P = 1 and cost 0, and without it all
// paths through it would tie and Dijkstra could return any of them, however
// long. With it, the most probable path that is also shortest wins.
//
// The search is bidirectional: Dijkstra forward from the start and backward
// from the goals over an index of in-edges, the side with the smaller queue
// expanded first, stopping once the two queues' tops add up to the best
// path found (Pohl 1971). On a chain where every node reaches many others
// each side settles a small ball instead of one side settling most of the
// chain. The in-edge index follows the chain's edge set: each learned edge
// change patches it in O(in-degree); a merge or a load rebuilds it in O(E);
// a change of counts alone costs nothing (costs are read from the chain). The
// work area is allocated once; plan() is real-time safe and costs
// O(E log E) for E = nodes * actions * max_successors, bounded by config.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "engram/planner/action.hpp"
#include "engram/planner/markov_chain.hpp"

namespace engram::planner {

enum class EdgeCost : std::uint8_t { LogProbability, Hops };

struct Plan {
  bool found = false;
  std::uint32_t length = 0;  // actions on the path
  double probability = 0;    // product of P along the path
  double cost = 0;           // sum of edge weights
  const std::uint32_t* nodes = nullptr;  // length + 1 nodes, from .. goal
  const Action* actions = nullptr;       // length actions
  Action first_action() const noexcept { return length > 0 ? actions[0] : Action::Stop; }
};

class Planner {
 public:
  /// Not real-time safe: allocates the work area for the chain's shape.
  explicit Planner(const ChainConfig& cfg);
  /// Real-time safe. The returned plan's arrays stay valid until the next call.
  const Plan& plan(const MarkovChain& chain, std::uint32_t from, std::uint32_t goal,
                   EdgeCost cost = EdgeCost::LogProbability, float hop_penalty = 0.01f) noexcept {
    return plan(chain, from, std::span<const std::uint32_t>(&goal, 1), cost, hop_penalty);
  }
  /// Real-time safe. To whichever of several goal nodes is cheapest to reach
  /// (the nodes a goal image matches about equally well: one place whose
  /// views the memory keeps in more than one node). A chain of another
  /// shape than the planner's (more actions or successors per row) gets no plan.
  const Plan& plan(const MarkovChain& chain, std::uint32_t from, std::span<const std::uint32_t> goals,
                   EdgeCost cost = EdgeCost::LogProbability, float hop_penalty = 0.01f) noexcept;
  /// How many times the in-edge index has been rebuilt whole, and patched
  /// with learned edge changes (for tests and benchmarks).
  std::uint64_t index_builds() const noexcept { return index_builds_; }
  std::uint64_t index_patches() const noexcept { return index_patches_; }

 private:
  struct Item {
    float key;
    std::uint32_t node;
  };
  /// A 4-ary min-heap over a fixed array, with lazy deletion (a stale entry
  /// is skipped when popped): shallower than a binary heap, and a node's
  /// children share a cache line.
  struct Heap {
    std::vector<Item> items;
    std::size_t size = 0;
    void push(float key, std::uint32_t node) noexcept;
    Item pop() noexcept;
    float top() const noexcept { return items[0].key; }
  };
  struct InEdge {
    std::uint32_t from;
    std::uint32_t slot;  // into MarkovChain::slots()
    std::uint32_t action;
  };
  bool fits(const MarkovChain& chain) const noexcept;
  void index(const MarkovChain& chain) noexcept;
  void rebuild(const MarkovChain& chain) noexcept;
  bool patch(const MarkovChain& chain, const MarkovChain::EdgeChange& c) noexcept;

  ChainConfig cfg_;
  // Forward search from the start (dist_f_, prev_) and backward search
  // from the goals over in-edges (dist_b_, next_), meeting in the middle.
  std::vector<float> dist_f_, dist_b_;
  std::vector<std::uint32_t> prev_, next_;
  std::vector<Action> prev_action_, next_action_;
  Heap fwd_, bwd_;
  // In-edges of every node: in_[in_start_[v] .. + in_count_[v]), with room
  // up to in_start_[v + 1] for edges learned later. When the chain's
  // structure() stamp changes, the chain's log of learned changes patches
  // it; a merge, a load, a gap in the log or a full node rebuilds it whole.
  std::vector<std::uint32_t> in_start_, in_count_;
  std::vector<InEdge> in_;
  std::uint64_t indexed_ = 0;
  std::uint64_t index_builds_ = 0, index_patches_ = 0;
  std::vector<std::uint32_t> path_nodes_;
  std::vector<Action> path_actions_;
  Plan plan_;
};

/// Expected-steps planning: the stochastic shortest path to the goal nodes
/// by value iteration over the chain (Bertsekas and Tsitsiklis 1991),
///   V(goal) = 0,  V(i) = min_a Q(i, a),
///   Q(i, a) = (1 + sum_{j != i} P(j | i, a) V(j)) / (1 - P(i | i, a)),
/// capped at `nodes` steps (no known way there). Dijkstra on -log P follows
/// the most probable chain of outcomes and takes a one-in-ten outcome as a
/// shortcut: where perception is noisy, the chain holds such false edges,
/// and the robot goes back and forth trying them. The expected cost weighs
/// every outcome, so a false edge costs what it is worth.
///
/// The values are kept across cycles for the same goal and refined by a
/// bounded number of Gauss-Seidel sweeps per cycle (alternating direction),
/// so learning between cycles and merges are absorbed without a restart and
/// each cycle costs at most sweeps x nodes x actions x max_successors; once
/// settled, a cycle with nothing new learned costs no sweep at all. A work
/// bound per call (rows plus outcomes read) caps it lower: as the rows fill
/// (1.7 outcomes per tried row after 1 000 steps, 6.7 after 100 000), a
/// sweep costs about four times more, and the bound keeps the cycle's cost
/// flat by letting the values settle over more cycles instead.
/// Every function but the constructor is real-time safe.
class ValuePlanner {
 public:
  /// Not real-time safe: allocates values and plan arrays for the chain's shape.
  explicit ValuePlanner(const ChainConfig& cfg);
  /// Real-time safe. New goal nodes (kNoNode and out-of-range ids ignored): values start afresh.
  void set_goals(std::span<const std::uint32_t> goals) noexcept;
  /// Real-time safe. Up to `max_sweeps` sweeps, fewer once a sweep changes
  /// no value by more than 0.01 steps; returns whether the values have converged.
  /// `max_work` > 0 bounds the call's work, counted in rows read plus the
  /// outcomes read in them, so that a call costs the same however full the
  /// rows have grown: a sweep cut short goes on from the same node at the
  /// next call (converged only after a whole sweep settles).
  bool update(const MarkovChain& chain, std::uint32_t max_sweeps, std::uint64_t max_work = 0) noexcept;
  /// Real-time safe. The best action from `from` and, for display and the
  /// step budget, the path of each best action's likeliest outcome, up to
  /// the goal or the first node it would visit twice (likeliest outcomes
  /// may loop where expected costs do not).
  /// found = false when the goal cannot be reached by what the chain knows
  /// (decided only once the values have converged; see converged()).
  const Plan& plan(const MarkovChain& chain, std::uint32_t from) noexcept;
  /// Real-time safe. The memory merged `removed` into `kept`; `moved` took id `removed`.
  void merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept;
  /// Real-time safe. Expected steps from a node to the goal (cap() when unknown).
  float value(std::uint32_t node) const noexcept { return node < values_.size() ? values_[node] : cap(); }
  /// Real-time safe. Q(node, a); cap() for an action never tried there.
  float q(const MarkovChain& chain, std::uint32_t node, std::uint32_t action) const noexcept;
  float cap() const noexcept { return static_cast<float>(cfg_.nodes); }
  bool converged() const noexcept { return converged_; }
  /// Real-time safe. Steps added to Q(i, a) per count in tries[i * actions + a]
  /// (null: none); the values settle again.
  void set_tries(const std::uint16_t* tries, std::uint32_t stride, float per_try) noexcept {
    tries_ = tries;
    tries_stride_ = stride;
    per_try_ = per_try;
    converged_ = false;
  }
  /// Real-time safe. A count in the tries array changed: the values settle again.
  void tries_changed() noexcept { converged_ = false; }
  std::uint64_t sweeps() const noexcept { return sweeps_; }
  /// Rows plus outcomes read by update() so far (what max_work counts).
  std::uint64_t work() const noexcept { return work_; }

 private:
  bool is_goal(std::uint32_t n) const noexcept {
    for (std::uint32_t k = 0; k < goal_count_; ++k)
      if (goals_[k] == n) return true;
    return false;
  }
  /// q(), inlined into update()'s sweeps.
  float q_inline(const MarkovChain& chain, std::uint32_t node, std::uint32_t action) const noexcept;
  /// min_a Q(node, a) over the first `actions` actions, each as q_inline()
  /// gives it: with three actions the rows are summed side by side; with
  /// any other count, min_q_each() takes q_inline() action by action.
  float min_q(const MarkovChain& chain, std::uint32_t node, std::uint32_t actions) const noexcept;
  float min_q_each(const MarkovChain& chain, std::uint32_t node, std::uint32_t actions) const noexcept;
  ChainConfig cfg_;
  std::vector<float> values_;
  const std::uint16_t* tries_ = nullptr;
  std::uint32_t tries_stride_ = 0;
  float per_try_ = 0;
  std::array<std::uint32_t, 8> goals_{};
  std::uint32_t goal_count_ = 0;
  bool converged_ = false;
  std::uint64_t settled_at_ = 0;  // the chain's transition count when the values last settled
  bool forward_ = true;
  std::uint64_t sweeps_ = 0;
  std::uint64_t work_ = 0;
  std::uint32_t cursor_ = 0;          // next node of a sweep cut short by max_work
  float sweep_change_ = 0;            // largest change so far in that sweep
  std::uint64_t sweep_from_ = 0;      // the chain's transition count when it began
  std::vector<std::uint32_t> path_nodes_;
  std::vector<Action> path_actions_;
  std::vector<std::uint32_t> on_path_;  // plan(): the call's stamp on each node its path has visited
  std::uint32_t path_stamp_ = 0;
  Plan plan_;
};

}  // namespace engram::planner
