// The registry of actuator drivers. A new driver is one file with its
// factory, and one line here.
#include "drivers.hpp"

#include <array>

#include "engram/sim/sim_actuator.hpp"

namespace engram::actuator {

std::span<const DriverEntry> builtin_drivers() {
  static const std::array<DriverEntry, 2> kDrivers{{
      {"sim", "moves the simulated body and publishes sim/pose", &sim::make_sim_actuator},
      {"log", "prints each action", &make_log_driver},
  }};
  return kDrivers;
}

}  // namespace engram::actuator
