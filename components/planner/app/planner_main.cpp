// engram-planner: planner::DecisionCycle (the same class engram-eval scores)
// on a fixed period, wired to DDS. Each cycle it
//  1. follows the memory: every memory/merge in order, none lost, and the
//     chain forgotten when the memory's node ids changed under it;
//  2. takes mode, goal node, a locate answer and at most one override;
//  3. steps the decision cycle with the latest percept and actuator state
//     (it learns only from a percept captured after the action was done,
//     keeps the belief, asks for help) and publishes planner/command,
//     planner/help and planner/plan when it decided.
// If percepts stop arriving, the robot is commanded to stop and a help
// request says that perception is lost.
#include <fmt/core.h>

#include "engram/runtime/component.hpp"
#include "engram/runtime/file_transfer.hpp"
#include "engram/runtime/topics.hpp"
#include "planner_msgs.hpp"

using namespace engram;
using engram::rt::CycleResult;

namespace {

class Planner final : public rt::Component {
 public:
  Planner() : Component("planner") {}

  Status on_configure(const Config& cfg) override {
    const planner::DecisionCycleConfig dc = planner::decision_config_from(cfg);
    cycle_ = std::make_unique<planner::DecisionCycle>(dc);
    const std::uint32_t n = dc.chain.nodes;
    memory_ = std::make_unique<planner::MemoryIn>(n, dc.chain);
    const std::string& chain = cfg.get_string("planner.chain_file");
    // A chain (or map) the operator sent (engram-console map copy) replaces the file.
    if (!chain.empty())
      if (auto st = rt::FileExchange::adopt(chain, "engram-planner"); !st) return st;
    if (auto st = chain_file_.start(chain, *cycle_, memory_->sync()); !st) return st;
    planner::Mode mode = planner::start_mode_from(cfg);
    bool learning = dc.learning;
    if (mode_file_.load(cfg.get_string("planner.chain_file"), mode, learning)) {
      static const char* names[] = {"idle", "explore", "seek", "teleop"};
      fmt::print("engram-planner: back in mode {} (learning {}), the operator's last\n", names[static_cast<int>(mode) & 3], learning ? "on" : "off");
      std::fflush(stdout);
    }
    mode_file_.set_path(cfg.get_string("planner.chain_file"));
    cycle_->set_mode(mode, learning);
    requests_.note(*cycle_);
    save_every_ = static_cast<std::uint64_t>(cfg.get_double("planner.save_period_s") * 1e6 / static_cast<double>(cfg.get_int("loop.period_us")));
    using rt::Delivery;
    namespace t = rt::topics;
    Status st;
    if ((st = percepts_.reader.open(participant(), t::kPercept, Delivery::Latest, 1, [n](const msg::Percept& p) { return components::percept_ok(p, n); }, [](msg::Percept& p) { components::reserve(p); })) &&
        (st = requests_.locates.open(participant(), t::kLocate, Delivery::Latest, 1, [n](const msg::Locate& l) { return components::locate_ok(l, n); })) &&
        (st = requests_.goals.open(participant(), t::kGoalNode, Delivery::Latest, 1, [n](const msg::GoalNode& g) { return components::goal_node_ok(g, n); },
                                     [](msg::GoalNode& g) { components::reserve(g); })) &&
        (st = memory_->merges.open(participant(), t::kMerge, Delivery::Queue, rt::kJournalDepth, [n](const msg::NodeMerge& m) { return components::merge_ok(m, n); })) &&
        (st = memory_->infos.open(participant(), t::kMemoryInfo, Delivery::Latest)) &&
        (st = overrides_.reader.open(participant(), t::kOverride.name, rt::QosPreset::Commands, Delivery::Queue, 16, components::override_ok)) &&
        (st = requests_.modes.open(participant(), t::kMode, Delivery::Latest, 1, components::mode_ok)) &&
        (st = states_.open(participant(), t::kActuatorState, Delivery::Latest, 16, components::actuator_state_ok)) &&
        (st = out_.commands.open(participant(), t::kCommand, 8)) && (st = out_.helps.open(participant(), t::kHelp, 8, [](msg::HelpRequest& h) { components::reserve(h); })) &&
        (st = out_.plans.open(participant(), t::kPlan, 2, [](msg::PlanView& v) { components::reserve(v); }))) {
      // loop.release: data decides as soon as a percept, the actuator's "done"
      // (a percept captured after it may already be waiting) or an override arrives.
      percepts_.reader.release_loop(loop()), states_.release_loop(loop()), overrides_.reader.release_loop(loop());
      memory_->merges.release_loop(loop());  // a percept may be waiting for this merge
      if (!chain.empty()) return files_.start(participant(), t::kPlannerFile, t::kPlannerFileStatus, "chain", chain, "engram-planner");
      return {};
    }
    return st;
  }

  Status on_activate() override {
    // Decision seqs start at the wall clock in microseconds, so that a
    // restarted planner's commands still count as newer at the actuator.
    cycle_->set_decision_seq(decision_seq_ = static_cast<std::uint64_t>(rt::realtime_ns() / 1000));
    return {};
  }

  CycleResult on_cycle(const rt::CycleInfo& info) override {
    if (files_.arrived()) return CycleResult::Stop;  // to start again with the chain that came (it said so)
    const std::int64_t now = rt::monotonic_ns();
    planner::DecisionCycle& dc = *cycle_;
    bool resynced = false;
    if (!memory_->follow(dc, now, resynced)) return CycleResult::Stop;  // on_deactivate says why
    // The goal went with the old ids; one the restarted clustering answered already stands again.
    if (resynced) requests_.resynced(dc, memory_->sync().followed().instance);
    if (requests_.apply(dc)) consolidations_.exploring_ended(dc);  // (off unless consolidation.history > 0)
    planner::CycleInput in;
    in.now_ns = now;
    if (const rt::ReadStatus ps = percepts_.read(memory_->sync(), now, percept_); ps != rt::ReadStatus::NoData) {
      in.percept = &percept_;
      in.percept_fresh = ps == rt::ReadStatus::NewData;
      if (in.percept_fresh) memory_->saw(percepts_.reader.latest().memory_instance(), percepts_.reader.latest().memory_version());
    }
    if (const rt::ReadStatus as = states_.read_latest(); as != rt::ReadStatus::NoData) {
      const msg::ActuatorState& s = states_.latest();
      actuator_ = planner::ActuatorInput{s.command_seq(), s.done(), s.done_stamp_ns()};
      actuator_.moving = as == rt::ReadStatus::NewData && !s.done() && !s.watchdog_stop();
      actuator_.has_odometry = s.has_odometry();
      actuator_.odometry = map::Odometry{s.odom_forward_m(), s.odom_turn_rad()};
      in.actuator = &actuator_;
    }
    in.has_override = overrides_.next(rt::realtime_ns(), in.override_action);
    const planner::CycleOutput& out = dc.step(in);
    learned_.store(dc.learned(), std::memory_order_relaxed);  // for the health thread
    localising_.store(dc.localising(), std::memory_order_relaxed);
    searching_.store(dc.searching(), std::memory_order_relaxed);
    unconfirmed_.store(dc.unconfirmed(), std::memory_order_relaxed);
    asked_where_.store(dc.ambiguous_asked(), std::memory_order_relaxed);
    if (save_every_ && info.cycle > 0 && info.cycle % save_every_ == 0) chain_file_.offer(dc, memory_->sync());
    if (!out.decided) return CycleResult::Continue;  // waiting for the outcome: an override stays queued
    if (in.has_override) overrides_.taken();
    decision_seq_ = out.decision_seq;
    out_.publish(out, dc.goal(), requests_.goal_seq(), now);
    return CycleResult::Continue;
  }

  void on_deactivate() override {
    if (memory_->sync().last_reason() == planner::MemorySync::Reason::CapacityDiffers)
      fmt::print(stderr, "engram-planner: memory/info says the memory holds up to {} nodes, but this planner's memory.nodes is {}: "
                         "set memory.nodes alike for the clustering and the planner\n",
                 memory_->sync().info_capacity(), cycle_->chain().config().nodes);
    out_.stop(++decision_seq_);  // leave the robot stopped
  }

  void on_cleanup() override {
    files_.stop();
    chain_file_.stop_and_save(*cycle_, memory_->sync());
    percepts_.reader.close(), requests_.close(), memory_->close(), overrides_.reader.close(), states_.close(), out_.close();
  }

  void fill_health(msg::Health& h) override {
    h.learn_steps(learned_.load());
    h.rejected(percepts_.reader.rejected() + requests_.rejected() + memory_->merges.rejected() + overrides_.reader.rejected());
    // Superseded overrides count as queue drops: dropped by design, for the newest.
    h.queue_drops(memory_->merges.drops() + overrides_.reader.drops() + out_.drops() + overrides_.superseded());
    memory_->report();
    mode_file_.save_if_changed(requests_.mode(), requests_.learning());
    static const char* modes[] = {"idle", "explore", "seek", "teleop"};
    const std::uint64_t forgot = memory_->forgotten();
    // Health's status holds 96 characters: what tells a broken link comes first.
    h.status(fmt::format("mode {}{}, {} learned, {} unconfirmed, {} command readers, {} merges, {} percepts waited for merges ({} in vain), "
                         "{} asked where, {} located{}{}{}",
                         modes[static_cast<int>(requests_.mode()) & 3],
                         localising_.load() ? " (localising)" : searching_.load() ? " (searching)" : "", learned_.load(), unconfirmed_.load(), out_.commands.matched(),
                         memory_->applied(), percepts_.waited(), percepts_.timed_out(), asked_where_.load(), requests_.located(),
                         forgot ? fmt::format(", {} memory resyncs", forgot) : "",
                         memory_->rolled_back() ? fmt::format(", {} rollbacks", memory_->rolled_back()) : "", consolidations_.status()));
  }

 private:
  std::unique_ptr<planner::DecisionCycle> cycle_;
  std::unique_ptr<planner::MemoryIn> memory_;
  planner::ChainFile chain_file_;
  rt::FileExchange files_;  // planner.chain_file to and from the operator (map copy)
  planner::ModeFile mode_file_;
  planner::OverridesIn overrides_;
  std::uint64_t decision_seq_ = 0, save_every_ = 0;
  planner::PerceptInput percept_;
  planner::ActuatorInput actuator_;
  planner::PerceptIn percepts_;
  rt::Reader<msg::ActuatorState> states_;
  planner::RequestsIn requests_;
  planner::DecisionsOut out_;
  planner::Consolidations consolidations_;
  std::atomic<std::uint64_t> learned_{0}, unconfirmed_{0}, asked_where_{0};
  std::atomic<bool> localising_{false};  // finding where it is before a goal (DecisionCycle::begin_localising)
  std::atomic<bool> searching_{false};   // looking for a goal picture no place looks like
};

}  // namespace

int main(int argc, char** argv) {
  auto schema = rt::Component::base_schema(100'000);
  planner::add_planner_schema(schema);
  Planner c;
  return rt::run_component(c, schema, argc, argv, "planner: the decision cycle");
}
