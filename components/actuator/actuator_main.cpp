// engram-actuator: the control loop. Applies each new, valid planner/command
// through a driver and reports actuator/state (the applied command's seq and
// the time the action finished). A watchdog stops the robot when no valid
// command arrived within actuator.watchdog_s. Commands with unknown actions
// or a seq that does not increase are rejected and counted.
// Drivers: sim (moves the simulated body, publishes sim/pose), log (prints).
#include <array>
#include <fmt/core.h>

#include "engram/runtime/paths.hpp"
#include "engram/components/messages.hpp"
#include "engram/runtime/component.hpp"
#include "engram/sim/eval_config.hpp"
#include "engram/sim/kinematics.hpp"
#include "engram/version.hpp"
#include "engram/runtime/topics.hpp"

using namespace engram;
using engram::rt::CycleResult;

namespace {

/// The hardware side, kept apart from the logic (as ros2_control does).
class ActuatorDriver {
 public:
  virtual ~ActuatorDriver() = default;
  /// Real-time safe. Starts the action; returns false if the body refused it.
  virtual bool apply(planner::Action a) noexcept = 0;
  /// Real-time safe. Stop moving now.
  virtual void stop() noexcept = 0;
  /// Real-time safe. Called every cycle (e.g. to publish the body's state).
  virtual void update() noexcept {}
};

class SimDriver final : public ActuatorDriver {
 public:
  SimDriver(sim::World world, const sim::KinematicsConfig& kc, rt::Writer<msg::SimPose>& out)
      : world_(std::move(world)), kin_(world_, kc), pose_(world_.start), out_(out) {}
  bool apply(planner::Action a) noexcept override {
    const auto r = kin_.step(pose_, a);
    pose_ = r.pose;
    bumps_ += r.bumped;
    ++seq_;
    publish();
    return true;
  }
  void stop() noexcept override {}  // a grid body is at rest between actions
  void update() noexcept override {
    if (++cycles_ % 10 == 0) publish();  // also let late joiners see where the body is
  }
  std::uint64_t bumps() const { return bumps_; }

 private:
  void publish() noexcept {
    if (msg::SimPose* p = out_.begin_publish()) {
      p->x(pose_.x);
      p->y(pose_.y);
      p->heading(pose_.heading);
      p->off_x(pose_.off_x);
      p->off_y(pose_.off_y);
      p->off_heading_deg(pose_.off_heading_deg);
      p->stamp_ns(rt::realtime_ns());
      p->command_seq(seq_);
      out_.commit_publish();
    }
  }
  sim::World world_;
  sim::Kinematics kin_;
  sim::Pose pose_;
  rt::Writer<msg::SimPose>& out_;
  std::uint64_t bumps_ = 0, seq_ = 0, cycles_ = 0;
};

class LogDriver final : public ActuatorDriver {
 public:
  explicit LogDriver(rt::SpscQueue<planner::Action>& log) : log_(log) {}
  bool apply(planner::Action a) noexcept override {
    (void)log_.try_push(a);  // printed by the health thread, never from the loop
    return true;
  }
  void stop() noexcept override { (void)log_.try_push(planner::Action::Stop); }

 private:
  rt::SpscQueue<planner::Action>& log_;
};

class Actuator final : public rt::Component {
 public:
  Actuator() : Component("actuator") {}

  Status on_configure(const Config& cfg) override {
    watchdog_ns_ = static_cast<std::int64_t>(cfg.get_double("actuator.watchdog_s") * 1e9);
    action_ns_ = static_cast<std::int64_t>(cfg.get_double("actuator.action_s") * 1e9);
    const std::string driver = cfg.get_string("actuator.driver");
    Status st;
    if (!(st = commands_.open(participant(), rt::topics::kCommand, rt::Delivery::Queue, 32, components::command_ok)) ||
        !(st = states_.open(participant(), rt::topics::kActuatorState, 8)))
      return st;
    commands_.release_loop(loop());  // loop.release: data applies a command as soon as it arrives
    if (driver == "sim") {
      auto w = sim::load_world(cfg.get_string("actuator.world"));
      if (!w) return w.error();
      if (auto s2 = poses_.open(participant(), rt::topics::kSimPose, 8); !s2) return s2;
      auto kc = sim::kinematics_config_from(cfg);
      kc.seed = static_cast<std::uint64_t>(cfg.get_int("actuator.seed"));
      auto sd = std::make_unique<SimDriver>(std::move(w).value(), kc, poses_);
      sim_ = sd.get();
      driver_ = std::move(sd);
    } else {
      driver_ = std::make_unique<LogDriver>(log_);
    }
    return {};
  }

  Status on_activate() override {
    last_valid_ns_ = rt::monotonic_ns();
    driver_->update();
    return {};
  }

  CycleResult on_cycle(const rt::CycleInfo&) override {
    const std::int64_t now = rt::monotonic_ns();
    // Take every queued command; apply only the newest valid one.
    const msg::ActionCommand* newest = nullptr;
    msg::ActionCommand latest;
    while (msg::ActionCommand* c = commands_.front()) {
      // Sequence numbers are per writer: one writer's huge seq (a planner
      // restarted, or anyone else on the network) does not lock out another.
      std::uint64_t& last = last_seq_of(commands_.front_origin());
      if (c->decision_seq() <= last) {
        rejected_.fetch_add(1, std::memory_order_relaxed);  // duplicate or out of order
      } else {
        latest = *c;  // small type: no allocation
        newest = &latest;
        last = c->decision_seq();
        last_seq_ = c->decision_seq();
      }
      commands_.pop();
    }
    if (newest) {
      planner::Action a = planner::Action::Stop;
      components::from_msg(newest->action(), a);
      last_valid_ns_ = now;
      watchdog_tripped_.store(false, std::memory_order_relaxed);
      const std::int64_t applied = rt::realtime_ns();
      if (a == planner::Action::Stop) driver_->stop();
      else driver_->apply(a);
      // The action is done when its duration has passed (0: at once).
      pending_ = true;
      pending_cmd_ = latest;
      applied_ns_ = applied;
      done_at_ = now + action_ns_;
      loop()->release_at(done_at_);  // data release: report "done" on time, not at the next period
      // Frame to wheel: the first command made from each frame. A planner
      // that decides again from the same percept (a stop while it waits,
      // say) adds no new latency sample: its frame is not new.
      if (newest->frame_stamp_ns() > 0 && newest->frame_seq() != last_e2e_frame_) {
        last_e2e_frame_ = newest->frame_seq();
        e2e_.record(applied - newest->frame_stamp_ns());
        // Per hop, where the stamps are there and in order (a stage that
        // does not stamp, or clocks that disagree across hosts, leave gaps).
        const std::int64_t t[msg::HOPS + 1] = {newest->frame_stamp_ns(), newest->frame_taken_ns(), newest->percept_published_ns(),
                                               newest->percept_taken_ns(), newest->decided_ns(), applied};
        for (std::size_t h = 0; h < msg::HOPS; ++h)
          if (t[h] > 0 && t[h + 1] >= t[h]) hops_[h].record(t[h + 1] - t[h]);
      }
    }
    if (pending_ && now >= done_at_) {
      pending_ = false;
      publish_state(pending_cmd_, true, false);
    }
    if (!watchdog_tripped_.load(std::memory_order_relaxed) && now - last_valid_ns_ > watchdog_ns_) {
      watchdog_tripped_.store(true, std::memory_order_relaxed);
      driver_->stop();
      watchdog_stops_.fetch_add(1, std::memory_order_relaxed);
      msg::ActionCommand stop;
      stop.decision_seq(last_seq_);
      stop.action(msg::ACTION_STOP);
      stop.source(msg::SOURCE_STOP);
      publish_state(stop, true, true);
    }
    driver_->update();
    return CycleResult::Continue;
  }

  void on_deactivate() override { driver_->stop(); }
  void on_cleanup() override {
    commands_.close();
    states_.close();
    poses_.close();
  }

  void fill_health(msg::Health& h) override {
    const auto e = e2e_.percentiles();
    h.e2e_p50_us(e.p50_us);
    h.e2e_p99_us(e.p99_us);
    h.e2e_max_us(e.max_us);
    h.e2e_count(e.count);
    h.hop_p50_us().clear();
    h.hop_p99_us().clear();
    for (const auto& hop : hops_) {
      const auto p = hop.percentiles();
      h.hop_p50_us().push_back(p.p50_us);
      h.hop_p99_us().push_back(p.p99_us);
    }
    h.rejected(rejected_.load() + commands_.rejected());
    h.queue_drops(commands_.drops() + states_.drops());
    while (planner::Action* a = log_.front()) {
      fmt::print("engram-actuator: {}\n", planner::to_string(*a));
      log_.pop();
    }
    std::fflush(stdout);
    h.status(fmt::format("{} commands applied, {} watchdog stops{}", applied_.load(), watchdog_stops_.load(),
                         watchdog_tripped_.load(std::memory_order_relaxed) ? ", stopped by watchdog" : ""));
  }

 private:
  void publish_state(const msg::ActionCommand& c, bool done, bool watchdog) noexcept {
    if (msg::ActuatorState* s = states_.begin_publish()) {
      s->command_seq(c.decision_seq());
      s->action(c.action());
      s->source(c.source());
      s->done(done);
      s->done_stamp_ns(rt::realtime_ns());
      s->frame_seq(c.frame_seq());
      s->frame_stamp_ns(c.frame_stamp_ns());
      s->applied_ns(applied_ns_);
      s->watchdog_stop(watchdog);
      s->rejected(rejected_.load(std::memory_order_relaxed));
      states_.commit_publish();
    }
    if (!watchdog) applied_.fetch_add(1, std::memory_order_relaxed);
  }

  std::unique_ptr<ActuatorDriver> driver_;
  SimDriver* sim_ = nullptr;
  rt::SpscQueue<planner::Action> log_{256};
  rt::Reader<msg::ActionCommand> commands_;
  rt::Writer<msg::ActuatorState> states_;
  rt::Writer<msg::SimPose> poses_;
  rt::LatencyHistogram e2e_;
  std::array<rt::LatencyHistogram, msg::HOPS> hops_;
  std::uint64_t last_e2e_frame_ = 0;
  std::int64_t watchdog_ns_ = 0, action_ns_ = 0, last_valid_ns_ = 0, done_at_ = 0, applied_ns_ = 0;
  std::uint64_t last_seq_ = 0;  // of the last applied command, whoever wrote it
  // The last seq of each writer seen recently; the least recently used
  // entry makes room for a new writer. Fixed size: no allocation.
  struct WriterSeq {
    rt::Origin origin;
    std::uint64_t seq = 0;
    std::uint64_t used = 0;
  };
  std::array<WriterSeq, 8> writers_{};
  std::uint64_t writer_clock_ = 0;
  std::uint64_t& last_seq_of(const rt::Origin& o) noexcept {
    WriterSeq* oldest = &writers_[0];
    for (WriterSeq& w : writers_) {
      if (w.used > 0 && w.origin == o) {
        w.used = ++writer_clock_;
        return w.seq;
      }
      if (w.used < oldest->used) oldest = &w;
    }
    *oldest = WriterSeq{o, 0, ++writer_clock_};
    return oldest->seq;
  }
  std::atomic<bool> watchdog_tripped_{false};  // written by the cycle, read by the health thread
  bool pending_ = false;
  msg::ActionCommand pending_cmd_;
  std::atomic<std::uint64_t> rejected_{0}, applied_{0}, watchdog_stops_{0};
};

}  // namespace

int main(int argc, char** argv) {
  auto schema = rt::Component::base_schema(10'000);
  schema.add_string("actuator.driver", "sim", "sim (moves the simulated body) or log (prints)", {"sim", "log"});
  schema.add_string("actuator.world", rt::data_file("config/worlds/default.yaml"), "sim driver: world file");
  schema.add_double("actuator.watchdog_s", 0.5, 0.01, 60.0, "stop when no valid command arrived for this long");
  schema.add_double("actuator.action_s", 0.0, 0.0, 60.0, "time an action takes before it is reported done");
  schema.add_int("actuator.seed", 1, 0, 2'000'000'000, "sim driver: seed of the slip");
  sim::add_sim_schema(schema);
  Actuator c;
  return rt::run_component(c, schema, argc, argv, "actuator: the control loop");
}
