#pragma once
// The actuator drivers engram-actuator can use, by name (actuator.driver).
#include <span>

#include "engram/actuator/actuator_driver.hpp"

namespace engram::actuator {
/// Not real-time safe. The registry: every driver's name, help and factory.
std::span<const DriverEntry> builtin_drivers();
}  // namespace engram::actuator
