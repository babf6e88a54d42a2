#pragma once
// The configuration keys of the simulator (shared by engram-eval and the
// components' sim drivers); the decision cycle's keys are in
// engram/planner/planner_config.hpp. Not real-time safe.
#include "engram/runtime/config.hpp"
#include "engram/planner/planner_config.hpp"
#include "engram/sim/evaluator.hpp"

namespace engram::sim {

/// render.*, kinematics.* keys.
void add_sim_schema(ConfigSchema& s);
RenderConfig render_config_from(const Config& c);
KinematicsConfig kinematics_config_from(const Config& c);

}  // namespace engram::sim
