#pragma once
// The simulated body as an actuator driver: each action moves it through
// the world's kinematics (slip, bumps, pose jitter), and it reports its pose
// to the BodySink (engram-actuator publishes it on sim/pose, which the sim
// camera renders from). An action is done `actuator.action_s` after it began.
#include "engram/actuator/actuator_driver.hpp"

namespace engram::sim {

/// Not real-time safe. Reads actuator.world, actuator.seed, actuator.action_s
/// and the kinematics.* keys.
Result<std::unique_ptr<actuator::ActuatorDriver>> make_sim_actuator(const actuator::DriverContext& ctx);

}  // namespace engram::sim
