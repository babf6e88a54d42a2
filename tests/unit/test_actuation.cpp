// ActuationController with a fake driver and a fake clock: the seq filter
// per writer, "done" from the driver, faults, the watchdog, latency, and no
// allocation per step. Then the driver registry and the two built-in drivers.
#include "engram/actuator/actuation_controller.hpp"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "alloc_counter.hpp"
#include "drivers.hpp"
#include "engram/sim/sim_config.hpp"
#include "engram/actuator/sim_driver.hpp"

using namespace engram;
using namespace engram::actuator;
using planner::Action;

namespace {

constexpr std::int64_t kMs = 1'000'000;

class FakeDriver final : public ActuatorDriver {
 public:
  bool write(Action a, std::int64_t) noexcept override {
    if (writes < kMax) written[writes] = a;
    ++writes;
    left = moving_reads;
    return accept;
  }
  DriveState read(std::int64_t) noexcept override {
    ++reads;
    if (fault_next) {
      fault_next = false;
      return DriveState::Fault;
    }
    if (left > 0) {
      --left;
      return DriveState::Moving;
    }
    return DriveState::Done;
  }
  void stop() noexcept override { ++stops; }
  const char* fault() const noexcept override { return "motor overcurrent"; }
  bool odometry(MeasuredMotion& out) const noexcept override {
    out = measured;
    return measures;
  }

  static constexpr int kMax = 64;
  Action written[kMax]{};
  int writes = 0, reads = 0, stops = 0;
  int moving_reads = 0, left = 0;
  bool accept = true, fault_next = false;
  bool measures = false;
  MeasuredMotion measured{};
};

Command cmd(std::uint64_t seq, Action a, std::uint8_t writer = 1) {
  Command c;
  c.writer[0] = writer;
  c.seq = seq;
  c.action = a;
  return c;
}

ActuationConfig config() {
  ActuationConfig c;
  c.watchdog_ns = 500 * kMs;
  c.poll_ns = 1 * kMs;
  return c;
}

// The same, with actions that may run up to max_ms while the planner waits
// (and a "still at it" state every progress_ms).
ActuationConfig bounded(std::int64_t max_ms, std::int64_t progress_ms = 0) {
  ActuationConfig c = config();
  c.max_action_ns = max_ms * kMs;
  c.progress_ns = progress_ms * kMs;
  return c;
}

}  // namespace

TEST(Actuation, TheNewestValidCommandOfACycleIsAppliedAndStaleOnesAreRejected) {
  FakeDriver d;
  ActuationController c(config(), d);
  c.start(0);
  EXPECT_TRUE(c.offer(cmd(1, Action::Forward)));
  EXPECT_TRUE(c.offer(cmd(2, Action::SpinLeft)));
  const StepOut& o = c.step(1 * kMs, 1000);
  EXPECT_TRUE(o.applied);
  ASSERT_EQ(d.writes, 1);
  EXPECT_EQ(d.written[0], Action::SpinLeft);
  ASSERT_EQ(o.state_count, 1u);  // the fake is done at once
  EXPECT_EQ(o.states[0].command_seq, 2u);
  EXPECT_TRUE(o.states[0].done);
  EXPECT_FALSE(o.states[0].watchdog_stop);
  EXPECT_EQ(o.states[0].applied_ns, 1000);
  EXPECT_FALSE(c.offer(cmd(2, Action::Forward)));  // a duplicate
  EXPECT_FALSE(c.offer(cmd(1, Action::Forward)));  // out of order
  EXPECT_FALSE(c.step(2 * kMs, 2000).applied);
  EXPECT_EQ(c.rejected(), 2u);
  EXPECT_TRUE(c.offer(cmd(3, Action::Back)));
  EXPECT_TRUE(c.step(3 * kMs, 3000).applied);
  EXPECT_EQ(d.written[1], Action::Back);
  EXPECT_EQ(c.applied(), 2u);
}

TEST(Actuation, SequenceNumbersArePerWriter) {
  FakeDriver d;
  ActuationController c(config(), d);
  c.start(0);
  EXPECT_TRUE(c.offer(cmd(1'000'000, Action::Forward, 1)));  // someone with a huge seq
  EXPECT_TRUE(c.offer(cmd(1, Action::SpinRight, 2)));        // does not lock out the planner
  EXPECT_FALSE(c.offer(cmd(999'999, Action::Forward, 1)));
  EXPECT_TRUE(c.offer(cmd(2, Action::Forward, 2)));
  EXPECT_EQ(c.rejected(), 1u);
}

TEST(Actuation, DoneIsWhatTheDriverReportsAndTheLoopIsAskedToLookAgain) {
  FakeDriver d;
  d.moving_reads = 3;
  ActuationController c(config(), d);
  c.start(0);
  c.offer(cmd(1, Action::Forward));
  std::int64_t t = 0;
  for (int k = 0; k < 3; ++k) {
    t += kMs;
    const StepOut& o = c.step(t, t);
    EXPECT_EQ(o.state_count, 0u) << "step " << k;
    EXPECT_EQ(o.poll_again_ns, t + kMs) << "step " << k;
  }
  t += kMs;
  const StepOut& o = c.step(t, t);
  ASSERT_EQ(o.state_count, 1u);
  EXPECT_TRUE(o.states[0].done);
  EXPECT_EQ(o.states[0].stamp_ns, t);  // when the body said so
  EXPECT_EQ(o.poll_again_ns, 0);
  EXPECT_EQ(c.step(t + kMs, t + kMs).state_count, 0u);  // once
}

TEST(Actuation, ADoneStateCarriesTheMotionTheDriverMeasured) {
  FakeDriver d;
  ActuationController c(config(), d);
  c.start(0);
  c.offer(cmd(1, Action::Forward));
  const StepOut& none = c.step(kMs, kMs);
  ASSERT_EQ(none.state_count, 1u);
  EXPECT_FALSE(none.states[0].has_odometry) << "a driver that measures nothing reports no odometry";
  d.measures = true;
  d.measured = MeasuredMotion{0.49f, 0.02f};
  c.offer(cmd(2, Action::Forward));
  const StepOut& o = c.step(2 * kMs, 2 * kMs);
  ASSERT_EQ(o.state_count, 1u);
  EXPECT_TRUE(o.states[0].done);
  EXPECT_TRUE(o.states[0].has_odometry);
  EXPECT_FLOAT_EQ(o.states[0].odometry.forward_m, 0.49f);
  EXPECT_FLOAT_EQ(o.states[0].odometry.turn_rad, 0.02f);
}

TEST(Actuation, AFaultOrARefusalStopsTheBodyAndEndsTheAction) {
  FakeDriver d;
  d.moving_reads = 5;
  ActuationController c(config(), d);
  c.start(0);
  c.offer(cmd(1, Action::Forward));
  EXPECT_EQ(c.step(1 * kMs, 1).state_count, 0u);
  d.fault_next = true;
  const StepOut& o = c.step(2 * kMs, 2);
  ASSERT_EQ(o.state_count, 1u);
  EXPECT_TRUE(o.states[0].done);
  EXPECT_TRUE(o.states[0].fault);
  EXPECT_EQ(d.stops, 1);
  EXPECT_EQ(c.faults(), 1u);
  d.accept = false;  // the body refuses the next one
  c.offer(cmd(2, Action::Forward));
  const StepOut& r = c.step(3 * kMs, 3);
  ASSERT_EQ(r.state_count, 1u);
  EXPECT_TRUE(r.states[0].fault);
  EXPECT_EQ(c.faults(), 2u);
}

TEST(Actuation, TheWatchdogStopsTheBodyOncePerSilence) {
  FakeDriver d;
  ActuationController c(config(), d);
  c.start(0);
  c.offer(cmd(7, Action::Forward));
  EXPECT_EQ(c.step(0, 0).state_count, 1u);  // applied and done
  EXPECT_EQ(c.step(400 * kMs, 0).state_count, 0u);
  EXPECT_FALSE(c.stopped_by_watchdog());
  const StepOut& o = c.step(501 * kMs, 0);
  ASSERT_EQ(o.state_count, 1u);
  EXPECT_TRUE(o.states[0].watchdog_stop);
  EXPECT_EQ(o.states[0].action, Action::Stop);
  EXPECT_EQ(o.states[0].command_seq, 7u);  // the last command it applied
  EXPECT_EQ(d.stops, 1);
  EXPECT_TRUE(c.stopped_by_watchdog());
  EXPECT_EQ(c.step(900 * kMs, 0).state_count, 0u);  // once per silence
  EXPECT_EQ(c.watchdog_stops(), 1u);
  c.offer(cmd(8, Action::Forward));
  c.step(1000 * kMs, 0);
  EXPECT_FALSE(c.stopped_by_watchdog());
  c.step(1600 * kMs, 0);
  EXPECT_EQ(c.watchdog_stops(), 2u);
  EXPECT_EQ(d.stops, 2);
}

TEST(Actuation, ABoundedActionRunsToItsEndWhileThePlannerWaitsAndTheWatchdogCountsFromThen) {
  FakeDriver d;
  ActuationController c(bounded(5000), d);
  c.start(0);
  d.moving_reads = 3;  // Moving at 0, 1000 and 1900 ms, done at 2000 ms
  c.offer(cmd(1, Action::Forward));
  EXPECT_EQ(c.step(0, 0).state_count, 0u);
  EXPECT_EQ(c.step(1000 * kMs, 0).state_count, 0u);  // twice the watchdog's time, still driving
  EXPECT_EQ(c.step(1900 * kMs, 0).state_count, 0u);
  const StepOut& done = c.step(2000 * kMs, 0);
  ASSERT_EQ(done.state_count, 1u);
  EXPECT_TRUE(done.states[0].done);
  EXPECT_FALSE(done.states[0].watchdog_stop);
  EXPECT_EQ(d.stops, 0);
  EXPECT_EQ(c.watchdog_stops(), 0u);
  // From the end of the action, the planner has the watchdog's time for its next command.
  EXPECT_EQ(c.step(2400 * kMs, 0).state_count, 0u);
  const StepOut& silent = c.step(2501 * kMs, 0);
  ASSERT_EQ(silent.state_count, 1u);
  EXPECT_TRUE(silent.states[0].watchdog_stop);
  EXPECT_EQ(d.stops, 1);
}

TEST(Actuation, AnActionThatRunsPastItsLimitIsStoppedAsAFault) {
  FakeDriver d;
  ActuationController c(bounded(3000), d);
  c.start(0);
  d.moving_reads = 1000;  // a base that never arrives
  c.offer(cmd(1, Action::Forward));
  for (std::int64_t t = 0; t <= 3000; t += 100) EXPECT_EQ(c.step(t * kMs, 0).state_count, 0u) << t;
  const StepOut& o = c.step(3100 * kMs, 0);
  ASSERT_EQ(o.state_count, 1u);
  EXPECT_TRUE(o.states[0].fault);
  EXPECT_TRUE(o.states[0].done);
  EXPECT_EQ(d.stops, 1);
  EXPECT_EQ(c.overruns(), 1u);
  EXPECT_EQ(c.faults(), 1u);
  EXPECT_EQ(c.watchdog_stops(), 0u);
}

TEST(Actuation, WithoutALimitTheWatchdogStopsAnActionThatOutlastsIt) {
  FakeDriver d;
  ActuationController c(config(), d);  // max_action_ns 0: as before
  c.start(0);
  d.moving_reads = 1000;
  c.offer(cmd(1, Action::Forward));
  c.step(0, 0);
  const StepOut& o = c.step(501 * kMs, 0);
  ASSERT_EQ(o.state_count, 1u);
  EXPECT_TRUE(o.states[0].watchdog_stop);
}

TEST(Actuation, WhileAnActionRunsAStateSaysSoAtItsPeriod) {
  FakeDriver d;
  ActuationController c(bounded(5000, 500), d);
  c.start(0);
  d.moving_reads = 1000;
  c.offer(cmd(4, Action::Forward));
  int progress = 0;
  for (std::int64_t t = 0; t <= 2000; t += 100) {
    const StepOut& o = c.step(t * kMs, 0);
    for (std::uint32_t k = 0; k < o.state_count; ++k) {
      EXPECT_FALSE(o.states[k].done);
      EXPECT_FALSE(o.states[k].watchdog_stop);
      EXPECT_EQ(o.states[k].command_seq, 4u);
      ++progress;
    }
  }
  EXPECT_EQ(progress, 4);  // at 500, 1000, 1500 and 2000 ms
}

TEST(Actuation, FrameToWheelLatencyOncePerFrameAndPerHop) {
  FakeDriver d;
  ActuationController c(config(), d);
  c.start(0);
  Command k = cmd(1, Action::Forward);
  k.frame_seq = 5;
  k.frame_stamp_ns = 1000;
  k.frame_taken_ns = 1100;
  k.percept_published_ns = 1300;
  k.percept_taken_ns = 1400;
  k.decided_ns = 1500;
  c.offer(k);
  c.step(1, 2000);
  k.seq = 2;  // decided again from the same frame: no new sample
  c.offer(k);
  c.step(2, 3000);
  EXPECT_EQ(c.e2e().percentiles().count, 1u);
  EXPECT_NEAR(c.e2e().percentiles().max_us, 1.0, 0.05);  // 2000 - 1000 ns
  for (std::size_t h = 0; h < kHops; ++h) EXPECT_EQ(c.hops()[h].percentiles().count, 1u) << "hop " << h;
  EXPECT_NEAR(c.hops()[4].percentiles().max_us, 0.5, 0.05);  // decided → applied
}

TEST(Actuation, AStepAllocatesNothing) {
  FakeDriver d;
  d.moving_reads = 2;
  ActuationController c(config(), d);
  c.start(0);
  c.offer(cmd(1, Action::Forward));
  c.step(0, 0);
  const long before = test::allocations();
  std::int64_t t = 0;
  for (std::uint64_t s = 2; s < 5000; ++s) {
    t += kMs;
    Command k = cmd(s, s % 2 ? Action::Forward : Action::SpinLeft, static_cast<std::uint8_t>(s % 11));
    k.frame_seq = s;
    k.frame_stamp_ns = t - 100;
    c.offer(k);
    (void)c.offer(cmd(1, Action::Back, 3));  // mostly stale
    c.step(t, t);
    if (s % 500 == 0) c.step(t + 600 * kMs, t);  // and a watchdog now and then
  }
  EXPECT_EQ(test::allocations() - before, 0) << "allocations in 5000 actuation steps";
  EXPECT_GT(d.writes, 4000);
}

// The health thread reads the figures while the loop steps (the TSan build
// runs this: the figures must be atomics, not plain fields).
TEST(Actuation, FiguresAreReadWhileTheLoopSteps) {
  FakeDriver d;
  ActuationController c(config(), d);
  c.start(0);
  // The reader runs until it sees the loop's last figure.
  std::uint64_t seen = 0, other = 0;
  std::thread health([&] {
    while ((seen = c.applied()) < 19999u) {
      other += c.rejected() + c.watchdog_stops() + c.faults() + (c.stopped_by_watchdog() ? 1 : 0);
      other += c.e2e().percentiles().count + c.hops()[0].percentiles().count;
    }
  });
  std::int64_t t = 0;
  for (std::uint64_t s = 1; s < 20000; ++s) {
    t += kMs;
    Command k = cmd(s, Action::Forward);
    k.frame_seq = s;
    k.frame_stamp_ns = t - 500;
    c.offer(k);
    c.step(t, t);
    if (s % 1000 == 0) c.step(t + 600 * kMs, t);
  }
  health.join();
  EXPECT_EQ(seen, 19999u);  // read from the other thread
  EXPECT_EQ(c.watchdog_stops(), 19u);
  (void)other;
}

namespace {
class Poses final : public BodySink {
 public:
  void pose(const BodyPose& p) noexcept override {
    last = p;
    ++count;
  }
  BodyPose last;
  int count = 0;
};

Config driver_config(const std::vector<std::string>& sets) {
  auto schema = ConfigSchema();
  schema.add_string("actuator.world", "", "");
  schema.add_int("actuator.seed", 1, 0, 100, "");
  schema.add_double("actuator.action_s", 0.0, 0.0, 60.0, "");
  sim::add_sim_schema(schema);
  auto c = load_config_text(schema, "", "test", sets);
  EXPECT_TRUE(c.ok()) << (c.ok() ? "" : c.error().message);
  return std::move(c).value();
}
}  // namespace

TEST(ActuatorDrivers, AnUnknownDriverIsRefusedNamingTheChoices) {
  Poses poses;
  const Config cfg = driver_config({});
  auto d = make_driver(builtin_drivers(), "ros2_control", DriverContext{cfg, poses});
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, 2);
  EXPECT_NE(d.error().message.find("'ros2_control'"), std::string::npos) << d.error().message;
  EXPECT_NE(d.error().message.find("sim, log"), std::string::npos) << d.error().message;
}

TEST(ActuatorDrivers, TheLogDriverIsDoneAfterItsActionTime) {
  Poses poses;
  const Config cfg = driver_config({"actuator.action_s=0.2"});
  auto d = make_driver(builtin_drivers(), "log", DriverContext{cfg, poses});
  ASSERT_TRUE(d.ok()) << d.error().message;
  ActuatorDriver& drv = **d;
  EXPECT_EQ(drv.read(0), DriveState::Idle);
  EXPECT_TRUE(drv.write(Action::Forward, 0));
  EXPECT_EQ(drv.read(100 * kMs), DriveState::Moving);
  EXPECT_EQ(drv.read(200 * kMs), DriveState::Done);
  EXPECT_EQ(drv.read(300 * kMs), DriveState::Idle);
}

TEST(ActuatorDrivers, TheSimDriverMovesTheBodyAndReportsItsPose) {
  Poses poses;
  const Config cfg = driver_config({"actuator.world=" ENGRAM_SOURCE_DIR "/tests/integration/worlds/closed.yaml",
                                    "sim.profile=ideal"});
  auto d = make_driver(builtin_drivers(), "sim", DriverContext{cfg, poses});
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(poses.count, 1);  // where it starts, once opened
  const BodyPose start = poses.last;
  ActuatorDriver& drv = **d;
  EXPECT_TRUE(drv.write(Action::SpinLeft, 0));
  EXPECT_EQ(drv.read(0), DriveState::Done);
  EXPECT_EQ(poses.count, 2);
  EXPECT_EQ(poses.last.actions, 1u);
  EXPECT_NE(poses.last.heading, start.heading);
  EXPECT_EQ(poses.last.x, start.x);
  // The wheels measured the spin: a quarter or an eighth of a turn to the left.
  MeasuredMotion m;
  ASSERT_TRUE(drv.odometry(m));
  EXPECT_FLOAT_EQ(m.forward_m, 0.0f);
  EXPECT_GT(m.turn_rad, 0.7f);
  const Config missing = driver_config({"actuator.world=/nonexistent/world.yaml"});
  auto bad = make_driver(builtin_drivers(), "sim", DriverContext{missing, poses});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("/nonexistent/world.yaml"), std::string::npos) << bad.error().message;
}

TEST(Actuation, AMovingCommandDecidedTooLongAgoIsNeverApplied) {
  FakeDriver d;
  ActuationController c(config(), d);  // max_age_ns 0.5 s by default
  c.start(0);
  const std::int64_t wall = 10'000 * kMs;
  Command old = cmd(1, Action::Forward);
  old.decided_ns = wall - 600 * kMs;  // queued while the actuator was stopped, say
  ASSERT_TRUE(c.offer(old));
  const StepOut& out = c.step(1 * kMs, wall);
  EXPECT_FALSE(out.applied);
  EXPECT_EQ(d.writes, 0) << "the body was driven by a stale command";
  EXPECT_EQ(c.stale(), 1u);
  EXPECT_EQ(c.applied(), 0u);
  ASSERT_EQ(out.state_count, 1u);  // answered, so the planner decides again
  EXPECT_TRUE(out.states[0].done);
  EXPECT_TRUE(out.states[0].fault);
  EXPECT_EQ(out.states[0].applied_ns, 0);
  EXPECT_EQ(out.states[0].command_seq, 1u);

  Command fresh = cmd(2, Action::Forward);
  fresh.decided_ns = wall - 400 * kMs;
  ASSERT_TRUE(c.offer(fresh));
  EXPECT_TRUE(c.step(2 * kMs, wall).applied);
  EXPECT_EQ(d.writes, 1);

  Command stop = cmd(3, Action::Stop);  // a stop is never too old to obey
  stop.decided_ns = wall - 5000 * kMs;
  ASSERT_TRUE(c.offer(stop));
  EXPECT_TRUE(c.step(3 * kMs, wall).applied);
  EXPECT_EQ(c.stale(), 1u);
}

TEST(Actuation, NoAgeLimitWhenItIsOff) {
  FakeDriver d;
  ActuationConfig cfg = config();
  cfg.max_age_ns = 0;
  ActuationController c(cfg, d);
  c.start(0);
  Command old = cmd(1, Action::Forward);
  old.decided_ns = 1;
  c.offer(old);
  EXPECT_TRUE(c.step(1 * kMs, 100'000 * kMs).applied);
  EXPECT_EQ(c.stale(), 0u);
}
