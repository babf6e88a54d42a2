#pragma once
// DecisionCycle: everything the planner does in one decision cycle, as a
// library class stepped with its inputs and the time, so that engram-planner
// (over DDS) and engram-eval (in process, against the simulator) run the same
// code. Per step:
//  1. the last action's outcome: learned (chain.record) only from a percept
//     whose frame was captured after the actuator reported the action done;
//     until then the cycle waits (decided = false), up to action_timeout;
//  2. the belief: predicted through the chain with the action taken, then
//     corrected by a new percept's best matches;
//  3. the robot is unsure where it is (the best node's probability below
//     ambiguous_below for ambiguous_cycles seek decisions in a row): it stops
//     and asks, reason Ambiguous, with the top candidates; locate() answers;
//  4. the policy decides (override / help / explore / seek) from the belief's
//     most probable node.
// A robot that starts from a chain (or map) it did not learn here, at an
// unknown pose (begin_localising: a file loaded, another robot's copy),
// first finds where it is: while seeking, it explores until its best node's
// probability has been at least localise_sure for localise_steps views in
// a row (or localise_max_steps passed), and only then goes for the goal,
// whose step budget starts then.
// With consolidation.history > 0 each view it learns from or acts on is also
// kept in a fixed ring, and consolidate() (not real-time) re-learns the chain
// from it (consolidation.hpp).
// Merges from the memory (apply_merge) keep the chain, the belief, the ring
// and every node id held here in step with the memory's ids.
//
// With map.kind = experience (engram_map's ExperienceMap) the states are
// experiences instead of appearance nodes: each outcome's view and the
// motion the body measured (ActuatorInput::odometry) go to the map, which
// says where the robot is; the chain counts the map's links between
// experiences, the policy plans over them from the map's hypotheses, a goal
// picture names the experiences whose views it matches, and locate() takes
// an experience. The belief over nodes is not used. The memory's merges
// reach the map's views only.
//
// Threading: one thread (the planner loop, or the evaluator). Everything but
// the constructor and consolidate() is real-time safe: no allocation, no
// locks, no exceptions.
#include <array>
#include <cstdint>

#include "engram/map/experience_map.hpp"
#include "engram/map/motion_grid.hpp"
#include "engram/planner/belief.hpp"
#include "engram/planner/consolidation.hpp"
#include "engram/planner/markov_chain.hpp"
#include "engram/planner/policy.hpp"

namespace engram::planner {

inline constexpr std::size_t kMaxMatches = clustering::kMaxMatches;  // a percept's best matches
inline constexpr std::size_t kMaxCandidates = 8;  // places offered in an ambiguous help request

struct DecisionCycleConfig {
  ChainConfig chain;
  PolicyConfig policy;
  BeliefConfig belief;
  ConsolidationConfig consolidation;  // history kept, and how consolidate() re-learns the chain from it
  bool use_belief = true;          // false: decide from the percept's winner alone
  double ambiguous_below = 0.3;    // best node's probability under this ...
  std::uint32_t ambiguous_cycles = 8;  // ... for this many seek decisions in a row: ask where it is
  /// Localisation before goals (begin_localising): sure at this probability ...
  double localise_sure = 0.5;
  std::uint32_t localise_steps = 3;       // ... for this many views in a row
  std::uint32_t localise_max_steps = 100;  // then it seeks anyway (and asks, if unsure); 0: never localise first
  // A goal picture that no place looks like (set_unknown_goal): while
  // seeking, the robot explores for up to this many steps to find it (the
  // memory says when a view is the place: set_goal), then asks for help (no
  // path). 0: it asks at once.
  std::uint32_t search_steps = 300;
  // A goal picture that looks like several places apart (its nearest nodes
  // within goal_ratio, and not the headings of one place): ask which one
  // (help reason AmbiguousGoal), once, while going on toward the nearest
  // of them; an answer (set_goal(node)) narrows the goal to it.
  bool ask_goal = true;
  std::int64_t perception_timeout_ns = 2'000'000'000;
  std::int64_t action_timeout_ns = 2'000'000'000;
  /// A spin in place is undone by the opposite spin: when the chain learns
  /// (i, spin left) -> j it also learns (j, spin right) -> i, and the
  /// reverse (chain.inverse_spins).
  bool inverse_spins = true;
  bool learning = true;
  double goal_ratio = 1.0;  // goal nodes: matches within this x the nearest distance (1 = the nearest only)
  /// kind = none: the chain over appearance nodes (as before the map). The
  /// chain's node count is then the memory's; with experience, the map's capacity.
  map::MapConfig map{};
  map::MotionGridConfig grid{};  // policy.explore=grid: the dead-reckoned grid exploring covers
  /// policy.explore=grid with map.kind=none: the grid is placed where a
  /// lattice filter of its own (map.kind=lattice's, for the pose only) puts
  /// the robot, so the views correct the slips that dead reckoning cannot.
  bool grid_lattice = false;
  /// The motion assumed for an action whose actuator reports no odometry
  /// (a driver that cannot measure it): metres forward, radians turned.
  float nominal_forward_m = 0.5f, nominal_turn_rad = 0.7853982f;
};

struct PerceptInput {
  std::uint64_t frame_seq = 0;
  std::int64_t frame_stamp_ns = 0;  // capture time
  std::int64_t frame_taken_ns = 0;  // hop stamps, passed on to the command (see msg::HOPS)
  std::int64_t published_ns = 0;
  std::int64_t taken_ns = 0;        // when the planner took this percept
  std::uint32_t node = clustering::kNoNode;  // the memory's winner
  std::array<clustering::Match, kMaxMatches> matches{};  // nearest first; matches[0] is the winner
  std::uint32_t match_count = 0;
};

struct ActuatorInput {
  std::uint64_t command_seq = 0;
  bool done = false;
  std::int64_t done_stamp_ns = 0;
  /// The motion the body measured for the finished action (wheel odometry);
  /// has_odometry false: the driver measures nothing (the nominal motion is assumed).
  bool has_odometry = false;
  map::Odometry odometry{};
  /// A fresh state saying the body is still carrying out command_seq (done
  /// false): the wait for its outcome starts again (a real base's 0.5 m takes seconds).
  bool moving = false;
};

struct CycleInput {
  std::int64_t now_ns = 0;
  const PerceptInput* percept = nullptr;  // the latest percept; null when none has come yet
  bool percept_fresh = false;             // it arrived since the last step
  const ActuatorInput* actuator = nullptr;  // the latest actuator state; null when none
  bool has_override = false;
  Action override_action = Action::Stop;
};

struct CycleOutput {
  bool decided = false;  // false: waiting for the last action's outcome (publish nothing)
  std::uint64_t decision_seq = 0;
  Decision decision;
  std::uint32_t node = clustering::kNoNode;  // where the robot believes it is
  float node_probability = 0;
  std::uint64_t frame_seq = 0;
  std::int64_t frame_stamp_ns = 0;
  std::int64_t frame_taken_ns = 0, percept_published_ns = 0, percept_taken_ns = 0;  // the percept's hop stamps
  /// Ambiguous help requests: the most probable places, most probable first.
  std::array<Hypothesis, kMaxCandidates> candidates{};
  std::uint32_t candidate_count = 0;
  /// AmbiguousGoal: the views beside each candidate, turned left and right
  /// (the chain's likeliest outcome of a spin; kNoNode: not known).
  std::array<std::uint32_t, kMaxCandidates> candidate_left{}, candidate_right{};
};

class DecisionCycle {
 public:
  /// Not real-time safe.
  explicit DecisionCycle(const DecisionCycleConfig& cfg);

  /// Real-time safe. The memory merged `removed` into `kept`; `moved` took id `removed`.
  void apply_merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept;
  /// Real-time safe.
  void set_mode(Mode m, bool learning) noexcept;
  /// Real-time safe. A goal node (step budget and help state start afresh).
  void set_goal(std::uint32_t node) noexcept;
  /// Real-time safe. The goal from a goal image's best matches (nearest
  /// first): every node within goal_ratio x the nearest one's distance, up
  /// to kMaxGoalNodes. A place the memory keeps in two nodes is then reached
  /// by either.
  void set_goal(std::span<const clustering::Match> matches) noexcept;
  void clear_goal() noexcept;
  /// Real-time safe. The memory's node ids no longer mean what the chain,
  /// the belief and the goal took them for (a lost merge, a memory that
  /// restarted from an older file): forget all three and learn again.
  void forget_memory() noexcept;
  /// Real-time safe. The memory restarted from an older file and the chain
  /// went back to what it was then (ChainRollback, on chain()): the belief,
  /// the goal and the ring of views named nodes of the memory that was
  /// lost, and go; the robot finds where it is again before goals
  /// (begin_localising). With map.kind=experience, as forget_memory().
  void rolled_back() noexcept;
  /// Real-time safe. The goal image matches nothing in memory: while
  /// seeking, the robot explores for it for up to search_steps steps (the
  /// place found is given with set_goal), then asks for help (no path).
  void set_unknown_goal() noexcept;
  /// Real-time safe. While searching: the memory says the view now is the
  /// place the goal picture shows (node): that is the goal, and the robot
  /// is there.
  void found_goal(std::uint32_t node) noexcept;
  /// Real-time safe. Exploring for a goal picture no place looks like.
  bool searching() const noexcept { return unknown_goal_ && search_taken_ < cfg_.search_steps; }
  /// Steps explored for unknown goals so far, and searches begun.
  std::uint64_t search_steps_taken() const noexcept { return search_total_; }
  std::uint64_t searches() const noexcept { return searches_; }
  /// "Which place?" questions asked (AmbiguousGoal).
  std::uint64_t goal_questions() const noexcept { return goal_questions_; }
  /// Real-time safe. The chain's likeliest outcome of `action` from `node` (kNoNode: none known).
  std::uint32_t likeliest(std::uint32_t node, Action action) const noexcept;
  /// Real-time safe. A person says where the robot is: the belief becomes that node.
  void locate(std::uint32_t node) noexcept;
  /// Real-time safe. The body was carried elsewhere: forget the action in flight and the belief.
  void relocated() noexcept;
  /// Real-time safe. The robot is somewhere in a chain (or map) it did not
  /// learn on this run: goals wait until it knows where (see above).
  void begin_localising() noexcept;
  /// Still finding where it is (goals wait).
  bool localising() const noexcept { return localising_; }
  /// Decisions spent localising since the last begin_localising().
  std::uint32_t localise_steps_taken() const noexcept { return localise_taken_; }
  /// Real-time safe. Decision seqs continue from here (the planner starts them at the wall clock).
  void set_decision_seq(std::uint64_t seq) noexcept { seq_ = seq; }

  /// NOT real-time safe (allocates; milliseconds per thousand steps of
  /// history): re-learns the chain from the kept history (see
  /// consolidation.hpp). Call it between cycles, not inside one.
  ConsolidationStats consolidate();
  const History& history() const noexcept { return history_; }

  /// Real-time safe. One decision cycle.
  const CycleOutput& step(const CycleInput& in) noexcept;

  Mode mode() const noexcept { return policy_.mode(); }
  bool learning() const noexcept { return cfg_.learning; }
  const DecisionCycleConfig& config() const noexcept { return cfg_; }
  std::uint32_t goal() const noexcept { return policy_.goal(); }
  const MarkovChain& chain() const noexcept { return chain_; }
  MarkovChain& chain() noexcept { return chain_; }
  const Belief& belief() const noexcept { return belief_; }
  const Policy& policy() const noexcept { return policy_; }
  bool uses_map() const noexcept { return cfg_.map.kind != map::MapKind::None; }
  const map::ExperienceMap& experience_map() const noexcept { return map_; }
  /// Where exploring has been (policy.explore=grid): the dead-reckoned grid.
  const map::MotionGrid& motion_grid() const noexcept { return grid_; }
  map::ExperienceMap& experience_map() noexcept { return map_; }
  /// Outcomes whose actuator reported no odometry (the nominal motion was assumed).
  std::uint64_t nominal_motions() const noexcept { return nominal_motions_; }
  /// Steps taken while seeking from where the map has no place (the map
  /// full, or new ground): the robot steps on instead of standing still.
  std::uint64_t unmapped_steps() const noexcept { return unmapped_steps_; }
  std::uint64_t learned() const noexcept { return learned_; }
  std::uint64_t unconfirmed() const noexcept { return unconfirmed_; }
  std::uint64_t ambiguous_asked() const noexcept { return ambiguous_asked_; }

 private:
  void forget_ids() noexcept;  // the belief, the goal, the ring: what named the memory's nodes
  void correct_with(const PerceptInput& p) noexcept;
  // The chain learns from -(the action in flight)-> to, and with
  // inverse_spins the opposite spin's way back.
  void learn_outcome(std::uint32_t from, std::uint32_t to) noexcept;
  void map_outcome(const PerceptInput& p, const ActuatorInput& act) noexcept;
  void map_view(const PerceptInput& p) noexcept;

  DecisionCycleConfig cfg_;
  std::uint64_t last_decided_frame_ = 0;  // the frame the last decision saw
  bool decided_any_ = false;
  MarkovChain chain_;
  map::ExperienceMap map_;
  map::MotionGrid grid_;  // policy.explore=grid; a small unused one otherwise
  map::ExperienceMap pose_map_;  // grid_lattice: the lattice that places the grid; a small unused one otherwise
  bool pose_lattice_ = false;
  std::uint64_t unmapped_steps_ = 0;  // steps taken while seeking where the map has no place
  bool grid_visited_ = false;  // the first view's state is marked
  bool grid_blind_ = false;    // an action finished without odometry: the grid cannot follow
  std::uint64_t map_frame_ = 0;  // the last frame the map saw
  bool map_fed_ = false;
  std::uint64_t nominal_motions_ = 0;
  Policy policy_;
  Belief belief_;
  History history_;
  std::uint8_t linked_action_ = History::kBreak;  // the action whose outcome the current percept is
  CycleOutput out_;
  std::uint64_t seq_ = 0;
  bool started_ = false;
  std::int64_t last_percept_ns_ = 0;
  std::uint64_t corrected_frame_ = 0;
  bool corrected_any_ = false;
  bool in_flight_ = false;
  std::uint64_t in_flight_seq_ = 0;
  Action in_flight_action_ = Action::Stop;
  std::int64_t in_flight_since_ = 0;
  std::uint32_t prev_node_ = clustering::kNoNode;  // the percept's winner when the action was chosen
  bool unknown_goal_ = false;
  std::uint32_t search_taken_ = 0;  // this search's steps
  bool goal_question_ = false;      // the goal picture looks like places apart: ask which, once
  std::array<Hypothesis, kMaxCandidates> goal_candidates_{};
  std::uint32_t goal_candidate_count_ = 0;
  std::uint64_t goal_questions_ = 0;
  // Whether two nodes are one place (headings a spin or two apart, or
  // nodes with the same view beside them).
  bool one_place(std::uint32_t a, std::uint32_t b) const noexcept;
  std::uint64_t search_total_ = 0, searches_ = 0;
  std::uint32_t unsure_ = 0;
  bool asked_where_ = false;
  bool localising_ = false;
  std::uint32_t localise_taken_ = 0, sure_in_row_ = 0;
  std::uint64_t learned_ = 0, unconfirmed_ = 0, ambiguous_asked_ = 0;
};

}  // namespace engram::planner
