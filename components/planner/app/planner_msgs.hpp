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
#include "engram/components/messages.hpp"
#include "engram/planner/decision_cycle.hpp"
#include "engram/planner/memory_sync.hpp"
#include "engram/planner/override_gate.hpp"
#include "engram/planner/planner_config.hpp"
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

/// memory/percept, held back while it is ahead of the merges applied: a
/// percept classified after a merge names nodes by their new ids, and the
/// merge comes on another topic, sometimes after it (a tenth of the
/// percepts of a full memory in the demo). Used before those merges, it
/// would teach the chain a wrong transition. Held at most kHoldNs (a lost
/// merge is MemorySync's to find).
class PerceptIn {
 public:
  rt::Reader<msg::Percept> reader;
  static constexpr std::int64_t kHoldNs = 200'000'000;
  /// Real-time safe. NewData once a percept may be used (it is then in
  /// `out`), OldData while `out` holds an earlier one, NoData before any.
  rt::ReadStatus read(const MemorySync& sync, std::int64_t now_ns, PerceptInput& out) noexcept {
    if (reader.read_latest() == rt::ReadStatus::NewData && !held_) {
      held_ = true;
      held_since_ = now_ns;
    }
    if (held_) {
      const msg::Percept& p = reader.latest();
      const bool caught_up = sync.caught_up(p.memory_instance(), p.merge_seq());
      if (caught_up || now_ns - held_since_ >= kHoldNs) {
        if (!caught_up) timed_out_.fetch_add(1, std::memory_order_relaxed);
        held_ = false;
        from_msg(p, true, rt::realtime_ns(), out);
        have_ = true;
        return rt::ReadStatus::NewData;
      }
      if (now_ns == held_since_) waited_.fetch_add(1, std::memory_order_relaxed);
    }
    return have_ ? rt::ReadStatus::OldData : rt::ReadStatus::NoData;
  }
  /// Percepts that waited for merges, and those that waited in vain.
  std::uint64_t waited() const noexcept { return waited_.load(std::memory_order_relaxed); }
  std::uint64_t timed_out() const noexcept { return timed_out_.load(std::memory_order_relaxed); }

 private:
  bool held_ = false, have_ = false;
  std::int64_t held_since_ = 0;
  std::atomic<std::uint64_t> waited_{0}, timed_out_{0};
};

/// memory/info and memory/merge: merges applied in order, none lost, and
/// the chain forgotten when the memory's node ids are no longer the ones it
/// follows (MemorySync).
class MemoryIn {
 public:
  rt::Reader<msg::NodeMerge> merges;
  rt::Reader<msg::MemoryInfo> infos;
  explicit MemoryIn(std::uint32_t capacity) : sync_(capacity) {}
  MemorySync& sync() noexcept { return sync_; }
  /// Real-time safe. False when the memory cannot be followed at all (its capacity differs).
  bool follow(DecisionCycle& dc, std::int64_t now_ns) noexcept {
    MemorySync::Verdict v = sync_.tick(now_ns);
    if (v == MemorySync::Verdict::Forget) dc.forget_memory();
    if (infos.read_latest() == rt::ReadStatus::NewData) {
      const msg::MemoryInfo& i = infos.latest();
      if (!sync_.info(i.instance(), i.capacity(), i.loaded_version(), i.memory_version(), i.merge_seq(), i.node_count(),
                      merges.front() != nullptr, v))
        return false;
      if (v == MemorySync::Verdict::Forget) dc.forget_memory();
    }
    while (msg::NodeMerge* m = merges.front()) {
      v = sync_.merge(m->instance(), m->merge_seq(), m->memory_version(), now_ns);
      if (v == MemorySync::Verdict::Wait) break;  // for its process's memory/info
      if (v == MemorySync::Verdict::Skip) {  // replayed by the journal, applied before the restart
        merges.pop();
        skipped_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      if (v == MemorySync::Verdict::Forget) dc.forget_memory();
      dc.apply_merge(m->kept(), m->removed(), m->moved());
      merges.pop();
      applied_.fetch_add(1, std::memory_order_relaxed);
    }
    // For the health thread: copies, not the sync's own fields.
    forgotten_.store(sync_.forgotten(), std::memory_order_relaxed);
    reason_.store(static_cast<int>(sync_.last_reason()), std::memory_order_relaxed);
    expected_.store(sync_.gap_expected(), std::memory_order_relaxed);
    got_.store(sync_.gap_got(), std::memory_order_relaxed);
    return true;
  }
  std::uint64_t applied() const noexcept { return applied_.load(std::memory_order_relaxed); }
  std::uint64_t skipped() const noexcept { return skipped_.load(std::memory_order_relaxed); }
  std::uint64_t forgotten() const noexcept { return forgotten_.load(std::memory_order_relaxed); }
  /// Not real-time safe (health thread). Says why, once per resync.
  void report() {
    const std::uint64_t f = forgotten();
    if (f <= reported_) return;
    reported_ = f;
    const auto r = static_cast<MemorySync::Reason>(reason_.load(std::memory_order_relaxed));
    const std::string why = r == MemorySync::Reason::Gap ? fmt::format("merge {} expected, merge {} came", expected_.load(), got_.load())
        : r == MemorySync::Reason::MissedWhileAway ? fmt::format("merges {} to {} were made while the planner was not running", expected_.load(), got_.load())
        : std::string("the clustering restarted from another memory");
    fmt::print(stderr, "engram-planner: the memory's node ids changed under the planner ({}); forgot the chain, "
                       "the belief and the goal, learning again\n", why);
  }
  /// Not real-time safe.
  void close() { merges.close(), infos.close(); }

 private:
  MemorySync sync_;
  std::atomic<std::uint64_t> applied_{0}, skipped_{0}, forgotten_{0}, expected_{0}, got_{0};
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
    if (goals.read_latest() == rt::ReadStatus::NewData) {
      const msg::GoalNode& g = goals.latest();
      goal_seq_ = g.goal_seq();
      if (g.valid()) dc.set_goal(g.node());
      else if (g.unknown_place()) dc.set_unknown_goal();  // nothing in memory looks like it: ask
      else dc.clear_goal();
    }
    if (locates.read_latest() == rt::ReadStatus::NewData) {
      dc.locate(locates.latest().node());
      located_.fetch_add(1, std::memory_order_relaxed);
    }
    mode_.store(static_cast<int>(dc.mode()), std::memory_order_relaxed);
    learning_.store(dc.learning(), std::memory_order_relaxed);
    return explored;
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
  std::uint64_t goal_seq_ = 0;
};

/// planner/command, planner/help and planner/plan for each decision.
class DecisionsOut {
 public:
  rt::Writer<msg::ActionCommand> commands;
  rt::Writer<msg::HelpRequest> helps;
  rt::Writer<msg::PlanView> plans;
  /// Real-time safe. A stop that repeats the last command says nothing new:
  /// it goes out only as the actuator's keepalive (well inside its
  /// watchdog). Sent on every wake-up, each would bring back an actuator
  /// state, which wakes the planner again: a ping-pong at the speed of the
  /// DDS hops. An operator's stop, a help request or a goal reached always goes out.
  void publish(const CycleOutput& out, std::uint32_t goal, std::uint64_t goal_seq, std::int64_t now_ns) noexcept {
    const Decision& d = out.decision;
    const bool stop = d.action == Action::Stop;
    if (stop && last_was_stop_ && d.source != Source::Operator && d.help == HelpReason::None && !d.goal_reached &&
        now_ns - last_ns_ < kKeepaliveNs)
      return;
    last_was_stop_ = stop;
    last_ns_ = now_ns;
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
  static constexpr std::int64_t kKeepaliveNs = 100'000'000;  // a repeated stop, at most this often
  bool last_was_stop_ = false;
  std::int64_t last_ns_ = 0;
  std::uint64_t help_seq_ = 0;
};

/// The chain file: loaded at start with the memory identity it follows,
/// saved on a period (saver thread, from a copy the cycle makes) and at
/// shutdown. With map.kind=experience it is a map file: the experience map,
/// with the chain over its experiences (and the memory identity) after it.
/// A file of the other kind is refused, naming what it holds: never misread.
class ChainFile {
 public:
  struct Snapshot {
    MarkovChain chain;
    MemoryIdentity followed;
    map::ExperienceMap map;  // capacity 1 when map.kind=none
  };
  /// Not real-time safe. An unreadable file is refused (the caller exits).
  Status start(std::string file, DecisionCycle& dc, MemorySync& sync) {
    file_ = std::move(file);
    uses_map_ = dc.uses_map();
    if (file_.empty()) return {};
    if (std::filesystem::exists(file_)) {
      MemoryIdentity id;
      if (auto st = load(dc, id); !st)
        return make_error(fmt::format("{} ({}; move it away to start afresh)", st.error().message,
                                      uses_map_ ? "map.kind=experience reads a map file" : "map.kind=none reads a chain file"), 1);
      sync.resume(id);
      fmt::print("engram-planner: loaded a {} of {} transitions{} from {}{}\n", uses_map_ ? "map" : "chain", dc.chain().transitions(),
                 uses_map_ ? fmt::format(" over {} experiences", dc.experience_map().size()) : "", file_,
                 id.known ? "" : " (saved by an older engram, without the memory version it follows: taken as the memory's)");
      std::fflush(stdout);
    }
    saver_ = std::make_unique<rt::SnapshotSaver<Snapshot>>(
        Snapshot{MarkovChain(dc.chain().config()), {}, dc.experience_map()},
        [f = file_, m = uses_map_](const Snapshot& s) { return m ? save_map(f, s.map, s.chain.serialize(&s.followed)) : save_chain(f, s.chain, &s.followed); });
    return {};
  }
  /// Real-time safe: copies the chain (and the map); skipped while the last copy is being written.
  void offer(const DecisionCycle& dc, const MemorySync& sync) noexcept {
    if (saver_)
      saver_->try_fill([&](Snapshot& s) {
        s.chain = dc.chain(), s.followed = sync.followed();
        if (uses_map_) s.map = dc.experience_map();
      });
  }
  /// Not real-time safe. The last save, at shutdown.
  void stop_and_save(const DecisionCycle& dc, const MemorySync& sync) {
    if (!saver_) return;
    saver_->stop();
    const MemoryIdentity id = sync.followed();
    const Status st = uses_map_ ? save_map(file_, dc.experience_map(), dc.chain().serialize(&id)) : save_chain(file_, dc.chain(), &id);
    if (!st) fmt::print(stderr, "engram-planner: could not save the {}: {}\n", uses_map_ ? "map" : "chain", st.error().message);
    else if (uses_map_) fmt::print("engram-planner: saved {} experiences and {} transitions to {}\n", dc.experience_map().size(), dc.chain().transitions(), file_);
    else fmt::print("engram-planner: saved {} transitions to {}\n", dc.chain().transitions(), file_);
  }

 private:
  Status load(DecisionCycle& dc, MemoryIdentity& id) {
    if (!uses_map_) return load_chain(file_, dc.chain(), &id);
    // Both parts are checked before either is used: a map whose chain is
    // damaged changes nothing.
    map::ExperienceMap m(dc.experience_map().config());
    std::vector<char> extra;
    if (auto st = map::load_map(file_, m, &extra); !st) return st;
    MarkovChain c(dc.chain().config());
    if (auto st = c.deserialize(extra, file_, &id); !st) return st;
    dc.experience_map() = m;
    dc.chain() = c;
    return {};
  }

  std::string file_;
  bool uses_map_ = false;
  std::unique_ptr<rt::SnapshotSaver<Snapshot>> saver_;
};

/// The operator's last mode, kept beside the chain file (<chain_file>.mode):
/// a restarted planner comes back in it. hri/mode is latched, but its sample
/// goes with the writer, and `engram-console mode explore` exits at once.
class ModeFile {
 public:
  /// Not real-time safe. The saved mode, when there is one. A damaged file
  /// is reported and left alone (the planner starts in planner.mode).
  bool load(const std::string& chain_file, Mode& m, bool& learning) {
    if (chain_file.empty()) return false;
    path_ = chain_file + ".mode";
    if (!std::filesystem::exists(path_)) return false;
    auto blob = persist::load_blob(path_, "planner-mode");
    std::uint8_t mode = 0, learn = 1;
    if (blob) {
      persist::BlobReader rd(blob.value().data(), blob.value().size(), path_);
      if (rd.get(mode) && rd.get(learn) && rd.at_end() && mode <= static_cast<std::uint8_t>(Mode::Teleop)) {
        m = static_cast<Mode>(mode);
        learning = learn != 0;
        saved_ = static_cast<int>(mode) * 2 + (learning ? 1 : 0);
        return true;
      }
    }
    fmt::print(stderr, "engram-planner: warning: {} is not a saved mode ({}); starting in planner.mode\n", path_,
               blob ? "impossible values" : blob.error().message);
    return false;
  }
  /// Not real-time safe (health thread). Saves the mode when it changed.
  void save_if_changed(Mode m, bool learning) {
    const int now = static_cast<int>(m) * 2 + (learning ? 1 : 0);
    if (path_.empty() || now == saved_) return;
    persist::BlobWriter w;
    w.put(static_cast<std::uint8_t>(m));
    w.put(static_cast<std::uint8_t>(learning ? 1 : 0));
    if (auto st = persist::save_atomic(path_, "planner-mode", w.bytes()); !st) {
      if (!warned_) fmt::print(stderr, "engram-planner: could not save the mode: {}\n", st.error().message);
      warned_ = true;
      return;
    }
    saved_ = now;
  }
  void set_path(const std::string& chain_file) {
    if (!chain_file.empty()) path_ = chain_file + ".mode";
  }

 private:
  std::string path_;
  int saved_ = -1;
  bool warned_ = false;
};

/// Not real-time safe. engram-planner's configuration keys.
inline void add_planner_schema(ConfigSchema& schema) {
  clustering::add_capacity_schema(schema);
  schema.add_int("planner.actions", 3, 1, 4, "learnable actions: 3 (forward, spin_left, spin_right) or 4 (+ back)");
  schema.add_string("planner.chain_file", "", "chain file (with map.kind=experience: map file) to load at start and save to (empty = none)");
  schema.add_double("planner.save_period_s", 30.0, 0.5, 86400.0, "how often the chain is saved");
  schema.add_string("planner.mode", "idle", "mode at start, unless one was saved beside the chain file (the operator's last)",
                    {"idle", "explore", "seek", "teleop"});
  schema.add_bool("planner.learn", true, "learn transitions (hri/mode can change it)");
  schema.add_int("planner.seed", 1, 0, 2'000'000'000, "seed of the exploration");
  schema.add_double("planner.perception_timeout_s", 2.0, 0.05, 3600.0, "no percept for this long: stop and ask for help");
  schema.add_double("planner.action_timeout_s", 2.0, 0.05, 3600.0, "no outcome for an action for this long: give up on it");
  add_policy_schema(schema);
  add_belief_schema(schema);
  add_map_schema(schema);
}

/// Not real-time safe. The decision cycle as configured.
inline DecisionCycleConfig decision_config_from(const Config& cfg) {
  DecisionCycleConfig dc;
  dc.chain = ChainConfig{static_cast<std::uint32_t>(cfg.get_int("memory.nodes")),
                         static_cast<std::uint32_t>(cfg.get_int("planner.actions")),
                         static_cast<std::uint32_t>(cfg.get_int("policy.max_successors"))};
  dc.policy = policy_config_from(cfg);
  dc.policy.actions = dc.chain.actions;
  dc.policy.seed = static_cast<std::uint64_t>(cfg.get_int("planner.seed"));
  belief_config_into(cfg, dc);
  dc.learning = cfg.get_bool("planner.learn");
  dc.perception_timeout_ns = static_cast<std::int64_t>(cfg.get_double("planner.perception_timeout_s") * 1e9);
  dc.action_timeout_ns = static_cast<std::int64_t>(cfg.get_double("planner.action_timeout_s") * 1e9);
  map_config_into(cfg, dc);
  return dc;
}

/// planner.mode as a Mode.
inline Mode start_mode_from(const Config& cfg) {
  const std::string m = cfg.get_string("planner.mode");
  return m == "explore" ? Mode::Explore : m == "seek" ? Mode::Seek : m == "teleop" ? Mode::Teleop : Mode::Idle;
}

}  // namespace engram::planner
