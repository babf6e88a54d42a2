#pragma once
// The simulated body as an actuator driver: each action moves it through
// the world's kinematics (slip, bumps, pose jitter), and it reports its pose
// to the BodySink (engram-actuator publishes it on sim/pose, which the sim
// camera renders from). An action is done `actuator.action_s` after it began.
// Built in library engram_actuator_sim, with ENGRAM_SIM_DRIVERS.
#include "engram/actuator/actuator_driver.hpp"
#include "engram/runtime/config.hpp"

namespace engram::actuator {

/// Not real-time safe. Reads actuator.world, actuator.seed, actuator.action_s
/// and the kinematics.* keys.
Result<std::unique_ptr<ActuatorDriver>> make_sim_driver(const DriverContext& ctx);
/// Not real-time safe. The keys the sim driver reads (actuator.world,
/// actuator.seed, kinematics.*, odometry.*, sim.profile).
void add_sim_driver_keys(ConfigSchema& s);

}  // namespace engram::actuator
