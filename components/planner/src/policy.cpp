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
#define ENGRAM_HELP_NAME(name, wire, idl) \
  case HelpReason::name: return wire;
  switch (r) {
    case HelpReason::None: return "none";
    ENGRAM_HELP_REASONS(ENGRAM_HELP_NAME)
  }
#undef ENGRAM_HELP_NAME
  return "?";
}

Policy::Policy(const PolicyConfig& cfg, const ChainConfig& chain)
    : cfg_(cfg),
      planner_(chain),
      values_(chain),
      A_(chain.actions),
      tries_(static_cast<std::size_t>(chain.nodes) * chain.actions, 0),
      bfs_queue_(chain.nodes),
      bfs_seen_(chain.nodes, 0),
      bfs_first_(chain.nodes, 0),
      rng_(cfg.seed) {
  // The tries' penalty is part of Q in the value sweeps, so it raises the
  // values of every node on a loop, and of the nodes that lead into it (as
  // LRTA* learns its heuristic), not only of the action tried.
  values_.set_tries(tries_.data(), static_cast<std::uint32_t>(A_), static_cast<float>(cfg_.repeat_penalty));
}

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
  lookaround_ = 0;
  std::fill(tries_.begin(), tries_.end(), std::uint16_t{0});
  waiting_ = false;
  reached_ = false;
  budget_set_ = false;
  steps_ = 0;
  hold_ = 0;
}

void Policy::clear_goal() noexcept { set_goals({}); }

void Policy::follow_goal(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept {
  goal_count_ = follow_merge(goals_.data(), goal_count_, kept, removed, moved);
  values_.merge(kept, removed, moved);
  const std::size_t n = tries_.size() / A_;
  for (std::size_t a = 0; a < A_; ++a) {
    if (kept < n && removed < n) tries_[kept * A_ + a] = static_cast<std::uint16_t>(std::min(0xFFFF, tries_[kept * A_ + a] + tries_[removed * A_ + a]));
    if (removed < n) tries_[removed * A_ + a] = moved < n && moved != removed ? tries_[moved * A_ + a] : std::uint16_t{0};
    if (moved < n && moved != removed) tries_[moved * A_ + a] = 0;
  }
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

Action Policy::frontier_action(const MarkovChain& chain, std::uint32_t node) noexcept {
  const std::uint32_t A = std::min<std::uint32_t>(cfg_.actions, chain.actions());
  const std::uint32_t n = std::min<std::uint32_t>(chain.nodes(), static_cast<std::uint32_t>(bfs_seen_.size()));
  auto untried = [&](std::uint32_t v, std::uint32_t& count) {
    count = 0;
    for (std::uint32_t a = 0; a < A; ++a) count += chain.total(v, a) == 0;
    return count > 0;
  };
  std::uint32_t k = 0;
  if (untried(node, k)) {
    // One of the untried actions here, at random.
    std::uint32_t pick = std::uniform_int_distribution<std::uint32_t>(0, k - 1)(rng_);
    for (std::uint32_t a = 0; a < A; ++a)
      if (chain.total(node, a) == 0 && pick-- == 0) return action_of(static_cast<int>(a));
  }
  // Breadth first over every learned outcome; the first node reached with
  // an untried action is the nearest frontier.
  if (++bfs_stamp_ == 0) {
    std::fill(bfs_seen_.begin(), bfs_seen_.end(), 0u);
    bfs_stamp_ = 1;
  }
  std::uint32_t head = 0, tail = 0;
  bfs_seen_[node] = bfs_stamp_;
  for (std::uint32_t a = 0; a < A; ++a)
    for (const Successor& s : chain.successors(node, a))
      if (s.node < n && bfs_seen_[s.node] != bfs_stamp_) {
        bfs_seen_[s.node] = bfs_stamp_;
        bfs_first_[s.node] = static_cast<std::uint8_t>(a);
        bfs_queue_[tail++] = s.node;
      }
  while (head < tail) {
    const std::uint32_t v = bfs_queue_[head++];
    if (untried(v, k)) return action_of(bfs_first_[v]);
    for (std::uint32_t a = 0; a < A; ++a)
      for (const Successor& s : chain.successors(v, a))
        if (s.node < n && bfs_seen_[s.node] != bfs_stamp_ && tail < n) {
          bfs_seen_[s.node] = bfs_stamp_;
          bfs_first_[s.node] = bfs_first_[v];
          bfs_queue_[tail++] = s.node;
        }
  }
  return action_of(-1);  // none known: the caller falls back to novelty
}

Action Policy::explore_action(const MarkovChain& chain, std::uint32_t node) noexcept {
  const std::uint32_t A = std::min<std::uint32_t>(cfg_.actions, chain.actions());
  if (cfg_.explore == ExploreRule::Grid && hint_ != Action::Stop) return hint_;
  if (cfg_.explore == ExploreRule::Frontier && node < chain.nodes()) {
    const Action a = frontier_action(chain, node);
    if (index_of(a) >= 0) return a;
  }
  if (cfg_.explore == ExploreRule::Random || node >= chain.nodes()) {  // (frontier found nothing: novelty below)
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
  const bool substitute = cfg_.untried >= 0;
  for (std::uint32_t a = 0; a < A; ++a) {
    double e = 0, w = 0;
    for (const Hypothesis& x : h) {
      if (x.node >= chain.nodes() || !(x.probability > 0)) continue;
      // At a goal node the goal is reached whatever the action: it adds no
      // steps. Q includes the repeat penalty (set_tries above).
      double q = 0;
      if (!is_goal(x.node)) {
        const float v = values_.value(x.node);
        // A place that knows no way to the goal at all says nothing about
        // any action: left out. An action never tried at a place (a view
        // seen little) says nothing about the action: it costs what the
        // place's best known way does, plus `untried` steps.
        if (substitute && v >= values_.cap()) continue;
        q = substitute && chain.total(x.node, a) == 0 ? static_cast<double>(v) + cfg_.untried
                                                       : static_cast<double>(values_.q(chain, x.node, a));
      }
      e += x.probability * q;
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

Decision Policy::localise(const MarkovChain& chain, const PolicyInput& in) noexcept {
  Decision d;
  hint_ = in.explore_hint;
  if (in.perception_lost) {
    d.source = Source::Stop;
    return d;
  }
  d.action = in.node < chain.nodes() ? explore_action(chain, in.node)
                                     : action_of(static_cast<int>(rng_() % std::max<std::uint32_t>(1, cfg_.actions)));
  d.source = Source::Explore;
  return d;
}

Decision Policy::decide(const MarkovChain& chain, const PolicyInput& in) noexcept {
  Decision d;
  hint_ = in.explore_hint;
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
  if (!in.perception_lost && in.node == clustering::kNoNode && mode_ == Mode::Explore) {
    // Exploring from a view no state stands for yet: any step shows more.
    d.action = action_of(static_cast<int>(rng_() % std::max<std::uint32_t>(1, cfg_.actions)));
    d.source = Source::Explore;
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
    // Arrival is confirmed by goal_hold_cycles views in a row: a single
    // view that looks like the goal is, one time in ten, another place.
    if (in.new_view) ++hold_;
    if (hold_ >= cfg_.goal_hold_cycles) {
      reached_ = true;
      d.goal_reached = true;
    }
    d.has_plan = true;
    d.plan_probability = 1.0;
    return d;
  }
  hold_ = 0;
  const bool by_value = cfg_.plan == PlanRule::Value;
  if (by_value) values_.update(chain, cfg_.value_sweeps, static_cast<std::uint64_t>(cfg_.sweep_work) * chain.nodes());
  // Whether any way leads there is Dijkstra's verdict, exact at once; the
  // values, which may still be settling after a new goal or many merges,
  // choose the step once they reach this node.
  // (A finite value is itself proof of a way, so Dijkstra runs only where
  // the value is not yet known.)
  const Plan* chosen = nullptr;
  if (by_value && values_.value(in.node) < values_.cap()) {
    const Plan& v = values_.plan(chain, in.node);
    if (v.found) chosen = &v;
  }
  if (!chosen) chosen = &planner_.plan(chain, in.node, goals(), cfg_.edge_cost, cfg_.hop_penalty);
  // The step budget counts from the expected steps, not only the likeliest outcomes' path.
  // (Only a known value: on Dijkstra's fallback it is still the cap, which
  // would make the budget thousands of steps.)
  const std::uint32_t expected_len = by_value && chosen->found && values_.value(in.node) < values_.cap()
                                         ? static_cast<std::uint32_t>(std::ceil(values_.value(in.node)))
                                         : 0;
  const Plan& p = *chosen;
  d.plan = &p;
  Action act = p.first_action();
  std::uint32_t length = std::max(p.length, expected_len);
  bool found = p.found;
  if (by_value) {
    // From the belief's hypotheses, which may know a way where the most
    // probable node alone (a view the chain has seen little of) does not.
    const Hypothesis here{in.node, 1.0f};
    const auto [a, expected] =
        weighed_action(chain, in.hypotheses.size() > 1 ? in.hypotheses : std::span<const Hypothesis>(&here, 1));
    if (expected < values_.cap()) {
      act = a;
      if (!found) length = static_cast<std::uint32_t>(std::ceil(expected));
      found = true;
    }
  }
  if (!found && lookaround_ < cfg_.lookaround) {
    // No way known from what it sees: a step elsewhere may show a view
    // the chain knows (a misrecognised start, a view seen little). Only
    // after `lookaround` such steps in a row does it ask.
    ++lookaround_;
    ++steps_;
    d.action = explore_action(chain, in.node);
    d.source = Source::Explore;
    d.steps_taken = steps_;
    return d;
  }
  if (!found) {
    waiting_ = true;
    d.help = HelpReason::NoPath;
    d.steps_taken = steps_;
    return d;
  }
  lookaround_ = 0;
  d.has_plan = true;
  d.plan_length = length;
  d.plan_probability = p.probability;
  // The budget is slack times the best estimate of the whole trip so far
  // (steps taken + expected steps left), so it tightens as the values settle
  // after a new goal: the first decision's values can still be near the
  // cap, and a budget set from them alone would never run out.
  if (const std::uint32_t b = budget_for(steps_ + length, p.probability); !budget_set_ || b < budget_) budget_ = b;
  budget_set_ = true;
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
  if (by_value && in.node < chain.nodes() && index_of(act) >= 0) {
    std::uint16_t& t = tries_[static_cast<std::size_t>(in.node) * A_ + static_cast<std::size_t>(index_of(act))];
    if (t < 0xFFFF) ++t;
    values_.tries_changed();
  }
  return d;
}

}  // namespace engram::planner
