#pragma once
// Policy: one decide() per decision cycle.
//
// Modes: idle (stop), explore (learn the world), seek (go to the goal),
// teleop (only operator overrides move the robot).
//  - An override replaces the action for exactly this cycle (source
//    Operator); the next cycle resumes autonomous selection. It also answers
//    a pending help request: the step budget starts afresh.
//  - Explore: a seeded random action, or novelty seeking (each action's
//    chance proportional to c / (c + n(i, a))).
//  - Seek: Dijkstra to the goal, first action of the plan (source
//    Autonomous). The goal is reached when the current node has been the
//    goal node for goal_hold_cycles cycles. Help is asked, and the robot
//    stops until an override or a new goal, when (a) no path exists or
//    (b) it has taken more steps since the goal was set (or since the last
//    help) than the budget: L x slack, or with the patience rule L x (k + 1)
//    for the smallest k with (1 - p)^(k+1) < 1 - p_min, p the plan's
//    probability; L is the trip's best estimate so far, the least over its
//    decisions of steps taken + the plan's length from there.
// decide() is real-time safe.
#include <array>
#include <cstdint>
#include <span>
#include <vector>
#include <random>

#include "engram/planner/action.hpp"
#include "engram/planner/belief.hpp"
#include "engram/planner/help_reason.hpp"
#include "engram/planner/markov_chain.hpp"
#include "engram/planner/planner.hpp"

namespace engram::planner {

enum class Mode : std::uint8_t { Idle, Explore, Seek, Teleop };
enum class Source : std::uint8_t { Autonomous, Operator, Explore, Stop };
// frontier: an untried action here, else the first step of the fewest-hops
// way to the nearest node with an untried action (frontier-based
// exploration, Yamauchi 1997, on the chain instead of a grid); novelty when
// no such node is known.
enum class ExploreRule : std::uint8_t { Random, Novelty, Frontier, Grid };
enum class EstimateRule : std::uint8_t { Slack, Patience };
// value: expected steps (ValuePlanner); path: Dijkstra's most probable path.
enum class PlanRule : std::uint8_t { Value, Path };

const char* to_string(Mode m) noexcept;
const char* to_string(Source s) noexcept;

struct PolicyConfig {
  std::uint32_t actions = 3;  // learnable actions used (Forward, SpinLeft, SpinRight[, Back])
  ExploreRule explore = ExploreRule::Novelty;
  double novelty_c = 0.2;
  EstimateRule estimate = EstimateRule::Slack;
  double slack = 4.0;
  std::uint32_t min_budget = 4;  // steps allowed at least, whatever the estimate
  double p_min = 0.95;
  std::uint32_t goal_hold_cycles = 2;  // new views in a row on the goal node that count as reached
  EdgeCost edge_cost = EdgeCost::LogProbability;
  float hop_penalty = 0.01f;  // added to -log P per edge: shortest among the most probable
  PlanRule plan = PlanRule::Value;
  std::uint32_t value_sweeps = 8;   // value: most sweeps per decision
  std::uint32_t sweep_work = 60;    // value: most rows + outcomes the sweeps read per decision, per node (0 = no bound)
  std::uint32_t lookaround = 4;     // steps taken to find a known view before asking for help (no path)
  double untried = 1.0;            // value, over the belief's hypotheses: an action untried at one costs its best way + this (< 0: the cap)
  double repeat_penalty = 1.0;      // value: steps added to Q(node, action) per earlier try for this goal, in the sweeps
  std::uint64_t seed = 1;
};

struct PolicyInput {
  std::uint32_t node = clustering::kNoNode;  // current node, kNoNode when unknown
  bool perception_lost = false;
  bool has_override = false;
  Action override_action = Action::Stop;
  // The belief's most probable nodes (node first among them). With value
  // planning the action is the one of fewest expected steps over them
  // (QMDP, Littman, Cassandra and Kaelbling 1995), so a robot unsure between
  // two places takes a step that is good from both. An action never tried
  // at a hypothesis counts there as its best known way plus `untried` steps
  // (not as the cap: one unlikely view seen little would veto the action
  // the likely place knows), and a hypothesis that knows no way at all is
  // left out.
  std::span<const Hypothesis> hypotheses{};
  // Whether this decision sees a frame the last one did not: only new views
  // count toward goal_hold_cycles (the same frame twice confirms nothing).
  bool new_view = true;
  // policy.explore=grid: the first step toward the nearest state the
  // dead-reckoned grid has not visited (Stop: none known; novelty then).
  Action explore_hint = Action::Stop;
};

struct Decision {
  Action action = Action::Stop;
  Source source = Source::Stop;
  HelpReason help = HelpReason::None;  // != None: a new help request this cycle
  bool goal_reached = false;           // true on the cycle the goal counts as reached
  bool has_plan = false;
  std::uint32_t plan_length = 0;
  double plan_probability = 0;
  std::uint32_t steps_taken = 0;  // since the goal was set or the last help
  std::uint32_t estimate = 0;     // step budget
  const Plan* plan = nullptr;
};

inline constexpr std::size_t kMaxGoalNodes = 8;

class Policy {
 public:
  /// Not real-time safe.
  Policy(const PolicyConfig& cfg, const ChainConfig& chain);
  // The value planner holds a pointer to tries_: not copied or moved.
  Policy(const Policy&) = delete;
  Policy& operator=(const Policy&) = delete;

  /// Real-time safe.
  void set_mode(Mode m) noexcept;
  Mode mode() const noexcept { return mode_; }
  /// Real-time safe. A new goal node: step budget and help state start afresh.
  void set_goal(std::uint32_t node) noexcept;
  /// Real-time safe. A goal that is any of several nodes (nodes[0] the
  /// primary, what goal() returns); up to kMaxGoalNodes are kept.
  void set_goals(std::span<const std::uint32_t> nodes) noexcept;
  void clear_goal() noexcept;
  /// Real-time safe. The goal nodes' ids changed (a memory merge): nothing else does.
  void follow_goal(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept;
  std::span<const std::uint32_t> goals() const noexcept { return {goals_.data(), goal_count_}; }
  bool is_goal(std::uint32_t node) const noexcept {
    for (std::uint32_t k = 0; k < goal_count_; ++k)
      if (goals_[k] == node) return true;
    return false;
  }
  /// Real-time safe. The step budget starts afresh (the robot was told where it is).
  void restart_budget() noexcept {
    waiting_ = false;
    budget_set_ = false;
    steps_ = 0;
  }
  std::uint32_t goal() const noexcept { return goal_count_ ? goals_[0] : clustering::kNoNode; }
  bool waiting_for_help() const noexcept { return waiting_; }
  bool goal_reached() const noexcept { return reached_; }
  const ValuePlanner& values() const noexcept { return values_; }

  /// Real-time safe. One decision per cycle.
  Decision decide(const MarkovChain& chain, const PolicyInput& in) noexcept;
  /// Real-time safe. A step to find out where the robot is while its goal
  /// waits (DecisionCycle's localisation): an exploring step from the
  /// believed node (any action from a view no state stands for); a stop
  /// when perception is lost. The goal's step budget is not touched.
  Decision localise(const MarkovChain& chain, const PolicyInput& in) noexcept;

  /// The step budget for a plan under the configured rule.
  std::uint32_t budget_for(std::uint32_t length, double probability) const noexcept;

 private:
  Action explore_action(const MarkovChain& chain, std::uint32_t node) noexcept;
  Action hint_ = Action::Stop;  // the decision's PolicyInput::explore_hint
  // QMDP over the hypotheses: the best action and its expected steps (cap when none leads anywhere).
  std::pair<Action, float> weighed_action(const MarkovChain& chain, std::span<const Hypothesis> h) const noexcept;

  PolicyConfig cfg_;
  Planner planner_;
  ValuePlanner values_;
  std::size_t A_;                     // actions per node in tries_
  std::vector<std::uint16_t> tries_;  // this goal's tries of each (node, action)
  std::uint32_t lookaround_ = 0;      // no-path steps in a row
  // Frontier search work area (nodes each), allocated once.
  std::vector<std::uint32_t> bfs_queue_, bfs_seen_;
  std::vector<std::uint8_t> bfs_first_;
  std::uint32_t bfs_stamp_ = 0;
  Action frontier_action(const MarkovChain& chain, std::uint32_t node) noexcept;
  std::mt19937_64 rng_;
  Mode mode_ = Mode::Idle;
  std::array<std::uint32_t, kMaxGoalNodes> goals_{};
  std::uint32_t goal_count_ = 0;
  bool waiting_ = false;
  bool reached_ = false;
  bool budget_set_ = false;
  std::uint32_t budget_ = 0;
  std::uint32_t steps_ = 0;
  std::uint32_t hold_ = 0;
  bool lost_reported_ = false;
};

}  // namespace engram::planner
