#pragma once
// The in-process evaluator: the whole cognitive loop (render, features,
// memory, chain, plan, act) in one process, as fast as the machine allows,
// with ground truth to score it. Training explores from the world's start;
// then each episode teleports the robot to a seeded random reachable start,
// shows it the view at a random goal pose and lets it seek until it reaches
// the goal pose, asks for help (answered by an oracle operator's one-cycle
// overrides, or for "where am I" by the true place, if enabled) or uses
// step_limit x the optimal number of steps. The decisions come from
// planner::DecisionCycle, the class engram-planner runs.
// Not real-time code (it runs flat out); the same seed gives the same result.
#include <functional>
#include <limits>
#include <map>
#include <string>

#include "engram/clustering/memory.hpp"
#include "engram/clustering/whitener.hpp"
#include "engram/planner/decision_cycle.hpp"
#include "engram/sim/renderer.hpp"

namespace engram::sim {

struct EvalConfig {
  clustering::ClustererConfig clusterer;
  clustering::FeatureConfig features;
  /// The features' map learned from spin-away-and-back pairs while
  /// exploring (pairs = 0: off, the struct's default; the schema's is 250),
  /// as engram-clustering's MemoryService does.
  clustering::WhitenConfig whiten;
  RenderConfig render;
  KinematicsConfig kinematics;
  planner::PolicyConfig policy;
  /// Belief and ambiguity settings (chain and policy come from the fields here).
  planner::DecisionCycleConfig decision;
  std::uint32_t max_successors = 16;
  std::uint32_t train_steps = 5000;
  std::uint32_t goals = 50;
  std::uint64_t seed = 1;
  bool oracle = false;
  bool learn_in_episodes = true;
  double step_limit = 4.0;  // times the optimal steps
  /// Test aid: a perfect memory whose node is the true state (cell, heading),
  /// to check the chain, planner and policy apart from perception.
  bool oracle_memory = false;
  /// Diagnostic: one prototype per true state, the running mean of that
  /// state's views (labelled by the simulator), matched by the features:
  /// what the features allow with a perfect clusterer.
  bool labelled_memory = false;
  /// Diagnostic, with the labelled memory: after training the chain holds
  /// the transitions between the true states the robot went through (not
  /// the percepts' winners), and learning stops (learn_in_episodes must be
  /// false): what a perfectly learned chain is worth.
  bool true_chain = false;
  /// Diagnostic, with the labelled memory: the goal image is taken for the
  /// goal's true state (a perfectly recognised goal).
  bool true_goal = false;
  /// Diagnostic: print every cycle of the first N goals (true state, percept,
  /// belief and their states, action, optimal action) to stderr.
  std::uint32_t trace_goals = 0;
  /// Diagnostic (needs consolidation.history >= train_steps): a file to
  /// write the training walk to, one line per step the chain learned from:
  /// the action that led to it (255: none), the true state, then the
  /// percept's matches (node distance ...) in the final memory's ids.
  std::string walk_file;
  /// memory.goal_match_max: a goal picture farther than this from every
  /// node is of a place never seen; the robot searches for it
  /// (policy.search_steps). 0: every picture names its nearest node.
  float goal_match_max = 0;
  /// A folder to write the memory and the chain (or map) to at the end of
  /// the run (memory.mem, chain.mem): a robot's learning, to give to another.
  std::string save_memory;
  /// A folder written by save_memory to start from instead of an empty
  /// memory (with train_steps=0: no exploring at all). Every episode starts
  /// at a random pose with no belief, so the robot first finds where it is.
  std::string memory_from;
};

struct EvalResult {
  std::string world, clusterer, operator_kind;
  std::uint32_t nodes = 0, nodes_used = 0, train_steps = 0, goals = 0;
  std::uint64_t seed = 0;
  std::uint64_t whitened_at = 0;  // the view (counted from the first training step, on into the goals) at which the features' map was made (0: none)
  double success_rate = 0, goal_node_rate = 0;
  double steps_ratio_mean = 0, steps_ratio_median = 0;
  std::map<std::string, std::uint32_t> help_requests;  // by reason
  // How each goal's episode ended: reached, stopped_elsewhere (the robot
  // believed it was there), asked_for_help (no operator to answer), step_limit.
  std::map<std::string, std::uint32_t> episode_ends;
  std::uint32_t overrides = 0;
  double quantization_error = 0, topographic_error = 0;
  /// Fraction of fresh views whose node stands mostly for their own state,
  /// and how many distinct nodes three views of one state fall on (NaN for
  /// the oracle memory).
  double place_purity = std::numeric_limits<double>::quiet_NaN();
  double nodes_per_place = std::numeric_limits<double>::quiet_NaN();
  /// The share of the states reachable from the start that the robot was in
  /// at least once while training (how much of the world exploring covered).
  double coverage = std::numeric_limits<double>::quiet_NaN();
  /// Where the losses come from (NaN for the oracle memory). Each node
  /// stands for the true state most of the views it learned came from
  /// (merges followed); then: the fraction of goal images whose node stands
  /// for the goal's state, and of the seek decisions whose percept winner,
  /// and whose belief's node, stands for the true state.
  double goal_recognition = std::numeric_limits<double>::quiet_NaN();
  double percept_accuracy = std::numeric_limits<double>::quiet_NaN();
  double belief_accuracy = std::numeric_limits<double>::quiet_NaN();
  /// Lost: the steps each episode took (every one starts at a random pose
  /// with no belief) before the belief's node first stood for the true
  /// state; an episode that never got there counts all its steps, and
  /// never_localised counts them.
  double lost_steps_p50 = std::numeric_limits<double>::quiet_NaN();
  double lost_steps_p95 = std::numeric_limits<double>::quiet_NaN();
  std::uint32_t never_localised = 0;
  /// With memory_from: the steps the robot explored to find where it is
  /// before it took its first goal (belief.localise_*; -1: it did not
  /// localise first). They do not count against that goal's step limit.
  std::int64_t localise_steps = -1;
  /// Goals whose picture matched no place (memory.goal_match_max), how many
  /// of them the robot's view found while searching, and reached.
  std::uint32_t unseen_goals = 0, unseen_found = 0, unseen_reached = 0;
  /// "Which place?" questions (help_requests["ambiguous_goal"]): how many
  /// had the goal's own place among their candidates, and how many the
  /// oracle operator answered.
  std::uint32_t goal_questions_with_truth = 0, goal_questions_answered = 0;
  /// The goals reached among those whose goal image's node stands for the
  /// goal's state, and among the rest (NaN when there are none, and for the
  /// oracle memory): what the robot loses to taking the picture for another
  /// place, against what it loses on the way.
  double success_recognised = std::numeric_limits<double>::quiet_NaN();
  double success_unrecognised = std::numeric_limits<double>::quiet_NaN();
  /// Of the goal images whose node stands for another state: those whose
  /// state no node stands for (its views joined other places' nodes), and
  /// among them those whose state the robot never saw (0 for the oracle and
  /// labelled memories).
  std::uint32_t unrecognised_no_node = 0, unrecognised_never_seen = 0;
  /// Consolidation after training: expected transitions the smoother moved
  /// off the percepts' winners (0 with consolidation.history = 0).
  double relabelled = 0;
  /// The experience map (map.kind = experience; NaN or 0 without it). Each
  /// experience stands for the true state most of the sure views the map
  /// placed on it came from (the simulator's labels, counted here and never
  /// shown to the map). localisation_accuracy: the share of seek decisions
  /// whose current experience stands for the true state;
  /// experiences_per_place: experiences per state that has any;
  /// shared_experiences: the share of experiences whose views came from two
  /// or more states, each at least a fifth of them.
  std::string map_kind = "none";
  std::uint32_t experiences = 0;
  double localisation_accuracy = std::numeric_limits<double>::quiet_NaN();
  double experiences_per_place = std::numeric_limits<double>::quiet_NaN();
  double shared_experiences = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t relocalisations = 0, map_full = 0;
  std::uint64_t unmapped_steps = 0;  // steps taken while seeking from where the map had no place
  double train_steps_per_second = 0, steps_per_second = 0;
  std::uint64_t total_steps = 0;
  /// One JSON object (NaN as null).
  std::string json() const;
};

using Progress = std::function<void(const char* phase, std::uint32_t done, std::uint32_t total)>;

/// Runs one evaluation. Errors (code 2) for a configuration the world cannot take.
Result<EvalResult> run_eval(const World& world, const EvalConfig& cfg, const Progress& progress = {});

}  // namespace engram::sim
