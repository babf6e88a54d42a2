// The registry of actuator drivers. A new driver is one file with its
// factory, and one line here.
#include "drivers.hpp"

#include <array>

#include "engram/sim/sim_actuator.hpp"
#include "ros2_driver.hpp"

namespace engram::actuator {

std::span<const DriverEntry> builtin_drivers() {
  static const std::array<DriverEntry, 3> kDrivers{{
      {"sim", "moves the simulated body and publishes sim/pose", &sim::make_sim_actuator},
      {"log", "prints each action", &make_log_driver},
      {"ros2", "drives a ROS 2 base: cmd_vel out, nav_msgs/Odometry in, each action done when the odometry says so",
       &make_ros2_driver},
  }};
  return kDrivers;
}

}  // namespace engram::actuator
