#pragma once
// The configuration keys of the decision cycle (policy.*, belief.*), shared
// by engram-planner and engram-eval so that both read the same settings the
// same way. Not real-time safe.
#include "engram/planner/decision_cycle.hpp"
#include "engram/runtime/config.hpp"

namespace engram::planner {

/// Not real-time safe. engram-planner's keys: memory.nodes, planner.*, and
/// those of the policy, the belief and the map.
void add_planner_schema(ConfigSchema& schema);
/// Not real-time safe. The decision cycle as engram-planner's keys configure it.
DecisionCycleConfig decision_config_from(const Config& cfg);
/// planner.mode as a Mode.
Mode start_mode_from(const Config& cfg);

/// policy.* keys.
void add_policy_schema(ConfigSchema& s);
PolicyConfig policy_config_from(const Config& c);
/// belief.* keys (the decision cycle's belief and ambiguity rule).
void add_belief_schema(ConfigSchema& s);
void belief_config_into(const Config& c, DecisionCycleConfig& d);
/// map.* keys (the experience map).
void add_map_schema(ConfigSchema& s);
void map_config_into(const Config& c, DecisionCycleConfig& d);

}  // namespace engram::planner
