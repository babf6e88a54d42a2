#pragma once
// Planner: Dijkstra from the current node to the goal over the chain, with
// edges weighted -log P(j | i, a) (the most probable path) or 1 (fewest
// hops). A small hop penalty is added to every edge: in a deterministic
// stretch of the world every edge has P = 1 and cost 0, and without it all
// paths through it would tie and Dijkstra could return any of them, however
// long. With it, the most probable path that is also shortest wins. The work area is allocated once; plan() is real-time safe and costs
// O(E log E) for E = nodes * actions * max_successors, bounded by config.
#include <cstdint>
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
                   EdgeCost cost = EdgeCost::LogProbability, float hop_penalty = 0.01f) noexcept;

 private:
  struct Item {
    float key;
    std::uint32_t node;
  };
  void push(float key, std::uint32_t node) noexcept;
  Item pop() noexcept;

  ChainConfig cfg_;
  std::vector<float> dist_;
  std::vector<std::uint32_t> prev_;
  std::vector<Action> prev_action_;
  std::vector<std::uint8_t> done_;
  std::vector<Item> heap_;
  std::size_t heap_size_ = 0;
  std::vector<std::uint32_t> path_nodes_;
  std::vector<Action> path_actions_;
  Plan plan_;
};

}  // namespace engram::planner
