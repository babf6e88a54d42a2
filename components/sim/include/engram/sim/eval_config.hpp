#pragma once
// The configuration keys of the simulator and evaluator (shared by
// engram-eval and the components' sim drivers). Not real-time safe.
#include "engram/runtime/config.hpp"
#include "engram/sim/evaluator.hpp"

namespace engram::sim {

/// render.*, kinematics.* keys.
void add_sim_schema(ConfigSchema& s);
RenderConfig render_config_from(const Config& c);
KinematicsConfig kinematics_config_from(const Config& c);
/// policy.* keys.
void add_policy_schema(ConfigSchema& s);
planner::PolicyConfig policy_config_from(const Config& c);
/// belief.* keys (the decision cycle's belief and ambiguity rule).
void add_belief_schema(ConfigSchema& s);
void belief_config_into(const Config& c, planner::DecisionCycleConfig& d);

}  // namespace engram::sim
