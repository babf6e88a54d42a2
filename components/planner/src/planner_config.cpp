#include "engram/planner/planner_config.hpp"

#include <algorithm>
#include <cmath>

#include "engram/clustering/memory.hpp"

namespace engram::planner {

void add_policy_schema(ConfigSchema& s) {
  s.add_string("policy.explore", "novelty",
               "exploration rule: random, novelty (untried actions likelier), frontier (to the nearest node with an untried action), "
               "grid (to the nearest place and heading the measured motion has not been to; needs odometry)",
               {"random", "novelty", "frontier", "grid"});
  s.add_double("policy.novelty_c", 0.2, 0.001, 1e6, "novelty: chance of action a is c / (c + n(i, a))");
  s.add_string("policy.estimate", "slack", "step budget rule", {"slack", "patience"});
  s.add_double("policy.slack", 4.0, 1.0, 100.0,
               "budget = slack x the trip's best estimate so far (the least, over its decisions, of steps taken + expected steps left)");
  s.add_int("policy.min_budget", 4, 0, 100000, "steps allowed at least before asking for help");
  s.add_double("policy.p_min", 0.95, 0.01, 0.999999, "patience rule: wanted chance of success");
  s.add_int("policy.goal_hold_cycles", 2, 1, 1000,
            "new views in a row on the goal node that count as reached (the robot stops to look again)");
  s.add_string("policy.edge_cost", "log-probability", "planner edge weight", {"log-probability", "hops"});
  s.add_double("policy.hop_penalty", 0.1, 0.0, 10.0, "added to -log P per edge, so the shortest of the most probable paths wins");
  s.add_double("policy.goal_ratio", 1.0, 1.0, 10.0,
               "a goal image's nodes: every match within this x the nearest one's distance (1 = the nearest only)");
  s.add_string("policy.plan", "value",
               "value: fewest expected steps, every outcome weighed (value iteration); path: Dijkstra's most probable path",
               {"value", "path"});
  s.add_double("policy.repeat_penalty", 1.0, 0.0, 1000.0,
               "value: steps added to Q(node, action) for each time it was already tried for this goal, in the value sweeps, so a loop's nodes and the ways into it grow costlier (LRTA*; breaks loops between look-alike places)");
  s.add_double("policy.untried", 1.0, -1.0, 1000.0,
               "value, choosing over the belief's hypotheses: an action never tried at one of them costs there its best known "
               "way plus this many steps (negative: the cap, the node count), and one that knows no way is left out");
  s.add_int("policy.lookaround", 4, 0, 1000, "with no known way from here, steps taken to find a known view before asking for help");
  s.add_int("policy.value_sweeps", 8, 1, 100000, "value: most value-iteration sweeps per decision");
  s.add_int("policy.sweep_work", 60, 0, 100000,
            "value: most rows plus outcomes the sweeps read per decision, per memory node (0 = no bound); a sweep cut short goes on at "
            "the next decision, so a decision costs no more however full the chain's rows grow");
  s.add_int("policy.max_successors", 16, 1, 255, "successors kept per (node, action) in the chain");
}

void add_belief_schema(ConfigSchema& s) {
  s.add_bool("belief.enabled", true, "keep a belief over nodes (prediction through the chain, correction by the percept's matches)");
  s.add_double("belief.sharpness", 15.0, 0.0, 1000.0, "likelihood of a node: (winner's distance / its distance)^sharpness");
  s.add_double("belief.recovery", 0.05, 0.0, 1.0, "fraction of the belief taken from the percept alone each cycle");
  s.add_double("belief.ambiguous_below", 0.3, 0.0, 1.0, "seeking with the best node below this probability ...");
  s.add_int("belief.ambiguous_cycles", 8, 1, 100000, "... for this many decisions in a row: ask where the robot is");
  s.add_double("belief.localise_sure", 0.5, 0.0, 1.0,
               "started from a chain file (or a copy): goals wait, the robot exploring, until its best node has this probability ...");
  s.add_int("belief.localise_steps", 3, 1, 100000, "... for this many views in a row");
  s.add_int("belief.localise_max_steps", 100, 0, 1'000'000, "... or this many steps passed (0 = take goals at once)");
  s.add_bool("policy.ask_goal", true,
             "a goal picture that looks like several places apart: ask which one (help reason ambiguous_goal, with the views beside "
             "each), once, while going toward the nearest");
  s.add_int("policy.search_steps", 300, 0, 1'000'000,
            "a goal picture no place looks like (memory.goal_match_max): the robot explores this many steps at most to find it, "
            "then asks for help (0: it asks at once)");
  s.add_bool("chain.inverse_spins", true,
             "when the chain learns a spin's outcome it also learns the opposite spin's way back (a spin in place is undone by the "
             "opposite one)");
  s.add_int("consolidation.history", 0, 0, 65'536,
            "steps of experience kept to re-learn the chain from when exploring ends (0 = off; not real-time: the planner's cycle that "
            "ends exploring is late by about 10 ms per 1000 steps)");
  s.add_int("consolidation.iterations", 4, 1, 100, "expectation-maximisation iterations per consolidation");
  s.add_double("consolidation.unseen", 0.05, 0.0, 10.0, "pseudo-count of a transition never counted, while consolidating");
}

void add_map_schema(ConfigSchema& s) {
  s.add_string("map.kind", "none",
               "experience: where the robot is comes from its views and its measured motion (an experience map), and the chain, "
               "the plans and the goals are over experiences (experimental: not yet better than none, see docs/experience-map.md); "
               "lattice: the same, with poses on the lattice of the robot's own moves (a forward is one cell, a spin one heading; "
               "experimental, see docs/experience-map.md); "
               "none: the chain over the memory's appearance nodes",
               {"experience", "lattice", "none"});
  s.add_int("map.capacity", 1024, 4, 65'536, "experiences the map keeps at most (the per-cycle cost grows with it)");
  s.add_int("map.hypotheses", 32, 1, static_cast<std::int64_t>(map::kMaxHypotheses), "pose hypotheses kept");
  s.add_double("map.match_radius_m", 0.25, 0.001, 100.0,
               "path integration lands on an experience within this distance (about half a forward step) ...");
  s.add_double("map.match_angle_deg", 22.5, 0.1, 180.0, "... and within this heading (about half a spin)");
  s.add_double("map.view_decay", 0.5, 0.01, 0.99, "an experience's view likelihood: this ^ the rank of its best node among the matches");
  s.add_double("map.new_place", 0.25, 1e-6, 1.0, "the view likelihood of a place not yet mapped");
  s.add_double("map.slip", 0.05, 0.0, 0.5, "share of the belief that stays put after an action (the wheels moved, the body did not)");
  s.add_double("map.overshoot", 0.0, 0.0, 0.5, "share of the belief that moves twice the measured motion (the body slid on; see docs/experience-map.md)");
  s.add_double("map.recovery", 0.05, 0.0, 1.0, "share of the belief given each cycle to the experiences the view alone names");
  s.add_double("map.sure", 0.5, 0.0, 0.999, "the best hypothesis above this share is where the robot is (experiences and links are learned)");
  s.add_double("map.create_sure", 0.5, 0.0, 0.999, "a place not yet mapped above this share becomes an experience");
  s.add_int("map.relax_links", 64, 0, 1'000'000, "links relaxed per decision cycle (loop closures correct the poses)");
  s.add_bool("map.view_led", true, "where no link leads, the places the view names (and a new place), placed in the links' local frame, not by the global poses");
  s.add_double("map.landing_share", 0.5, 0.0, 1.0, "map.view_led: the share of the belief the experience the global poses land on takes (the view's places and a new place share the rest)");
  s.add_int("map.local_hops", 12, 1, 64, "map.view_led: the local frame reaches this many links");
  s.add_double("map.relax_rate", 0.5, 0.0, 1.0, "share of a link's pose error corrected per relaxation");
  s.add_double("map.nominal_forward_m", 0.5, 0.0, 100.0, "the forward distance assumed when the actuator reports no odometry");
  s.add_double("map.nominal_turn_deg", 45.0, 0.0, 180.0,
               "the spin assumed when the actuator reports no odometry; map.kind=lattice: the spin, 45 or 90 (8 or 4 headings)");
  s.add_double("map.view_prior", 3.0, 0.0, 1000.0,
               "map.kind=lattice: pseudo-views of a place; its view likelihood is smoothed toward how often the memory's node is seen anywhere");
  s.add_double("map.view_temper", 0.5, 0.01, 1.0, "map.kind=lattice: the exponent of the view likelihood (views of one place vary)");
  s.add_double("map.parity_miss", 1e-3, 1e-9, 1.0,
               "map.kind=lattice: the likelihood of a forward whose measured length says the body faces a diagonal where the lattice says an axis, or the reverse");
  s.add_int("map.grid_cells", 256, 16, 4096,
            "policy.explore=grid: cells per side of the dead-reckoned grid (it wraps; 256 cells of half a step is 64 steps)");
  s.add_double("map.grid_cell_m", 0.0, 0.0, 100.0, "policy.explore=grid: the grid's cell side (0: half the first forward measured)");
  s.add_int("map.grid_forget", 0, 0, 100'000'000, "policy.explore=grid: a visit counts for this many steps (0: for ever); older ground is new again");
  s.add_bool("map.grid_lattice", false,
             "policy.explore=grid with map.kind=none: place the grid where a lattice filter (map.kind=lattice's, for the pose only) "
             "puts the robot, so that the views correct the wheels' slips");
  s.add_int("map.grid_search", 40'000, 16, 4'000'000, "policy.explore=grid: states the search for the nearest unvisited one reads at most per decision");
}

void map_config_into(const Config& c, DecisionCycleConfig& d) {
  map::MapConfig& m = d.map;
  const std::string kind = c.get_string("map.kind");
  m.kind = kind == "experience" ? map::MapKind::Experience : kind == "lattice" ? map::MapKind::Lattice : map::MapKind::None;
  m.headings = static_cast<std::uint32_t>(std::lround(360.0 / std::max(1.0, c.get_double("map.nominal_turn_deg"))));
  m.view_prior = c.get_double("map.view_prior");
  m.view_temper = c.get_double("map.view_temper");
  m.parity_miss = c.get_double("map.parity_miss");
  m.capacity = static_cast<std::uint32_t>(c.get_int("map.capacity"));
  m.hypotheses = static_cast<std::uint32_t>(c.get_int("map.hypotheses"));
  m.match_radius_m = static_cast<float>(c.get_double("map.match_radius_m"));
  m.match_angle_deg = static_cast<float>(c.get_double("map.match_angle_deg"));
  m.view_decay = c.get_double("map.view_decay");
  m.new_place = c.get_double("map.new_place");
  m.slip = c.get_double("map.slip");
  m.overshoot = c.get_double("map.overshoot");
  m.recovery = c.get_double("map.recovery");
  m.sure = c.get_double("map.sure");
  m.create_sure = c.get_double("map.create_sure");
  m.relax_links = static_cast<std::uint32_t>(c.get_int("map.relax_links"));
  m.relax_rate = static_cast<float>(c.get_double("map.relax_rate"));
  m.view_led = c.get_bool("map.view_led");
  m.landing_share = c.get_double("map.landing_share");
  m.local_hops = static_cast<std::uint32_t>(c.get_int("map.local_hops"));
  d.grid.size = static_cast<std::uint32_t>(c.get_int("map.grid_cells"));
  d.grid.cell_m = static_cast<float>(c.get_double("map.grid_cell_m"));
  d.grid.search_budget = static_cast<std::uint32_t>(c.get_int("map.grid_search"));
  d.grid.forget = static_cast<std::uint32_t>(c.get_int("map.grid_forget"));
  d.grid_lattice = c.get_bool("map.grid_lattice");
  d.nominal_forward_m = static_cast<float>(c.get_double("map.nominal_forward_m"));
  d.nominal_turn_rad = static_cast<float>(c.get_double("map.nominal_turn_deg") * 3.14159265358979323846 / 180.0);
}

void belief_config_into(const Config& c, DecisionCycleConfig& d) {
  d.use_belief = c.get_bool("belief.enabled");
  d.belief.sharpness = c.get_double("belief.sharpness");
  d.belief.recovery = c.get_double("belief.recovery");
  d.ambiguous_below = c.get_double("belief.ambiguous_below");
  d.ambiguous_cycles = static_cast<std::uint32_t>(c.get_int("belief.ambiguous_cycles"));
  d.localise_sure = c.get_double("belief.localise_sure");
  d.localise_steps = static_cast<std::uint32_t>(c.get_int("belief.localise_steps"));
  d.localise_max_steps = static_cast<std::uint32_t>(c.get_int("belief.localise_max_steps"));
  d.search_steps = static_cast<std::uint32_t>(c.get_int("policy.search_steps"));
  d.ask_goal = c.get_bool("policy.ask_goal");
  d.consolidation.history = static_cast<std::uint32_t>(c.get_int("consolidation.history"));
  d.consolidation.iterations = static_cast<std::uint32_t>(c.get_int("consolidation.iterations"));
  d.consolidation.unseen = c.get_double("consolidation.unseen");
  d.consolidation.sharpness = d.belief.sharpness;
  d.goal_ratio = c.get_double("policy.goal_ratio");
  d.inverse_spins = c.get_bool("chain.inverse_spins");
}

PolicyConfig policy_config_from(const Config& c) {
  PolicyConfig p;
  const std::string explore = c.get_string("policy.explore");
  p.explore = explore == "random"     ? ExploreRule::Random
              : explore == "frontier" ? ExploreRule::Frontier
              : explore == "grid"     ? ExploreRule::Grid
                                      : ExploreRule::Novelty;
  p.novelty_c = c.get_double("policy.novelty_c");
  p.estimate = c.get_string("policy.estimate") == "patience" ? EstimateRule::Patience : EstimateRule::Slack;
  p.slack = c.get_double("policy.slack");
  p.min_budget = static_cast<std::uint32_t>(c.get_int("policy.min_budget"));
  p.p_min = c.get_double("policy.p_min");
  p.goal_hold_cycles = static_cast<std::uint32_t>(c.get_int("policy.goal_hold_cycles"));
  p.edge_cost = c.get_string("policy.edge_cost") == "hops" ? EdgeCost::Hops : EdgeCost::LogProbability;
  p.hop_penalty = static_cast<float>(c.get_double("policy.hop_penalty"));
  p.plan = c.get_string("policy.plan") == "path" ? PlanRule::Path : PlanRule::Value;
  p.value_sweeps = static_cast<std::uint32_t>(c.get_int("policy.value_sweeps"));
  p.sweep_work = static_cast<std::uint32_t>(c.get_int("policy.sweep_work"));
  p.repeat_penalty = c.get_double("policy.repeat_penalty");
  p.untried = c.get_double("policy.untried");
  p.lookaround = static_cast<std::uint32_t>(c.get_int("policy.lookaround"));
  return p;
}

/// Not real-time safe. engram-planner's configuration keys.
void add_planner_schema(ConfigSchema& schema) {
  clustering::add_capacity_schema(schema);
  schema.add_int("planner.actions", 3, 1, 4, "learnable actions: 3 (forward, spin_left, spin_right) or 4 (+ back)");
  schema.add_string("planner.chain_file", "", "chain file (with map.kind=experience: map file) to load at start and save to (empty = none)");
  schema.add_double("planner.save_period_s", 30.0, 0.5, 86400.0, "how often the chain is saved");
  schema.add_string("planner.mode", "idle", "mode at start, unless one was saved beside the chain file (the operator's last)",
                    {"idle", "explore", "seek", "teleop"});
  schema.add_bool("planner.learn", true, "learn transitions (hri/mode can change it)");
  schema.add_int("planner.seed", 1, 0, 2'000'000'000, "seed of the exploration");
  schema.add_double("planner.perception_timeout_s", 2.0, 0.05, 3600.0, "no percept for this long: stop and ask for help");
  schema.add_double("planner.action_timeout_s", 2.0, 0.05, 3600.0, "no outcome for an action for this long: give up on it");
  add_policy_schema(schema);
  add_belief_schema(schema);
  add_map_schema(schema);
}

/// Not real-time safe. The decision cycle as configured.
DecisionCycleConfig decision_config_from(const Config& cfg) {
  DecisionCycleConfig dc;
  dc.chain = ChainConfig{static_cast<std::uint32_t>(cfg.get_int("memory.nodes")),
                         static_cast<std::uint32_t>(cfg.get_int("planner.actions")),
                         static_cast<std::uint32_t>(cfg.get_int("policy.max_successors"))};
  dc.policy = policy_config_from(cfg);
  dc.policy.actions = dc.chain.actions;
  dc.policy.seed = static_cast<std::uint64_t>(cfg.get_int("planner.seed"));
  belief_config_into(cfg, dc);
  dc.learning = cfg.get_bool("planner.learn");
  dc.perception_timeout_ns = static_cast<std::int64_t>(cfg.get_double("planner.perception_timeout_s") * 1e9);
  dc.action_timeout_ns = static_cast<std::int64_t>(cfg.get_double("planner.action_timeout_s") * 1e9);
  map_config_into(cfg, dc);
  return dc;
}

/// planner.mode as a Mode.
Mode start_mode_from(const Config& cfg) {
  const std::string m = cfg.get_string("planner.mode");
  return m == "explore" ? Mode::Explore : m == "seek" ? Mode::Seek : m == "teleop" ? Mode::Teleop : Mode::Idle;
}


}  // namespace engram::planner
