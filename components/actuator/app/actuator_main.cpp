// engram-actuator: the control loop, a thin DDS adapter over
// actuator::ActuationController (the seq filter per writer, the watchdog,
// "done" from the driver, frame-to-wheel latency) and a driver chosen by
// name from the registry (app/drivers.cpp): sim (moves the simulated body,
// publishes sim/pose), log (prints) or ros2 (a ROS 2 base, each action
// closed on its odometry).
#include <fmt/core.h>

#include <string>
#include <vector>

#include "actuator_msgs.hpp"
#include "drivers.hpp"
#include "engram/actuator/actuation_controller.hpp"
#include "engram/components/messages.hpp"
#include "engram/runtime/component.hpp"
#include "engram/runtime/paths.hpp"
#include "engram/runtime/topics.hpp"

using namespace engram;
using engram::rt::CycleResult;

namespace {

class Actuator final : public rt::Component {
 public:
  Actuator() : Component("actuator") {}

  Status on_configure(const Config& cfg) override {
    Status st;
    if (!(st = commands_.open(participant(), rt::topics::kCommand, rt::Delivery::Queue, 32, components::command_ok)) ||
        !(st = states_.open(participant(), rt::topics::kActuatorState, 8)))
      return st;
    commands_.release_loop(loop());  // loop.release: data applies a command as soon as it arrives
    const std::string name = cfg.get_string("actuator.driver");
    if (name == "sim" && !(st = pose_out_.writer.open(participant(), rt::topics::kSimPose, 8))) return st;
    auto d = actuator::make_driver(actuator::builtin_drivers(), name, actuator::DriverContext{cfg, pose_out_});
    if (!d) return d.error();
    driver_ = std::move(d).value();
    actuator::ActuationConfig ac;
    ac.watchdog_ns = static_cast<std::int64_t>(cfg.get_double("actuator.watchdog_s") * 1e9);
    ac.max_action_ns = static_cast<std::int64_t>(cfg.get_double("actuator.max_action_s") * 1e9);
    ac.progress_ns = static_cast<std::int64_t>(cfg.get_double("actuator.progress_s") * 1e9);
    ac.max_age_ns = static_cast<std::int64_t>(cfg.get_double("actuator.max_command_age_s") * 1e9);
    control_ = std::make_unique<actuator::ActuationController>(ac, *driver_);
    return {};
  }

  Status on_activate() override {
    control_->start(rt::monotonic_ns());
    return {};
  }

  CycleResult on_cycle(const rt::CycleInfo&) override {
    while (msg::ActionCommand* c = commands_.front()) {
      (void)control_->offer(actuator::from_msg(*c, commands_.front_origin()));
      commands_.pop();
    }
    const actuator::StepOut& out = control_->step(rt::monotonic_ns(), rt::realtime_ns());
    for (std::uint32_t k = 0; k < out.state_count; ++k) publish(out.states[k]);
    // Data release: look again when the action may be done, not a period later.
    if (out.poll_again_ns) loop()->release_at(out.poll_again_ns);
    return CycleResult::Continue;
  }

  void on_deactivate() override { control_->stop(); }
  void on_cleanup() override {
    if (driver_) driver_->close();
    commands_.close();
    states_.close();
    pose_out_.writer.close();
  }

  void fill_health(msg::Health& h) override {
    const auto e = control_->e2e().percentiles();
    h.e2e_p50_us(e.p50_us);
    h.e2e_p99_us(e.p99_us);
    h.e2e_max_us(e.max_us);
    h.e2e_count(e.count);
    h.hop_p50_us().clear();
    h.hop_p99_us().clear();
    for (const auto& hop : control_->hops()) {
      const auto p = hop.percentiles();
      h.hop_p50_us().push_back(p.p50_us);
      h.hop_p99_us().push_back(p.p99_us);
    }
    h.rejected(control_->rejected() + commands_.rejected());
    h.queue_drops(commands_.drops() + states_.drops());
    driver_->flush_log();
    const std::uint64_t faults = control_->faults();
    // The matched count tells a planner that is not running (or not
    // granted) from one whose link has not come up.
    const std::uint64_t stale = control_->stale();
    h.status(fmt::format("{} commands applied ({} planner/command writers), {} watchdog stops{}{}{}", control_->applied(),
                         commands_.matched(), control_->watchdog_stops(),
                         control_->stopped_by_watchdog() ? ", stopped by watchdog" : "",
                         stale ? fmt::format(", {} too old refused", stale) : "",
                         faults ? fmt::format(", {} driver faults (last: {}; {} actions ran past actuator.max_action_s)", faults,
                                              control_->overruns() ? "an action ran too long" : driver_->fault(), control_->overruns())
                                : ""));
  }

 private:
  void publish(const actuator::StateOut& o) noexcept {
    if (msg::ActuatorState* s = states_.begin_publish()) {
      actuator::to_msg(o, *s);
      states_.commit_publish();
    }
  }

  std::unique_ptr<actuator::ActuatorDriver> driver_;
  std::unique_ptr<actuator::ActuationController> control_;
  rt::Reader<msg::ActionCommand> commands_;
  rt::Writer<msg::ActuatorState> states_;
  actuator::PoseOut pose_out_;
};

}  // namespace

int main(int argc, char** argv) {
  auto schema = rt::Component::base_schema(10'000);
#if ENGRAM_SIM_DRIVERS
  actuator::add_driver_keys(schema, actuator::builtin_drivers(), "sim");
#else
  actuator::add_driver_keys(schema, actuator::builtin_drivers(), "log");
#endif
  schema.add_double("actuator.watchdog_s", 0.5, 0.01, 60.0, "stop when no valid command arrived for this long");
  schema.add_double("actuator.max_command_age_s", 0.5, 0.0, 60.0,
                    "never apply a moving command decided longer ago than this (0: any age)");
  schema.add_double("actuator.max_action_s", 10.0, 0.0, 600.0,
                    "an action the body is still carrying out may run this long while the planner waits for it (then it is stopped, as a fault); "
                    "0: it must end within actuator.watchdog_s");
  schema.add_double("actuator.progress_s", 0.5, 0.0, 60.0,
                    "while an action runs, a state saying so this often (the planner waits for it instead of timing out; 0: none)");
  schema.add_double("actuator.action_s", 0.0, 0.0, 60.0, "time an action takes before it is reported done");
  Actuator c;
  return rt::run_component(c, schema, argc, argv, "actuator: the control loop");
}
