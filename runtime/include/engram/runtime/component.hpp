#pragma once
// Component: the lifecycle every engram process follows.
//
//   configure  - read config, create DDS entities, load files   (not RT)
//   activate   - last chance to allocate; the loop starts after  (not RT)
//   run        - cycle() on the PeriodicLoop until stopped       (RT)
//   deactivate - the loop has stopped; e.g. command a stop       (not RT)
//   cleanup    - save files, release DDS entities                (not RT)
//
// Errors are values (Status); none reaches the loop. SIGINT/SIGTERM stop the
// loop at its next wake-up. A health thread publishes health/<name> once a
// second from the loop's counters. run_component() wires all of this for a
// main() and returns its exit code.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "engram/runtime/cli.hpp"
#include "engram/runtime/config.hpp"
#include "engram/runtime/dds.hpp"
#include "engram/runtime/periodic_loop.hpp"
#include "engram/runtime/result.hpp"
#include "engram/runtime/wakeup.hpp"

namespace engram::rt {

enum class LifecycleState : std::uint32_t { Unconfigured, Inactive, Active, Finalized };

class ServiceNotifier;
class LinkHealer;

class Component {
 public:
  explicit Component(std::string name) : name_(std::move(name)) {}
  virtual ~Component() = default;
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;

  const std::string& name() const { return name_; }

  /// The keys every component has (loop.*, rt.*, dds.*, health.*). Add your own to it.
  static ConfigSchema base_schema(std::int64_t default_period_us);

  /// Not real-time safe. Create entities with participant(); read cfg.
  virtual Status on_configure(const Config& cfg) = 0;
  /// Not real-time safe. The last place to allocate.
  virtual Status on_activate() { return {}; }
  /// Real-time safe: the periodic body. Must not allocate, lock, throw or block.
  virtual CycleResult on_cycle(const CycleInfo& info) = 0;
  /// Not real-time safe. The loop has stopped.
  virtual void on_deactivate() {}
  /// Not real-time safe. Save and release everything DDS.
  virtual void on_cleanup() {}
  /// Health thread (not real-time). Fill component-specific figures; read
  /// only atomics or other thread-safe state.
  virtual void fill_health(msg::Health& /*h*/) {}

  Participant& participant() { return participant_; }
  const PeriodicLoop* loop() const { return loop_.get(); }
  /// The loop, for readers whose arrivals release a cycle (loop.release:
  /// data; Reader::release_loop). Set before on_configure.
  PeriodicLoop* loop() { return loop_.get(); }
  LifecycleState state() const { return state_.load(); }
  /// Any thread / signal handler.
  void request_stop() noexcept;

  friend int run_component(Component& c, const ConfigSchema& schema, int argc, char** argv, const char* summary);

 private:
  /// run_component's active part: the health thread and the loop, until it
  /// stops. Returns the exit code.
  int run_active(const Config& cfg, const std::string& bin, Writer<msg::Health>& health);
  /// The health thread's body, until `run` is false.
  void health_loop(Writer<msg::Health>& health, std::int64_t period_ns, const std::atomic<bool>& run, Wakeup& wake,
                   ServiceNotifier& service, LinkHealer& healer);
  std::string name_;
  Participant participant_;
  std::unique_ptr<PeriodicLoop> loop_;
  std::atomic<LifecycleState> state_{LifecycleState::Unconfigured};
  std::atomic<bool> stop_{false};
  std::atomic<bool> link_silent_{false};  // a link stayed silent after its reader was recreated
};

/// The main() of a component: CLI and config (exit 2 on error), RT setup,
/// participant, lifecycle, health, signals. Returns the process exit code:
/// 0 after a clean stop, 1 when the component could not do its job, 2 for
/// bad configuration, 3 when the loop stopped on an overrun, 4 when a link
/// stayed silent after its reader was recreated (engram/runtime/link_health.hpp:
/// start it again, with a new participant).
int run_component(Component& c, const ConfigSchema& schema, int argc, char** argv, const char* summary);

/// Installs SIGINT/SIGTERM handlers that set the returned flag. Not RT.
const std::atomic<bool>& install_stop_signals();

}  // namespace engram::rt
