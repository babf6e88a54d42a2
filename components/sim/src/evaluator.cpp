#include "engram/sim/evaluator.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "engram/sim/optimal_paths.hpp"

namespace engram::sim {
namespace {

using clustering::kNoNode;
using planner::Action;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : "null"; }

// Keeps ids the evaluator holds (previous node, goal node) valid across merges.
struct IdFollower final : clustering::MergeListener {
  std::uint32_t* ids[2];
  void on_merge(std::uint32_t kept, std::uint32_t removed, std::uint32_t moved) noexcept override {
    for (auto* id : ids) {
      if (*id == removed) *id = kept;
      else if (*id == moved && moved != removed) *id = removed;
    }
  }
};

// One closed-loop step's perception: render, features, learn or classify.
struct Perception {
  Renderer& renderer;
  clustering::FeatureExtractor& features;
  clustering::Clusterer& memory;
  std::vector<float> x;
  std::uint64_t frame = 0;
  const OptimalPaths* oracle = nullptr;  // perfect memory: node = true state
  std::uint32_t see(const Pose& p, bool learn) {
    if (oracle) return static_cast<std::uint32_t>(oracle->state_index(p));
    const cv::Mat& img = renderer.render(p, frame++);
    (void)features.extract(img, x.data());
    return learn ? memory.learn(x.data()).node : memory.classify(x.data()).node;
  }
};

}  // namespace

std::string EvalResult::json() const {
  std::string help = "{";
  bool first = true;
  for (const auto& [k, v] : help_requests) {
    help += fmt::format("{}\"{}\": {}", first ? "" : ", ", k, v);
    first = false;
  }
  help += "}";
  return fmt::format(
      "{{\"world\": \"{}\", \"clusterer\": \"{}\", \"nodes\": {}, \"nodes_used\": {}, \"train_steps\": {}, "
      "\"goals\": {}, \"seed\": {}, \"operator\": \"{}\", \"success_rate\": {}, \"goal_node_rate\": {}, "
      "\"steps_ratio_mean\": {}, \"steps_ratio_median\": {}, \"help_requests\": {}, \"overrides\": {}, "
      "\"quantization_error\": {}, \"topographic_error\": {}, \"train_steps_per_second\": {}, "
      "\"steps_per_second\": {}, \"total_steps\": {}}}",
      world, clusterer, nodes, nodes_used, train_steps, goals, seed, operator_kind, num(success_rate),
      num(goal_node_rate), num(steps_ratio_mean), num(steps_ratio_median), help, overrides, num(quantization_error),
      num(topographic_error), num(train_steps_per_second), num(steps_per_second), total_steps);
}

Result<EvalResult> run_eval(const World& world, const EvalConfig& cfg, const Progress& progress) {
  if (cfg.kinematics.headings != 4 && cfg.kinematics.headings != 8) return make_error("headings must be 4 or 8", 2);
  Kinematics kin(world, cfg.kinematics);
  if (!kin.valid(world.start)) return make_error(fmt::format("the world's start heading {} is not one of {} headings", world.start.heading, cfg.kinematics.headings), 2);
  clustering::FeatureExtractor features(cfg.features);
  auto made = clustering::make_clusterer(cfg.clusterer, features.dims());
  if (!made) return made.error();
  auto memory = std::move(made).value();
  OptimalPaths optimal(world, kin);
  const auto states = static_cast<std::uint32_t>(optimal.states().size());
  planner::ChainConfig cc{cfg.oracle_memory ? states : memory->capacity(), static_cast<std::uint32_t>(kin.actions()),
                          cfg.max_successors};
  planner::MarkovChain chain(cc);
  planner::PolicyConfig pc = cfg.policy;
  pc.actions = static_cast<std::uint32_t>(kin.actions());
  pc.seed = cfg.seed;
  planner::Policy policy(pc, cc);
  Renderer renderer(world, cfg.kinematics.headings, cfg.render);
  memory->add_merge_listener(&chain);
  std::uint32_t prev_node = kNoNode, goal_node = kNoNode;
  IdFollower follower;
  follower.ids[0] = &prev_node;
  follower.ids[1] = &goal_node;
  memory->add_merge_listener(&follower);
  Perception see{renderer, features, *memory, std::vector<float>(static_cast<std::size_t>(features.dims())), 0,
                 cfg.oracle_memory ? &optimal : nullptr};

  EvalResult r;
  r.world = world.name;
  r.clusterer = clustering::to_string(cfg.clusterer.kind);
  r.operator_kind = cfg.oracle ? "oracle" : "none";
  r.nodes = cc.nodes;
  if (cfg.oracle_memory) r.clusterer = "oracle";
  r.train_steps = cfg.train_steps;
  r.goals = cfg.goals;
  r.seed = cfg.seed;
  for (const char* reason : {"no_path", "over_estimate"}) r.help_requests[reason] = 0;

  // ---- training: explore from the start, learning on ----
  Pose pose = world.start;
  Action last = Action::Stop;
  policy.set_mode(planner::Mode::Explore);
  const auto t_train = std::chrono::steady_clock::now();
  for (std::uint32_t s = 0; s < cfg.train_steps; ++s) {
    const std::uint32_t node = see.see(pose, true);
    if (prev_node != kNoNode && last != Action::Stop)
      chain.record(prev_node, static_cast<std::uint32_t>(planner::index_of(last)), node);
    planner::PolicyInput in;
    in.node = node;
    last = policy.decide(chain, in).action;
    pose = kin.step(pose, last).pose;
    prev_node = node;
    if (progress && (s % 250 == 0 || s + 1 == cfg.train_steps)) progress("train", s + 1, cfg.train_steps);
  }
  r.train_steps_per_second = cfg.train_steps / std::max(1e-9, seconds_since(t_train));

  // Map quality on the views of every reachable pose (up to 2000, seeded sample).
  std::mt19937_64 rng(cfg.seed * 7919 + 17);
  const std::vector<Pose> reachable = optimal.reachable_from(world.start);
  {
    std::vector<Pose> sample = reachable;
    std::shuffle(sample.begin(), sample.end(), rng);
    if (sample.size() > 2000) sample.resize(2000);
    std::vector<float> views;
    for (const Pose& p : sample) {
      (void)features.extract(renderer.render(p, 0), see.x.data());
      views.insert(views.end(), see.x.begin(), see.x.end());
    }
    r.quantization_error = clustering::quantization_error(*memory, views, features.dims());
    r.topographic_error = clustering::topographic_error(*memory, views, features.dims());
  }

  // ---- goal episodes ----
  std::uniform_int_distribution<std::size_t> pick(0, reachable.size() - 1);
  std::vector<double> ratios;
  std::uint32_t successes = 0, node_reached = 0;
  std::uint64_t loop_steps = 0;
  const auto t_goals = std::chrono::steady_clock::now();
  std::vector<float> goal_x(static_cast<std::size_t>(features.dims()));
  for (std::uint32_t g = 0; g < cfg.goals; ++g) {
    Pose start, goal;
    int best = 0;
    do {
      start = reachable[pick(rng)];
      goal = reachable[pick(rng)];
      optimal.set_goal(goal);
      best = optimal.distance(start);
    } while (best <= 0);
    // The goal image: the view at the goal pose, as a person's photo of the place.
    (void)features.extract(renderer.render(goal, see.frame), goal_x.data());
    goal_node = cfg.oracle_memory ? static_cast<std::uint32_t>(optimal.state_index(goal)) : memory->classify(goal_x.data()).node;
    policy.set_mode(planner::Mode::Seek);
    policy.set_goal(goal_node);
    pose = start;
    prev_node = kNoNode;  // teleported: no transition to learn
    last = Action::Stop;
    const auto limit = static_cast<std::uint32_t>(std::ceil(cfg.step_limit * best));
    std::uint32_t steps = 0;
    bool override_next = false, success = false, reached_node = false;
    for (std::uint32_t cycle = 0; cycle < limit * 4 + 16 && steps < limit; ++cycle) {
      const std::uint32_t node = see.see(pose, cfg.learn_in_episodes);
      ++loop_steps;
      if (node == goal_node) reached_node = true;
      if (prev_node != kNoNode && last != Action::Stop)
        chain.record(prev_node, static_cast<std::uint32_t>(planner::index_of(last)), node);
      if (goal_node != kNoNode && policy.goal() != goal_node) policy.set_goal(goal_node);  // followed a merge
      planner::PolicyInput in;
      in.node = node;
      if (override_next) {
        in.has_override = true;
        in.override_action = optimal.best_action(pose);
        ++r.overrides;
        override_next = false;
      }
      const planner::Decision d = policy.decide(chain, in);
      prev_node = node;
      last = d.action;
      if (d.goal_reached) {
        reached_node = true;
        break;  // the robot believes it is there and stops
      }
      if (d.help != planner::HelpReason::None) {
        ++r.help_requests[planner::to_string(d.help)];
        if (!cfg.oracle) break;
        override_next = true;
        continue;
      }
      if (d.action == Action::Stop) continue;
      pose = kin.step(pose, d.action).pose;
      ++steps;
      if (pose == goal) {
        success = true;
        break;
      }
    }
    if (success) {
      ++successes;
      ratios.push_back(static_cast<double>(steps) / best);
    }
    // The goal node counts as reached if the robot perceived it at some cycle
    // (for a success, the view at the final pose).
    if (success && !reached_node) reached_node = see.see(pose, false) == goal_node;
    node_reached += reached_node;
    if (progress) progress("goals", g + 1, cfg.goals);
  }
  const double goal_secs = seconds_since(t_goals);
  r.success_rate = cfg.goals ? static_cast<double>(successes) / cfg.goals : 0;
  r.goal_node_rate = cfg.goals ? static_cast<double>(node_reached) / cfg.goals : 0;
  if (!ratios.empty()) {
    double sum = 0;
    for (double v : ratios) sum += v;
    r.steps_ratio_mean = sum / static_cast<double>(ratios.size());
    std::sort(ratios.begin(), ratios.end());
    const std::size_t n = ratios.size();
    r.steps_ratio_median = n % 2 ? ratios[n / 2] : (ratios[n / 2 - 1] + ratios[n / 2]) / 2;
  } else {
    r.steps_ratio_mean = r.steps_ratio_median = std::numeric_limits<double>::quiet_NaN();
  }
  r.total_steps = cfg.train_steps + loop_steps;
  r.steps_per_second = static_cast<double>(loop_steps) / std::max(1e-9, goal_secs);
  r.nodes_used = cfg.oracle_memory ? cc.nodes : memory->node_count();
  return r;
}

}  // namespace engram::sim
