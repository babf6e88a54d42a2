#pragma once
// The configuration keys of the simulated world: the renderer (render.*),
// the body (kinematics.*, odometry.*) and the perception profile
// (sim.profile). Shared by engram-eval, engram-demo-operator and the sim
// camera source and sim actuator driver. Not real-time safe.
#include "engram/runtime/config.hpp"
#include "engram/sim/kinematics.hpp"
#include "engram/sim/renderer.hpp"

namespace engram::sim {

/// render.*, kinematics.*, odometry.* and sim.profile keys.
void add_sim_schema(ConfigSchema& s);
RenderConfig render_config_from(const Config& c);
KinematicsConfig kinematics_config_from(const Config& c);

}  // namespace engram::sim
