#include "engram/actuator/actuator_driver.hpp"

#include <fmt/core.h>

#include <array>
#include <vector>

#include "engram/runtime/spsc_queue.hpp"

namespace engram::actuator {

Result<std::unique_ptr<ActuatorDriver>> make_driver(std::span<const DriverEntry> drivers, const std::string& name,
                                                    const DriverContext& ctx) {
  std::string names;
  for (const DriverEntry& d : drivers) {
    if (name == d.name) {
      auto made = d.make(ctx);
      if (!made) return made.error();
      if (auto st = (*made)->open(); !st) return make_error(fmt::format("actuator driver {}: {}", name, st.error().message));
      return made;
    }
    names += names.empty() ? d.name : fmt::format(", {}", d.name);
  }
  return make_error(fmt::format("actuator.driver '{}': no such driver (there are: {})", name, names), 2);
}

void add_driver_keys(ConfigSchema& schema, std::span<const DriverEntry> drivers, const std::string& def) {
  std::vector<std::string> names;
  std::string help;
  for (const DriverEntry& d : drivers) {
    names.emplace_back(d.name);
    help += fmt::format("{}{} ({})", help.empty() ? "" : ", ", d.name, d.help);
  }
  schema.add_string("actuator.driver", def, help, names);
  for (const DriverEntry& d : drivers)
    if (d.add_keys) schema.add_keys_for("actuator.driver", d.name, d.add_keys);
}

namespace {

class LogDriver final : public ActuatorDriver {
 public:
  explicit LogDriver(std::int64_t action_ns) : action_(action_ns) {}
  bool write(planner::Action a, std::int64_t now_ns) noexcept override {
    (void)log_.try_push(a);  // printed by flush_log, never from the loop
    action_.start(a, now_ns);
    return true;
  }
  DriveState read(std::int64_t now_ns) noexcept override { return action_.state(now_ns); }
  void stop() noexcept override {
    if (action_.moving()) (void)log_.try_push(planner::Action::Stop);
    action_.stop();
  }
  void flush_log() noexcept override {
    while (planner::Action* a = log_.front()) {
      fmt::print("engram-actuator: {}\n", planner::to_string(*a));
      log_.pop();
    }
    std::fflush(stdout);
  }

 private:
  TimedAction action_;
  rt::SpscQueue<planner::Action> log_{256};
};

}  // namespace

Result<std::unique_ptr<ActuatorDriver>> make_log_driver(const DriverContext& ctx) {
  return std::unique_ptr<ActuatorDriver>(
      std::make_unique<LogDriver>(static_cast<std::int64_t>(ctx.cfg.get_double("actuator.action_s") * 1e9)));
}

}  // namespace engram::actuator
