#include "engram/planner/policy.hpp"

#include <cmath>

namespace engram::planner {

const char* to_string(Mode m) noexcept {
  switch (m) {
    case Mode::Idle: return "idle";
    case Mode::Explore: return "explore";
    case Mode::Seek: return "seek";
    case Mode::Teleop: return "teleop";
  }
  return "?";
}
const char* to_string(Source s) noexcept {
  switch (s) {
    case Source::Autonomous: return "autonomous";
    case Source::Operator: return "operator";
    case Source::Explore: return "explore";
    case Source::Stop: return "stop";
  }
  return "?";
}
const char* to_string(HelpReason r) noexcept {
  switch (r) {
    case HelpReason::None: return "none";
    case HelpReason::NoPath: return "no_path";
    case HelpReason::OverEstimate: return "over_estimate";
    case HelpReason::PerceptionLost: return "perception_lost";
    case HelpReason::Ambiguous: return "ambiguous";
  }
  return "?";
}

Policy::Policy(const PolicyConfig& cfg, const ChainConfig& chain)
    : cfg_(cfg), planner_(chain), values_(chain), rng_(cfg.seed) {}

void Policy::set_mode(Mode m) noexcept {
  if (m != mode_) {
    mode_ = m;
    waiting_ = false;
    budget_set_ = false;
    steps_ = 0;
  }
}

void Policy::set_goal(std::uint32_t node) noexcept {
  if (node == clustering::kNoNode) set_goals({});
  else set_goals(std::span<const std::uint32_t>(&node, 1));
}

void Policy::set_goals(std::span<const std::uint32_t> nodes) noexcept {
  goal_count_ = 0;
  for (const std::uint32_t n : nodes)
    if (n != clustering::kNoNode && goal_count_ < kMaxGoalNodes && !is_goal(n)) goals_[goal_count_++] = n;
  values_.set_goals(goals());
  waiting_ = false;
  reached_ = false;
  budget_set_ = false;
  steps_ = 0;
  hold_ = 0;
}

void Policy::clear_goal() noexcept { set_goals({}); }

void Policy::follow_goal(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept {
  for (std::uint32_t k = 0; k < goal_count_; ++k) {
    std::uint32_t& g = goals_[k];
    if (g == removed) g = kept;
    else if (g == moved && moved != removed) g = removed;
  }
  // Two goal nodes that merged are one now (keep the first, in order).
  std::uint32_t w = 0;
  for (std::uint32_t k = 0; k < goal_count_; ++k) {
    bool dup = false;
    for (std::uint32_t j = 0; j < w; ++j) dup |= goals_[j] == goals_[k];
    if (!dup) goals_[w++] = goals_[k];
  }
  goal_count_ = w;
  values_.merge(kept, removed, moved);
}

std::uint32_t Policy::budget_for(std::uint32_t length, double probability) const noexcept {
  double b;
  if (cfg_.estimate == EstimateRule::Slack) {
    b = std::ceil(static_cast<double>(length) * cfg_.slack);
  } else {
    // Smallest k with (1 - p)^(k+1) < 1 - p_min: tries needed so that the
    // chance of all failing falls below 1 - p_min.
    const double p = std::clamp(probability, 1e-6, 1.0);
    std::uint32_t k = 0;
    if (p < 1.0) {
      const double q = std::log(1.0 - cfg_.p_min) / std::log(1.0 - p);  // k + 1 > q
      k = static_cast<std::uint32_t>(std::max(0.0, std::floor(q)));
      while (std::pow(1.0 - p, k + 1) >= 1.0 - cfg_.p_min && k < 1000) ++k;
    }
    b = static_cast<double>(length) * (k + 1);
  }
  return std::max(cfg_.min_budget, static_cast<std::uint32_t>(std::min(b, 1e6)));
}

Action Policy::explore_action(const MarkovChain& chain, std::uint32_t node) noexcept {
  const std::uint32_t A = std::min<std::uint32_t>(cfg_.actions, chain.actions());
  if (cfg_.explore == ExploreRule::Random || node >= chain.nodes()) {
    std::uniform_int_distribution<std::uint32_t> pick(0, A - 1);
    return action_of(static_cast<int>(pick(rng_)));
  }
  double w[kMaxActions] = {};
  double sum = 0;
  for (std::uint32_t a = 0; a < A; ++a) {
    w[a] = cfg_.novelty_c / (cfg_.novelty_c + static_cast<double>(chain.total(node, a)));
    sum += w[a];
  }
  double r = std::uniform_real_distribution<double>(0.0, sum)(rng_);
  for (std::uint32_t a = 0; a < A; ++a) {
    if (r < w[a]) return action_of(static_cast<int>(a));
    r -= w[a];
  }
  return action_of(static_cast<int>(A - 1));
}

std::pair<Action, float> Policy::weighed_action(const MarkovChain& chain, std::span<const Hypothesis> h) const noexcept {
  const std::uint32_t A = std::min<std::uint32_t>(cfg_.actions, chain.actions());
  Action best = Action::Stop;
  float best_e = values_.cap();
  for (std::uint32_t a = 0; a < A; ++a) {
    double e = 0, w = 0;
    for (const Hypothesis& x : h) {
      if (x.node >= chain.nodes() || !(x.probability > 0)) continue;
      // At a goal node the goal is reached whatever the action: it adds no steps.
      e += x.probability * (is_goal(x.node) ? 0.0 : static_cast<double>(values_.q(chain, x.node, a)));
      w += x.probability;
    }
    if (!(w > 0)) continue;
    const auto v = static_cast<float>(e / w);
    if (v < best_e) {
      best_e = v;
      best = action_of(static_cast<int>(a));
    }
  }
  return {best, best_e};
}

Decision Policy::decide(const MarkovChain& chain, const PolicyInput& in) noexcept {
  Decision d;
  if (in.has_override) {
    // One cycle of the operator's action; it also answers any help request.
    d.action = in.override_action;
    d.source = Source::Operator;
    waiting_ = false;
    budget_set_ = false;
    steps_ = 0;
    lost_reported_ = false;
    return d;
  }
  if (in.perception_lost || in.node == clustering::kNoNode) {
    d.source = Source::Stop;
    if (in.perception_lost && !lost_reported_ && mode_ != Mode::Idle) {
      d.help = HelpReason::PerceptionLost;
      lost_reported_ = true;
    }
    return d;
  }
  lost_reported_ = false;
  switch (mode_) {
    case Mode::Idle:
    case Mode::Teleop:
      return d;  // stop; teleop moves only by overrides
    case Mode::Explore:
      d.action = explore_action(chain, in.node);
      d.source = Source::Explore;
      return d;
    case Mode::Seek:
      break;
  }
  if (goal_count_ == 0 || reached_ || waiting_) {
    d.steps_taken = steps_;
    d.estimate = budget_;
    return d;
  }
  if (is_goal(in.node)) {
    if (++hold_ >= cfg_.goal_hold_cycles) {
      reached_ = true;
      d.goal_reached = true;
    }
    d.has_plan = true;
    d.plan_probability = 1.0;
    return d;
  }
  hold_ = 0;
  const bool by_value = cfg_.plan == PlanRule::Value;
  if (by_value) values_.update(chain, cfg_.value_sweeps);
  // Whether any way leads there is Dijkstra's verdict, exact at once; the
  // values, which may still be settling after a new goal or many merges,
  // choose the step once they reach this node.
  const Plan* chosen = &planner_.plan(chain, in.node, goals(), cfg_.edge_cost, cfg_.hop_penalty);
  if (by_value && chosen->found) {
    const Plan& v = values_.plan(chain, in.node);
    if (v.found) chosen = &v;
  }
  // The step budget counts from the expected steps, not only the likeliest outcomes' path.
  const std::uint32_t expected_len =
      by_value && chosen->found ? static_cast<std::uint32_t>(std::ceil(std::min(values_.value(in.node), values_.cap()))) : 0;
  const Plan& p = *chosen;
  d.plan = &p;
  Action act = p.first_action();
  std::uint32_t length = std::max(p.length, expected_len);
  bool found = p.found;
  if (by_value && found && in.hypotheses.size() > 1) {
    const auto [a, expected] = weighed_action(chain, in.hypotheses);
    if (expected < values_.cap()) act = a;
  }
  if (!found) {
    waiting_ = true;
    d.help = HelpReason::NoPath;
    d.steps_taken = steps_;
    return d;
  }
  d.has_plan = true;
  d.plan_length = length;
  d.plan_probability = p.probability;
  if (!budget_set_) {
    budget_ = budget_for(length, p.probability);
    budget_set_ = true;
    steps_ = 0;
  }
  d.estimate = budget_;
  if (steps_ >= budget_) {
    waiting_ = true;
    d.help = HelpReason::OverEstimate;
    d.steps_taken = steps_;
    return d;
  }
  ++steps_;
  d.steps_taken = steps_;
  d.action = act;
  d.source = Source::Autonomous;
  return d;
}

}  // namespace engram::planner
