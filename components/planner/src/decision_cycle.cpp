#include "engram/planner/decision_cycle.hpp"

#include <algorithm>
#include <span>

namespace engram::planner {

using clustering::kNoNode;

namespace {
// With the experience map the chain's states are experiences.
DecisionCycleConfig with_map(DecisionCycleConfig c) {
  if (c.map.kind != map::MapKind::None) {
    c.map.node_capacity = c.chain.nodes;  // the memory's node ids
    c.chain.nodes = c.map.capacity;
    c.map.actions = c.chain.actions;
    c.consolidation.history = 0;  // consolidation re-learns a chain over appearance nodes
  }
  return c;
}
map::MapConfig map_config(const DecisionCycleConfig& c) {
  map::MapConfig m = c.map;
  if (m.kind == map::MapKind::None) m.capacity = 1;  // unused
  m.actions = c.chain.actions;
  return m;
}
bool pose_lattice(const DecisionCycleConfig& c) {
  return c.grid_lattice && c.policy.explore == ExploreRule::Grid && c.map.kind == map::MapKind::None;
}
map::MapConfig pose_map_config(const DecisionCycleConfig& c) {
  map::MapConfig m = c.map;
  m.kind = pose_lattice(c) ? map::MapKind::Lattice : map::MapKind::None;
  if (m.kind == map::MapKind::None) m.capacity = 1;  // unused
  m.actions = c.chain.actions;
  m.node_capacity = c.chain.nodes;
  return m;
}
map::MotionGridConfig grid_config(const DecisionCycleConfig& c) {
  map::MotionGridConfig g = c.grid;
  if (c.policy.explore != ExploreRule::Grid) g.size = 16;  // unused
  return g;
}
}  // namespace

DecisionCycle::DecisionCycle(const DecisionCycleConfig& cfg)
    : cfg_(with_map(cfg)),
      chain_(cfg_.chain),
      map_(map_config(cfg_)),
      grid_(grid_config(cfg_)),
      pose_map_(pose_map_config(cfg_)),
      pose_lattice_(pose_lattice(cfg_)),
      policy_(cfg_.policy, cfg_.chain),
      belief_(cfg_.chain.nodes, cfg_.belief),
      history_(cfg_.consolidation.history) {}

ConsolidationStats DecisionCycle::consolidate() {
  if (cfg_.consolidation.history == 0) return {};
  return planner::consolidate(history_, chain_, cfg_.consolidation);
}

void DecisionCycle::apply_merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept {
  if (uses_map()) {
    map_.apply_merge(kept, removed, moved);  // the chain and the goals are over experiences
    return;
  }
  chain_.merge(kept, removed, moved);
  if (pose_lattice_) pose_map_.apply_merge(kept, removed, moved);
  belief_.merge(kept, removed, moved);
  if (cfg_.consolidation.history > 0) history_.merge(kept, removed, moved);
  prev_node_ = merged_id(prev_node_, kept, removed, moved);
  policy_.follow_goal(kept, removed, moved);
}

void DecisionCycle::set_mode(Mode m, bool learning) noexcept {
  policy_.set_mode(m);
  cfg_.learning = learning;
  unsure_ = 0;
  asked_where_ = false;
}

void DecisionCycle::set_goal(std::uint32_t node) noexcept {
  policy_.set_goal(node);
  unknown_goal_ = false;
  goal_question_ = false;
  unsure_ = 0;
  asked_where_ = false;
}

void DecisionCycle::set_goal(std::span<const clustering::Match> matches) noexcept {
  std::array<std::uint32_t, kMaxGoalNodes> nodes{};
  std::size_t n = 0;
  if (uses_map()) {
    n = map_.goal_experiences(matches, cfg_.goal_ratio, nodes);
    if (n == 0) {
      set_unknown_goal();  // no experience shows this view
      return;
    }
  } else if (!matches.empty()) {
    const float limit = matches[0].distance * static_cast<float>(cfg_.goal_ratio);
    for (const clustering::Match& m : matches) {
      if (n == nodes.size() || m.node == kNoNode) break;
      if (n > 0 && !(m.distance <= limit)) break;  // nearest first: the rest are farther
      nodes[n++] = m.node;
    }
  }
  policy_.set_goals(std::span<const std::uint32_t>(nodes.data(), n));
  unknown_goal_ = false;
  unsure_ = 0;
  asked_where_ = false;
  // Places apart that the picture looks alike: one candidate per place,
  // weighed as the belief weighs matches.
  goal_candidate_count_ = 0;
  goal_question_ = false;
  if (!cfg_.ask_goal || uses_map() || n < 2) return;
  const double d0 = std::max(1e-12, static_cast<double>(matches[0].distance));
  double sum = 0;
  for (std::size_t k = 0; k < n && goal_candidate_count_ < goal_candidates_.size(); ++k) {
    bool same = false;
    for (std::uint32_t j = 0; j < goal_candidate_count_ && !same; ++j) same = one_place(nodes[k], goal_candidates_[j].node);
    if (same) continue;
    const double w = match_likelihood(d0, matches[k].distance, cfg_.belief.sharpness);
    goal_candidates_[goal_candidate_count_++] = Hypothesis{nodes[k], static_cast<float>(w)};
    sum += w;
  }
  for (std::uint32_t j = 0; j < goal_candidate_count_; ++j)
    goal_candidates_[j].probability = static_cast<float>(goal_candidates_[j].probability / std::max(sum, 1e-300));
  goal_question_ = goal_candidate_count_ >= 2;
}

std::uint32_t DecisionCycle::likeliest(std::uint32_t node, Action action) const noexcept {
  const int a = index_of(action);
  if (node >= chain_.nodes() || a < 0 || static_cast<std::uint32_t>(a) >= chain_.actions()) return kNoNode;
  std::uint32_t best = kNoNode;
  std::uint32_t best_c = 0;
  for (const Successor& s : chain_.successors(node, static_cast<std::uint32_t>(a)))
    if (s.count > best_c) {
      best_c = s.count;
      best = s.node;
    }
  return best;
}

bool DecisionCycle::one_place(std::uint32_t a, std::uint32_t b) const noexcept {
  // A spin or two from a reaches b, or from b reaches a, either way.
  for (const auto& [from, to] : {std::pair{a, b}, std::pair{b, a}})
    for (const Action spin : {Action::SpinLeft, Action::SpinRight}) {
      std::uint32_t n = from;
      for (int k = 0; k < 2; ++k) {
        n = likeliest(n, spin);
        if (n == kNoNode) break;
        if (n == to) return true;
      }
    }
  // The same view beside both: one place kept in two nodes.
  for (const Action spin : {Action::SpinLeft, Action::SpinRight}) {
    const std::uint32_t na = likeliest(a, spin), nb = likeliest(b, spin);
    if (na != kNoNode && na == nb) return true;
  }
  return false;
}

void DecisionCycle::found_goal(std::uint32_t node) noexcept {
  set_goal(node);
  if (!uses_map() && node < chain_.nodes()) belief_.reset_to(node);  // its view found it: it is there
}

void DecisionCycle::clear_goal() noexcept {
  policy_.clear_goal();
  unknown_goal_ = false;
  goal_question_ = false;
}

void DecisionCycle::forget_memory() noexcept {
  if (uses_map()) {
    // The experiences, their links and the chain over them stay true; only
    // which memory nodes each place looks like is lost, and is learned again.
    map_.forget_views();
    policy_.clear_goal();
    unknown_goal_ = false;
    in_flight_ = false;
    unsure_ = 0;
    asked_where_ = false;
    return;
  }
  chain_.clear();
  forget_ids();
}

void DecisionCycle::rolled_back() noexcept {
  if (uses_map()) {
    forget_memory();
    return;
  }
  forget_ids();
  begin_localising();
}

void DecisionCycle::forget_ids() noexcept {
  if (pose_lattice_) pose_map_.forget_views();
  goal_question_ = false;  // its candidates named the nodes of a memory that is gone
  history_.clear();
  linked_action_ = History::kBreak;
  belief_.reset();
  policy_.clear_goal();
  unknown_goal_ = false;
  in_flight_ = false;
  prev_node_ = kNoNode;
  unsure_ = 0;
  asked_where_ = false;
}

void DecisionCycle::set_unknown_goal() noexcept {
  policy_.clear_goal();
  unknown_goal_ = true;
  search_taken_ = 0;
  if (cfg_.search_steps > 0) ++searches_;
  unsure_ = 0;
  asked_where_ = false;
}

void DecisionCycle::begin_localising() noexcept {
  localising_ = cfg_.localise_max_steps > 0;
  localise_taken_ = 0;
  sure_in_row_ = 0;
}

void DecisionCycle::locate(std::uint32_t node) noexcept {
  if (node >= chain_.nodes()) return;
  localising_ = false;  // told where it is
  if (uses_map()) map_.locate(node);
  else belief_.reset_to(node);
  unsure_ = 0;
  asked_where_ = false;
  policy_.restart_budget();
}

void DecisionCycle::relocated() noexcept {
  belief_.reset();
  map_.relocated();
  grid_.relocated();
  if (pose_lattice_) pose_map_.clear();  // the grid starts a new frame: so does its lattice
  grid_visited_ = false;
  in_flight_ = false;
  prev_node_ = kNoNode;
  linked_action_ = History::kBreak;
  unsure_ = 0;
  asked_where_ = false;
}

void DecisionCycle::correct_with(const PerceptInput& p) noexcept {
  if (corrected_any_ && p.frame_seq == corrected_frame_) return;  // once per frame
  const std::uint32_t k = std::clamp<std::uint32_t>(p.match_count, 1, kMaxMatches);
  belief_.correct(std::span<const clustering::Match>(p.matches.data(), k));
  corrected_frame_ = p.frame_seq;
  corrected_any_ = true;
}

void DecisionCycle::learn_outcome(std::uint32_t from, std::uint32_t to) noexcept {
  chain_.record(from, static_cast<std::uint32_t>(index_of(in_flight_action_)), to);
  ++learned_;
  if (cfg_.inverse_spins && (in_flight_action_ == Action::SpinLeft || in_flight_action_ == Action::SpinRight)) {
    const auto back = static_cast<std::uint32_t>(index_of(in_flight_action_ == Action::SpinLeft ? Action::SpinRight : Action::SpinLeft));
    if (back < chain_.actions()) chain_.record(to, back, from);
  }
}

void DecisionCycle::map_outcome(const PerceptInput& p, const ActuatorInput& act) noexcept {
  const auto a = static_cast<std::uint32_t>(index_of(in_flight_action_));
  map::Odometry odo = act.odometry;
  if (!act.has_odometry) {
    ++nominal_motions_;
    odo = map::Odometry{};
    if (in_flight_action_ == Action::Forward) odo.forward_m = cfg_.nominal_forward_m;
    else if (in_flight_action_ == Action::Back) odo.forward_m = -cfg_.nominal_forward_m;
    else if (in_flight_action_ == Action::SpinLeft) odo.turn_rad = cfg_.nominal_turn_rad;
    else if (in_flight_action_ == Action::SpinRight) odo.turn_rad = -cfg_.nominal_turn_rad;
  }
  const std::uint32_t k = std::clamp<std::uint32_t>(p.match_count, 1, kMaxMatches);
  const map::MapStep s = map_.observe(static_cast<int>(a), odo, std::span<const clustering::Match>(p.matches.data(), k), cfg_.learning);
  map_frame_ = p.frame_seq;
  map_fed_ = true;
  if (s.linked && cfg_.learning) learn_outcome(s.from, s.experience);
}

void DecisionCycle::map_view(const PerceptInput& p) noexcept {
  if (map_fed_ && p.frame_seq == map_frame_) return;  // once per frame
  const std::uint32_t k = std::clamp<std::uint32_t>(p.match_count, 1, kMaxMatches);
  (void)map_.observe(-1, map::Odometry{}, std::span<const clustering::Match>(p.matches.data(), k), cfg_.learning);
  map_frame_ = p.frame_seq;
  map_fed_ = true;
}

const CycleOutput& DecisionCycle::step(const CycleInput& in) noexcept {
  out_ = CycleOutput{};
  if (!started_) {
    started_ = true;
    last_percept_ns_ = in.now_ns;  // the timeout counts from the first step
  }
  const PerceptInput* p = in.percept;
  if (p && in.percept_fresh) last_percept_ns_ = in.now_ns;
  const bool lost = in.now_ns - last_percept_ns_ > cfg_.perception_timeout_ns;

  // 1. The last action's outcome.
  if (in_flight_ && in.actuator && in.actuator->moving && !in.actuator->done && in.actuator->command_seq == in_flight_seq_)
    in_flight_since_ = in.now_ns;  // the body is still at it: wait on
  if (in_flight_) {
    const bool done = in.actuator && in.actuator->command_seq == in_flight_seq_ && in.actuator->done;
    if (done && p && p->frame_stamp_ns > in.actuator->done_stamp_ns && cfg_.policy.explore == ExploreRule::Grid) {
      if (in.actuator->has_odometry && (cfg_.map.kind == map::MapKind::Lattice || pose_lattice_)) {
        grid_.moved(in_flight_action_ == Action::Forward || in_flight_action_ == Action::Back, in.actuator->odometry, false,
                    false);  // the lattice's filter places it
        int cx = 0, cy = 0, ch = 0;
        if (pose_lattice_ && p->node < clustering::kNoNode) {
          const std::uint32_t k = std::clamp<std::uint32_t>(p->match_count, 1, kMaxMatches);
          (void)pose_map_.observe(static_cast<int>(index_of(in_flight_action_)), in.actuator->odometry,
                                  std::span<const clustering::Match>(p->matches.data(), k), true);
          if (pose_map_.lattice_cell(cx, cy, ch)) grid_.place(cx, cy, ch);
        }
      } else if (in.actuator->has_odometry)
        grid_.moved(in_flight_action_ == Action::Forward || in_flight_action_ == Action::Back, in.actuator->odometry,
                    prev_node_ != kNoNode && p->node == prev_node_);
      else
        grid_blind_ = true;  // without measured motion a stall cannot be told from a step
    }
    if (done && p && p->frame_stamp_ns > in.actuator->done_stamp_ns && uses_map()) {
      if (p->node < clustering::kNoNode) map_outcome(*p, *in.actuator);
      int cx = 0, cy = 0, ch = 0;
      if (cfg_.policy.explore == ExploreRule::Grid && in.actuator->has_odometry && map_.lattice_cell(cx, cy, ch))
        grid_.place(cx, cy, ch);
      in_flight_ = false;
    } else if (done && p && p->frame_stamp_ns > in.actuator->done_stamp_ns) {
      // The frame was captured after the action finished: a true outcome.
      const auto a = static_cast<std::uint32_t>(index_of(in_flight_action_));
      // Predict with what the chain knew before this outcome, then learn it.
      if (cfg_.use_belief) belief_.predict(chain_, a);
      if (cfg_.learning && prev_node_ != kNoNode && p->node < chain_.nodes()) {
        learn_outcome(prev_node_, p->node);
        linked_action_ = static_cast<std::uint8_t>(a);
      }
      in_flight_ = false;
    } else if (in.now_ns - in_flight_since_ > cfg_.action_timeout_ns) {
      in_flight_ = false;  // no outcome in time: do not learn it
      linked_action_ = History::kBreak;
      ++unconfirmed_;
      map_.relocated();  // whether the body moved is unknown: the next view alone decides
      if (cfg_.use_belief) belief_.predict(chain_, static_cast<std::uint32_t>(index_of(in_flight_action_)));
    } else if (!lost) {
      return out_;  // wait for the outcome
    }
  }

  // 2. The percept corrects the belief, once per frame.
  const bool have = p && !lost && (uses_map() ? p->node != kNoNode : p->node < chain_.nodes());
  if (have && uses_map()) map_view(*p);
  else if (have && cfg_.use_belief) correct_with(*p);
  std::uint32_t node = kNoNode;
  float node_p = 0;
  std::array<Hypothesis, kMaxCandidates> map_hyp{};
  std::size_t map_hyp_n = 0;
  if (have && uses_map()) {
    (void)map_.relax();
    // The map's hypotheses that are experiences, most probable first.
    for (const map::PoseHypothesis& h : map_.hypotheses())
      if (h.experience != map::kNone && map_hyp_n < map_hyp.size())
        map_hyp[map_hyp_n++] = Hypothesis{h.experience, static_cast<float>(h.probability)};
    if (map_hyp_n > 0) {
      node = map_hyp[0].node;
      node_p = map_hyp[0].probability;
    }
  } else if (have) {
    if (cfg_.use_belief && belief_.valid() && belief_.best() < chain_.nodes()) {
      node = belief_.best();
      node_p = static_cast<float>(belief_.best_probability());
    } else {
      node = p->node;
      node_p = 1.0f;
    }
  }

  // 3. Unsure where it is, while seeking: ask (once, until answered).
  PolicyInput pin;
  pin.node = node;
  pin.perception_lost = lost;
  pin.has_override = in.has_override;
  pin.override_action = in.override_action;
  pin.new_view = have && (!decided_any_ || p->frame_seq != last_decided_frame_);
  if (cfg_.policy.explore == ExploreRule::Grid && !grid_blind_ && have) {
    if (!grid_visited_) {
      grid_.visit();
      grid_visited_ = true;
      if (pose_lattice_) {  // the lattice's origin is the grid's
        const std::uint32_t k = std::clamp<std::uint32_t>(p->match_count, 1, kMaxMatches);
        (void)pose_map_.observe(-1, map::Odometry{}, std::span<const clustering::Match>(p->matches.data(), k), true);
      }
    }
    if (policy_.mode() == Mode::Explore || localising_ || (unknown_goal_ && policy_.mode() == Mode::Seek)) {
      const map::Motion m = grid_.next();
      pin.explore_hint = m == map::Motion::Forward     ? Action::Forward
                         : m == map::Motion::TurnLeft  ? Action::SpinLeft
                         : m == map::Motion::TurnRight ? Action::SpinRight
                                                       : Action::Stop;
    }
  }
  std::array<Hypothesis, kMaxCandidates> hyp{};
  if (uses_map()) pin.hypotheses = std::span<const Hypothesis>(map_hyp.data(), map_hyp_n);
  else if (cfg_.use_belief && have && belief_.valid()) pin.hypotheses = std::span<const Hypothesis>(hyp.data(), belief_.top(hyp));
  bool ask_where = false;
  const bool seeking = policy_.mode() == Mode::Seek && policy_.goal() != kNoNode && !policy_.goal_reached();
  // Localising first (begin_localising): sure for localise_steps views in a row, or given up.
  bool localise = false;
  if (localising_ && seeking && !in.has_override && (cfg_.use_belief || uses_map())) {
    if (have) sure_in_row_ = node != kNoNode && node_p >= cfg_.localise_sure ? sure_in_row_ + 1 : 0;
    if (sure_in_row_ >= cfg_.localise_steps || localise_taken_ >= cfg_.localise_max_steps) {
      localising_ = false;
      policy_.restart_budget();  // the goal's steps count from here
    } else {
      localise = true;
    }
  }
  if (!localise && (cfg_.use_belief || uses_map()) && have && seeking && !in.has_override) {
    unsure_ = node_p < cfg_.ambiguous_below ? unsure_ + 1 : 0;
    if (!asked_where_ && unsure_ >= cfg_.ambiguous_cycles) ask_where = true;
  }
  if (in.has_override) asked_where_ = false;  // an operator's step answers too

  // 4. Decide.
  Decision d;
  if (localise) {
    d = policy_.localise(chain_, pin);
    if (d.action != Action::Stop) ++localise_taken_;
  } else if (ask_where || (asked_where_ && !in.has_override && seeking)) {
    d.source = Source::Stop;
    if (ask_where) {
      d.help = HelpReason::Ambiguous;
      asked_where_ = true;
      ++ambiguous_asked_;
      if (uses_map()) {
        out_.candidate_count = static_cast<std::uint32_t>(map_hyp_n);
        out_.candidates = map_hyp;
      } else {
        std::array<Hypothesis, kMaxCandidates> top{};
        out_.candidate_count = static_cast<std::uint32_t>(belief_.top(top));
        out_.candidates = top;
      }
    }
  } else if (uses_map() && have && node == kNoNode && seeking && !in.has_override) {
    // Where the map has no place (a full map, or new ground): a step shows
    // more, and known ground is near; standing still would never end.
    d = policy_.localise(chain_, pin);
    ++unmapped_steps_;
  } else {
    d = policy_.decide(chain_, pin);
    if (unknown_goal_ && !in.has_override && policy_.mode() == Mode::Seek && search_taken_ < cfg_.search_steps) {
      // A place never seen: go and look for it (the memory says when this
      // view is the place).
      d = policy_.localise(chain_, pin);
      if (d.action != Action::Stop) {
        ++search_taken_;
        ++search_total_;
      }
    } else if (unknown_goal_ && !in.has_override) {
      d = Decision{};
      d.help = HelpReason::NoPath;  // no place in memory to go to
      unknown_goal_ = false;
    } else if (goal_question_ && seeking && !in.has_override && d.help == HelpReason::None) {
      // "Which place?": asked once; the robot goes on toward the nearest
      // candidate meanwhile, and an answer narrows the goal.
      d.help = HelpReason::AmbiguousGoal;
      goal_question_ = false;
      ++goal_questions_;
      out_.candidate_count = goal_candidate_count_;
      out_.candidates = goal_candidates_;
      for (std::uint32_t j = 0; j < goal_candidate_count_; ++j) {
        out_.candidate_left[j] = likeliest(goal_candidates_[j].node, Action::SpinLeft);
        out_.candidate_right[j] = likeliest(goal_candidates_[j].node, Action::SpinRight);
      }
    }
  }
  if (have) {
    last_decided_frame_ = p->frame_seq;
    decided_any_ = true;
    // Kept for consolidation: each view the robot learned from or acts on,
    // once, with the action that led to it.
    if (cfg_.learning && cfg_.consolidation.history > 0 && (linked_action_ != History::kBreak || d.action != Action::Stop)) {
      const std::uint32_t k = std::clamp<std::uint32_t>(p->match_count, 1, kMaxMatches);
      history_.push(linked_action_, std::span<const clustering::Match>(p->matches.data(), k));
    }
    linked_action_ = History::kBreak;
  }
  out_.decided = true;
  out_.decision_seq = ++seq_;
  out_.decision = d;
  out_.node = node;
  out_.node_probability = node_p;
  out_.frame_seq = p ? p->frame_seq : 0;
  out_.frame_stamp_ns = p ? p->frame_stamp_ns : 0;
  out_.frame_taken_ns = p ? p->frame_taken_ns : 0;
  out_.percept_published_ns = p ? p->published_ns : 0;
  out_.percept_taken_ns = p ? p->taken_ns : 0;
  if (d.action != Action::Stop) {
    in_flight_ = true;
    in_flight_seq_ = out_.decision_seq;
    in_flight_action_ = d.action;
    in_flight_since_ = in.now_ns;
    prev_node_ = have ? p->node : kNoNode;
  } else {
    prev_node_ = kNoNode;  // a stop teaches nothing
  }
  return out_;
}

}  // namespace engram::planner
