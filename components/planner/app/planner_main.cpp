// engram-planner: the decision cycle on a fixed period.
//  1. apply every memory/merge (in order, none lost) to the chain and to the
//     ids the planner holds;
//  2. take mode, goal node and at most one operator override;
//  3. learn the transition of the last action, but only from a percept whose
//     frame was captured after the actuator reported that action done;
//  4. decide (override / help / explore / seek) and publish planner/command,
//     planner/help and planner/plan.
// One action is in flight at a time: the next decision waits for the
// actuator's "done" and a percept captured after it. If percepts stop
// arriving, the robot is commanded to stop and a help request says that
// perception is lost.
#include <fmt/core.h>

#include <filesystem>

#include "engram/components/messages.hpp"
#include "engram/planner/markov_chain.hpp"
#include "engram/runtime/component.hpp"
#include "engram/runtime/snapshot_saver.hpp"
#include "engram/sim/eval_config.hpp"

using namespace engram;
using engram::rt::CycleResult;
using clustering::kNoNode;

namespace {

class Planner final : public rt::Component {
 public:
  Planner() : Component("planner") {}

  Status on_configure(const Config& cfg) override {
    chain_cfg_ = planner::ChainConfig{static_cast<std::uint32_t>(cfg.get_int("memory.nodes")),
                                      static_cast<std::uint32_t>(cfg.get_int("planner.actions")),
                                      static_cast<std::uint32_t>(cfg.get_int("policy.max_successors"))};
    chain_ = std::make_unique<planner::MarkovChain>(chain_cfg_);
    chain_file_ = cfg.get_string("planner.chain_file");
    if (!chain_file_.empty() && std::filesystem::exists(chain_file_)) {
      if (auto st = planner::load_chain(chain_file_, *chain_); !st) {
        return make_error(st.error().message + " (move it away to start with an empty chain)", 1);
      }
      fmt::print("engram-planner: loaded a chain of {} transitions from {}\n", chain_->transitions(), chain_file_);
      std::fflush(stdout);
    }
    if (!chain_file_.empty()) {
      const std::string file = chain_file_;
      saver_ = std::make_unique<rt::SnapshotSaver<planner::MarkovChain>>(
          planner::MarkovChain(chain_cfg_), [file](const planner::MarkovChain& c) { return planner::save_chain(file, c); });
    }
    planner::PolicyConfig pc = sim::policy_config_from(cfg);
    pc.actions = chain_cfg_.actions;
    pc.seed = static_cast<std::uint64_t>(cfg.get_int("planner.seed"));
    policy_ = std::make_unique<planner::Policy>(pc, chain_cfg_);
    const std::string mode = cfg.get_string("planner.mode");
    const planner::Mode start_mode = mode == "explore" ? planner::Mode::Explore : mode == "seek" ? planner::Mode::Seek
        : mode == "teleop" ? planner::Mode::Teleop : planner::Mode::Idle;
    policy_->set_mode(start_mode);
    mode_.store(static_cast<int>(start_mode));
    learning_ = cfg.get_bool("planner.learn");
    const auto period = cfg.get_int("loop.period_us") * 1000;
    perception_timeout_ns_ = static_cast<std::int64_t>(cfg.get_double("planner.perception_timeout_s") * 1e9);
    action_timeout_ns_ = static_cast<std::int64_t>(cfg.get_double("planner.action_timeout_s") * 1e9);
    save_every_ = static_cast<std::uint64_t>(cfg.get_double("planner.save_period_s") * 1e9 / static_cast<double>(period));

    const std::uint32_t n = chain_cfg_.nodes;
    auto goal_ok = [n](const msg::GoalNode& g) { return !g.valid() || g.node() < n; };
    auto merge_ok = [n](const msg::NodeMerge& m) { return m.kept() < n && m.removed() < n && m.kept() != m.removed(); };
    auto override_ok = [](const msg::Override& o) {
      planner::Action a;
      return components::from_msg(o.action(), a);
    };
    auto mode_ok = [](const msg::ModeRequest& r) {
      planner::Mode mm;
      return components::from_msg(r.mode(), mm);
    };
    Status st;
    if ((st = percepts_.open(participant(), "memory/percept", rt::QosPreset::Commands, rt::Delivery::Latest, 1,
                             [n](const msg::Percept& p) { return p.node() < n; })) &&
        (st = goal_nodes_.open(participant(), "memory/goal_node", rt::QosPreset::Latched, rt::Delivery::Latest, 1, goal_ok)) &&
        (st = merges_.open(participant(), "memory/merge", rt::QosPreset::Events, rt::Delivery::Queue, 256, merge_ok)) &&
        (st = overrides_.open(participant(), "hri/override", rt::QosPreset::Commands, rt::Delivery::Queue, 16, override_ok)) &&
        (st = modes_.open(participant(), "hri/mode", rt::QosPreset::Latched, rt::Delivery::Latest, 1, mode_ok)) &&
        (st = states_.open(participant(), "actuator/state", rt::QosPreset::Commands, rt::Delivery::Latest)) &&
        (st = commands_.open(participant(), "planner/command", rt::QosPreset::Commands, 8)) &&
        (st = helps_.open(participant(), "planner/help", rt::QosPreset::Events, 8)) &&
        (st = plans_.open(participant(), "planner/plan", rt::QosPreset::Status, 2, [](msg::PlanView& p) {
          p.nodes().reserve(msg::MAX_PATH_NODES);
          p.actions().reserve(msg::MAX_PATH_NODES);
        }))) {
      return {};
    }
    return st;
  }

  Status on_activate() override {
    last_percept_ns_ = rt::monotonic_ns();
    // Decision seqs start at the wall clock in microseconds, so that a
    // restarted planner's commands still count as newer at the actuator.
    decision_seq_ = static_cast<std::uint64_t>(rt::realtime_ns() / 1000);
    return {};
  }

  CycleResult on_cycle(const rt::CycleInfo& info) override {
    const std::int64_t now = rt::monotonic_ns();
    // 1. merges, in order
    while (msg::NodeMerge* m = merges_.front()) {
      chain_->merge(m->kept(), m->removed(), m->moved());
      follow(prev_node_, *m);
      follow(goal_, *m);
      if (goal_ != kNoNode && policy_->goal() != goal_) policy_->set_goal(goal_);
      merges_.pop();
      merges_applied_.fetch_add(1, std::memory_order_relaxed);
    }
    // 2. mode and goal
    if (modes_.read_latest() == rt::ReadStatus::NewData) {
      planner::Mode m = planner::Mode::Idle;
      components::from_msg(modes_.latest().mode(), m);
      policy_->set_mode(m);
      learning_ = modes_.latest().learning();
      mode_.store(static_cast<int>(m), std::memory_order_relaxed);
    }
    if (goal_nodes_.read_latest() == rt::ReadStatus::NewData) {
      const msg::GoalNode& g = goal_nodes_.latest();
      goal_ = g.valid() ? g.node() : kNoNode;
      if (g.valid()) policy_->set_goal(goal_);
      else policy_->clear_goal();
      unknown_goal_ = g.unknown_place();  // nothing in memory looks like it: ask
    }
    const bool fresh = percepts_.read_latest() == rt::ReadStatus::NewData;
    if (fresh) last_percept_ns_ = now;
    const bool have_percept = percepts_.read_latest() != rt::ReadStatus::NoData;
    const msg::Percept& p = percepts_.latest();
    const bool lost = now - last_percept_ns_ > perception_timeout_ns_;

    // 3. the last action's outcome
    if (in_flight_) {
      states_.read_latest();
      const msg::ActuatorState& s = states_.latest();
      const bool done = s.command_seq() == in_flight_seq_ && s.done();
      if (done && have_percept && p.frame_stamp_ns() > s.done_stamp_ns()) {
        // The frame was captured after the action finished: a true outcome.
        if (learning_ && prev_node_ != kNoNode && in_flight_action_ != planner::Action::Stop) {
          chain_->record(prev_node_, static_cast<std::uint32_t>(planner::index_of(in_flight_action_)), p.node());
          learned_.fetch_add(1, std::memory_order_relaxed);
        }
        in_flight_ = false;
      } else if (now - in_flight_since_ > action_timeout_ns_) {
        in_flight_ = false;  // no outcome in time: do not learn it
        unconfirmed_.fetch_add(1, std::memory_order_relaxed);
      } else if (!lost) {
        return CycleResult::Continue;  // wait for the outcome
      }
    }

    // 4. decide
    planner::PolicyInput in;
    in.node = have_percept && !lost ? p.node() : kNoNode;
    in.perception_lost = lost;
    if (msg::Override* o = overrides_.front()) {
      components::from_msg(o->action(), in.override_action);
      in.has_override = true;
      overrides_.pop();
    }
    planner::Decision d = policy_->decide(*chain_, in);
    if (unknown_goal_ && !in.has_override) {
      d = planner::Decision{};
      d.help = planner::HelpReason::NoPath;  // no place in memory to go to
      unknown_goal_ = false;
    }
    const std::uint64_t seq = ++decision_seq_;
    if (msg::ActionCommand* c = commands_.begin_publish()) {
      c->decision_seq(seq);
      c->action(components::to_msg(d.action));
      c->source(components::to_msg(d.source));
      c->frame_seq(have_percept ? p.frame_seq() : 0);
      c->frame_stamp_ns(have_percept ? p.frame_stamp_ns() : 0);
      c->decided_ns(rt::realtime_ns());
      c->plan_length(d.plan_length);
      c->goal_reached(d.goal_reached);
      c->node(in.node);
      commands_.commit_publish();
    }
    if (d.action != planner::Action::Stop) {
      in_flight_ = true;
      in_flight_seq_ = seq;
      in_flight_action_ = d.action;
      in_flight_since_ = now;
      prev_node_ = in.node;
    } else {
      prev_node_ = kNoNode;  // a stop teaches nothing
    }
    if (d.help != planner::HelpReason::None) {
      if (msg::HelpRequest* h = helps_.begin_publish()) {
        h->help_seq(++help_seq_);
        h->decision_seq(seq);
        h->reason(components::to_msg(d.help));
        h->current_node(in.node);
        h->goal_node(policy_->goal());
        h->steps_taken(d.steps_taken);
        h->estimate(d.estimate);
        helps_.commit_publish();
      }
    }
    if (msg::PlanView* v = plans_.begin_publish()) {
      v->decision_seq(seq);
      v->current_node(in.node);
      v->goal_node(policy_->goal());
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
      saver_->try_fill([this](planner::MarkovChain& s) { s = *chain_; });
    }
    return CycleResult::Continue;
  }

  void on_deactivate() override {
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
      if (auto st = planner::save_chain(chain_file_, *chain_); !st) {
        fmt::print(stderr, "engram-planner: could not save the chain: {}\n", st.error().message);
      } else {
        fmt::print("engram-planner: saved {} transitions to {}\n", chain_->transitions(), chain_file_);
      }
    }
    percepts_.close();
    goal_nodes_.close();
    merges_.close();
    overrides_.close();
    modes_.close();
    states_.close();
    commands_.close();
    helps_.close();
    plans_.close();
  }

  void fill_health(msg::Health& h) override {
    h.learn_steps(learned_.load());
    h.rejected(percepts_.rejected() + goal_nodes_.rejected() + merges_.rejected() + overrides_.rejected() + modes_.rejected());
    h.queue_drops(merges_.drops() + overrides_.drops() + commands_.drops() + helps_.drops());
    static const char* modes[] = {"idle", "explore", "seek", "teleop"};
    h.status(fmt::format("mode {}, {} transitions learned, {} merges applied, {} unconfirmed",
                         modes[mode_.load() & 3], learned_.load(), merges_applied_.load(), unconfirmed_.load()));
  }

 private:
  static void follow(std::uint32_t& id, const msg::NodeMerge& m) noexcept {
    if (id == m.removed()) id = m.kept();
    else if (id == m.moved() && m.moved() != m.removed()) id = m.removed();
  }

  planner::ChainConfig chain_cfg_;
  std::unique_ptr<planner::MarkovChain> chain_;
  std::unique_ptr<planner::Policy> policy_;
  std::unique_ptr<rt::SnapshotSaver<planner::MarkovChain>> saver_;
  std::string chain_file_;
  bool learning_ = true;
  bool in_flight_ = false;
  bool unknown_goal_ = false;
  std::uint64_t in_flight_seq_ = 0, decision_seq_ = 0, help_seq_ = 0, save_every_ = 0;
  planner::Action in_flight_action_ = planner::Action::Stop;
  std::int64_t in_flight_since_ = 0, last_percept_ns_ = 0, perception_timeout_ns_ = 0, action_timeout_ns_ = 0;
  std::uint32_t prev_node_ = kNoNode, goal_ = kNoNode;
  rt::Reader<msg::Percept> percepts_;
  rt::Reader<msg::GoalNode> goal_nodes_;
  rt::Reader<msg::NodeMerge> merges_;
  rt::Reader<msg::Override> overrides_;
  rt::Reader<msg::ModeRequest> modes_;
  rt::Reader<msg::ActuatorState> states_;
  rt::Writer<msg::ActionCommand> commands_;
  rt::Writer<msg::HelpRequest> helps_;
  rt::Writer<msg::PlanView> plans_;
  std::atomic<std::uint64_t> learned_{0}, merges_applied_{0}, unconfirmed_{0};
  std::atomic<int> mode_{0};
};

}  // namespace

int main(int argc, char** argv) {
  auto schema = rt::Component::base_schema(100'000);
  schema.add_int("memory.nodes", 512, 1, 4096, "node count of the clustering memory (must match engram-clustering)");
  schema.add_int("planner.actions", 3, 1, 4, "learnable actions: 3 (forward, spin_left, spin_right) or 4 (+ back)");
  schema.add_string("planner.chain_file", "", "chain file to load at start and save to (empty = none)");
  schema.add_double("planner.save_period_s", 30.0, 0.5, 86400.0, "how often the chain is saved");
  schema.add_string("planner.mode", "idle", "mode at start", {"idle", "explore", "seek", "teleop"});
  schema.add_bool("planner.learn", true, "learn transitions (hri/mode can change it)");
  schema.add_int("planner.seed", 1, 0, 2'000'000'000, "seed of the exploration");
  schema.add_double("planner.perception_timeout_s", 2.0, 0.05, 3600.0, "no percept for this long: stop and ask for help");
  schema.add_double("planner.action_timeout_s", 2.0, 0.05, 3600.0, "no outcome for an action for this long: give up on it");
  sim::add_policy_schema(schema);
  Planner c;
  return rt::run_component(c, schema, argc, argv, "planner: the decision cycle");
}
