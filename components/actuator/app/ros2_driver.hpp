#pragma once
// The ros2 actuator driver (actuator.driver=ros2): see ros2_driver.cpp.
#include "engram/actuator/actuator_driver.hpp"
#include "engram/runtime/config.hpp"

namespace engram::actuator {
/// Not real-time safe (the driver it makes is, once opened).
Result<std::unique_ptr<ActuatorDriver>> make_ros2_driver(const DriverContext& ctx);
/// Not real-time safe. The ros2.* keys the driver reads.
void add_ros2_driver_schema(ConfigSchema& schema);
}  // namespace engram::actuator
