#include "engram/sim/eval_config.hpp"

namespace engram::sim {

void add_sim_schema(ConfigSchema& s) {
  s.add_int("render.width", 160, 8, 640, "rendered view width");
  s.add_int("render.height", 120, 6, 480, "rendered view height");
  s.add_double("render.fov_deg", 70.0, 10.0, 170.0, "horizontal field of view");
  s.add_string("sim.profile", "realistic",
               "realistic: the noise, drift, slip and jitter keys apply; ideal: all of them are 0 (exact repeats)",
               {"realistic", "ideal"});
  s.add_double("render.noise", 4.0, 0.0, 100.0, "pixel noise std-dev (grey levels)");
  s.add_double("render.drift", 0.2, 0.0, 0.9, "lighting drift amplitude (fraction of brightness)");
  s.add_double("render.drift_period", 2000.0, 1.0, 1e9, "frames per lighting drift cycle");
  s.add_int("kinematics.headings", 8, 4, 8, "headings: 8 or 4");
  s.add_bool("kinematics.allow_back", false, "enable the back action");
  s.add_double("kinematics.slip", 0.05, 0.0, 1.0, "probability an action slips (nothing or overshoot)");
  s.add_double("kinematics.position_jitter", 0.1, 0.0, 0.4, "std-dev of the rest position off the cell centre (fraction of a cell)");
  s.add_double("kinematics.heading_jitter_deg", 3.0, 0.0, 15.0, "std-dev of the rest heading off the nominal one (degrees)");
}

namespace {
bool ideal(const Config& c) { return c.get_string("sim.profile") == "ideal"; }
}  // namespace

RenderConfig render_config_from(const Config& c) {
  RenderConfig r;
  r.width = static_cast<int>(c.get_int("render.width"));
  r.height = static_cast<int>(c.get_int("render.height"));
  r.fov_deg = c.get_double("render.fov_deg");
  r.noise = ideal(c) ? 0.0 : c.get_double("render.noise");
  r.drift = ideal(c) ? 0.0 : c.get_double("render.drift");
  r.drift_period = c.get_double("render.drift_period");
  return r;
}

KinematicsConfig kinematics_config_from(const Config& c) {
  KinematicsConfig k;
  k.headings = static_cast<int>(c.get_int("kinematics.headings"));
  k.allow_back = c.get_bool("kinematics.allow_back");
  k.slip = ideal(c) ? 0.0 : c.get_double("kinematics.slip");
  k.position_jitter = ideal(c) ? 0.0 : c.get_double("kinematics.position_jitter");
  k.heading_jitter_deg = ideal(c) ? 0.0 : c.get_double("kinematics.heading_jitter_deg");
  return k;
}

void add_policy_schema(ConfigSchema& s) {
  s.add_string("policy.explore", "novelty", "exploration rule", {"random", "novelty"});
  s.add_double("policy.novelty_c", 0.2, 0.001, 1e6, "novelty: chance of action a is c / (c + n(i, a))");
  s.add_string("policy.estimate", "slack", "step budget rule", {"slack", "patience"});
  s.add_double("policy.slack", 2.0, 1.0, 100.0, "budget = plan length x slack");
  s.add_int("policy.min_budget", 4, 0, 100000, "steps allowed at least before asking for help");
  s.add_double("policy.p_min", 0.95, 0.01, 0.999999, "patience rule: wanted chance of success");
  s.add_int("policy.goal_hold_cycles", 1, 1, 1000, "cycles on the goal node that count as reached");
  s.add_string("policy.edge_cost", "log-probability", "planner edge weight", {"log-probability", "hops"});
  s.add_double("policy.hop_penalty", 0.1, 0.0, 10.0, "added to -log P per edge, so the shortest of the most probable paths wins");
  s.add_int("policy.max_successors", 16, 1, 255, "successors kept per (node, action) in the chain");
}

void add_belief_schema(ConfigSchema& s) {
  s.add_bool("belief.enabled", true, "keep a belief over nodes (prediction through the chain, correction by the percept's matches)");
  s.add_double("belief.sharpness", 15.0, 0.0, 1000.0, "likelihood of a node: (winner's distance / its distance)^sharpness");
  s.add_double("belief.recovery", 0.05, 0.0, 1.0, "fraction of the belief taken from the percept alone each cycle");
  s.add_double("belief.ambiguous_below", 0.3, 0.0, 1.0, "seeking with the best node below this probability ...");
  s.add_int("belief.ambiguous_cycles", 8, 1, 100000, "... for this many decisions in a row: ask where the robot is");
}

void belief_config_into(const Config& c, planner::DecisionCycleConfig& d) {
  d.use_belief = c.get_bool("belief.enabled");
  d.belief.sharpness = c.get_double("belief.sharpness");
  d.belief.recovery = c.get_double("belief.recovery");
  d.ambiguous_below = c.get_double("belief.ambiguous_below");
  d.ambiguous_cycles = static_cast<std::uint32_t>(c.get_int("belief.ambiguous_cycles"));
}

planner::PolicyConfig policy_config_from(const Config& c) {
  planner::PolicyConfig p;
  p.explore = c.get_string("policy.explore") == "random" ? planner::ExploreRule::Random : planner::ExploreRule::Novelty;
  p.novelty_c = c.get_double("policy.novelty_c");
  p.estimate = c.get_string("policy.estimate") == "patience" ? planner::EstimateRule::Patience : planner::EstimateRule::Slack;
  p.slack = c.get_double("policy.slack");
  p.min_budget = static_cast<std::uint32_t>(c.get_int("policy.min_budget"));
  p.p_min = c.get_double("policy.p_min");
  p.goal_hold_cycles = static_cast<std::uint32_t>(c.get_int("policy.goal_hold_cycles"));
  p.edge_cost = c.get_string("policy.edge_cost") == "hops" ? planner::EdgeCost::Hops : planner::EdgeCost::LogProbability;
  p.hop_penalty = static_cast<float>(c.get_double("policy.hop_penalty"));
  return p;
}

}  // namespace engram::sim
