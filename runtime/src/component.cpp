#include "engram/runtime/paths.hpp"
#include "engram/runtime/component.hpp"

#include <fmt/core.h>

#include <csignal>
#include <thread>

#include <cerrno>  // program_invocation_short_name

#include "engram/runtime/dds_env.hpp"
#include "engram/runtime/link_health.hpp"
#include "engram/runtime/robots.hpp"
#include "engram/runtime/rt_setup.hpp"
#include "engram/runtime/service_notify.hpp"
#include "engram/version.hpp"

namespace engram::rt {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<Component*> g_component{nullptr};

extern "C" void on_stop_signal(int) {
  g_stop.store(true);
  if (Component* c = g_component.load()) c->request_stop();
}

}  // namespace

const std::atomic<bool>& install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
  return g_stop;
}

void Component::request_stop() noexcept {
  stop_.store(true);
  // loop_ is set before signals are routed here and cleared after; see run_component.
  if (loop_) loop_->request_stop();
}

ConfigSchema Component::base_schema(std::int64_t default_period_us) {
  ConfigSchema s;
  s.add_int("loop.period_us", default_period_us, 100, 10'000'000, "period of the real-time loop in microseconds");
  s.add_string("loop.overrun", "skip", "what to do when a cycle overruns its deadline", {"skip", "catch-up", "stop"});
  s.add_string("loop.release", "period",
               "when a cycle runs: period (on the period grid) or data (as soon as an input arrives, and at least every period)",
               {"period", "data"});
  s.add_int("loop.min_gap_us", 0, 0, 10'000'000,
            "data release: least time between two input-released cycles (0 = a quarter period, at most 500 us)");
  s.add_int("rt.fifo_priority", 0, 0, 99, "SCHED_FIFO priority of the loop thread (0 = normal scheduler)");
  s.add_int_list("rt.cpus", "", 0, 1023, "CPUs to pin the loop thread to (comma list; empty = any)");
  s.add_bool("rt.lock_memory", false, "mlockall the process");
  add_dds_keys(s, dds_env_or_exit(program_invocation_short_name), "",
               "DDS Security: identity file stem in that folder (empty = the component's name)", RobotRole::Component);
  s.add_string("dds.profile", "engram_local", "participant profile name in that file");
  s.add_double("health.period_s", 1.0, 0.05, 60.0, "how often health/<name> is published");
  s.add_bool("link.heal", true,
             "recreate a reader that hears nothing while its writers' health says they write (then exit 4 to get a new participant)");
  s.add_double("link.heal_after_s", 3.0, 0.5, 3600.0, "silence that makes a link silent, once its writers wrote link.heal_samples");
  s.add_int("link.heal_samples", 3, 1, 1'000'000, "samples the writers must have written on the topic meanwhile");
  return s;
}

namespace {

LoopConfig loop_config_from(const Config& cfg) {
  LoopConfig lc;
  lc.period_ns = cfg.get_int("loop.period_us") * 1000;
  parse_overrun_policy(cfg.get_string("loop.overrun"), lc.overrun);
  parse_release(cfg.get_string("loop.release"), lc.release);
  lc.min_gap_ns = cfg.get_int("loop.min_gap_us") > 0 ? cfg.get_int("loop.min_gap_us") * 1000
                                                     : std::min<std::int64_t>(lc.period_ns / 4, 500'000);
  return lc;
}

RtSettings rt_settings_from(const Config& cfg) {
  RtSettings rs;
  rs.fifo_priority = static_cast<int>(cfg.get_int("rt.fifo_priority"));
  for (auto cpu : cfg.get_int_list("rt.cpus")) rs.cpus.push_back(static_cast<int>(cpu));
  rs.lock_memory = cfg.get_bool("rt.lock_memory");
  return rs;
}

// The loop's figures into a health sample.
void loop_health(const LoopStats& s, std::int64_t period_ns, msg::Health& h) {
  const auto wake = s.wake_latency.percentiles();
  const auto exec = s.exec_time.percentiles();
  h.stamp_ns(realtime_ns());
  h.period_us(static_cast<double>(period_ns) / 1e3);
  h.cycles(s.cycles.load());
  h.deadline_misses(s.deadline_misses.load());
  h.exec_p50_us(exec.p50_us);
  h.exec_p99_us(exec.p99_us);
  h.exec_max_us(exec.max_us);
  h.wake_p50_us(wake.p50_us);
  h.wake_p99_us(wake.p99_us);
  h.wake_p999_us(wake.p999_us);
  h.wake_max_us(wake.max_us);
}

}  // namespace

void Component::health_loop(Writer<msg::Health>& health, std::int64_t period_ns, const std::atomic<bool>& run, Wakeup& wake,
                            ServiceNotifier& service, LinkHealer& healer) {
  use_normal_scheduler();
  msg::Health h;
  h.name(name_);
  LoopPet pet;
  const std::int64_t pet_every = service.pet_interval_ns();
  std::int64_t next_health = 0;
  while (run.load()) {
    const std::int64_t now = monotonic_ns();
    if (pet_every > 0) {
      const LoopStats& ls = loop_->stats();
      if (pet.earned(ls.cycles.load(), ls.deadline_misses.load())) service.notify("WATCHDOG=1");
    }
    if (now < next_health) {
      wake.wait_for(std::min(pet_every, next_health - now));
      continue;
    }
    next_health = now + period_ns;
    if (std::string why; healer.check(now, why) == LinkHealer::Outcome::Restart && !link_silent_.exchange(true)) {
      fmt::print(stderr, "engram-{}: {}\n", name_, why);
      request_stop();
    }
    loop_health(loop_->stats(), loop_->config().period_ns, h);
    h.state(static_cast<std::uint32_t>(state_.load()));
    fill_health(h);
    fill_published(participant_, h);
    health.write(h);
    wake.wait_for(pet_every > 0 ? std::min(pet_every, period_ns) : period_ns);
  }
}

int Component::run_active(const Config& cfg, const std::string& bin, Writer<msg::Health>& health) {
  state_.store(LifecycleState::Active);
  // The service manager (systemd, or engram-launch): ready now; the
  // watchdog is petted from the health thread while the loop cycles on time.
  ServiceNotifier service;
  service.notify(fmt::format("READY=1\nSTATUS={} active, period {} us", bin, loop_->config().period_ns / 1000));
  // Health thread: once per health.period_s, from the loop's counters.
  std::atomic<bool> health_run{true};
  Wakeup health_wake;
  const auto health_period = static_cast<std::int64_t>(cfg.get_double("health.period_s") * 1e9);
  // The readers are all open now: watch their links (engram/runtime/link_health.hpp).
  LinkHealer healer;
  LinkHealer::Options heal;
  heal.enabled = cfg.get_bool("link.heal");
  heal.after_s = cfg.get_double("link.heal_after_s");
  heal.samples = static_cast<std::uint64_t>(cfg.get_int("link.heal_samples"));
  healer.open(participant_, name_, heal, bin);
  std::thread health_thread([&] { health_loop(health, health_period, health_run, health_wake, service, healer); });

  int code = 0;
  const LoopExit exit = loop_->run([this](const CycleInfo& info) { return on_cycle(info); });
  state_.store(LifecycleState::Inactive);
  if (exit == LoopExit::Overrun) {
    fmt::print(stderr, "{}: stopping: a cycle overran its deadline and loop.overrun is 'stop'\n", bin);
    code = 3;
  } else if (exit == LoopExit::BodyStopped && !stop_.load()) {
    code = 1;  // the component gave up; it printed why
  }
  if (link_silent_.load()) code = kExitLinkSilent;  // it printed why
  service.notify("STOPPING=1");
  on_deactivate();
  health_run.store(false);
  health_wake.post();
  health_thread.join();
  healer.close();
  if (link_silent_.load()) code = kExitLinkSilent;
  return code;
}

int run_component(Component& c, const ConfigSchema& schema, int argc, char** argv, const char* summary) {
  const std::string bin = "engram-" + c.name();
  Config cfg = load_config_or_exit(schema, argc, argv, bin.c_str(), summary);
  install_stop_signals();
  auto fail = [&](const Error& e, const char* stage) {
    fmt::print(stderr, "{}: {} failed: {}\n", bin, stage, e.message);
    return e.code == 0 ? 1 : e.code;
  };
  c.loop_ = std::make_unique<PeriodicLoop>(loop_config_from(cfg));
  g_component.store(&c);
  if (g_stop.load()) c.request_stop();

  // RT settings first: the loop runs on this (main) thread, and the threads
  // made from here on inherit its policy: Fast DDS's receive and event
  // threads and the outbox senders, which carry every hop of a frame's chain.
  // Left at the normal scheduler they wait behind any load (a DDS hop's p99
  // went from 0.4 ms raw to 2-3 ms in the pipeline under stress-ng). The
  // health and saver threads return to the normal scheduler themselves.
  apply_rt_settings(rt_settings_from(cfg), bin.c_str());

  SecurityConfig sec;
  sec.dir = cfg.get_string("dds.security_dir");
  sec.identity = cfg.get_string("dds.identity").empty() ? c.name() : cfg.get_string("dds.identity");
  // Named ROBOT/PROGRAM, in the partition ROBOT (engram/runtime/robots.hpp).
  const std::string& robot = cfg.get_string("robot.name");
  if (const std::string why = robot_name_problem(robot); !why.empty()) return fail(make_error("robot.name: " + why, 2), "configure");
  auto part = Participant::create(cfg.get_string("dds.profile_file"), cfg.get_string("dds.profile"),
                                  robot_participant_name(robot, bin), static_cast<int>(cfg.get_int("dds.domain")), sec,
                                  robot);
  if (!part) return fail(part.error(), "DDS setup");
  c.participant_ = std::move(part).value();

  int code = 0;
  if (auto st = c.on_configure(cfg); !st) {
    code = fail(st.error(), "configure");
  } else {
    c.state_.store(LifecycleState::Inactive);
    Writer<msg::Health> health;
    if (auto hs = health.open(c.participant_, "health/" + c.name(), QosPreset::Status); !hs) {
      code = fail(hs.error(), "configure");
    } else if (auto as = c.on_activate(); !as) {
      code = fail(as.error(), "activate");
    } else {
      code = c.run_active(cfg, bin, health);
    }
    c.on_cleanup();
    health.close();
  }
  c.state_.store(LifecycleState::Finalized);
  c.participant_.reset();
  g_component.store(nullptr);
  return code;
}

}  // namespace engram::rt
