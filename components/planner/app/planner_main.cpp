// engram-planner: planner::DecisionCycle (the same class engram-eval scores)
// on a fixed period, wired to DDS. Each cycle it
//  1. applies every memory/merge (in order, none lost) to the decision cycle;
//  2. takes mode, goal node, a locate answer and at most one override;
//  3. steps the decision cycle with the latest percept and actuator state
//     (it learns only from a percept captured after the action was done,
//     keeps the belief, asks for help) and publishes planner/command,
//     planner/help and planner/plan when it decided.
// If percepts stop arriving, the robot is commanded to stop and a help
// request says that perception is lost.
#include <fmt/core.h>

#include <array>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "engram/components/messages.hpp"
#include "engram/planner/decision_cycle.hpp"
#include "engram/planner/memory_sync.hpp"
#include "engram/runtime/component.hpp"
#include "engram/runtime/snapshot_saver.hpp"
#include "engram/planner/planner_config.hpp"
#include "engram/runtime/topics.hpp"

using namespace engram;
using engram::rt::CycleResult;
using clustering::kNoNode;

namespace {

class Planner final : public rt::Component {
 public:
  Planner() : Component("planner") {}

  Status on_configure(const Config& cfg) override {
    planner::DecisionCycleConfig dc;
    dc.chain = planner::ChainConfig{static_cast<std::uint32_t>(cfg.get_int("memory.nodes")),
                                    static_cast<std::uint32_t>(cfg.get_int("planner.actions")),
                                    static_cast<std::uint32_t>(cfg.get_int("policy.max_successors"))};
    chain_cfg_ = dc.chain;
    dc.policy = planner::policy_config_from(cfg);
    dc.policy.actions = chain_cfg_.actions;
    dc.policy.seed = static_cast<std::uint64_t>(cfg.get_int("planner.seed"));
    planner::belief_config_into(cfg, dc);
    dc.learning = cfg.get_bool("planner.learn");
    dc.perception_timeout_ns = static_cast<std::int64_t>(cfg.get_double("planner.perception_timeout_s") * 1e9);
    dc.action_timeout_ns = static_cast<std::int64_t>(cfg.get_double("planner.action_timeout_s") * 1e9);
    cycle_ = std::make_unique<planner::DecisionCycle>(dc);
    chain_file_ = cfg.get_string("planner.chain_file");
    if (!chain_file_.empty() && std::filesystem::exists(chain_file_)) {
      if (auto st = planner::load_chain(chain_file_, cycle_->chain()); !st) {
        return make_error(st.error().message + " (move it away to start with an empty chain)", 1);
      }
      fmt::print("engram-planner: loaded a chain of {} transitions from {}\n", cycle_->chain().transitions(), chain_file_);
      std::fflush(stdout);
    }
    if (!chain_file_.empty()) {
      const std::string file = chain_file_;
      saver_ = std::make_unique<rt::SnapshotSaver<planner::MarkovChain>>(
          planner::MarkovChain(chain_cfg_), [file](const planner::MarkovChain& c) { return planner::save_chain(file, c); });
    }
    const std::string mode = cfg.get_string("planner.mode");
    const planner::Mode start_mode = mode == "explore" ? planner::Mode::Explore : mode == "seek" ? planner::Mode::Seek
        : mode == "teleop" ? planner::Mode::Teleop : planner::Mode::Idle;
    cycle_->set_mode(start_mode, dc.learning);
    mode_.store(static_cast<int>(start_mode));
    const auto period = cfg.get_int("loop.period_us") * 1000;
    save_every_ = static_cast<std::uint64_t>(cfg.get_double("planner.save_period_s") * 1e9 / static_cast<double>(period));

    const std::uint32_t n = chain_cfg_.nodes;
    sync_ = std::make_unique<planner::MemorySync>(n);
    auto goal_ok = [n](const msg::GoalNode& g) { return components::goal_node_ok(g, n); };
    auto merge_ok = [n](const msg::NodeMerge& m) { return components::merge_ok(m, n); };
    auto percept_ok = [n](const msg::Percept& p) { return components::percept_ok(p, n); };
    auto reserve_percept = [](msg::Percept& p) {
      p.match_nodes().reserve(msg::MAX_MATCHES);
      p.match_distances().reserve(msg::MAX_MATCHES);
    };
    Status st;
    if ((st = percepts_.open(participant(), rt::topics::kPercept, rt::Delivery::Latest, 1,
                             percept_ok, reserve_percept)) &&
        (st = locates_.open(participant(), rt::topics::kLocate, rt::Delivery::Latest, 1,
                            [n](const msg::Locate& l) { return components::locate_ok(l, n); })) &&
        (st = goal_nodes_.open(participant(), rt::topics::kGoalNode, rt::Delivery::Latest, 1, goal_ok)) &&
        (st = merges_.open(participant(), rt::topics::kMerge, rt::Delivery::Queue, 256, merge_ok)) &&
        (st = overrides_.open(participant(), rt::topics::kOverride.name, rt::QosPreset::Commands, rt::Delivery::Queue, 16, components::override_ok)) &&
        (st = modes_.open(participant(), rt::topics::kMode, rt::Delivery::Latest, 1, components::mode_ok)) &&
        (st = states_.open(participant(), rt::topics::kActuatorState, rt::Delivery::Latest)) &&
        (st = infos_.open(participant(), rt::topics::kMemoryInfo, rt::Delivery::Latest)) &&
        (st = commands_.open(participant(), rt::topics::kCommand, 8)) &&
        (st = helps_.open(participant(), rt::topics::kHelp, 8, [](msg::HelpRequest& h) {
          h.nodes().reserve(msg::MAX_HELP_NODES);
          h.probabilities().reserve(msg::MAX_HELP_NODES);
        })) &&
        (st = plans_.open(participant(), rt::topics::kPlan, 2, [](msg::PlanView& p) {
          p.nodes().reserve(msg::MAX_PATH_NODES);
          p.actions().reserve(msg::MAX_PATH_NODES);
        }))) {
      // loop.release: data decides as soon as a percept, the actuator's
      // "done" (a percept captured after it may already be waiting) or an
      // operator's override arrives.
      percepts_.release_loop(loop());
      states_.release_loop(loop());
      overrides_.release_loop(loop());
      return {};
    }
    return st;
  }

  Status on_activate() override {
    // Decision seqs start at the wall clock in microseconds, so that a
    // restarted planner's commands still count as newer at the actuator.
    decision_seq_ = static_cast<std::uint64_t>(rt::realtime_ns() / 1000);
    cycle_->set_decision_seq(decision_seq_);
    return {};
  }

  CycleResult on_cycle(const rt::CycleInfo& info) override {
    const std::int64_t now = rt::monotonic_ns();
    planner::DecisionCycle& dc = *cycle_;
    // 0. the memory's identity: are our node ids still the memory's?
    planner::MemorySync::Verdict verdict = planner::MemorySync::Verdict::Apply;
    if (infos_.read_latest() == rt::ReadStatus::NewData) {
      const msg::MemoryInfo& i = infos_.latest();
      if (!sync_->info(i.instance(), i.capacity(), i.loaded_version(), i.memory_version(), merges_.front() != nullptr, verdict))
        return CycleResult::Stop;  // on_deactivate says why
      if (verdict == planner::MemorySync::Verdict::Forget) forget(dc);
    }
    // 1. merges, in order
    while (msg::NodeMerge* m = merges_.front()) {
      verdict = sync_->merge(m->instance(), m->merge_seq(), m->memory_version(), now);
      if (verdict == planner::MemorySync::Verdict::Wait) break;  // for its process's memory/info
      if (verdict == planner::MemorySync::Verdict::Forget) forget(dc);
      dc.apply_merge(m->kept(), m->removed(), m->moved());
      merges_.pop();
      merges_applied_.fetch_add(1, std::memory_order_relaxed);
    }
    // 2. mode, goal, a person's answer to "where am I"
    if (modes_.read_latest() == rt::ReadStatus::NewData) {
      planner::Mode m = planner::Mode::Idle;
      components::from_msg(modes_.latest().mode(), m);
      dc.set_mode(m, modes_.latest().learning());
      mode_.store(static_cast<int>(m), std::memory_order_relaxed);
    }
    if (goal_nodes_.read_latest() == rt::ReadStatus::NewData) {
      const msg::GoalNode& g = goal_nodes_.latest();
      if (g.valid()) dc.set_goal(g.node());
      else if (g.unknown_place()) dc.set_unknown_goal();  // nothing in memory looks like it: ask
      else dc.clear_goal();
    }
    if (locates_.read_latest() == rt::ReadStatus::NewData) {
      dc.locate(locates_.latest().node());
      located_.fetch_add(1, std::memory_order_relaxed);
    }
    // 3. the latest percept and actuator state
    planner::CycleInput in;
    in.now_ns = now;
    const rt::ReadStatus ps = percepts_.read_latest();
    if (ps != rt::ReadStatus::NoData) {
      const msg::Percept& p = percepts_.latest();
      percept_.frame_seq = p.frame_seq();
      percept_.frame_stamp_ns = p.frame_stamp_ns();
      percept_.frame_taken_ns = p.frame_taken_ns();
      percept_.published_ns = p.published_ns();
      if (ps == rt::ReadStatus::NewData) percept_.taken_ns = rt::realtime_ns();
      percept_.node = p.node();
      const std::size_t k = std::min<std::size_t>(p.match_nodes().size(), planner::kMaxMatches);
      for (std::size_t i = 0; i < k; ++i) percept_.matches[i] = clustering::Match{p.match_nodes()[i], p.match_distances()[i]};
      if (k == 0) percept_.matches[0] = clustering::Match{p.node(), p.distance()};
      percept_.match_count = static_cast<std::uint32_t>(std::max<std::size_t>(k, 1));
      in.percept = &percept_;
      in.percept_fresh = ps == rt::ReadStatus::NewData;
    }
    if (states_.read_latest() != rt::ReadStatus::NoData) {
      const msg::ActuatorState& s = states_.latest();
      actuator_ = planner::ActuatorInput{s.command_seq(), s.done(), s.done_stamp_ns()};
      in.actuator = &actuator_;
    }
    // The operator's newest intent wins: overrides that queued up behind it
    // (presses faster than decisions, or a burst delivered late when a link
    // comes back) are dropped and counted, never replayed one step each.
    while (overrides_.queued() > 1) {
      overrides_.pop();
      overrides_superseded_.fetch_add(1, std::memory_order_relaxed);
    }
    // And an override that arrives late is dropped: operators stamp each
    // with their wall clock (its seq), and one that took 0.5 s longer than
    // the quickest from the same writer so far (clocks need not agree across
    // hosts: only the difference counts) was held back, by a cut link, say.
    if (msg::Override* o = overrides_.front()) {
      const std::int64_t lag = rt::realtime_ns() - static_cast<std::int64_t>(o->seq());
      std::int64_t& quickest = quickest_lag_of(overrides_.front_origin(), lag);
      if (lag < quickest) quickest = lag;
      if (lag - quickest > kOverrideMaxDelayNs) {
        overrides_.pop();
        overrides_superseded_.fetch_add(1, std::memory_order_relaxed);
      }
    }
    if (msg::Override* o = overrides_.front()) {
      components::from_msg(o->action(), in.override_action);
      in.has_override = true;
    }
    const planner::CycleOutput& out = dc.step(in);
    // The health thread reads these: copies, not the cycle's own fields.
    learned_.store(dc.learned(), std::memory_order_relaxed);
    unconfirmed_.store(dc.unconfirmed(), std::memory_order_relaxed);
    asked_where_.store(dc.ambiguous_asked(), std::memory_order_relaxed);
    // Waiting for the outcome: an override stays queued for the next decision.
    if (!out.decided) return CycleResult::Continue;
    if (in.has_override) overrides_.pop();
    const planner::Decision& d = out.decision;
    decision_seq_ = out.decision_seq;
    // A stop that repeats the last command says nothing new: it goes out
    // only as the actuator's keepalive (well inside its watchdog). Sent on
    // every wake-up, each would bring back an actuator state, which wakes
    // the planner again: a ping-pong at the speed of the DDS hops.
    const bool repeat_stop = d.action == planner::Action::Stop && d.source != planner::Source::Operator && last_was_stop_ &&
                             d.help == planner::HelpReason::None &&
                             !d.goal_reached && now - last_command_ns_ < kKeepaliveNs;
    if (repeat_stop) return CycleResult::Continue;
    last_was_stop_ = d.action == planner::Action::Stop;
    last_command_ns_ = now;
    if (msg::ActionCommand* c = commands_.begin_publish()) {
      c->decision_seq(out.decision_seq);
      c->action(components::to_msg(d.action));
      c->source(components::to_msg(d.source));
      c->frame_seq(out.frame_seq);
      c->frame_stamp_ns(out.frame_stamp_ns);
      c->frame_taken_ns(out.frame_taken_ns);
      c->percept_published_ns(out.percept_published_ns);
      c->percept_taken_ns(out.percept_taken_ns);
      c->decided_ns(rt::realtime_ns());
      c->plan_length(d.plan_length);
      c->goal_reached(d.goal_reached);
      c->node(out.node);
      commands_.commit_publish();
    }
    if (d.help != planner::HelpReason::None) {
      if (msg::HelpRequest* h = helps_.begin_publish()) {
        h->help_seq(++help_seq_);
        h->decision_seq(out.decision_seq);
        h->reason(components::to_msg(d.help));
        h->current_node(out.node);
        h->goal_node(dc.goal());
        h->steps_taken(d.steps_taken);
        h->estimate(d.estimate);
        const std::uint32_t k = std::min<std::uint32_t>(out.candidate_count, msg::MAX_HELP_NODES);
        h->nodes().resize(k);  // within the reserved capacity
        h->probabilities().resize(k);
        for (std::uint32_t i = 0; i < k; ++i) {
          h->nodes()[i] = out.candidates[i].node;
          h->probabilities()[i] = out.candidates[i].probability;
        }
        helps_.commit_publish();
      }
    }
    if (msg::PlanView* v = plans_.begin_publish()) {
      v->decision_seq(out.decision_seq);
      v->current_node(out.node);
      v->goal_node(dc.goal());
      v->has_path(d.has_plan);
      v->probability(static_cast<float>(d.plan_probability));
      const std::uint32_t len = d.plan && d.plan->found ? std::min<std::uint32_t>(d.plan->length, msg::MAX_PATH_NODES - 1) : 0;
      v->nodes().resize(d.plan && d.plan->found ? len + 1 : 0);
      v->actions().resize(len);
      for (std::uint32_t k = 0; k < len; ++k) v->actions()[k] = components::to_msg(d.plan->actions[k]);
      for (std::uint32_t k = 0; d.plan && d.plan->found && k <= len; ++k) v->nodes()[k] = d.plan->nodes[k];
      plans_.commit_publish();
    }
    if (saver_ && save_every_ && info.cycle > 0 && info.cycle % save_every_ == 0) {
      saver_->try_fill([this](planner::MarkovChain& s) { s = cycle_->chain(); });
    }
    return CycleResult::Continue;
  }

  void on_deactivate() override {
    if (sync_->last_reason() == planner::MemorySync::Reason::CapacityDiffers)
      fmt::print(stderr,
                 "engram-planner: memory/info says the memory holds up to {} nodes, but this planner's memory.nodes is {}: "
                 "set memory.nodes alike for the clustering and the planner\n",
                 sync_->info_capacity(), chain_cfg_.nodes);
    // Leave the robot stopped.
    msg::ActionCommand c;
    c.decision_seq(++decision_seq_);
    c.action(msg::ACTION_STOP);
    c.source(msg::SOURCE_STOP);
    commands_.write(c);
  }

  void on_cleanup() override {
    if (saver_) {
      saver_->stop();
      if (auto st = planner::save_chain(chain_file_, cycle_->chain()); !st) {
        fmt::print(stderr, "engram-planner: could not save the chain: {}\n", st.error().message);
      } else {
        fmt::print("engram-planner: saved {} transitions to {}\n", cycle_->chain().transitions(), chain_file_);
      }
    }
    percepts_.close();
    locates_.close();
    goal_nodes_.close();
    merges_.close();
    infos_.close();
    overrides_.close();
    modes_.close();
    states_.close();
    commands_.close();
    helps_.close();
    plans_.close();
  }

  void fill_health(msg::Health& h) override {
    h.learn_steps(learned_.load());
    h.rejected(percepts_.rejected() + locates_.rejected() + goal_nodes_.rejected() + merges_.rejected() + overrides_.rejected() + modes_.rejected());
    // Superseded overrides count as queue drops: dropped by design, for the newest.
    h.queue_drops(merges_.drops() + overrides_.drops() + commands_.drops() + helps_.drops() + overrides_superseded_.load());
    static const char* modes[] = {"idle", "explore", "seek", "teleop"};
    const std::uint64_t forgot = forgotten_.load();
    if (forgot > reported_forgotten_) {
      reported_forgotten_ = forgot;
      fmt::print(stderr, "engram-planner: the memory's node ids changed under the planner ({}); forgot the chain, "
                         "the belief and the goal, learning again\n",
                 forget_reason_.load() == 1 ? fmt::format("merge {} expected, merge {} came", gap_expected_.load(), gap_got_.load())
                                            : std::string("the clustering restarted from another memory"));
    }
    h.status(fmt::format("mode {}, {} learned, {} merges, {} unconfirmed, {} asked where, {} located{}",
                         modes[mode_.load() & 3], learned_.load(), merges_applied_.load(), unconfirmed_.load(),
                         asked_where_.load(), located_.load(), forgot ? fmt::format(", {} memory resyncs", forgot) : ""));
  }

 private:
  planner::ChainConfig chain_cfg_;
  std::unique_ptr<planner::DecisionCycle> cycle_;
  std::unique_ptr<rt::SnapshotSaver<planner::MarkovChain>> saver_;
  std::string chain_file_;
  std::uint64_t decision_seq_ = 0, help_seq_ = 0, save_every_ = 0;
  planner::PerceptInput percept_;
  planner::ActuatorInput actuator_;
  rt::Reader<msg::Percept> percepts_;
  rt::Reader<msg::Locate> locates_;
  rt::Reader<msg::GoalNode> goal_nodes_;
  rt::Reader<msg::NodeMerge> merges_;
  rt::Reader<msg::MemoryInfo> infos_;
  std::unique_ptr<planner::MemorySync> sync_;
  // For the health thread: what the last resync was about.
  std::atomic<std::uint64_t> forgotten_{0}, gap_expected_{0}, gap_got_{0};
  std::atomic<int> forget_reason_{0};
  std::uint64_t reported_forgotten_ = 0;
  void forget(planner::DecisionCycle& dc) noexcept {
    dc.forget_memory();
    gap_expected_.store(sync_->gap_expected(), std::memory_order_relaxed);
    gap_got_.store(sync_->gap_got(), std::memory_order_relaxed);
    forget_reason_.store(sync_->last_reason() == planner::MemorySync::Reason::Gap ? 1 : 2, std::memory_order_relaxed);
    forgotten_.store(sync_->forgotten(), std::memory_order_relaxed);
  }
  static constexpr std::int64_t kKeepaliveNs = 100'000'000;  // a repeated stop, at most this often
  bool last_was_stop_ = false;
  std::int64_t last_command_ns_ = 0;
  rt::Reader<msg::Override> overrides_;
  rt::Reader<msg::ModeRequest> modes_;
  rt::Reader<msg::ActuatorState> states_;
  rt::Writer<msg::ActionCommand> commands_;
  rt::Writer<msg::HelpRequest> helps_;
  rt::Writer<msg::PlanView> plans_;
  std::atomic<std::uint64_t> merges_applied_{0}, located_{0}, learned_{0}, unconfirmed_{0}, asked_where_{0},
      overrides_superseded_{0};
  static constexpr std::int64_t kOverrideMaxDelayNs = 500'000'000;
  // Per override writer: the quickest arrival so far (receive time minus its
  // stamp). Fixed size, least recently used replaced: no allocation.
  struct WriterLag {
    rt::Origin origin;
    std::int64_t quickest = 0;
    std::uint64_t used = 0;
  };
  std::array<WriterLag, 8> override_writers_{};
  std::uint64_t override_clock_ = 0;
  std::int64_t& quickest_lag_of(const rt::Origin& o, std::int64_t lag) noexcept {
    WriterLag* oldest = &override_writers_[0];
    for (WriterLag& w : override_writers_) {
      if (w.used > 0 && w.origin == o) {
        w.used = ++override_clock_;
        return w.quickest;
      }
      if (w.used < oldest->used) oldest = &w;
    }
    *oldest = WriterLag{o, lag, ++override_clock_};
    return oldest->quickest;
  }
  std::atomic<int> mode_{0};
};

}  // namespace

int main(int argc, char** argv) {
  auto schema = rt::Component::base_schema(100'000);
  schema.add_int("memory.nodes", 1024, 1, 4096, "node count of the clustering memory (must match engram-clustering)");
  schema.add_int("planner.actions", 3, 1, 4, "learnable actions: 3 (forward, spin_left, spin_right) or 4 (+ back)");
  schema.add_string("planner.chain_file", "", "chain file to load at start and save to (empty = none)");
  schema.add_double("planner.save_period_s", 30.0, 0.5, 86400.0, "how often the chain is saved");
  schema.add_string("planner.mode", "idle", "mode at start", {"idle", "explore", "seek", "teleop"});
  schema.add_bool("planner.learn", true, "learn transitions (hri/mode can change it)");
  schema.add_int("planner.seed", 1, 0, 2'000'000'000, "seed of the exploration");
  schema.add_double("planner.perception_timeout_s", 2.0, 0.05, 3600.0, "no percept for this long: stop and ask for help");
  schema.add_double("planner.action_timeout_s", 2.0, 0.05, 3600.0, "no outcome for an action for this long: give up on it");
  planner::add_policy_schema(schema);
  planner::add_belief_schema(schema);
  Planner c;
  return rt::run_component(c, schema, argc, argv, "planner: the decision cycle");
}
