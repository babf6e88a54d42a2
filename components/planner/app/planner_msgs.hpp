#pragma once
// engram-planner's glue between the topic types and the decision cycle.
// Real-time safe unless marked: every sequence written here was reserved
// ahead, so filling it does not allocate.
#include <fmt/core.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <memory>
#include <string>

#include "engram/clustering/memory.hpp"
#include "engram/planner/wire.hpp"
#include "engram/planner/chain_rollback.hpp"
#include "engram/planner/decision_cycle.hpp"
#include "engram/planner/memory_sync.hpp"
#include "engram/planner/override_gate.hpp"
#include "engram/planner/planner_config.hpp"
#include "engram/planner/percept_hold.hpp"
#include "engram/planner/planner_files.hpp"
#include "engram/runtime/dds.hpp"
#include "engram/runtime/persist.hpp"
#include "engram/runtime/snapshot_saver.hpp"

namespace engram::planner {

/// memory/percept into the decision cycle's input; `fresh`: it just came.
inline void from_msg(const msg::Percept& p, bool fresh, std::int64_t wall_ns, PerceptInput& out) noexcept {
  out.frame_seq = p.frame_seq();
  out.frame_stamp_ns = p.frame_stamp_ns();
  out.frame_taken_ns = p.frame_taken_ns();
  out.published_ns = p.published_ns();
  if (fresh) out.taken_ns = wall_ns;
  out.node = p.node();
  const std::size_t k = std::min<std::size_t>(p.match_nodes().size(), kMaxMatches);
  for (std::size_t i = 0; i < k; ++i) out.matches[i] = clustering::Match{p.match_nodes()[i], p.match_distances()[i]};
  if (k == 0) out.matches[0] = clustering::Match{p.node(), p.distance()};
  out.match_count = static_cast<std::uint32_t>(std::max<std::size_t>(k, 1));
}

inline void to_msg(const CycleOutput& out, std::uint64_t goal_seq, std::int64_t wall_ns, msg::ActionCommand& c) noexcept {
  const Decision& d = out.decision;
  c.decision_seq(out.decision_seq);
  c.action(components::to_msg(d.action));
  c.source(components::to_msg(d.source));
  c.frame_seq(out.frame_seq);
  c.frame_stamp_ns(out.frame_stamp_ns);
  c.frame_taken_ns(out.frame_taken_ns);
  c.percept_published_ns(out.percept_published_ns);
  c.percept_taken_ns(out.percept_taken_ns);
  c.decided_ns(wall_ns);
  c.plan_length(d.plan_length);
  c.goal_reached(d.goal_reached);
  c.node(out.node);
  c.goal_seq(goal_seq);
}

inline void to_msg(const CycleOutput& out, std::uint32_t goal, std::uint64_t help_seq, msg::HelpRequest& h) noexcept {
  const Decision& d = out.decision;
  h.help_seq(help_seq);
  h.decision_seq(out.decision_seq);
  h.reason(components::to_msg(d.help));
  h.current_node(out.node);
  h.goal_node(goal);
  h.steps_taken(d.steps_taken);
  h.estimate(d.estimate);
  const std::uint32_t k = std::min<std::uint32_t>(out.candidate_count, msg::MAX_HELP_NODES);
  h.nodes().resize(k);
  h.probabilities().resize(k);
  for (std::uint32_t i = 0; i < k; ++i) {
    h.nodes()[i] = out.candidates[i].node;
    h.probabilities()[i] = out.candidates[i].probability;
  }
  const std::uint32_t beside = d.help == HelpReason::AmbiguousGoal ? k : 0;
  h.left_nodes().resize(beside);
  h.right_nodes().resize(beside);
  for (std::uint32_t i = 0; i < beside; ++i) {
    h.left_nodes()[i] = out.candidate_left[i];
    h.right_nodes()[i] = out.candidate_right[i];
  }
}

inline void to_msg(const CycleOutput& out, std::uint32_t goal, msg::PlanView& v) noexcept {
  const Decision& d = out.decision;
  v.decision_seq(out.decision_seq);
  v.current_node(out.node);
  v.goal_node(goal);
  v.has_path(d.has_plan);
  v.probability(static_cast<float>(d.plan_probability));
  const bool found = d.plan && d.plan->found;
  const std::uint32_t len = found ? std::min<std::uint32_t>(d.plan->length, msg::MAX_PATH_NODES - 1) : 0;
  v.nodes().resize(found ? len + 1 : 0);
  v.actions().resize(len);
  for (std::uint32_t k = 0; k < len; ++k) v.actions()[k] = components::to_msg(d.plan->actions[k]);
  for (std::uint32_t k = 0; found && k <= len; ++k) v.nodes()[k] = d.plan->nodes[k];
}

/// memory/percept, held back while it is ahead of the merges applied (PerceptHold).
class PerceptIn {
 public:
  rt::Reader<msg::Percept> reader;
  /// Real-time safe. NewData once a percept may be used (it is then in
  /// `out`), OldData while `out` holds an earlier one, NoData before any.
  rt::ReadStatus read(const MemorySync& sync, std::int64_t now_ns, PerceptInput& out) noexcept {
    if (reader.read_latest() == rt::ReadStatus::NewData) hold_.arrived(now_ns);
    if (hold_.held()) {
      const msg::Percept& p = reader.latest();
      if (hold_.release(sync.caught_up(p.memory_instance(), p.merge_seq()), now_ns)) {
        from_msg(p, true, rt::realtime_ns(), out);
        have_ = true;
        return rt::ReadStatus::NewData;
      }
    }
    return have_ ? rt::ReadStatus::OldData : rt::ReadStatus::NoData;
  }
  std::uint64_t waited() const noexcept { return hold_.waited(); }
  std::uint64_t timed_out() const noexcept { return hold_.timed_out(); }

 private:
  PerceptHold hold_;
  bool have_ = false;
};

/// memory/info and memory/merge: merges applied in order, none lost, and
/// the chain forgotten when the memory's node ids are no longer the ones it
/// follows (MemorySync).
class MemoryIn {
 public:
  rt::Reader<msg::NodeMerge> merges;
  rt::Reader<msg::MemoryInfo> infos;
  MemoryIn(std::uint32_t capacity, const ChainConfig& chain) : sync_(capacity), rollback_(chain) {}
  MemorySync& sync() noexcept { return sync_; }
  /// Real-time safe (a rollback is bounded: ChainRollback). False when the
  /// memory cannot be followed at all (its capacity differs). `resynced`:
  /// the ids changed (the chain went back or was forgotten) in this call.
  bool follow(DecisionCycle& dc, std::int64_t now_ns, bool& resynced) noexcept {
    resynced = false;
    resync(sync_.tick(now_ns), dc, resynced);
    if (infos.read_latest() == rt::ReadStatus::NewData) {
      const msg::MemoryInfo& i = infos.latest();
      MemorySync::Verdict v = MemorySync::Verdict::Apply;
      if (!sync_.info(i.instance(), i.capacity(), i.loaded_version(), i.memory_version(), i.merge_seq(), i.node_count(),
                      merges.front() != nullptr, v))
        return false;
      resync(v, dc, resynced);
    }
    while (msg::NodeMerge* m = merges.front()) {
      const MemorySync::Verdict v = sync_.merge(m->instance(), m->merge_seq(), m->memory_version(), now_ns);
      if (v == MemorySync::Verdict::Wait) break;  // for its process's memory/info
      if (v == MemorySync::Verdict::Skip) {  // replayed by the journal, applied before the restart
        merges.pop();
        skipped_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      resync(v, dc, resynced);
      dc.apply_merge(m->kept(), m->removed(), m->moved());
      rollback_.merged(m->memory_version(), m->kept(), m->removed(), m->moved());
      merges.pop();
      applied_.fetch_add(1, std::memory_order_relaxed);
    }
    // The chain as it is when a newer memory file is on disk: where a crash
    // of the clustering would take it back to. (Once the merges queued
    // before it are applied; the info of a process not followed yet waits.)
    if (const msg::MemoryInfo& i = infos.latest(); i.instance() != 0 && !merges.front() && i.instance() == sync_.followed().instance)
      rollback_.saved(i.saved_version(), dc.chain());
    // For the health thread: copies, not the sync's own fields.
    forgotten_.store(sync_.forgotten(), std::memory_order_relaxed);
    reason_.store(static_cast<int>(sync_.last_reason()), std::memory_order_relaxed);
    expected_.store(sync_.gap_expected(), std::memory_order_relaxed);
    got_.store(sync_.gap_got(), std::memory_order_relaxed);
    return true;
  }
  /// Real-time safe. The cycle takes a percept of process `instance` at memory version `version`.
  void saw(std::uint64_t instance, std::uint64_t version) noexcept {
    if (instance != 0 && instance == sync_.followed().instance) rollback_.seen(version);
  }
  std::uint64_t rolled_back() const noexcept { return rolled_back_.load(std::memory_order_relaxed); }
  std::uint64_t applied() const noexcept { return applied_.load(std::memory_order_relaxed); }
  std::uint64_t skipped() const noexcept { return skipped_.load(std::memory_order_relaxed); }
  std::uint64_t forgotten() const noexcept { return forgotten_.load(std::memory_order_relaxed); }
  /// Not real-time safe (health thread). Says why, once per resync.
  void report() {
    if (const std::uint64_t r = rolled_back(); r > reported_rollbacks_) {
      reported_rollbacks_ = r;
      fmt::print(stderr, "engram-planner: the clustering restarted from its memory file (version {}); the chain went back "
                         "to what it was then ({} transitions, {} merges replayed, {} newer ones undone), the belief was "
                         "dropped{}\n", rollback_to_.load(), rollback_transitions_.load(), rollback_replayed_.load(),
                 rollback_dropped_.load(), goal_words(rollback_goal_.load()));
    }
    const std::uint64_t f = forgotten();
    if (f <= reported_) return;
    reported_ = f;
    const auto r = static_cast<MemorySync::Reason>(reason_.load(std::memory_order_relaxed));
    const std::string why = MemorySync::explain(r, expected_.load(), got_.load());
    fmt::print(stderr, "engram-planner: the memory's node ids changed under the planner ({}); forgot the chain, "
                       "the belief and the goal, learning again\n", why);
  }
  /// Not real-time safe.
  void close() { merges.close(), infos.close(); }

 private:
  // A verdict that changes the ids: the chain goes back (Rollback, when
  // ChainRollback covers the file the clustering loaded) or is forgotten.
  void resync(MemorySync::Verdict v, DecisionCycle& dc, bool& resynced) noexcept {
    if (v == MemorySync::Verdict::Rollback) {
      const std::uint32_t had = dc.goal();
      std::uint32_t goal = had;
      if (!dc.uses_map() && rollback_.restore(sync_.rollback_to(), sync_.rollback_from(), dc.chain(), &goal)) {
        dc.rolled_back();
        // The goal as the restarted memory numbers it (the console's node
        // goal is not sent again; an image goal is answered again anyway).
        if (goal != clustering::kNoNode) dc.set_goal(goal);
        rollback_goal_.store(had == clustering::kNoNode ? kNoGoal : goal, std::memory_order_relaxed);
        rollback_to_.store(sync_.rollback_to(), std::memory_order_relaxed);
        rollback_transitions_.store(dc.chain().transitions(), std::memory_order_relaxed);
        rollback_replayed_.store(rollback_.replayed(), std::memory_order_relaxed);
        rollback_dropped_.store(rollback_.dropped(), std::memory_order_relaxed);
        rolled_back_.fetch_add(1, std::memory_order_relaxed);
        resynced = true;
        return;
      }
      sync_.rollback_failed();
      v = MemorySync::Verdict::Forget;
    }
    if (v != MemorySync::Verdict::Forget) return;
    dc.forget_memory();
    rollback_.clear();
    resynced = true;
  }

  static constexpr std::uint32_t kNoGoal = clustering::kNoNode - 1;  // none was set
  static std::string goal_words(std::uint32_t g) {
    if (g == kNoGoal) return "";
    if (g == clustering::kNoNode) return ", and the goal, whose node the memory did not have then";
    return fmt::format(", the goal is node {} as that memory numbers it", g);
  }

  MemorySync sync_;
  ChainRollback rollback_;
  std::atomic<std::uint32_t> rollback_goal_{kNoGoal};
  std::atomic<std::uint64_t> applied_{0}, skipped_{0}, forgotten_{0}, expected_{0}, got_{0};
  std::atomic<std::uint64_t> rolled_back_{0}, rollback_to_{0}, rollback_transitions_{0}, rollback_replayed_{0}, rollback_dropped_{0};
  std::uint64_t reported_rollbacks_ = 0;
  std::atomic<int> reason_{0};
  std::uint64_t reported_ = 0;
};

/// hri/override: the operator's newest intent wins. Overrides that queued
/// behind it (presses faster than decisions, or a burst delivered late when
/// a link comes back) are dropped and counted, never replayed one step
/// each; one that came late (OverrideGate) is dropped too.
class OverridesIn {
 public:
  rt::Reader<msg::Override> reader;
  /// Real-time safe. The override to obey in this decision, if any (it stays queued until taken()).
  bool next(std::int64_t wall_ns, Action& out) noexcept {
    while (reader.queued() > 1) drop();
    if (msg::Override* o = reader.front(); o && !gate_.on_time(reader.front_origin().handle, static_cast<std::int64_t>(o->seq()), wall_ns)) drop();
    msg::Override* o = reader.front();
    return o && components::from_msg(o->action(), out);
  }
  /// Real-time safe. The decision took the override next() gave.
  void taken() noexcept { reader.pop(); }
  std::uint64_t superseded() const noexcept { return superseded_.load(std::memory_order_relaxed); }

 private:
  void drop() noexcept {
    reader.pop();
    superseded_.fetch_add(1, std::memory_order_relaxed);
  }
  OverrideGate gate_;
  std::atomic<std::uint64_t> superseded_{0};
};

/// The chain re-learned from the kept history when exploring ends
/// (consolidation.history > 0; see planner/consolidation.hpp).
class Consolidations {
 public:
  /// NOT real-time safe when the history holds steps: the calling cycle is
  /// late by the consolidation's time (about 10 ms per 1000 steps kept).
  /// Does nothing with consolidation off (an empty history).
  void exploring_ended(DecisionCycle& dc) {
    if (dc.history().size() == 0) return;
    const ConsolidationStats cs = dc.consolidate();
    done_.fetch_add(1, std::memory_order_relaxed);
    last_us_.store(static_cast<std::uint64_t>(cs.seconds * 1e6), std::memory_order_relaxed);
  }
  /// For the health status (any thread): "" until the first consolidation.
  std::string status() const {
    const std::uint64_t n = done_.load(std::memory_order_relaxed);
    return n ? fmt::format(", consolidated {}x (last {:.1f} ms)", n, static_cast<double>(last_us_.load(std::memory_order_relaxed)) / 1000.0) : "";
  }

 private:
  std::atomic<std::uint64_t> done_{0}, last_us_{0};
};

/// hri/mode, memory/goal_node and hri/locate: what people ask of the planner.
class RequestsIn {
 public:
  rt::Reader<msg::ModeRequest> modes;
  rt::Reader<msg::GoalNode> goals;
  rt::Reader<msg::Locate> locates;
  /// Real-time safe. True when this call ended exploring (the mode left Explore).
  bool apply(DecisionCycle& dc) noexcept {
    bool explored = false;
    if (modes.read_latest() == rt::ReadStatus::NewData) {
      Mode m = Mode::Idle;
      components::from_msg(modes.latest().mode(), m);
      explored = dc.mode() == Mode::Explore && m != Mode::Explore;
      dc.set_mode(m, modes.latest().learning());
    }
    if (goals.read_latest() == rt::ReadStatus::NewData) take_goal(dc);
    if (locates.read_latest() == rt::ReadStatus::NewData) {
      dc.locate(locates.latest().node());
      located_.fetch_add(1, std::memory_order_relaxed);
    }
    mode_.store(static_cast<int>(dc.mode()), std::memory_order_relaxed);
    learning_.store(dc.learning(), std::memory_order_relaxed);
    return explored;
  }
  /// Real-time safe. The memory's ids changed (MemoryIn::follow's
  /// `resynced`) and the goal went with them: the last memory/goal_node
  /// stands again when the clustering process now followed answered it (it
  /// names that memory's nodes); an older one waits for the new answer.
  void resynced(DecisionCycle& dc, std::uint64_t instance) noexcept {
    if (instance != 0 && goals.latest().memory_instance() == instance) take_goal(dc);
  }
  bool learning() const noexcept { return learning_.load(std::memory_order_relaxed); }
  /// Real-time safe. The mode as it is now (at start, before any request).
  void note(const DecisionCycle& dc) noexcept {
    mode_.store(static_cast<int>(dc.mode()), std::memory_order_relaxed);
    learning_.store(dc.learning(), std::memory_order_relaxed);
  }
  std::uint64_t located() const noexcept { return located_.load(std::memory_order_relaxed); }
  /// Real-time safe (the cycle's thread only). The goal_seq of the last
  /// memory/goal_node applied: which goal the cycle's decisions serve, so
  /// that a goal reached is never taken for the next one's (0 before any).
  std::uint64_t goal_seq() const noexcept { return goal_seq_; }
  Mode mode() const noexcept { return static_cast<Mode>(mode_.load(std::memory_order_relaxed)); }
  std::uint64_t rejected() const noexcept { return modes.rejected() + goals.rejected() + locates.rejected(); }
  void close() { modes.close(), goals.close(), locates.close(); }

 private:
  std::atomic<std::uint64_t> located_{0};
  std::atomic<int> mode_{0};
  std::atomic<bool> learning_{true};
  void take_goal(DecisionCycle& dc) noexcept {
    const msg::GoalNode& g = goals.latest();
    // The memory's second answer to a picture no place looked like: the
    // view found the place while the robot searched for it.
    const bool found = g.valid() && g.goal_seq() == goal_seq_ && dc.searching();
    goal_seq_ = g.goal_seq();
    if (found) {
      dc.found_goal(g.node());
    } else if (g.valid() && !g.match_nodes().empty()) {
      // The picture's nearest nodes: the goal is each place it looks like
      // (and the robot asks which, when they are places apart).
      std::array<clustering::Match, clustering::kMaxMatches> m{};
      const std::size_t k = std::min(g.match_nodes().size(), m.size());
      for (std::size_t i = 0; i < k; ++i) m[i] = clustering::Match{g.match_nodes()[i], g.match_distances()[i]};
      dc.set_goal(std::span<const clustering::Match>(m.data(), k));
    } else if (g.valid()) {
      dc.set_goal(g.node());
    }
    else if (g.unknown_place()) dc.set_unknown_goal();  // nothing in memory looks like it: ask
    else dc.clear_goal();
  }
  std::uint64_t goal_seq_ = 0;
};

/// planner/command, planner/help and planner/plan for each decision.
class DecisionsOut {
 public:
  rt::Writer<msg::ActionCommand> commands;
  rt::Writer<msg::HelpRequest> helps;
  rt::Writer<msg::PlanView> plans;
  /// Real-time safe. The decision, unless CommandThrottle holds back a repeated stop.
  void publish(const CycleOutput& out, std::uint32_t goal, std::uint64_t goal_seq, std::int64_t now_ns) noexcept {
    const Decision& d = out.decision;
    if (!throttle_.send(d, now_ns)) return;
    if (msg::ActionCommand* c = commands.begin_publish()) to_msg(out, goal_seq, rt::realtime_ns(), *c), commands.commit_publish();
    if (d.help != HelpReason::None)
      if (msg::HelpRequest* h = helps.begin_publish()) to_msg(out, goal, ++help_seq_, *h), helps.commit_publish();
    if (msg::PlanView* v = plans.begin_publish()) to_msg(out, goal, *v), plans.commit_publish();
  }
  /// Not real-time safe (a DDS write). Leaves the robot stopped.
  void stop(std::uint64_t decision_seq) {
    msg::ActionCommand c;
    c.decision_seq(decision_seq);
    c.action(msg::ACTION_STOP);
    c.source(msg::SOURCE_STOP);
    commands.write(c);
  }
  std::uint64_t drops() const noexcept { return commands.drops() + helps.drops(); }
  void close() { commands.close(), helps.close(), plans.close(); }

 private:
  CommandThrottle throttle_;
  std::uint64_t help_seq_ = 0;
};

}  // namespace engram::planner
