// The registry of actuator drivers. A new driver is one file with its
// factory, and one line here.
#include "drivers.hpp"

#include "ros2_driver.hpp"
#if ENGRAM_SIM_DRIVERS
#include "engram/actuator/sim_driver.hpp"
#endif

namespace engram::actuator {

std::span<const DriverEntry> builtin_drivers() {
  static const DriverEntry kDrivers[] = {
#if ENGRAM_SIM_DRIVERS
      {"sim", "moves the simulated body and publishes sim/pose", &make_sim_driver, &add_sim_driver_keys},
#endif
      {"log", "prints each action", &make_log_driver},
      {"ros2", "drives a ROS 2 base: cmd_vel out, nav_msgs/Odometry in, each action done when the odometry says so",
       &make_ros2_driver, &add_ros2_driver_schema},
  };
  return kDrivers;
}

}  // namespace engram::actuator
